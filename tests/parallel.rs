//! Parallel stepping and the dense arrays: the same bits on any number of threads, through births,
//! deaths and compactions, and after a resume.

mod common;

use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::checkpoint::Checkpoint;
use sticky_feet::dense::{DenseWorld, Parallelism};
use sticky_feet::prelude::*;

/// A world on `threads` threads that splits work among them however small it is.
fn on_threads(sim: &mut Simulation, threads: usize) {
    let mut p = Parallelism::with_threads(threads);
    p.min_points = 0;
    assert_eq!(p.threads(), threads);
    sim.world_mut().insert_resource(p);
}

/// Adds a host's `systems` to the simulation's step schedule.
fn add_step_systems<M>(
    sim: &mut Simulation,
    systems: impl IntoScheduleConfigs<sticky_feet::bevy_ecs::system::ScheduleSystem, M>,
) {
    sim.world_mut()
        .resource_mut::<sticky_feet::bevy_ecs::schedule::Schedules>()
        .add_systems(SimulationStep, systems);
}

/// The lone-ancestor world with a crowd of moving ancestors, so that captures, births, deaths
/// and sensors all happen within a few thousand steps.
fn busy_world() -> Simulation {
    let mut loaded = common::scenario("lone_ancestor");
    loaded.scenario.seed = 5;
    loaded.groups[0].count = 30;
    loaded.groups[0].placement = sticky_feet::placement::Placement::Random { tries: 40 };
    Simulation::from_scenario(&loaded)
}

#[test]
fn any_number_of_threads_gives_the_same_bits() {
    let mut hashes = Vec::new();
    let mut captures = Vec::new();
    for threads in [1, 2, 3, 5] {
        let mut sim = busy_world();
        on_threads(&mut sim, threads);
        sim.step(3000);
        hashes.push(sim.state_hash());
        captures.push(
            sim.world()
                .resource::<sticky_feet::reproduction::EvolutionCounters>()
                .captures,
        );
    }
    assert!(
        captures[0] >= 20,
        "the test world should be busy: {captures:?}"
    );
    assert!(hashes.iter().all(|&h| h == hashes[0]), "{hashes:x?}");
    assert!(captures.iter().all(|&c| c == captures[0]), "{captures:?}");
}

/// The physics stages passed over the world body by body (the default) and stage by stage give
/// the same bits, on one thread and on two, through captures, births and sensor changes.
#[test]
fn a_body_by_body_pass_gives_the_same_bits_as_a_pass_per_stage() {
    let mut results = Vec::new();
    for threads in [1, 2] {
        for pass in [BodyPass::BodyByBody, BodyPass::StageByStage] {
            let mut sim = busy_world();
            on_threads(&mut sim, threads);
            sim.world_mut().insert_resource(pass);
            sim.step(3000);
            let captures = sim
                .world()
                .resource::<sticky_feet::reproduction::EvolutionCounters>()
                .captures;
            results.push((threads, pass, sim.state_hash(), captures));
        }
    }
    assert!(
        results[0].3 >= 20,
        "the test world should be busy: {results:?}"
    );
    assert!(
        results
            .iter()
            .all(|r| (r.2, r.3) == (results[0].2, results[0].3)),
        "{results:x?}"
    );
}

/// The drive of every live segment as a host system between the oscillation and the friction
/// stages sees it in the dense arrays, step by step.
#[derive(Resource, Default)]
struct DrivesBetweenStages(Vec<Vec<f64>>);

fn note_drives(dense: Res<DenseWorld>, mut seen: ResMut<DrivesBetweenStages>) {
    seen.0
        .push(dense.segments.iter().map(|s| s.drive.rest_length).collect());
}

