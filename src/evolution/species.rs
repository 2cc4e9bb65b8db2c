//! Creature types (the paper's species) and their lineage.

use bevy_ecs::prelude::*;

use crate::body::creature::CreatureDesc;

/// One creature type: a body plan and its history.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TypeInfo {
    /// A name for people: the creature file's name for founders, `t<index>` for mutants.
    pub name: String,
    /// The type this one was mutated from; `None` for founders.
    pub parent: Option<u32>,
    /// The body every creature of this type is born with.
    pub description: CreatureDesc,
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

/// Every type a world has seen, indexed by [`crate::body::Creature::species`].
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct TypeRegistry {
    pub types: Vec<TypeInfo>,
}

impl TypeRegistry {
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
        let name = format!("t{}", self.types.len());
        description.name = name.clone();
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
        self.types.push(TypeInfo {
            name,
            parent,
            description,
            mutations,
            first_step: step,
            extinct_step: None,
            alive: 0,
            peak: 0,
            born: 0,
            captures: 0,
        });
        (self.types.len() - 1) as u32
    }

    /// The name of type `species`, or `"?"` if unknown.
    pub fn name(&self, species: u32) -> &str {
        self.types
            .get(species as usize)
            .map_or("?", |t| t.name.as_str())
    }

    /// The body of type `species`.
    pub fn description(&self, species: u32) -> Option<&CreatureDesc> {
        self.types.get(species as usize).map(|t| &t.description)
    }

    /// Counts a creature of type `species` placed at `step`.
    pub fn born(&mut self, species: u32, step: u64) {
        if let Some(t) = self.types.get_mut(species as usize) {
            if t.born == 0 {
                t.first_step = step;
            }
            t.born += 1;
            t.alive += 1;
            t.peak = t.peak.max(t.alive);
            t.extinct_step = None;
        }
    }

    /// Counts a creature of type `species` removed at `step`.
    pub fn died(&mut self, species: u32, step: u64) {
        if let Some(t) = self.types.get_mut(species as usize) {
            t.alive = t.alive.saturating_sub(1);
            if t.alive == 0 {
                t.extinct_step = Some(step);
            }
        }
    }

    /// Counts a capture by a creature of type `species`.
    pub fn captured(&mut self, species: u32) {
        if let Some(t) = self.types.get_mut(species as usize) {
            t.captures += 1;
        }
    }

    /// Types with at least one creature alive.
    pub fn live_types(&self) -> usize {
        self.types.iter().filter(|t| t.alive > 0).count()
    }

    /// The type with the most creatures alive (lowest index on ties), and its count.
    pub fn most_numerous(&self) -> Option<(u32, u64)> {
        self.types
            .iter()
            .enumerate()
            .filter(|(_, t)| t.alive > 0)
            .fold(None, |best: Option<(u32, u64)>, (i, t)| match best {
                Some((_, n)) if n >= t.alive => best,
                _ => Some((i as u32, t.alive)),
            })
    }
}

/// Reads a run's `types.ron`.
pub fn load_types(path: &std::path::Path) -> crate::base::error::Result<Vec<(u32, TypeInfo)>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| crate::base::error::Error::io(path, "read the types", e))?;
    let map: std::collections::BTreeMap<u32, TypeInfo> = crate::body::creature::ron_options()
        .from_str(&text)
        .map_err(|e| crate::base::error::Error::ron(path, &e))?;
    Ok(map.into_iter().collect())
}
