//! Sexual reproduction (the paper's future work: "sexual reproduction" instead of asexual): a
//! scenario's `evolution.mating`, one plugin, [`crate::evolution::plugin::MatingPlugin`].
//!
//! Under the lone-ancestor rule, when a predator captures, its child's genome is a crossover
//! ([`crate::evolution::crossover::cross`]) of the predator's and a mate's, then mutated as ever:
//!
//! 1. **The mate** is the live creature nearest the predator (heart to heart, on the torus, at
//!    the end of the step, the prey already gone) within [`MatingRule::radius`] that is of the
//!    predator's species: a genome within the compatibility threshold of the predator's
//!    ([`crate::evolution::crossover::distance`], NEAT's δ). Ties go to the lower id. The search
//!    visits every creature (a world of the paper's size holds 100), each type's δ once.
//!    "The predator's type" cannot mean its exact genome here: a type is one genome (an
//!    unmutated child shares its parent's), so a mate of the same type gives crossover nothing
//!    to cross. A species by compatibility is NEAT's answer; a mate of the same type still
//!    counts (its cross is a copy), as it would in nature.
//! 2. **No mate** within the radius: the child is an asexual copy, as in the paper.
//! 3. **The type.** A child whose genome differs from the predator's founds a new type, child
//!    of the predator's, recorded as made by `crossover:M` (M the mate's type) before its
//!    mutations' names, in `types.csv` and `events.csv`.
//! 4. **The marks.** The founding genomes get their historical marks at the first capture
//!    (points, segments, sensors, type by type in index order, after any mark a founder already
//!    carries); each mutation's new genes get the next ones ([`crate::evolution::crossover::renew_marks`]). The next mark is part of the
//!    state (checkpoints, state hash).
//!
//! Which of 1–2 each birth was is counted in [`MatingCounters`], written with each census row
//! to `mating.csv`.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::body::{Creature, OrganPaths};
use crate::evolution::capture::Capture;
use crate::evolution::crossover::{Compatibility, cross, distance, mark_unmarked, renew_marks};
use crate::evolution::reproduction::{Breed, Conceived};
use crate::evolution::species::TypeRegistry;

/// The rule's constants: the scenario's `evolution.mating` (every field has a default).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MatingRule {
    /// A mate's heart is at most this far from the predator's.
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub radius: f64,
    /// Who is of the predator's species.
    pub compatibility: Compatibility,
}

impl Default for MatingRule {
    fn default() -> Self {
        MatingRule {
            radius: 5.0,
            compatibility: Compatibility::default(),
        }
    }
}

/// The rule's books (checkpointed): running totals since step 0, and the next mark.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct MatingCounters {
    /// Children of a cross with a mate of another type.
    pub crossed: u64,
    /// Children of a mate of the predator's own type (a copy: one genome crossed with itself).
    pub same_type: u64,
    /// Children of a predator with no mate in reach: asexual copies.
    pub alone: u64,
    /// Crosses (of `crossed`) that needed a repair.
    pub repaired: u64,
    /// The historical mark the next new gene gets.
    pub next_mark: u64,
    /// Whether the founding genomes are marked.
    pub founders_marked: bool,
}

impl MatingCounters {
    /// The world's counters, if the rule is on.
    pub fn of(world: &World) -> Option<MatingCounters> {
        world.get_resource::<MatingCounters>().copied()
    }
}

/// The rule's [`Breed`].
pub struct SexualBreeder {
    rule: MatingRule,
    creatures: Option<QueryState<(Entity, &'static Creature, &'static OrganPaths)>>,
    /// δ of each type met at this capture to the predator's: (type, compatible).
    compatible: Vec<(u32, bool)>,
}

impl SexualBreeder {
    pub fn new(rule: MatingRule) -> SexualBreeder {
        SexualBreeder {
            rule,
            creatures: None,
            compatible: Vec::new(),
        }
    }

    /// The type and genome of the nearest creature to `predator` within the radius that is of
    /// its species.
    fn mate_of(
        &mut self,
        world: &mut World,
        predator: Entity,
        species: u32,
    ) -> Option<(u32, CreatureDesc)> {
        let here = world.get::<OrganPaths>(predator)?.heart[0];
        let torus = *world.resource::<Torus>();
        let query = self.creatures.get_or_insert_with(|| world.query());
        let registry = world.resource::<TypeRegistry>();
        let own = registry.description(species)?;
        let reach = self.rule.radius * self.rule.radius;
        self.compatible.clear();
        let mut best: Option<(f64, u64, u32)> = None;
        for (entity, creature, paths) in query.iter(world) {
            if entity == predator {
                continue;
            }
            let d2 = torus.minimum_image(paths.heart[0] - here).length_squared();
            if d2 > reach || best.is_some_and(|(b, id, _)| (d2, creature.id) >= (b, id)) {
                continue;
            }
            let t = creature.species;
            let ok = match self.compatible.iter().find(|c| c.0 == t) {
                Some(&(_, ok)) => ok,
                None => {
                    let ok = t == species
                        || registry.description(t).is_some_and(|theirs| {
                            distance(own, theirs, &self.rule.compatibility)
                                <= self.rule.compatibility.threshold
                        });
                    self.compatible.push((t, ok));
                    ok
                }
            };
            if ok {
                best = Some((d2, creature.id, t));
            }
        }
        let t = best?.2;
        Some((t, registry.description(t)?.clone()))
    }
}

/// Marks every gene of the registry's genomes that has none (the founders), once.
fn mark_founders(world: &mut World) {
    let Some(mut counters) = world.get_resource::<MatingCounters>().copied() else {
        return;
    };
    if counters.founders_marked {
        return;
    }
    let mut registry = world.resource_mut::<TypeRegistry>();
    // A founder may carry marks already (a body taken from a run under the rule): the new
    // marks come after every mark there is.
    let highest = registry
        .types
        .values()
        .filter_map(|t| t.description.as_ref())
        .flat_map(crate::evolution::crossover::marks_of)
        .max();
    if let Some(m) = highest {
        counters.next_mark = counters.next_mark.max(m + 1);
    }
    for info in registry.types.values_mut() {
        if let Some(desc) = info.description.as_mut() {
            mark_unmarked(desc, &mut counters.next_mark);
        }
    }
    counters.founders_marked = true;
    world.insert_resource(counters);
}

impl Breed for SexualBreeder {
    fn conceive(&mut self, world: &mut World, capture: &Capture) -> Option<Conceived> {
        mark_founders(world);
        let species = capture.predator_type;
        let parent = world
            .resource::<TypeRegistry>()
            .description(species)?
            .clone();
        let mate = self.mate_of(world, capture.predator, species);
        let mut counters = *world.resource::<MatingCounters>();
        let conceived = match mate {
            None => {
                counters.alone += 1;
                Conceived::copy(parent)
            }
            Some((t, _)) if t == species => {
                counters.same_type += 1;
                Conceived::copy(parent)
            }
            Some((t, theirs)) => {
                counters.crossed += 1;
                let crossed = cross(&parent, &theirs, &mut world.resource_mut::<SimRng>().0);
                if crossed.repairs.any() {
                    counters.repaired += 1;
                }
                let changed = crossed.child != parent;
                Conceived {
                    genome: crossed.child,
                    note: changed.then(|| format!("crossover:{t}")),
                }
            }
        };
        world.insert_resource(counters);
        Some(conceived)
    }

    fn mutated(&mut self, world: &mut World, before: &CreatureDesc, after: &mut CreatureDesc) {
        if let Some(mut counters) = world.get_resource_mut::<MatingCounters>() {
            renew_marks(before, after, &mut counters.next_mark);
        }
    }
}
