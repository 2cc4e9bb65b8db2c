//! Stage 7, reproduction under the lone-ancestor rules: every capture removes the prey and adds
//! a copy of the predator, sometimes mutated, at a random free place.
//!
//! For each [`Capture`] message of the step, in order: the prey is despawned with its parts; the
//! child is the predator's type's body, mutated with probability 0.1 (then again with
//! probability 0.4, and again, …; see [`crate::evolution::mutation`]); a mutated child founds a new type
//! whose parent is the predator's type, an unmutated one shares it. The child gets a random
//! orientation and up to 40 random positions at which its bounding box must overlap no other
//! creature's (on the torus); if none is clear the child is lost and the failure counted, and the
//! population shrinks.
//!
//! The rule is one plugin, [`crate::evolution::plugin::ReproductionPlugin`]; a different rule (a contest that moves the
//! loser instead) is another plugin filling the same set, used in its place.
//!
//! Where the child's genome comes from is the one thing a plugin may change within the rule: a
//! [`Breeder`] resource, if there is one, makes the genome that mutation starts from and sees
//! each mutation ([`Breed`]). Without one (the paper's world) it is the predator's type's body.

use bevy_ecs::message::{MessageCursor, Messages};
use bevy_ecs::prelude::*;
use glam::DVec2;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::base::clock::SimClock;
use crate::base::parallel::Parallelism;
use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::body::{BodyCount, Creature, Points};
use crate::evolution::capture::{Capture, read_captures};
use crate::evolution::mutation::{MutationRules, try_mutate_once_with};
use crate::evolution::placement::{Occupancy, TorusBox};
use crate::evolution::spawn::spawn_creature;
use crate::evolution::species::TypeRegistry;

/// The numbers of the lone-ancestor rules (defaults: the paper's).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReproductionSettings {
    /// Probability that a child is mutated. Paper: 0.1.
    #[serde(deserialize_with = "crate::base::bounds::probability")]
    pub mutation_probability: f64,
    /// Probability of one more mutation after each. Paper: 0.4.
    #[serde(deserialize_with = "crate::base::bounds::probability_below_one")]
    pub mutate_again: f64,
    /// Placement tries for a child. Paper: 40.
    pub placement_tries: u32,
}

impl Default for ReproductionSettings {
    fn default() -> Self {
        Self {
            mutation_probability: 0.1,
            mutate_again: 0.4,
            placement_tries: 40,
        }
    }
}

/// Running totals of a world's evolution.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EvolutionCounters {
    pub captures: u64,
    /// Children placed (the initial population not included).
    pub births: u64,
    /// Children lost because no clear spot was found.
    pub placement_failures: u64,
}

impl EvolutionCounters {
    /// The world's counters (all zero in a world that does not evolve).
    pub fn of(world: &World) -> EvolutionCounters {
        world
            .get_resource::<EvolutionCounters>()
            .copied()
            .unwrap_or_default()
    }
}

/// What became of one capture's child: written by [`reproduce`] for each capture it applies, in
/// the captures' order, for any system after the reproduction set (the energy model's
/// [`crate::evolution::energy::endow_births`], a host's).
#[derive(Message, Debug, Clone, Copy, PartialEq)]
pub struct Birth {
    /// The predator whose copy the child is.
    pub parent: Entity,
    /// The prey it ate.
    pub prey: Entity,
    /// The child, or `None` if no free place was found for it.
    pub child: Option<Entity>,
}

/// The genome a child starts from, before its mutations, and a note for the event log and the
/// type's record (beside the mutations' names).
#[derive(Debug, Clone, PartialEq)]
pub struct Conceived {
    pub genome: CreatureDesc,
    pub note: Option<String>,
}

impl Conceived {
    /// `genome` as it is (the asexual copy).
    pub fn copy(genome: CreatureDesc) -> Conceived {
        Conceived { genome, note: None }
    }
}

/// How a child's genome is made under the lone-ancestor rule, when a plugin replaces the
/// predator's copy (sexual reproduction: [`crate::evolution::mating`]). Called by [`reproduce`]
/// for each capture, in order, with the prey already removed.
pub trait Breed: Send + Sync + 'static {
    /// The child's genome before mutation; `None` if there is none to give (the predator's
    /// type is gone: no child).
    fn conceive(&mut self, world: &mut World, capture: &Capture) -> Option<Conceived>;
    /// Sees each mutation of the child as it is made: `before` is the genome it changed, `after`
    /// the result, which it may amend (but not in structure or numbers: it is the child).
    fn mutated(&mut self, world: &mut World, before: &CreatureDesc, after: &mut CreatureDesc);
}

/// The [`Breed`] in force, if a plugin put one in the world.
#[derive(Resource)]
pub struct Breeder(pub Box<dyn Breed>);

/// Ages the birth messages once per step.
pub fn update_birth_messages(mut messages: ResMut<Messages<Birth>>) {
    messages.update();
}

