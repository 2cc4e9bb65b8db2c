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

/// A grid entry of a still organ at `p`, owned by an entity of index `i`.
pub fn still_entry(i: u64, p: DVec2) -> sticky_feet::evolution::grid::GridEntry {
    sticky_feet::evolution::grid::GridEntry {
        position: p,
        owner: sticky_feet::bevy_ecs::entity::Entity::from_raw_u32(i as u32)
            .expect("an entity index"),
    }
}

/// The index of the entity that owns `entry`.
pub fn entry_id(entry: &sticky_feet::evolution::grid::GridEntry) -> u64 {
    u64::from(entry.owner.index_u32())
}

/// The ids of `entries` within `r` of `p` on `torus` (sorted), by brute force and as `grid`
/// finds them; asserts that the grid visits no entry twice and that its packed-position query
/// agrees on whether there is any.
pub fn near_both_ways(
    grid: &sticky_feet::evolution::grid::PointGrid,
    entries: &[sticky_feet::evolution::grid::GridEntry],
    torus: &Torus,
    p: DVec2,
    r: f64,
) -> (Vec<u64>, Vec<u64>) {
    let near = |q: DVec2| torus.minimum_image(q - p).length() < r;
    let mut brute: Vec<u64> = entries
        .iter()
        .filter(|e| near(e.position))
        .map(entry_id)
        .collect();
    brute.sort();
    let mut found = Vec::new();
    grid.for_each_near(p, r, |e| {
        if near(e.position) {
            found.push(entry_id(e));
        }
    });
    let visits = found.len();
    found.sort();
    found.dedup();
    assert_eq!(found.len(), visits, "an entry was visited twice");
    assert_eq!(
        grid.any_position_near(p, r, |q, _| near(q)),
        !brute.is_empty(),
        "any_position_near at {p} r {r}"
    );
    (brute, found)
}

/// Runs the `stickyfeet` binary with `args` in `cwd`.
pub fn stickyfeet(args: &[&str], cwd: &Path) -> std::process::Output {
    std::process::Command::new(bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run stickyfeet")
}

/// What a command wrote to standard output.
pub fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What a command wrote to standard error.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The path of `scenarios/NAME`, as an argument.
pub fn scenario_file(name: &str) -> String {
    repo()
        .join("scenarios")
        .join(name)
        .to_str()
        .expect("utf-8 path")
        .to_string()
}