/// What [`BodyPass`] promises a host system placed between two physics stages: stage by stage it
/// sees the drives of the step being computed (the ones that step publishes); body by body it
/// sees the step before's, the oscillation being done later, in the integration stage's pass.
#[test]
fn a_system_between_the_physics_stages_sees_this_steps_drives_only_stage_by_stage() {
    for pass in [BodyPass::StageByStage, BodyPass::BodyByBody] {
        // Oscillating bodies and no births (which would add segments between two looks).
        let mut sim = sticky_feet::reference::ladder_world(20, false, 1);
        sim.world_mut().insert_resource(pass);
        sim.world_mut().init_resource::<DrivesBetweenStages>();
        add_step_systems(
            &mut sim,
            note_drives
                .after(StickyFeetSystems::Oscillation)
                .before(StickyFeetSystems::FrictionAccumulation),
        );
        let mut published = Vec::new();
        for _ in 0..5 {
            sim.step(1);
            let dense = sim.world().resource::<DenseWorld>();
            published.push(
                dense
                    .segments
                    .iter()
                    .map(|s| s.drive.rest_length)
                    .collect::<Vec<_>>(),
            );
        }
        let seen = &sim.world().resource::<DrivesBetweenStages>().0;
        assert_eq!(seen.len(), 5);
        for step in 1..5 {
            assert_ne!(
                published[step],
                published[step - 1],
                "the drives should change"
            );
            let expected = match pass {
                BodyPass::StageByStage => &published[step],
                BodyPass::BodyByBody => &published[step - 1],
            };
            assert_eq!(&seen[step], expected, "{pass:?}, step {step}");
        }
    }
}

fn forget_organs(mut dense: ResMut<DenseWorld>) {
    dense.organs_fresh = false;
}

/// The grid and capture stages read each heart and mouth from the copy the integration stage's
/// pass leaves in its creature's record (`DenseCreature::organs`): the same world, capture for
/// capture, as reading them from the points, on 1 and 2 threads; and after every step each
/// live record's copy is its points.
#[test]
fn the_organs_the_integration_leaves_are_the_points_the_grid_would_read() {
    for threads in [1, 2] {
        let mut ends = Vec::new();
        for from_points in [false, true] {
            let mut sim = busy_world();
            on_threads(&mut sim, threads);
            if from_points {
                add_step_systems(
                    &mut sim,
                    forget_organs
                        .after(StickyFeetSystems::Integration)
                        .before(StickyFeetSystems::GridRebuild),
                );
            }
            for _ in 0..30 {
                sim.step(100);
                let dense = sim.world().resource::<DenseWorld>();
                assert_eq!(dense.organs_fresh, !from_points);
                if from_points {
                    continue;
                }
                let at = |slot: Option<usize>| {
                    slot.map_or([glam::DVec2::ZERO; 2], |s| {
                        [dense.points[s].position, dense.points[s].previous]
                    })
                };
                for c in dense.creatures.iter().filter(|c| c.alive) {
                    assert_eq!(c.organs.heart, at(c.heart_slot()), "creature {}", c.id);
                    assert_eq!(c.organs.mouth, at(c.mouth_slot()), "creature {}", c.id);
                }
            }
            let captures = sim
                .world()
                .resource::<sticky_feet::reproduction::EvolutionCounters>()
                .captures;
            ends.push((sim.state_hash(), captures));
        }
        assert!(ends[0].1 > 20, "{} captures", ends[0].1);
        assert_eq!(ends[0], ends[1], "{threads} threads");
    }
    // A world of physics alone builds no grid: nothing is copied.
    let mut physics_only = sticky_feet::reference::ladder_world(20, false, 1);
    physics_only.step(3);
    assert!(!physics_only.world().resource::<DenseWorld>().organs_fresh);
}

