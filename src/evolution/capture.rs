//! Stage 6, capture: a creature captures another when its mouth comes within the heart radius of
//! the other's heart at any moment of the step.
//!
//! Mouth and heart are taken to move in straight lines over the step, so the test is on their
//! paths and nothing tunnels at speed: with o the mouth-to-heart vector at the start and δ its
//! change over the step (both by the minimum-image rule), the first t ∈ [0, 1] with
//! |o + tδ| < r is the capture time. Captures are applied in time order (ties by predator id,
//! then prey id); a creature already eaten in this step neither captures nor is eaten again.
//! Each applied capture is written as a [`Capture`] message, in that order, for the
//! reproduction stage and for any host system.
//!
//! A mouth far from every heart is not tested again until a heart could have come within the
//! radius ([`MouthMemo`]): the same captures, bit for bit, with fewer grid queries.

use bevy_ecs::message::{MessageCursor, Messages};
use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::parallel::Parallelism;
use crate::base::torus::Torus;
use crate::body::{BodyCount, Creature, OrganPaths, Organs, PartsMoved, SensedPart};
use crate::evolution::grid::{ChangeMarks, HeartRadius, OrganGrids, rounding_allowance};

/// One capture: `predator`'s mouth reached `prey`'s heart at `time` ∈ [0, 1] within the step.
#[derive(Message, Debug, Clone, Copy, PartialEq)]
pub struct Capture {
    pub predator: Entity,
    pub prey: Entity,
    pub predator_id: u64,
    pub prey_id: u64,
    pub predator_type: u32,
    pub prey_type: u32,
    /// Step in which the capture happened (the step counter before it advances).
    pub step: u64,
    /// Fraction of the step at which the mouth reached the heart radius.
    pub time: f64,
}

/// The first time t ∈ [0, 1] at which a point starting at offset `o` from another and moving by
/// `delta` relative to it comes within `r`, if it does.
#[inline]
pub fn swept_hit(o: DVec2, delta: DVec2, r: f64) -> Option<f64> {
    let c = o.length_squared() - r * r;
    if c < 0.0 {
        return Some(0.0);
    }
    let a = delta.length_squared();
    if a == 0.0 {
        return None;
    }
    let b = o.dot(delta);
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    // The smaller root of a t² + 2 b t + c = 0; c ≥ 0 so both roots have the sign of −b.
    let t = (-b - disc.sqrt()) / a;
    (0.0..=1.0).contains(&t).then_some(t)
}

/// What the capture stage keeps of a mouth from step to step, to pass over it while it is far
/// from every heart.
///
/// When a mouth is tested in full, `gap` is the distance from it to the nearest heart of
/// another creature, less the heart radius (capped at how far the query looked). Over later
/// steps the mouth moves along its paths by at most `moved` in all, and any heart by at most
/// [`OrganGrids::heart_travel`] now less `hearts` (distances on the torus obey the triangle
/// inequality): while the two sum to less than the gap, no heart comes within the radius of
/// the mouth at any moment of a step, so no swept test can find a capture, and the mouth is
/// not tested (the same captures, bit for bit, as testing it). A heart that arrives is
/// checked against `at`; anything else that moves parts voids every memo.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct MouthMemo {
    /// The mouth's position at the full test.
    at: DVec2,
    /// Distance to the nearest heart less the radius; −∞ when nothing is kept.
    gap: f64,
    /// How far the mouth has moved since (summed step by step).
    moved: f64,
    /// [`OrganGrids::heart_travel`] at the full test.
    hearts: f64,
}

impl Default for MouthMemo {
    fn default() -> Self {
        MouthMemo::NONE
    }
}

impl MouthMemo {
    /// Nothing kept: the mouth is tested in full.
    pub const NONE: MouthMemo = MouthMemo {
        at: DVec2::ZERO,
        gap: f64::NEG_INFINITY,
        moved: 0.0,
        hearts: 0.0,
    };
}

/// A capture found this step, before resolution (kept between steps only for its buffer).
#[derive(Debug, Clone, Copy)]
pub struct Candidate {
    pub time: f64,
    pub predator_id: u64,
    pub prey_id: u64,
    pub predator: Entity,
    pub prey: Entity,
    pub predator_type: u32,
    pub prey_type: u32,
}

