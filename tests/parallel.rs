//! Parallel stepping and the components the stages keep: the same bits on any number of
//! threads, through births and deaths, and after a resume.

mod common;

use sticky_feet::base::parallel::Parallelism;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::prelude::*;

/// A world on `threads` threads that splits work among them however small it is.
fn on_threads(sim: &mut Simulation, threads: usize) {
    let mut p = Parallelism::with_threads(threads);
    p.min_points = 0;
    assert_eq!(p.threads(), threads);
    sim.world_mut().insert_resource(p);
}

/// The lone-ancestor world with a crowd of moving ancestors, so that captures, births, deaths
/// and sensors all happen within a few thousand steps.
fn busy_world() -> Simulation {
    let mut loaded = common::scenario("lone_ancestor");
    loaded.scenario.seed = 5;
    loaded.groups[0].count = 30;
    loaded.groups[0].placement = sticky_feet::evolution::placement::Placement::Random { tries: 40 };
    Simulation::from_scenario(&loaded)
}

#[test]
fn any_number_of_threads_gives_the_same_bits() {
    let mut hashes = Vec::new();
    let mut captures = Vec::new();
    let mut records = Vec::new();
    for threads in [1, 2, 3, 5] {
        let mut sim = busy_world();
        on_threads(&mut sim, threads);
        sim.step(3000);
        hashes.push(sim.state_hash());
        // The numerics met, maxima over bodies split among the threads: the same bits.
        records.push(sim.numerics());
        captures.push(
            sim.world()
                .resource::<sticky_feet::evolution::reproduction::EvolutionCounters>()
                .captures,
        );
    }
    assert!(
        captures[0] >= 20,
        "the test world should be busy: {captures:?}"
    );
    assert!(hashes.iter().all(|&h| h == hashes[0]), "{hashes:x?}");
    assert!(captures.iter().all(|&c| c == captures[0]), "{captures:?}");
    assert!(records[0].met.stretch > 0.0, "{:?}", records[0]);
    assert!(records.iter().all(|r| *r == records[0]), "{records:?}");
}

/// The grid and capture stages read each heart and mouth from the paths the body pass leaves
/// on its creature ([`OrganPaths`]): after every step, on 1 and 2 threads, each creature's
/// paths are its points' positions; and the world's [`BodyCount`], kept by the hooks as
/// creatures come and go, every creature's sensor probes, kept by the sensing stage, and what
/// the guard keeps of its body (`GuardMemo`), are what counting and listing afresh give.
#[test]
fn what_the_stages_keep_follows_the_points_births_and_deaths() {
    use sticky_feet::dynamics::oscillation::Swing;
    use sticky_feet::dynamics::stability::GuardMemo;
    use sticky_feet::evolution::sensing::SensorProbes;
    for threads in [1, 2] {
        let mut sim = busy_world();
        on_threads(&mut sim, threads);
        let mut births = 0;
        for _ in 0..30 {
            sim.step(100);
            let world = sim.world_mut();
            let mut q = world.query::<(
                &Creature,
                &Points,
                &Organs,
                &OrganPaths,
                &Segments,
                &Sensors,
                &SensorReadings,
                &SensorProbes,
            )>();
            let (mut creatures, mut points) = (0, 0);
            for (c, body, organs, paths, segments, sensors, readings, probes) in q.iter(world) {
                creatures += 1;
                points += body.0.len();
                assert_eq!(*paths, OrganPaths::of(organs, &body.0), "creature {}", c.id);
                let listed = SensorProbes::of(sensors, segments, readings, body.0.len());
                let key = |p: &SensorProbes| -> Vec<(u16, f64)> {
                    p.0.iter().map(|p| (p.segment, p.radius)).collect()
                };
                assert_eq!(key(probes), key(&listed), "creature {}", c.id);
                for p in &probes.0 {
                    assert_eq!(p.memo.value, readings.0[p.segment as usize]);
                }
            }
            // What the guard keeps of each body, against working it out afresh.
            let physics = *world.resource::<sticky_feet::base::physics::Physics>();
            let mut q = world.query::<(
                &Creature,
                &Points,
                &Segments,
                &Sensors,
                &SensorReadings,
                &Springs,
                &GuardMemo,
            )>();
            for (c, body, segments, sensors, readings, springs, kept) in q.iter(world) {
                let swings: Vec<Swing> = Swing::all_of(segments, sensors, readings).collect();
                let mut fresh = GuardMemo::default();
                fresh.refresh_swings(springs.0.len(), &swings);
                fresh.refresh_rates(&physics, &body.0, &springs.0, &[], &mut Vec::new());
                assert_eq!(*kept, fresh, "creature {}", c.id);
            }
            let count = *world.resource::<BodyCount>();
            assert_eq!((count.creatures, count.points), (creatures, points));
            births = world
                .resource::<sticky_feet::evolution::reproduction::EvolutionCounters>()
                .births;
        }
        assert!(births > 20, "{births} births");
    }
}

