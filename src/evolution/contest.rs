//! The paper's two experiments as reproduction rules, each a plugin that fills
//! [`crate::base::labels::StickyFeetSystems::Reproduction`] in place of [`crate::evolution::plugin::ReproductionPlugin`]:
//!
//! - [`crate::evolution::plugin::ContestPlugin`], the between-generation contest: a captured creature is moved to a random
//!   free place (same body, at rest) instead of dying; nothing is copied or mutated; captures are
//!   counted per predator type, and captures between creatures of one type are ignored.
//! - [`crate::evolution::plugin::TournamentPlugin`]: the winner of each encounter between two types is copied, unmutated,
//!   and the loser removed; encounters within one type are ignored. A tournament is over when one
//!   type is left.

use std::collections::BTreeMap;

use bevy_ecs::message::MessageCursor;
use bevy_ecs::prelude::*;
use serde::Serialize;

use crate::base::clock::SimClock;
use crate::base::torus::Torus;
use crate::body::Points;
use crate::evolution::capture::{Capture, read_captures};
use crate::evolution::reproduction::{
    EvolutionCounters, ReproductionSettings, StepOccupancy, free_pose, remove_prey,
};
use crate::evolution::spawn::{Pose, spawn_creature};
use crate::evolution::species::TypeRegistry;

/// Captures counted under the contest and tournament rules.
#[derive(Resource, Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct ContestScores {
    /// Captures of another type's creature, by predator type.
    pub captures: BTreeMap<u32, u64>,
    /// Captures between creatures of one type (ignored).
    pub same_type: u64,
    /// Captured creatures that found no free place to move to (contest) or children that found
    /// none (tournament).
    pub placement_failures: u64,
    /// Step at which only one type was left (tournament).
    pub decided_at: Option<u64>,
}

fn count_capture(world: &mut World, capture: &Capture) {
    *world
        .resource_mut::<ContestScores>()
        .captures
        .entry(capture.predator_type)
        .or_default() += 1;
}

/// Counts this step's captures between types and moves each prey to a random free place.
pub fn move_the_captured(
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
    let torus = *world.resource::<Torus>();
    for capture in captures.iter() {
        if capture.predator_type == capture.prey_type {
            world.resource_mut::<ContestScores>().same_type += 1;
            continue;
        }
        count_capture(world, capture);
        world
            .resource_mut::<TypeRegistry>()
            .captured(capture.predator_type);
        world.resource_mut::<EvolutionCounters>().captures += 1;
        // The prey's body at rest, placed clear of every creature (its own present place
        // included).
        let Some(body) = world
            .resource::<TypeRegistry>()
            .description(capture.prey_type)
            .cloned()
        else {
            continue;
        };
        match free_pose(world, &mut occupancy, &body, settings.placement_tries) {
            Some(pose) => {
                move_creature(world, capture.prey, &body, pose, &torus);
                // Its old place is free again; the new one is its.
                occupancy.boxes.remove_owner(capture.prey);
                occupancy.boxes.own_last(capture.prey);
            }
            None => world.resource_mut::<ContestScores>().placement_failures += 1,
        }
    }
}

/// Puts every point of `creature` where `pose` puts the matching point of `body`, at rest.
fn move_creature(
    world: &mut World,
    creature: Entity,
    body: &crate::body::creature::CreatureDesc,
    pose: Pose,
    torus: &Torus,
) {
    let Some(mut points) = world.get_mut::<Points>(creature) else {
        return;
    };
    // The body pass sees that something moved them (what sensing and capture kept is void).
    for (p, d) in points.0.iter_mut().zip(&body.points) {
        let at = torus.wrap(pose.apply(glam::DVec2::new(d.x, d.y)));
        p.position = at;
        p.previous = at;
        p.velocity = glam::DVec2::ZERO;
    }
}

