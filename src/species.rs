//! Creature types (the paper's species).

use bevy_ecs::prelude::*;

/// One creature type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeInfo {
    /// A name for people: the creature file's stem for founders.
    pub name: String,
    /// The type this one was mutated from; `None` for founders.
    pub parent: Option<u32>,
}

/// Every type a world has seen, indexed by [`crate::body::Creature::species`].
#[derive(Resource, Debug, Clone, Default, PartialEq, Eq)]
pub struct TypeRegistry {
    pub types: Vec<TypeInfo>,
}

impl TypeRegistry {
    /// Registers a founding type and returns its index.
    pub fn found(&mut self, name: impl Into<String>) -> u32 {
        self.types.push(TypeInfo {
            name: name.into(),
            parent: None,
        });
        (self.types.len() - 1) as u32
    }

    /// The name of type `species`, or `"?"` if unknown.
    pub fn name(&self, species: u32) -> &str {
        self.types
            .get(species as usize)
            .map_or("?", |t| t.name.as_str())
    }
}