#[test]
fn the_dense_arrays_follow_births_deaths_and_compaction() {
    let mut sim = busy_world();
    let mut compacted = false;
    let mut last_len = 0;
    let mut checks_after = 0;
    let mut most_dead_listed = 0;
    for _ in 0..800 {
        if compacted {
            checks_after += 1;
            if checks_after > 10 {
                break;
            }
        }
        sim.step(50);
        // Bring the arrays up to this step's births and deaths (the next step would).
        sim.world_mut()
            .run_system_cached(sticky_feet::dense::gather)
            .expect("gather runs");
        let world = sim.world();
        let dense = world.resource::<DenseWorld>();
        // Every live record is a creature of the world with its parts in its blocks.
        let live: Vec<_> = dense.live().copied().collect();
        let mut creatures = sim.creatures();
        assert_eq!(live.len(), creatures.len());
        creatures.sort_by_key(|(e, _)| *e);
        for record in &live {
            let points = sim.points_of(record.entity);
            assert_eq!(points.len(), record.points.1 as usize);
            let dense = sim.world().resource::<DenseWorld>();
            for (k, p) in points.iter().enumerate() {
                let d = dense.points[record.points.0 as usize + k];
                assert_eq!(d.position, p.position, "creature {}", record.id);
                assert_eq!(d.velocity, p.velocity);
            }
        }
        let dense = sim.world().resource::<DenseWorld>();
        if dense.creatures.len() < last_len {
            compacted = true;
        }
        last_len = dense.creatures.len();
        // Dead space never exceeds the live blocks by much (compaction at half dead).
        assert!(dense.points.len() <= 2 * dense.live_points().max(256) + 64);
        // The lists, kept up to date birth by birth and death by death, are what listing every
        // live record afresh gives, in record order.
        let alive = |k: usize| dense.creatures[k].alive;
        let hearts: Vec<u32> = (0..dense.creatures.len())
            .filter(|&k| alive(k) && dense.creatures[k].heart.is_some())
            .map(|k| k as u32)
            .collect();
        let mouths: Vec<u32> = (0..dense.creatures.len())
            .filter(|&k| alive(k) && dense.creatures[k].mouth.is_some())
            .map(|k| k as u32)
            .collect();
        let sensors: Vec<(u32, u32)> = (0..dense.creatures.len())
            .filter(|&k| alive(k))
            .flat_map(|k| {
                dense.creatures[k]
                    .segment_range()
                    .filter(|&s| dense.sensors_of[s].sensor.is_some())
                    .map(move |s| (k as u32, s as u32))
            })
            .collect();
        // The dead stay listed until they are an eighth of the live, their probes unread.
        let listed = |list: &[u32]| -> Vec<u32> {
            assert!(list.is_sorted(), "a list out of record order");
            list.iter()
                .copied()
                .filter(|&k| alive(k as usize))
                .collect()
        };
        assert_eq!(listed(&dense.hearts), hearts);
        assert_eq!(listed(&dense.mouths), mouths);
        let dead_listed = dense.hearts.len() - hearts.len();
        assert!(
            dead_listed * 8 <= live.len().max(64) + 8,
            "{dead_listed} dead hearts listed among {} live",
            live.len()
        );
        most_dead_listed = most_dead_listed.max(dead_listed);
        for p in dense.probes.iter().filter(|p| !alive(p.record as usize)) {
            assert_eq!((p.radius, p.reach, p.memo.value), (0.0, 0.0, 0.0));
        }
        let probed: Vec<(u32, u32)> = dense
            .probes
            .iter()
            .filter(|p| alive(p.record as usize))
            .map(|p| (p.record, p.slot))
            .collect();
        assert_eq!(probed, sensors);
    }
    assert!(compacted, "40,000 busy steps should compact the arrays");
    assert!(
        most_dead_listed > 0,
        "the dead should stay listed for a while"
    );
}

#[test]
fn a_resumed_world_on_other_threads_ends_in_the_same_state() {
    let mut straight = busy_world();
    straight.step(2000);
    let want = straight.state_hash();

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
}