#[test]
fn a_resumed_world_on_other_threads_ends_in_the_same_state() {
    let mut straight = busy_world();
    straight.step(2000);
    let want = straight.state_hash();
    let record = straight.numerics();

    let mut first = busy_world();
    on_threads(&mut first, 2);
    first.step(1100);
    let loaded = common::scenario("lone_ancestor");
    let checkpoint = Checkpoint::capture(&mut first, &loaded.scenario, "busy.ron");
    let mut resumed = checkpoint.restore();
    on_threads(&mut resumed, 3);
    resumed.step(900);
    assert_eq!(resumed.steps_done(), 2000);
    assert_eq!(resumed.state_hash(), want);
    // The running maxima, checked at step 1,104 before the checkpoint and 1,112 after it,
    // continue from the checkpoint's.
    assert_eq!(resumed.numerics(), record);
}

#[test]
fn the_flat_reference_kernel_gives_the_same_bits_as_the_ecs_step() {
    let mut sim = sticky_feet::experiments::reference::ladder_world(40, false, 3);
    sim.step(7);
    let mut flat = sticky_feet::experiments::reference::FlatWorld::from_world(sim.world_mut());
    assert_eq!(flat.points(), 400);
    // 150 steps from step 7: through two exact re-evaluations of the phases (steps 64, 128).
    for _ in 0..150 {
        flat.step();
    }
    sim.step(150);
    let mut k = 0;
    let mut moved = 0.0f64;
    for (e, _) in sim.creatures() {
        for p in sim.points_of(e) {
            assert_eq!(p.position, flat.position[k], "point {k}");
            assert_eq!(p.velocity, flat.velocity[k], "point {k}");
            moved = moved.max(p.velocity.length());
            k += 1;
        }
    }
    assert_eq!(k, 400);
    assert!(moved > 0.01, "the ladders move: {moved}");
}

#[test]
fn the_guarded_reference_kernel_meets_what_the_ecs_guard_meets() {
    // The benchmark's like-for-like kernel (`physics/kernel_guarded`) runs the guard's shape
    // test as the ECS step does: at the same steps, over the same segments, with the same
    // numbers. 150 steps from step 7: the tests after steps 8, 16, … 152.
    let mut sim = sticky_feet::experiments::reference::ladder_world(40, false, 3);
    sim.step(7);
    let before = sim.numerics();
    let mut flat =
        sticky_feet::experiments::reference::FlatWorld::from_world(sim.world_mut()).guarded();
    for _ in 0..150 {
        flat.step();
    }
    sim.step(150);
    let after = sim.numerics();
    assert_eq!(after.shape_checks - before.shape_checks, 19);
    let (met, kernel) = (after.met, flat.guard);
    assert_eq!(kernel.faults, 0);
    assert!(met.stretch_of_limit > 0.01, "{met:?}");
    assert_eq!(kernel.of_limit, met.stretch_of_limit);
    assert_eq!(kernel.h_omega, met.h_omega);
    assert_eq!(kernel.h_lambda, met.h_lambda);
}

#[test]
fn one_long_call_equals_many_short_ones_across_tick_checks() {
    // 140,000 steps in one call cross two of the runner's change-tick checks
    // (TICK_CHECK_STEPS = 65,536); the same steps in calls of 1,000 give the same state.
    const { assert!(140_000 > 2 * sticky_feet::sim::schedule::TICK_CHECK_STEPS) };
    let loaded = common::scenario("ancestor_alone");
    let mut long = Simulation::from_scenario(&loaded);
    long.step(140_000);
    let mut short = Simulation::from_scenario(&loaded);
    for _ in 0..140 {
        short.step(1_000);
    }
    assert_eq!(long.steps_done(), 140_000);
    assert_eq!(long.state_hash(), short.state_hash());
}

