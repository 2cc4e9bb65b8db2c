//! What makes the world evolve (stages 4–7 and their rules): the organ grids, sensing, capture,
//! reproduction and the contest rules, mutation, placement, types and lineage, spawning.

pub mod capture;
pub mod contest;
pub mod crossover;
pub mod energy;
pub mod grid;
pub mod mating;
pub mod mutation;
pub mod placement;
pub mod plugin;
pub mod reproduction;
pub mod sensing;
pub mod sensing_stats;
pub mod spawn;
pub mod species;