/// One thing that happened, for the event log.
#[derive(Debug, Clone, PartialEq)]
pub struct LifeEvent {
    pub step: u64,
    /// Fraction of the step at which the capture happened.
    pub time: f64,
    pub predator: u64,
    pub predator_type: u32,
    pub prey: u64,
    pub prey_type: u32,
    /// The child's id and type, or `None` if it could not be placed.
    pub child: Option<(u64, u32)>,
    /// Mutations applied to the child (empty: an identical copy).
    pub mutations: Vec<String>,
}

/// Events since the log was last drained. Off by default (a host that never drains it would
/// only accumulate); the headless runner turns it on when it writes `events.csv`.
#[derive(Resource, Debug, Clone, Default)]
pub struct EventLog {
    pub enabled: bool,
    pub events: Vec<LifeEvent>,
}

/// The axis-aligned box of every creature alive, from its current points (unwrapped around its
/// first point), worked out on the threads in a large world (into `held`: one per creature,
/// with its owner).
pub fn occupancy_of(
    world: &mut World,
    occupancy: &mut Occupancy,
    held: &mut Vec<Option<(TorusBox, Entity)>>,
) {
    let torus = *world.resource::<Torus>();
    occupancy.clear(&torus);
    held.clear();
    let parallelism = world
        .get_resource::<Parallelism>()
        .cloned()
        .unwrap_or_default();
    let points = world.get_resource::<BodyCount>().map_or(0, |c| c.points);
    let mut creatures = world.query_filtered::<(Entity, &Points), With<Creature>>();
    let bodies: Vec<(Entity, &Points)> = creatures.iter(world).collect();
    parallelism.map_into(points, bodies.len(), held, |k| {
        let (owner, body) = bodies[k];
        let (lo, hi) = bounds(body.0.iter().map(|p| p.position), &torus)?;
        Some((box_around(lo, hi, &torus), owner))
    });
    occupancy.fill(held.iter().flatten().copied());
}

/// The box with corners `lo` and `hi` (unwrapped).
fn box_around(lo: DVec2, hi: DVec2, torus: &Torus) -> TorusBox {
    TorusBox {
        centre: torus.wrap((lo + hi) * 0.5),
        half: (hi - lo) * 0.5,
    }
}

/// The corners of the box around `positions`, unwrapped next to the first; `None` for none.
fn bounds(positions: impl Iterator<Item = DVec2>, torus: &Torus) -> Option<(DVec2, DVec2)> {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    let mut origin = None;
    for p in positions {
        let o = *origin.get_or_insert(p);
        let q = o + torus.minimum_image(p - o);
        lo = lo.min(q);
        hi = hi.max(q);
    }
    origin.map(|_| (lo, hi))
}

/// The boxes of every creature alive, taken once per step (at its first capture) and then kept
/// up to date capture by capture: O(creatures) per step with captures, not per capture.
#[derive(Debug, Default)]
pub struct StepOccupancy {
    pub boxes: Occupancy,
    step: Option<u64>,
    /// Scratch: the box of every creature, with its owner.
    held: Vec<Option<(TorusBox, Entity)>>,
}

impl StepOccupancy {
    /// Takes every creature's box if this step has not yet.
    pub fn ready(&mut self, world: &mut World) {
        let step = world.resource::<SimClock>().step;
        if self.step != Some(step) {
            occupancy_of(world, &mut self.boxes, &mut self.held);
            self.step = Some(step);
        }
    }

    /// Forgets the box of a creature that died or is about to move (after [`StepOccupancy::ready`]).
    pub fn remove(&mut self, world: &mut World, creature: Entity) {
        self.ready(world);
        self.boxes.remove_owner(creature);
    }
}

/// A random pose for `body` clear of every creature alive (at most `tries` positions), drawn
/// from the world's generator. On success the pose's box is recorded (without an owner: give it
/// one with [`Occupancy::own_last`]).
pub fn free_pose(
    world: &mut World,
    occupancy: &mut StepOccupancy,
    body: &CreatureDesc,
    tries: u32,
) -> Option<crate::evolution::spawn::Pose> {
    let torus = *world.resource::<Torus>();
    occupancy.ready(world);
    let mut rng = world.resource_mut::<SimRng>();
    occupancy
        .boxes
        .place_randomly(body, tries, &torus, &mut rng)
}

/// Removes a captured creature with its parts and counts the capture (for its predator's type,
/// and in [`EvolutionCounters`]). `false` if it was already gone.
pub fn remove_prey(world: &mut World, capture: &Capture, step: u64) -> bool {
    if world.get_entity(capture.prey).is_err() {
        return false;
    }
    world.despawn(capture.prey);
    let mut types = world.resource_mut::<TypeRegistry>();
    types.died(capture.prey_type, step);
    types.captured(capture.predator_type);
    world.resource_mut::<EvolutionCounters>().captures += 1;
    true
}

