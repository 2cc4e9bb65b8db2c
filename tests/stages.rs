//! The physics stages as systems a host schedules: a host system between two stages, a stage
//! replaced by a host's own, and the fused pass that refuses both.

mod common;

use common::*;
use sticky_feet::bevy_app::{App, Plugin, PluginGroupBuilder};
use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;
use sticky_feet::sim::headless::Assembly;

/// One ancestor alone, placed as the original program places it, its stages run as `assembly`
/// says.
fn ancestor(assembly: Assembly) -> (Simulation, Entity) {
    let desc = creature("ancestor");
    let mut sim = Simulation::assembled(
        Torus::default(),
        Physics::default(),
        &Default::default(),
        0,
        Stages::PHYSICS,
        assembly,
    );
    let species = sim.found_type(&desc);
    let e = sim.spawn(&desc, original_ancestor_pose(&desc), species);
    (sim, e)
}

/// Why the step schedule does not build, if it does not (the error with the systems' names).
fn build_error(sim: &mut Simulation) -> Option<String> {
    sim.world_mut()
        .schedule_scope(SimulationStep, |world, schedule| {
            schedule
                .initialize(world)
                .err()
                .map(|e| e.to_string(schedule.graph(), world))
        })
}

fn positions(sim: &Simulation, e: Entity) -> Vec<DVec2> {
    let points = sim.world().get::<Points>(e).expect("points");
    points.0.iter().map(|p| p.position).collect()
}

fn frictions(sim: &Simulation, e: Entity) -> Vec<f64> {
    sim.world()
        .get::<Frictions>(e)
        .expect("frictions")
        .0
        .to_vec()
}

/// What a host system saw of the one creature, step by step.
#[derive(Resource, Default)]
struct Seen {
    steps: Vec<u64>,
    frictions: Vec<Vec<f64>>,
    positions: Vec<Vec<DVec2>>,
}

fn look(clock: Res<SimClock>, bodies: Query<(&Frictions, &Points)>, mut seen: ResMut<Seen>) {
    let (frictions, points) = bodies.single().expect("one creature");
    seen.steps.push(clock.step);
    seen.frictions.push(frictions.0.to_vec());
    seen.positions
        .push(points.0.iter().map(|p| p.position).collect());
}

#[test]
fn a_host_system_between_friction_and_integration_sees_this_steps_frictions_and_the_points_before_integration()
 {
    let (mut sim, e) = ancestor(Assembly::with_pass(PhysicsPass::Staged));
    sim.world_mut().init_resource::<Seen>();
    sim.app_mut().add_systems(
        SimulationStep,
        look.after(StickyFeetSystems::Friction)
            .before(StickyFeetSystems::Integration),
    );
    let (mut fused, f) = ancestor(Assembly::default());
    let steps = 300;
    let mut changed = 0;
    for k in 0..steps {
        let before = positions(&sim, e);
        sim.step(1);
        fused.step(1);
        let seen = sim.world().resource::<Seen>();
        let last = seen.frictions.len() - 1;
        assert_eq!(seen.steps[last], k, "seen at step {k}");
        assert_eq!(
            seen.positions[last], before,
            "points before step {k}'s integration"
        );
        assert_eq!(
            seen.frictions[last],
            frictions(&fused, f),
            "step {k}'s frictions"
        );
        changed += usize::from(last > 0 && seen.frictions[last] != seen.frictions[last - 1]);
    }
    assert!(changed >= 5, "the frictions changed {changed} times only");
    // And the staged world is the fused one, bit for bit.
    assert_eq!(positions(&sim, e), positions(&fused, f));
    assert_eq!(sim.state_hash(), fused.state_hash());
}

#[test]
fn with_the_fused_pass_a_host_system_between_two_stages_is_refused() {
    let (mut sim, _) = ancestor(Assembly::default());
    sim.world_mut().init_resource::<Seen>();
    sim.app_mut().add_systems(
        SimulationStep,
        look.after(StickyFeetSystems::Friction)
            .before(StickyFeetSystems::Integration),
    );
    let message =
        build_error(&mut sim).expect("a host system inside the fused pass must not build");
    // The two sets would have to run one after the other, and they hold the same system.
    assert!(
        message.contains("`Friction` and `Integration`") && message.contains("share systems"),
        "{message}"
    );
    // Ordered after the whole pass, it builds and runs.
    let (mut sim, _) = ancestor(Assembly::default());
    sim.world_mut().init_resource::<Seen>();
    sim.app_mut().add_systems(
        SimulationStep,
        look.after(StickyFeetSystems::Integration)
            .before(StickyFeetSystems::GridRebuild),
    );
    sim.step(3);
    assert_eq!(sim.world().resource::<Seen>().steps, [0, 1, 2]);
}

/// The paper's friction rule, written again by a host: each point's sum of its segments'
/// friction terms (+ at a segment's first point, − at its second), clamped to [0, 1].
fn paper_friction(mut bodies: Query<(&mut Frictions, &Springs)>, mut sums: Local<Vec<f64>>) {
    for (mut frictions, springs) in &mut bodies {
        sums.clear();
        sums.resize(frictions.0.len(), 0.0);
        for s in &springs.0 {
            sums[usize::from(s.a)] += s.drive.friction_term;
            sums[usize::from(s.b)] -= s.drive.friction_term;
        }
        for (f, sum) in frictions.0.iter_mut().zip(sums.iter()) {
            *f = sum.clamp(0.0, 1.0);
        }
    }
}

