//! Creature types (the paper's species) and their lineage.
//!
//! The registry keeps what the simulation needs and no more: every founding type, every type
//! with a creature alive, and every ancestor of one (the lineage tree pruned to its living
//! lines). A type whose last creature dies and that has no kept descendant leaves the
//! registry, and so may its ancestors in turn; a run writes each such type's record as it
//! leaves ([`TypeRegistry::take_departed`], `types.csv` in a run folder). An ancestor kept for
//! its living descendants lets its body go when its last creature dies
//! ([`TypeRegistry::take_bodies`], `bodies.jsonl.gz`): only founders and types alive hold a
//! body. So memory follows the living world, not the history of the run (the lineage of the
//! living grows by a record of some 200 bytes per type). Nothing the simulation does depends on
//! a type that left or on an extinct type's body: only live creatures capture and reproduce.

use std::collections::{BTreeMap, HashMap};

use bevy_ecs::prelude::*;

use crate::body::creature::CreatureDesc;

/// One creature type: a body plan and its history.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TypeInfo {
    /// A name for people: the creature file's name for founders, `t<index>` for mutants.
    pub name: String,
    /// The type this one was mutated from; `None` for founders.
    pub parent: Option<u32>,
    /// The body every creature of this type is born with. In a world's registry and its
    /// checkpoints: there for founders and types with creatures alive, `None` for an extinct
    /// ancestor (its body was written out as it died out). Read from a run's history: `None`
    /// for a type whose body the run did not keep
    /// ([`crate::io::scenario::OutputOptions::bodies_from_peak`]).
    pub description: Option<CreatureDesc>,
    /// The mutations that made it from its parent (empty for founders).
    pub mutations: Vec<String>,
    /// Step at which its first creature appeared.
    pub first_step: u64,
    /// Step at which its last creature died, if it has.
    pub extinct_step: Option<u64>,
    /// Creatures alive now.
    pub alive: u64,
    /// Most creatures alive at once.
    pub peak: u64,
    /// Creatures of this type ever placed.
    pub born: u64,
    /// Captures made by creatures of this type.
    pub captures: u64,
}

/// Types by index ([`crate::body::Creature::species`]).
pub type TypeTable = BTreeMap<u32, TypeInfo>;

/// A type that left the registry at `step`, with its final record.
#[derive(Debug, Clone, PartialEq)]
pub struct Departed {
    pub step: u64,
    pub index: u32,
    pub info: TypeInfo,
}

/// The body of an ancestor that died out at `step`, let go by the registry.
#[derive(Debug, Clone, PartialEq)]
pub struct LetGo {
    pub step: u64,
    pub index: u32,
    pub body: CreatureDesc,
}

/// The types a world keeps (see the module's notes), indexed by [`crate::body::Creature::species`].
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct TypeRegistry {
    /// Founders, types with creatures alive, and their ancestors.
    pub types: TypeTable,
    /// Types ever registered: the next type's index.
    count: u32,
    /// Of each kept type, how many kept types name it as their parent.
    children: HashMap<u32, u32>,
    /// Whether types that leave are kept in `departed` until taken (a run turns it on and takes
    /// them after every stretch of steps; otherwise they are dropped).
    pub record_departures: bool,
    departed: Vec<Departed>,
    let_go: Vec<LetGo>,
}

impl TypeRegistry {
    /// A registry holding `types`, of `count` types ever registered (at least one more than the
    /// highest index).
    pub fn from_table(types: TypeTable, count: u32) -> TypeRegistry {
        let count = count.max(types.keys().next_back().map_or(0, |&i| i + 1));
        let mut children = HashMap::new();
        for info in types.values() {
            if let Some(p) = info.parent
                && types.contains_key(&p)
            {
                *children.entry(p).or_insert(0) += 1;
            }
        }
        TypeRegistry {
            types,
            count,
            children,
            record_departures: false,
            departed: Vec::new(),
            let_go: Vec::new(),
        }
    }

    /// Types ever registered, kept or not.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Registers a founding type with body `description` and returns its index.
    pub fn found(&mut self, description: &CreatureDesc, step: u64) -> u32 {
        self.push(
            description.name.clone(),
            None,
            description.clone(),
            Vec::new(),
            step,
        )
    }