/// Finds every mouth that reached another creature's heart during the step and writes the
/// captures that apply, in time order.
#[allow(clippy::too_many_arguments)]
pub fn detect_captures(
    torus: Res<Torus>,
    radius: Res<HeartRadius>,
    grid: Res<OrganGrids>,
    clock: Res<crate::base::clock::SimClock>,
    parts_moved: Res<PartsMoved>,
    count: Res<BodyCount>,
    mut writer: MessageWriter<Capture>,
    parallelism: Res<Parallelism>,
    mut mouths: Query<(Entity, &Creature, &Organs, &OrganPaths, &mut MouthMemo)>,
    others: Query<(&Creature, &OrganPaths)>,
    mut found: Local<Vec<Vec<Candidate>>>,
    mut candidates: Local<Vec<Candidate>>,
    mut eaten: Local<Vec<Entity>>,
    mut near: Local<ChangeMarks>,
) {
    let mut moved = parts_moved.0 || torus.is_changed() || radius.is_changed();
    let r = radius.0;
    let torus = *torus;
    // Where hearts arrived, so that a kept memo checks them only if one is near it.
    let arrived = grid.arrivals.iter().filter(|c| c.0 == SensedPart::Heart);
    let reach = r + grid.hearts.one_ring_beyond(r);
    moved |= near.follow(&torus, reach, moved, arrived.map(|c| c.1));
    let near = &*near;
    let grid = &*grid;
    let test = MouthTest {
        torus,
        r,
        beyond: grid.hearts.one_ring_beyond(r),
        hearts: grid.heart_travel,
        tolerance: rounding_allowance(&torus, grid.heart_travel),
    };
    // Each mouth's swept test against the hearts near it, mouths split among the threads; the
    // candidates are then put in one total order, so the split does not matter.
    let parts = parallelism.for_each_item(
        count.points,
        mouths
            .iter_mut()
            .filter(|(_, _, organs, _, _)| organs.mouth.is_some()),
        &mut found,
        |(entity, creature, _, paths, mut memo), out: &mut Vec<Candidate>| {
            let memo = memo.bypass_change_detection();
            if moved {
                *memo = MouthMemo::NONE;
            } else if memo.gap > 0.0 && near.near(memo.at) {
                for &(part, q) in &grid.arrivals {
                    if part == SensedPart::Heart {
                        test.arrival(memo, q);
                    }
                }
            }
            test.mouth(grid, (entity, creature), paths.mouth, memo, &others, out);
        },
    );
    candidates.clear();
    for part in found[..parts].iter_mut() {
        candidates.append(part);
    }
    if candidates.is_empty() {
        return;
    }
    // The prey's id and type, for the order and the message.
    for c in candidates.iter_mut() {
        if let Ok((prey, _)) = others.get(c.prey) {
            (c.prey_id, c.prey_type) = (prey.id, prey.species);
        }
    }
    candidates.sort_by(|a, b| {
        a.time
            .total_cmp(&b.time)
            .then(a.predator_id.cmp(&b.predator_id))
            .then(a.prey_id.cmp(&b.prey_id))
    });
    eaten.clear();
    for c in candidates.iter() {
        if eaten.contains(&c.predator) || eaten.contains(&c.prey) {
            continue;
        }
        eaten.push(c.prey);
        writer.write(Capture {
            predator: c.predator,
            prey: c.prey,
            predator_id: c.predator_id,
            prey_id: c.prey_id,
            predator_type: c.predator_type,
            prey_type: c.prey_type,
            step: clock.step,
            time: c.time,
        });
    }
}

/// What testing a mouth needs, shared by every mouth of a step.
struct MouthTest {
    torus: Torus,
    r: f64,
    /// How far past the radius a full test looks for the nearest heart.
    beyond: f64,
    /// [`OrganGrids::heart_travel`] now.
    hearts: f64,
    tolerance: f64,
}

impl MouthTest {
    /// The candidates of the mouth of `predator` (every other creature's heart its path
    /// `[position, previous]` meets in this step, with the time it meets it; the prey's id and
    /// type left to fill) into `out`, unless `memo` shows it far from every heart; `memo`
    /// brought up to date.
    #[inline]
    fn mouth(
        &self,
        grid: &OrganGrids,
        (predator, creature): (Entity, &Creature),
        [mouth_at, mouth_before]: [DVec2; 2],
        memo: &mut MouthMemo,
        others: &Query<(&Creature, &OrganPaths)>,
        out: &mut Vec<Candidate>,
    ) {
        let torus = &self.torus;
        let mouth_motion = torus.minimum_image(mouth_at - mouth_before);
        let mouth_moved = mouth_motion.length();
        memo.moved += mouth_moved;
        if memo.moved + (self.hearts - memo.hearts) + self.tolerance < memo.gap {
            return;
        }
        let r = self.r;
        let reach = (r + mouth_moved + grid.max_heart_motion).max(r + self.beyond);
        let start = mouth_before;
        let mut nearest = f64::INFINITY;
        grid.hearts.for_each_near(mouth_at, reach, |heart| {
            if heart.owner == predator {
                return;
            }
            nearest = nearest.min(
                torus
                    .minimum_image(heart.position - mouth_at)
                    .length_squared(),
            );
            // The heart's start, from its creature's paths (not in the grid's entries, so that
            // they stay small).
            let Ok((_, paths)) = others.get(heart.owner) else {
                return;
            };
            let previous = paths.heart[1];
            let o = torus.minimum_image(start - previous);
            let delta = mouth_motion - torus.minimum_image(heart.position - previous);
            if let Some(time) = swept_hit(o, delta, r) {
                out.push(Candidate {
                    time,
                    predator_id: creature.id,
                    prey_id: 0,
                    predator,
                    prey: heart.owner,
                    predator_type: creature.species,
                    prey_type: 0,
                });
            }
        });
        *memo = MouthMemo {
            at: mouth_at,
            gap: self.beyond.min(nearest.sqrt() - r),
            moved: 0.0,
            hearts: self.hearts,
        };
    }

    /// Narrows the gap of `memo` to a heart that arrived at `q`.
    #[inline]
    fn arrival(&self, memo: &mut MouthMemo, q: DVec2) {
        memo.gap = memo
            .gap
            .min(self.torus.minimum_image(q - memo.at).length() - self.r);
    }
}

/// The capture messages `cursor` has not yet read, in the order they were written, into `into`
/// (cleared first). For exclusive systems that apply captures.
pub fn read_captures(world: &World, cursor: &mut MessageCursor<Capture>, into: &mut Vec<Capture>) {
    into.clear();
    into.extend(cursor.read(world.resource::<Messages<Capture>>()).copied());
}

/// Ages the capture messages once per step.
pub fn update_capture_messages(mut messages: ResMut<Messages<Capture>>) {
    messages.update();
}