/// Another rule: the other end of each segment sticks (the sum's sign turned over).
fn inverted_friction(mut bodies: Query<(&mut Frictions, &Springs)>) {
    for (mut frictions, springs) in &mut bodies {
        let mut sums = vec![0.0; frictions.0.len()];
        for s in &springs.0 {
            sums[usize::from(s.a)] -= s.drive.friction_term;
            sums[usize::from(s.b)] += s.drive.friction_term;
        }
        for (f, sum) in frictions.0.iter_mut().zip(sums) {
            *f = sum.clamp(0.0, 1.0);
        }
    }
}

struct PaperFriction;

impl Plugin for PaperFriction {
    fn build(&self, app: &mut App) {
        app.add_systems(
            SimulationStep,
            paper_friction.in_set(StickyFeetSystems::Friction),
        );
    }
}

struct InvertedFriction;

impl Plugin for InvertedFriction {
    fn build(&self, app: &mut App) {
        app.add_systems(
            SimulationStep,
            inverted_friction.in_set(StickyFeetSystems::Friction),
        );
    }
}

fn with_paper_friction(p: PluginGroupBuilder) -> PluginGroupBuilder {
    p.disable::<FrictionPlugin>().add(PaperFriction)
}

fn with_inverted_friction(p: PluginGroupBuilder) -> PluginGroupBuilder {
    p.disable::<FrictionPlugin>().add(InvertedFriction)
}

fn staged_with(plugins: fn(PluginGroupBuilder) -> PluginGroupBuilder) -> Assembly {
    Assembly {
        pass: PhysicsPass::Staged,
        plugins,
    }
}

#[test]
fn a_replaced_friction_stage_runs_in_its_place() {
    let steps = 3000;
    let run = |assembly: Assembly| {
        let (mut sim, e) = ancestor(assembly);
        sim.step(steps);
        (travel(&sim, e), sim.state_hash())
    };
    let (paper, paper_hash) = run(Assembly::with_pass(PhysicsPass::Staged));
    let (again, again_hash) = run(staged_with(with_paper_friction));
    let (other, _) = run(staged_with(with_inverted_friction));
    // The paper's rule written again gives the same bits; another rule another crawl.
    assert_eq!(again, paper);
    assert_eq!(again_hash, paper_hash);
    assert!(
        paper.displacement.length() > 1.0,
        "the ancestor crawls: {}",
        paper.displacement
    );
    let apart = (other.displacement - paper.displacement).length();
    assert!(
        apart > 0.1 * paper.displacement.length(),
        "inverted friction: {} against the paper's {}",
        other.displacement,
        paper.displacement
    );
    assert_eq!(other.steps, steps);
}

#[test]
fn a_replaced_stage_is_refused_by_the_fused_pass() {
    // The fused pass runs the stages itself: a system added to one of its sets conflicts with
    // it (both write `Frictions` with no order), which stops the schedule from building.
    let (mut sim, _) = ancestor(Assembly {
        pass: PhysicsPass::Fused,
        plugins: with_paper_friction,
    });
    let message = build_error(&mut sim).expect("must not build");
    assert!(
        message.contains("paper_friction") && message.contains("step_bodies"),
        "{message}"
    );
}

/// The golden runs of tests/golden.rs, in process, staged (the command line runs them fused);
/// the main job's first 200,000 steps also with the paper's friction written again by a host.
#[test]
fn the_golden_hashes_hold_with_the_staged_pass() {
    let golden = |name: &str, seed: Option<u64>, steps: u64, assembly: Assembly| {
        let mut loaded = scenario(name);
        if let Some(seed) = seed {
            loaded.scenario.seed = seed;
        }
        loaded.scenario.steps = steps;
        let mut sim = Simulation::from_scenario_with(&loaded, assembly);
        sim.step(steps);
        format!("{:016x}", sim.state_hash())
    };
    let staged = Assembly::with_pass(PhysicsPass::Staged);
    assert_eq!(
        golden("original_run24", None, 20_000, staged),
        "3845555b07436956"
    );
    assert_eq!(
        golden("lone_ancestor", Some(3), 200_000, staged),
        "f41fd79365ea6972"
    );
    assert_eq!(
        golden(
            "lone_ancestor",
            Some(3),
            200_000,
            staged_with(with_paper_friction)
        ),
        "f41fd79365ea6972"
    );
}

/// The names in the first column of the table under `heading` in docs/architecture.md (each
/// written `` `Name` ``, maybe followed by a note).
fn table_names(heading_row: &str) -> Vec<String> {
    let text = std::fs::read_to_string(repo().join("docs/architecture.md")).expect("architecture");
    let start = text.find(heading_row).expect("the table's heading row");
    text[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cell = l.trim_start_matches('|').split('|').next().unwrap_or("");
            cell.split('`').nth(1).unwrap_or("").to_string()
        })
        .collect()
}

#[test]
fn the_set_table_names_every_set_the_plugins_register() {
    let mut names = table_names("| set | filled by (plugin; the system's file) | reads | writes |");
    names.sort();
    for pass in [PhysicsPass::Staged, PhysicsPass::Fused] {
        let mut sim =
            Simulation::from_scenario_with(&scenario("lone_ancestor"), Assembly::with_pass(pass));
        let mut sets: Vec<String> =
            sim.world_mut()
                .schedule_scope(SimulationStep, |world, schedule| {
                    schedule.initialize(world).expect("the schedule builds");
                    schedule
                        .graph()
                        .system_sets
                        .iter()
                        .filter(|(_, set, _)| set.system_type().is_none())
                        .map(|(_, set, _)| format!("{set:?}"))
                        // The sets a tuple of systems makes for itself are no part of the table.
                        .filter(|name| !name.starts_with("AnonymousSet"))
                        .collect()
                });
        sets.sort();
        assert_eq!(names, sets, "{pass:?}");
    }
}
