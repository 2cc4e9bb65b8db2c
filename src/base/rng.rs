//! The world's one source of randomness.

use bevy_ecs::prelude::*;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The seeded generator every random draw of a world comes from (placement now; mutation and
/// reproduction later). Same seed, same draws, on every platform.
#[derive(Resource, Debug, Clone)]
pub struct SimRng(pub Xoshiro256PlusPlus);

impl SimRng {
    pub fn seeded(seed: u64) -> Self {
        Self(Xoshiro256PlusPlus::seed_from_u64(seed))
    }
}

impl Default for SimRng {
    fn default() -> Self {
        Self::seeded(0)
    }
}