    /// Registers a type mutated from `parent`; returns its index. Its name is `t<index>`.
    pub fn derive(
        &mut self,
        parent: u32,
        mut description: CreatureDesc,
        mutations: Vec<String>,
        step: u64,
    ) -> u32 {
        let name = format!("t{}", self.count);
        description.name = name.clone();
        if self.types.contains_key(&parent) {
            *self.children.entry(parent).or_insert(0) += 1;
        }
        self.push(name, Some(parent), description, mutations, step)
    }

    fn push(
        &mut self,
        name: String,
        parent: Option<u32>,
        description: CreatureDesc,
        mutations: Vec<String>,
        step: u64,
    ) -> u32 {
        let index = self.count;
        self.count += 1;
        self.types.insert(
            index,
            TypeInfo {
                name,
                parent,
                description: Some(description),
                mutations,
                first_step: step,
                extinct_step: None,
                alive: 0,
                peak: 0,
                born: 0,
                captures: 0,
            },
        );
        index
    }

    /// The name of type `species`, or `"?"` if it is not kept.
    pub fn name(&self, species: u32) -> &str {
        self.types.get(&species).map_or("?", |t| t.name.as_str())
    }

    /// The body of type `species`, if it is kept.
    pub fn description(&self, species: u32) -> Option<&CreatureDesc> {
        self.types
            .get(&species)
            .and_then(|t| t.description.as_ref())
    }

    /// Counts a creature of type `species` placed at `step`.
    pub fn born(&mut self, species: u32, step: u64) {
        if let Some(t) = self.types.get_mut(&species) {
            if t.born == 0 {
                t.first_step = step;
            }
            t.born += 1;
            t.alive += 1;
            t.peak = t.peak.max(t.alive);
            t.extinct_step = None;
        }
    }

    /// Counts a creature of type `species` removed at `step`; a type left with no creature and
    /// no kept descendant leaves the registry.
    pub fn died(&mut self, species: u32, step: u64) {
        if let Some(t) = self.types.get_mut(&species) {
            t.alive = t.alive.saturating_sub(1);
            if t.alive == 0 {
                t.extinct_step = Some(step);
                self.release(species, step);
                // Still kept, for its living descendants: its body is needed no more.
                if let Some(t) = self.types.get_mut(&species)
                    && t.parent.is_some()
                    && let Some(body) = t.description.take()
                    && self.record_departures
                {
                    self.let_go.push(LetGo {
                        step,
                        index: species,
                        body,
                    });
                }
            }
        }
    }

    /// Lets type `species` leave at `step` if nothing keeps it (it is no founder, has no
    /// creature alive and no kept descendant), and then its ancestors that nothing keeps
    /// either. Reproduction calls it for a new type whose first child found no place.
    pub fn release(&mut self, species: u32, step: u64) {
        let mut next = Some(species);
        while let Some(t) = next {
            let Some(info) = self.types.get(&t) else {
                return;
            };
            let kept = info.parent.is_none()
                || info.alive > 0
                || self.children.get(&t).is_some_and(|&n| n > 0);
            if kept {
                return;
            }
            let Some(info) = self.types.remove(&t) else {
                return;
            };
            self.children.remove(&t);
            next = info.parent;
            if let Some(p) = info.parent
                && let Some(n) = self.children.get_mut(&p)
            {
                *n = n.saturating_sub(1);
            }
            if self.record_departures {
                self.departed.push(Departed {
                    step,
                    index: t,
                    info,
                });
            }
        }
    }

    /// The types that left since the last call, in the order they left.
    pub fn take_departed(&mut self) -> Vec<Departed> {
        std::mem::take(&mut self.departed)
    }

    /// The bodies of ancestors that died out since the last call, in that order.
    pub fn take_bodies(&mut self) -> Vec<LetGo> {
        std::mem::take(&mut self.let_go)
    }

    /// Counts a capture by a creature of type `species`.
    pub fn captured(&mut self, species: u32) {
        if let Some(t) = self.types.get_mut(&species) {
            t.captures += 1;
        }
    }

    /// Types with at least one creature alive.
    pub fn live_types(&self) -> usize {
        self.types.values().filter(|t| t.alive > 0).count()
    }

    /// The type with the most creatures alive (lowest index on ties), and its count.
    pub fn most_numerous(&self) -> Option<(u32, u64)> {
        self.types.iter().filter(|(_, t)| t.alive > 0).fold(
            None,
            |best: Option<(u32, u64)>, (&i, t)| match best {
                Some((_, n)) if n >= t.alive => best,
                _ => Some((i, t.alive)),
            },
        )
    }
}