/// Applies this step's captures under the lone-ancestor rules.
pub fn reproduce(
    world: &mut World,
    mut cursor: Local<MessageCursor<Capture>>,
    mut occupancy: Local<StepOccupancy>,
    mut captures: Local<Vec<Capture>>,
) {
    read_captures(world, &mut cursor, &mut captures);
    if captures.is_empty() {
        return;
    }
    let settings = *world.resource::<ReproductionSettings>();
    let rules = world
        .get_resource::<MutationRules>()
        .copied()
        .unwrap_or_default();
    let step = world.resource::<SimClock>().step;
    let bred = world.contains_resource::<Breeder>();
    // The boxes are taken while every creature is alive, before a prey goes.
    occupancy.ready(world);
    for capture in captures.iter() {
        // The prey goes first, so its place is free for the child.
        if !remove_prey(world, capture, step) {
            continue;
        }
        occupancy.remove(world, capture.prey);

        let (child, mutations, note) = if bred {
            // A plugin's genome, then its mutations, each seen by the plugin (its own resource,
            // taken out of the world while it works; the generator a copy, put back after).
            let made = world.resource_scope(|world, mut b: Mut<Breeder>| {
                let conceived = b.0.conceive(world, capture)?;
                let mut rng = world.resource::<SimRng>().clone();
                let (child, mutations) = mutated_copy_seen(
                    conceived.genome,
                    &settings,
                    rules,
                    &mut rng,
                    &mut |before, after| b.0.mutated(world, before, after),
                );
                *world.resource_mut::<SimRng>() = rng;
                Some((child, mutations, conceived.note))
            });
            let Some(made) = made else {
                continue;
            };
            made
        } else {
            let Some(parent) = world
                .resource::<TypeRegistry>()
                .description(capture.predator_type)
                .cloned()
            else {
                continue;
            };
            let mut rng = world.resource_mut::<SimRng>();
            let (child, mutations) = mutated_copy(parent, &settings, rules, &mut rng);
            (child, mutations, None)
        };
        let made: Vec<String> = note
            .into_iter()
            .chain(mutations.iter().map(|m| m.to_string()))
            .collect();
        let species = if made.is_empty() {
            capture.predator_type
        } else {
            world.resource_mut::<TypeRegistry>().derive(
                capture.predator_type,
                child.clone(),
                made.clone(),
                step,
            )
        };
        let pose = free_pose(world, &mut occupancy, &child, settings.placement_tries);
        let spawned = pose.map(|pose| {
            let entity = spawn_creature(world, &child, pose, species);
            occupancy.boxes.own_last(entity);
            entity
        });
        if let Some(mut births) = world.get_resource_mut::<Messages<Birth>>() {
            births.write(Birth {
                parent: capture.predator,
                prey: capture.prey,
                child: spawned,
            });
        }
        let placed = spawned.map(|entity| world.get::<Creature>(entity).map_or(0, |c| c.id));
        {
            let mut counters = world.resource_mut::<EvolutionCounters>();
            if placed.is_some() {
                counters.births += 1;
            } else {
                counters.placement_failures += 1;
            }
        }
        if placed.is_none() {
            // A new type whose only child found no place never lived: it leaves at once.
            world.resource_mut::<TypeRegistry>().release(species, step);
        }
        let mut log = world.resource_mut::<EventLog>();
        if log.enabled {
            log.events.push(LifeEvent {
                step,
                time: capture.time,
                predator: capture.predator_id,
                predator_type: capture.predator_type,
                prey: capture.prey_id,
                prey_type: capture.prey_type,
                child: placed.map(|id| (id, species)),
                mutations: made,
            });
        }
    }
}

/// A copy of `parent`, mutated (under `rules`) with `settings.mutation_probability`, then again
/// while a draw falls under `settings.mutate_again`. Returns the child and what was applied.
pub fn mutated_copy(
    parent: CreatureDesc,
    settings: &ReproductionSettings,
    rules: MutationRules,
    rng: &mut SimRng,
) -> (CreatureDesc, Vec<crate::evolution::mutation::Mutation>) {
    mutated_copy_seen(parent, settings, rules, rng, &mut |_, _| {})
}

/// [`mutated_copy`], calling `seen` after each mutation with the genome before it and the
/// result (which `seen` may amend, as a [`Breed`] does with its marks).
pub fn mutated_copy_seen(
    mut parent: CreatureDesc,
    settings: &ReproductionSettings,
    rules: MutationRules,
    rng: &mut SimRng,
    seen: &mut dyn FnMut(&CreatureDesc, &mut CreatureDesc),
) -> (CreatureDesc, Vec<crate::evolution::mutation::Mutation>) {
    let mut applied = Vec::new();
    if rng.0.random::<f64>() < settings.mutation_probability {
        loop {
            let before = parent.clone();
            let Some(m) = try_mutate_once_with(&mut parent, rules, &mut rng.0) else {
                break;
            };
            seen(&before, &mut parent);
            applied.push(m);
            if rng.0.random::<f64>() >= settings.mutate_again {
                break;
            }
        }
    }
    (parent, applied)
}