/// Every component of every part (points with their previous positions and friction, drives,
/// sensor readings, travel), as a checkpoint holds them.
fn components(sim: &mut Simulation) -> Vec<sticky_feet::io::checkpoint::SavedCreature> {
    let loaded = common::scenario("lone_ancestor");
    Checkpoint::capture(sim, &loaded.scenario, "busy.ron").creatures
}

#[test]
fn a_batch_of_steps_leaves_the_same_components_as_steps_one_at_a_time() {
    // Same components whether stepped in calls of one step or of 3,000, through captures,
    // births and deaths inside the calls.
    const STEPS: u64 = 24_000;
    let mut one_by_one = busy_world();
    for _ in 0..STEPS {
        one_by_one.step(1);
    }
    let mut batched = busy_world();
    for _ in 0..STEPS / 3_000 {
        batched.step(3_000);
    }
    let captures = one_by_one
        .world()
        .resource::<sticky_feet::evolution::reproduction::EvolutionCounters>()
        .captures;
    assert!(captures >= 100, "the world should be busy: {captures}");
    let want = components(&mut one_by_one);
    assert!(want.iter().any(|c| c.travel.steps > 2_000));
    let got = components(&mut batched);
    assert_eq!(got.len(), want.len(), "creatures");
    let first_difference = got.iter().zip(&want).find(|(g, w)| g != w);
    assert!(first_difference.is_none(), "{first_difference:?}");
    assert_eq!(batched.state_hash(), one_by_one.state_hash());
}

#[test]
fn a_host_write_between_batches_is_read_at_the_next_step() {
    // A point the host moves between two calls is where the host put it when the next call
    // starts stepping; Travel the host resets starts again. And what sensing and capture kept
    // is void: the world goes on as one rebuilt from a checkpoint of the moved world.
    let mut sim = busy_world();
    sim.step(300);
    let (e, _) = sim.creatures()[0];
    let at = {
        let mut points = sim.world_mut().get_mut::<Points>(e).expect("points");
        let p = &mut points.0[0];
        p.position.x = (p.position.x + 0.5).rem_euclid(70.0);
        p.position
    };
    sim.world_mut().get_mut::<Travel>(e).expect("travel").steps = 0;
    let loaded = common::scenario("lone_ancestor");
    let mut rebuilt = Checkpoint::capture(&mut sim, &loaded.scenario, "busy.ron").restore();
    sim.step(1);
    let p = sim.points_of(e)[0];
    // One step from where the host put it: it moved a little, not back to where it was.
    assert!(
        sim.world()
            .resource::<sticky_feet::base::torus::Torus>()
            .minimum_image(p.previous - at)
            .length()
            < 1e-12,
        "the step began at the host's position"
    );
    assert_eq!(sim.world().get::<Travel>(e).expect("travel").steps, 1);
    sim.step(2000);
    rebuilt.step(2001);
    let captures = sim
        .world()
        .resource::<sticky_feet::evolution::reproduction::EvolutionCounters>()
        .captures;
    assert!(captures >= 10, "the world should be busy: {captures}");
    assert_eq!(sim.state_hash(), rebuilt.state_hash());
}

#[test]
fn a_contest_stepped_in_one_call_moves_its_captured_as_one_stepped_call_by_call() {
    // The contest rule moves each captured creature to a free place by writing its points;
    // inside one call the next step sees that they moved all the same.
    let loaded = common::scenario("contest");
    let mut one_by_one = Simulation::from_scenario(&loaded);
    for _ in 0..4_000 {
        one_by_one.step(1);
    }
    let mut batched = Simulation::from_scenario(&loaded);
    batched.step(4_000);
    let captures = one_by_one
        .world()
        .resource::<sticky_feet::evolution::reproduction::EvolutionCounters>()
        .captures;
    assert!(captures >= 5, "the contest should see captures: {captures}");
    assert_eq!(batched.state_hash(), one_by_one.state_hash());
    let want = components(&mut one_by_one);
    let got = components(&mut batched);
    let first_difference = got.iter().zip(&want).find(|(g, w)| g != w);
    assert!(first_difference.is_none(), "{first_difference:?}");
}
