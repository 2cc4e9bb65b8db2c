//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn creature(name: &str) -> CreatureDesc {
    let path = repo().join("assets/creatures").join(format!("{name}.ron"));
    CreatureDesc::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

pub fn scenario(name: &str) -> LoadedScenario {
    let path = repo().join("scenarios").join(format!("{name}.ron"));
    LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// A world of the original's defaults holding one creature in `pose`; returns it and the entity.
pub fn alone(
    desc: &CreatureDesc,
    pose: Pose,
    physics: Physics,
) -> (Simulation, sticky_feet::bevy_ecs::entity::Entity) {
    let mut sim = Simulation::new(Torus::default(), physics, 0, Stages::PHYSICS);
    let species = sim.found_type(desc);
    let e = sim.spawn(desc, pose, species);
    (sim, e)
}

/// The ancestor placed as the original program places it: box centre at the world centre,
/// rotated by 0.3 rad.
pub fn original_ancestor_pose(desc: &CreatureDesc) -> Pose {
    Pose::centred(desc, DVec2::new(35.0, 26.25), 0.3)
}

pub fn travel(sim: &Simulation, e: sticky_feet::bevy_ecs::entity::Entity) -> Travel {
    *sim.world().get::<Travel>(e).expect("creature has Travel")
}

pub fn bin() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_stickyfeet"))
}