#[test]
fn the_flat_reference_kernel_gives_the_same_bits_as_the_ecs_step() {
    let mut sim = sticky_feet::reference::ladder_world(40, false, 3);
    sim.step(7);
    let mut flat = sticky_feet::reference::FlatWorld::from_world(sim.world_mut());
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
fn one_long_call_equals_many_short_ones_across_tick_checks() {
    // 140,000 steps in one call cross two of the runner's change-tick checks
    // (TICK_CHECK_STEPS = 65,536); the same steps in calls of 1,000 give the same state.
    const { assert!(140_000 > 2 * sticky_feet::schedule::TICK_CHECK_STEPS) };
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
fn components(sim: &mut Simulation) -> Vec<sticky_feet::checkpoint::SavedCreature> {
    let loaded = common::scenario("lone_ancestor");
    Checkpoint::capture(sim, &loaded.scenario, "busy.ron").creatures
}

#[test]
fn a_batch_of_steps_publishes_the_same_components_as_steps_one_at_a_time() {
    use sticky_feet::dense::Publishing;
    // Inside one call the components are written only at its end (and where a fault or a
    // stage asks); one call per step, or `Publishing::EveryStep`, writes them at every step.
    // Same components either way, through captures, births and compactions inside the calls.
    const STEPS: u64 = 24_000;
    let mut one_by_one = busy_world();
    for _ in 0..STEPS {
        one_by_one.step(1);
    }
    let mut batched = busy_world();
    let mut compacted_inside = false;
    let mut records = 0;
    for _ in 0..STEPS / 3_000 {
        batched.step(3_000);
        let dense = batched.world().resource::<DenseWorld>();
        assert!(!dense.components_stale());
        compacted_inside |= dense.creatures.len() < records;
        records = dense.creatures.len();
    }
    let mut every = busy_world();
    every.world_mut().insert_resource(Publishing::EveryStep);
    every.step(STEPS);
    let captures = one_by_one
        .world()
        .resource::<sticky_feet::reproduction::EvolutionCounters>()
        .captures;
    assert!(captures >= 100, "the world should be busy: {captures}");
    assert!(
        compacted_inside,
        "the arrays should be packed inside a call"
    );
    let want = components(&mut one_by_one);
    assert!(want.iter().any(|c| c.travel.steps > 2_000));
    for (name, sim) in [("batched", &mut batched), ("every step", &mut every)] {
        let got = components(sim);
        assert_eq!(got.len(), want.len(), "{name}: creatures");
        let first_difference = got.iter().zip(&want).find(|(g, w)| g != w);
        assert!(first_difference.is_none(), "{name}: {first_difference:?}");
    }
    assert_eq!(batched.state_hash(), one_by_one.state_hash());
}

#[test]
fn a_host_write_between_batches_is_read_at_the_next_step() {
    use sticky_feet::dense::Publishing;
    // A point the host moves between two calls is where the host put it when the next call
    // starts stepping, whatever the publishing mode; Travel the host resets starts again.
    let mut finals = Vec::new();
    for mode in [Publishing::WhenSeen, Publishing::EveryStep] {
        let mut sim = busy_world();
        sim.world_mut().insert_resource(mode);
        sim.step(300);
        let (e, _) = sim.creatures()[0];
        let first_point = sim.world().get::<Points>(e).expect("points").entities()[0];
        let at = {
            let mut p = sim
                .world_mut()
                .get_mut::<PointMass>(first_point)
                .expect("point");
            p.position.x = (p.position.x + 0.5).rem_euclid(70.0);
            p.position
        };
        sim.world_mut().get_mut::<Travel>(e).expect("travel").steps = 0;
        sim.step(1);
        let p = *sim.world().get::<PointMass>(first_point).expect("point");
        // One step from where the host put it: it moved a little, not back to where it was.
        assert!(
            sim.world()
                .resource::<sticky_feet::torus::Torus>()
                .minimum_image(p.previous - at)
                .length()
                < 1e-12,
            "{mode:?}: the step began at the host's position"
        );
        assert_eq!(sim.world().get::<Travel>(e).expect("travel").steps, 1);
        sim.step(200);
        finals.push(sim.state_hash());
    }
    assert_eq!(finals[0], finals[1]);
}

#[test]
fn a_contest_stepped_in_one_call_moves_its_captured_as_one_stepped_call_by_call() {
    // The contest rule moves each captured creature to a free place by writing its points'
    // components after the step's publish; inside one call those are read back at the next
    // step all the same.
    let loaded = common::scenario("contest");
    let mut one_by_one = Simulation::from_scenario(&loaded);
    for _ in 0..4_000 {
        one_by_one.step(1);
    }
    let mut batched = Simulation::from_scenario(&loaded);
    batched.step(4_000);
    let captures = one_by_one
        .world()
        .resource::<sticky_feet::reproduction::EvolutionCounters>()
        .captures;
    assert!(captures >= 5, "the contest should see captures: {captures}");
    assert_eq!(batched.state_hash(), one_by_one.state_hash());
    let want = components(&mut one_by_one);
    let got = components(&mut batched);
    let first_difference = got.iter().zip(&want).find(|(g, w)| g != w);
    assert!(first_difference.is_none(), "{first_difference:?}");
}