/// Removes each prey of another type and places an unmutated copy of its predator.
pub fn copy_the_winner(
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
    let step = world.resource::<SimClock>().step;
    for capture in captures.iter() {
        if capture.predator_type == capture.prey_type {
            world.resource_mut::<ContestScores>().same_type += 1;
            continue;
        }
        if !remove_prey(world, capture, step) {
            continue;
        }
        occupancy.remove(world, capture.prey);
        count_capture(world, capture);
        let Some(child) = world
            .resource::<TypeRegistry>()
            .description(capture.predator_type)
            .cloned()
        else {
            continue;
        };
        match free_pose(world, &mut occupancy, &child, settings.placement_tries) {
            Some(pose) => {
                let child = spawn_creature(world, &child, pose, capture.predator_type);
                occupancy.boxes.own_last(child);
                world.resource_mut::<EvolutionCounters>().births += 1;
            }
            None => {
                world.resource_mut::<EvolutionCounters>().placement_failures += 1;
                world.resource_mut::<ContestScores>().placement_failures += 1;
            }
        }
    }
    let live = world.resource::<TypeRegistry>().live_types();
    let mut scores = world.resource_mut::<ContestScores>();
    if live <= 1 && scores.decided_at.is_none() {
        scores.decided_at = Some(step + 1);
    }
}

/// The outcome of a contest or tournament, for `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContestResult {
    /// The types' names in the order of the scenario's entries (the keys of the maps below).
    pub types: Vec<String>,
    /// Captures of other types' creatures, by type name.
    pub captures: BTreeMap<String, u64>,
    /// Captures between creatures of one type, ignored.
    pub same_type_captures: u64,
    /// Creatures alive at the end, by type name.
    pub alive: BTreeMap<String, u64>,
    /// The winning type's name, or `None` for a tie.
    pub winner: Option<String>,
    /// How the winner was decided: `captures` (contest), `last type standing` (tournament),
    /// `count at the step cap` (a tournament that ran out of steps), or `tie`.
    pub decided_by: &'static str,
    /// Step at which one type was left (tournament).
    pub decided_at: Option<u64>,
    pub placement_failures: u64,
}

impl ContestResult {
    /// Reads the result from a world that ran under `rule`.
    pub fn of(world: &World, tournament: bool) -> Option<ContestResult> {
        let scores = world.get_resource::<ContestScores>()?;
        let types = world.resource::<TypeRegistry>();
        // Names, made unique (two entries may bring types of one name, e.g. a type against
        // itself) by adding the index to repeated ones.
        let name = |t: u32| {
            let n = types.name(t);
            let repeated = types.types.values().filter(|x| x.name == n).count() > 1;
            if repeated {
                format!("{n}#{t}")
            } else {
                n.to_string()
            }
        };
        let founders: Vec<u32> = types
            .types
            .iter()
            .filter(|(_, t)| t.parent.is_none())
            .map(|(&i, _)| i)
            .collect();
        let captures: BTreeMap<String, u64> = founders
            .iter()
            .map(|&t| (name(t), scores.captures.get(&t).copied().unwrap_or(0)))
            .collect();
        let alive: BTreeMap<String, u64> = founders
            .iter()
            .map(|&t| (name(t), types.types.get(&t).map_or(0, |x| x.alive)))
            .collect();
        let best = |m: &BTreeMap<String, u64>| {
            let top = m.values().copied().max().unwrap_or(0);
            let leaders: Vec<&String> = m
                .iter()
                .filter(|(_, v)| **v == top)
                .map(|(k, _)| k)
                .collect();
            (top > 0 && leaders.len() == 1).then(|| leaders[0].clone())
        };
        let (winner, decided_by) = if tournament {
            match (scores.decided_at, best(&alive)) {
                (Some(_), w) => (w, "last type standing"),
                (None, Some(w)) => (Some(w), "count at the step cap"),
                (None, None) => (None, "tie"),
            }
        } else {
            match best(&captures) {
                Some(w) => (Some(w), "captures"),
                None => (None, "tie"),
            }
        };
        Some(ContestResult {
            types: founders.iter().map(|&t| name(t)).collect(),
            captures,
            same_type_captures: scores.same_type,
            alive,
            winner,
            decided_by,
            decided_at: scores.decided_at,
            placement_failures: scores.placement_failures,
        })
    }
}
