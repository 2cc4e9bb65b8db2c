//! Evolution in one world: grid against brute force, swept capture, capture order, sensing,
//! placement failure, and whole runs.

mod common;

use common::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sticky_feet::bevy_ecs::entity::Entity;
use sticky_feet::body::creature::{PointDesc, SegmentDesc, SensorDesc};
use sticky_feet::evolution::capture::swept_hit;
use sticky_feet::evolution::grid::{GridEntry, PointGrid};
use sticky_feet::evolution::reproduction::EventLog;
use sticky_feet::glam::DVec2;
use sticky_feet::io::scenario::Evolution;
use sticky_feet::prelude::*;

#[test]
fn the_grid_finds_exactly_what_brute_force_finds_seam_included() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for (w, h, n, radius) in [
        (70.0, 52.5, 100, 0.5),
        (70.0, 52.5, 2000, 1.7),
        (10.0, 7.0, 300, 3.0),
        (70.0, 52.5, 5, 4.0),
    ] {
        let torus = Torus {
            width: w,
            height: h,
        };
        let points: Vec<GridEntry> = (0..n)
            .map(|i| {
                // Crowd a third of them against the seams.
                let mut p = DVec2::new(rng.random_range(0.0..w), rng.random_range(0.0..h));
                if i % 3 == 0 {
                    p.x = if i % 2 == 0 {
                        rng.random_range(0.0..0.3)
                    } else {
                        w - rng.random_range(1e-9..0.3)
                    };
                }
                still_entry(i, p)
            })
            .collect();
        let mut grid = PointGrid::default();
        grid.configure(&torus, radius, n as usize);
        grid.rebuild(points.iter().copied());
        assert!(grid.cell_size().min_element() >= radius);
        for q in 0..500 {
            let mut p = DVec2::new(rng.random_range(0.0..w), rng.random_range(0.0..h));
            if q % 4 == 0 {
                p.y = h - rng.random_range(1e-9..0.2);
            }
            // Radii up to three cells: queries of one ring and of several.
            let r = radius * rng.random_range(0.2..3.0);
            let (brute, found) = near_both_ways(&grid, &points, &torus, p, r);
            assert_eq!(found, brute, "world {w}×{h}, {n} points, query {p} r {r}");
            let any = grid.any_near(p, r, |e| torus.minimum_image(e.position - p).length() < r);
            assert_eq!(any, !brute.is_empty(), "any_near at {p} r {r}");
        }
    }
}

#[test]
fn swept_capture_catches_a_mouth_passing_through_a_heart_in_one_step() {
    // Starts 2 to the left, ends 2 to the right: the radius is crossed at t = 1.5/4.
    assert_eq!(
        swept_hit(DVec2::new(-2.0, 0.0), DVec2::new(4.0, 0.0), 0.5),
        Some(0.375)
    );
    // Passes 0.6 beside it: no capture.
    assert_eq!(
        swept_hit(DVec2::new(-2.0, 0.6), DVec2::new(4.0, 0.0), 0.5),
        None
    );
    // Already inside: t = 0.
    assert_eq!(
        swept_hit(DVec2::new(0.1, 0.1), DVec2::new(4.0, 0.0), 0.5),
        Some(0.0)
    );
    // Stops short.
    assert_eq!(
        swept_hit(DVec2::new(-2.0, 0.0), DVec2::new(1.0, 0.0), 0.5),
        None
    );
}

/// A rigid two-point creature: heart at (0,0), mouth at (1,0) (or none).
fn stick(mouth: bool) -> CreatureDesc {
    CreatureDesc {
        name: if mouth { "stick".into() } else { "prey".into() },
        points: vec![
            PointDesc {
                mark: None,
                x: 0.0,
                y: 0.0,
                mass: None,
            },
            PointDesc {
                mark: None,
                x: 1.0,
                y: 0.0,
                mass: None,
            },
        ],
        segments: vec![SegmentDesc {
            mark: None,
            a: 0,
            b: 1,
            length: 1.0,
            amplitude: 0.0,
            frequency: 0.0,
            phase: 0.0,
            friction: 0.0,
            stiffness: None,
            damping: None,
            sensor: None,
        }],
        heart: 0,
        mouth: mouth.then_some(1),
        hinges: Vec::new(),
    }
}

/// A frictionless, undamped, unmutating world in which creatures glide at constant velocity.
fn gliding_world() -> Simulation {
    gliding_world_in(Torus::default(), 1)
}

fn gliding_world_in(torus: Torus, seed: u64) -> Simulation {
    let physics = Physics {
        friction: 0.0,
        base_damping: 0.0,
        ..Physics::default()
    };
    let evolution = Evolution {
        reproduction: ReproductionSettings {
            mutation_probability: 0.0,
            ..Default::default()
        },
        ..Evolution::default()
    };
    let mut sim = Simulation::with_evolution(torus, physics, &evolution, seed, Stages::ALL);
    sim.world_mut().resource_mut::<EventLog>().enabled = true;
    sim
}

fn launch(sim: &mut Simulation, desc: &CreatureDesc, at: DVec2, velocity: DVec2) -> Entity {
    let species = sim.found_type(desc);
    let e = sim.spawn(
        desc,
        Pose {
            translation: at,
            rotation: 0.0,
        },
        species,
    );
    set_velocity(sim, e, velocity);
    e
}

/// Gives every point of `creature` the velocity `velocity` (the whole body glides).
fn set_velocity(sim: &mut Simulation, creature: Entity, velocity: DVec2) {
    let mut points = sim.world_mut().get_mut::<Points>(creature).expect("points");
    for p in points.0.iter_mut() {
        p.velocity = velocity;
    }
}

fn events(sim: &mut Simulation) -> Vec<sticky_feet::evolution::reproduction::LifeEvent> {
    std::mem::take(&mut sim.world_mut().resource_mut::<EventLog>().events)
}

#[test]
fn a_fast_mouth_does_not_tunnel_through_a_heart() {
    let mut sim = gliding_world();
    // The mouth (at x = 11) moves 3 per step (speed 30, dt 0.1); the prey's heart is 1.5 ahead of
    // it: at the end of the step the mouth is 1.5 past the heart, but it passed through.
    let hunter = launch(
        &mut sim,
        &stick(true),
        DVec2::new(10.0, 20.0),
        DVec2::new(30.0, 0.0),
    );
    let prey = launch(&mut sim, &stick(false), DVec2::new(12.5, 20.0), DVec2::ZERO);
    sim.step(1);
    let log = events(&mut sim);
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].predator, 0);
    assert_eq!(log[0].prey, 1);
    // Mouth–heart distance 1.5 closes at 3 per step: the radius 0.5 is reached at t = 1/3.
    assert!((log[0].time - 1.0 / 3.0).abs() < 1e-12, "{}", log[0].time);
    assert!(sim.world().get_entity(prey).is_err(), "the prey is gone");
    assert!(sim.world().get_entity(hunter).is_ok());
    let counters = *sim.world().resource::<EvolutionCounters>();
    assert_eq!(
        (
            counters.captures,
            counters.births,
            counters.placement_failures
        ),
        (1, 1, 0)
    );
    // The child is an identical copy: same type as the hunter.
    let creatures = sim.creatures();
    assert_eq!(creatures.len(), 2);
    assert_eq!(creatures[1].1.species, creatures[0].1.species);
}

#[test]
fn captures_apply_in_time_order_and_the_eaten_neither_capture_nor_reproduce() {
    // A chain A → B → C: A's mouth reaches B's heart at t = 0.25; B's mouth would reach C's
    // heart at t = 0.75. B is eaten first, so its capture does not happen.
    let mut sim = gliding_world();
    launch(
        &mut sim,
        &stick(true),
        DVec2::new(10.0, 20.0),
        DVec2::new(10.0, 0.0),
    ); // A, mouth at 11
    launch(&mut sim, &stick(true), DVec2::new(11.75, 20.0), DVec2::ZERO); // B: heart at 11.75, mouth 12.75
    launch(
        &mut sim,
        &stick(false),
        DVec2::new(13.5, 20.0),
        DVec2::new(-1.0, 0.0),
    ); // C: heart 13.5
    // B's mouth–C's heart: 0.75 apart closing at 0.1 per step: not this step. Give B speed.
    let b = sim.creatures()[1].0;
    set_velocity(&mut sim, b, DVec2::new(4.0, 0.0));
    // A closes on B at (10 − 4)·0.1 = 0.6 per step from 0.75: t = 0.25/0.6 ≈ 0.417.
    // B closes on C at (4 + 1)·0.1 = 0.5 per step from 0.75: t = 0.25/0.5 = 0.5.
    sim.step(1);
    let log = events(&mut sim);
    assert_eq!(log.len(), 1, "only A's capture applies: {log:?}");
    assert_eq!((log[0].predator, log[0].prey), (0, 1));
    assert!((log[0].time - 0.25 / 0.6).abs() < 1e-12);
    // C survived; B is gone; A has a child.
    let ids: Vec<u64> = sim.creatures().iter().map(|(_, c)| c.id).collect();
    assert_eq!(ids, vec![0, 2, 3]);

    // The other order: B reaches C first (t = 0.25), then A reaches B (t ≈ 0.417): both apply,
    // and B reproduced before it was eaten.
    let mut sim = gliding_world();
    launch(
        &mut sim,
        &stick(true),
        DVec2::new(10.0, 20.0),
        DVec2::new(10.0, 0.0),
    );
    launch(
        &mut sim,
        &stick(true),
        DVec2::new(11.75, 20.0),
        DVec2::new(4.0, 0.0),
    );
    launch(
        &mut sim,
        &stick(false),
        DVec2::new(13.25, 20.0),
        DVec2::new(-1.0, 0.0),
    ); // 0.5 from B's mouth
    sim.step(1);
    let log = events(&mut sim);
    assert_eq!(log.len(), 2, "{log:?}");
    assert_eq!((log[0].predator, log[0].prey), (1, 2));
    assert_eq!((log[1].predator, log[1].prey), (0, 1));
    assert!(log[0].time < log[1].time);
    assert_eq!(sim.creatures().len(), 3, "two eaten, two born");
}

#[test]
fn a_creature_never_captures_itself() {
    let mut sim = gliding_world();
    // Mouth and heart 0.3 apart (inside the heart radius), and the body glides.
    let mut curled = stick(true);
    curled.points[1].x = 0.3;
    curled.segments[0].length = 0.3;
    launch(
        &mut sim,
        &curled,
        DVec2::new(30.0, 30.0),
        DVec2::new(1.0, 0.5),
    );
    sim.step(200);
    assert_eq!(sim.world().resource::<EvolutionCounters>().captures, 0);
    assert_eq!(sim.creatures().len(), 1);
}

/// The original lets a creature's mouth sit on its heart (`preset: Original`): as in the
/// original's capture rule (c2 ≠ c1), it never captures itself, though its mouth is always
/// inside its own heart; it captures another creature's heart, and its own heart can be
/// captured.
#[test]
fn a_mouth_on_the_heart_captures_others_never_itself_and_can_be_captured() {
    let mut sim = gliding_world();
    let mut one = stick(true);
    one.mouth = Some(0);
    assert!(one.validate().is_err() && one.validate_allowing_mouth_on_heart().is_ok());
    let me = launch(&mut sim, &one, DVec2::new(30.0, 30.0), DVec2::new(0.5, 0.0));
    sim.step(200);
    assert_eq!(sim.world().resource::<EvolutionCounters>().captures, 0);
    assert_eq!(sim.creatures().len(), 1);

    // A resting prey whose heart lies ahead of the gliding mouth-on-heart.
    let at = sim.points_of(me)[0].position;
    let prey = launch(
        &mut sim,
        &stick(false),
        at + DVec2::new(3.0, 0.0),
        DVec2::ZERO,
    );
    sim.step(80);
    let log = events(&mut sim);
    assert!(
        log.iter().any(|e| e.predator_type == 0 && e.prey_type == 1),
        "it should eat the prey: {log:?}"
    );
    assert!(sim.world().get_entity(prey).is_err());

    // A hunter whose mouth arrives at the mouth-on-heart's heart eats it.
    let mut sim = gliding_world();
    let target = launch(&mut sim, &one, DVec2::new(30.0, 30.0), DVec2::ZERO);
    launch(
        &mut sim,
        &stick(true),
        DVec2::new(26.0, 30.0),
        DVec2::new(1.0, 0.0),
    );
    sim.step(40);
    let log = events(&mut sim);
    assert!(
        log.iter().any(|e| e.prey_type == 0),
        "the mouth-on-heart should be eaten: {log:?}"
    );
    assert!(sim.world().get_entity(target).is_err());
}

#[test]
fn a_failed_placement_loses_the_child_and_shrinks_the_population() {
    // A 10 × 10 world tiled with motionless square food bodies 1.2 wide on a 1.25 lattice: no
    // child fits anywhere.
    let torus = Torus {
        width: 10.0,
        height: 10.0,
    };
    let mut sim = gliding_world_in(torus, 4);
    let square = CreatureDesc {
        name: "block".into(),
        points: vec![
            PointDesc {
                mark: None,
                x: 0.0,
                y: 0.0,
                mass: None,
            },
            PointDesc {
                mark: None,
                x: 1.2,
                y: 1.2,
                mass: None,
            },
        ],
        segments: vec![SegmentDesc {
            length: 1.2f64.hypot(1.2),
            ..stick(false).segments[0].clone()
        }],
        heart: 0,
        mouth: None,
        hinges: Vec::new(),
    };
    let food = sim.found_type(&square);
    for i in 0..8 {
        for j in 0..8 {
            if (i, j) == (0, 0) {
                continue;
            }
            let at = DVec2::new(0.025 + 1.25 * i as f64, 0.025 + 1.25 * j as f64);
            sim.spawn(
                &square,
                Pose {
                    translation: at,
                    rotation: 0.0,
                },
                food,
            );
        }
    }
    // A hunter in the gap at (0, 0), about to eat the block at (1, 0): an equilateral triangle of
    // side 1.6, whose box is at least 1.39 wide and high however it is turned, so that its child
    // fits in no hole of the lattice (the widest, left by the prey, is 1.3).
    let side = 1.6;
    let hunter = CreatureDesc {
        name: "hunter".into(),
        points: vec![
            PointDesc {
                mark: None,
                x: 0.0,
                y: 0.0,
                mass: None,
            },
            PointDesc {
                mark: None,
                x: 0.0,
                y: side,
                mass: None,
            },
            PointDesc {
                mark: None,
                x: side * 3f64.sqrt() / 2.0,
                y: side / 2.0,
                mass: None,
            },
        ],
        segments: [(0, 1), (1, 2), (2, 0)]
            .iter()
            .map(|&(a, b)| SegmentDesc {
                a,
                b,
                length: side,
                ..stick(false).segments[0].clone()
            })
            .collect(),
        heart: 0,
        mouth: Some(2),
        hinges: Vec::new(),
    };
    launch(
        &mut sim,
        &hunter,
        DVec2::new(-0.7, -0.6),
        DVec2::new(0.5, 0.0),
    );
    let before = sim.creatures().len();
    sim.step(20);
    let counters = *sim.world().resource::<EvolutionCounters>();
    assert_eq!(counters.captures, 1);
    assert_eq!(counters.births, 0);
    assert_eq!(counters.placement_failures, 1);
    assert_eq!(sim.creatures().len(), before - 1);
}

fn sensing_world(response: SensorResponse) -> Simulation {
    sensing_world_wrapping(response, true)
}

fn sensing_world_wrapping(response: SensorResponse, wraps: bool) -> Simulation {
    let evolution = Evolution {
        sensor_response: Some(response),
        sensing_wraps: Some(wraps),
        ..Evolution::default()
    };
    Simulation::with_evolution(
        Torus::default(),
        Physics::default(),
        &evolution,
        1,
        Stages::ALL,
    )
}

/// A one-segment creature that stays in place, with a sensor 3 ahead along +x.
fn watcher() -> CreatureDesc {
    let mut d = stick(false);
    d.name = "watcher".into();
    // It oscillates (amplitude 0.2, f = 1) but has no friction, so it stays where it is.
    d.segments[0].amplitude = 0.2;
    d.segments[0].frequency = 1.0;
    // Direction b → a is −x (a = 0 at x 0, b = 1 at x 1); angle 180° turns it to +x.
    d.segments[0].sensor = Some(SensorDesc {
        mark: None,
        angle_degrees: 180.0,
        distance: 3.0,
        radius: 1.0,
        senses: SensedPart::Heart,
        strength: -0.1,
        target: SensorTarget::Amplitude,
        also: MoreTargets::NONE,
    });
    d
}

fn reading(sim: &Simulation, creature: Entity) -> f64 {
    sim.world()
        .get::<SensorReadings>(creature)
        .expect("readings")
        .0[0]
}

/// The drive of the first segment of `creature`.
fn first_drive(sim: &Simulation, creature: Entity) -> SegmentDrive {
    sim.world().get::<Springs>(creature).expect("springs").0[0].drive
}

#[test]
fn sensors_fire_on_other_creatures_hearts_across_the_seam() {
    for response in [SensorResponse::AllOrNothing, SensorResponse::Count] {
        let mut sim = sensing_world(response);
        let w = sim.found_type(&watcher());
        let f = sim.found_type(&stick(false));
        // The sensor centre: midpoint (69.5 + 0.5) + 3 → x = 73 ≡ 3 across the seam, y = 10.
        let me = sim.spawn(
            &watcher(),
            Pose {
                translation: DVec2::new(69.0, 10.0),
                rotation: 0.0,
            },
            w,
        );
        sim.prime_sensors();
        assert_eq!(reading(&sim, me), 0.0, "nothing there yet");
        // Two hearts inside the sensor (at x 3.2 and 2.5), one outside (x 4.5).
        for x in [3.2, 2.5, 4.5] {
            sim.spawn(
                &stick(false),
                Pose {
                    translation: DVec2::new(x, 10.2),
                    rotation: 0.0,
                },
                f,
            );
        }
        sim.prime_sensors();
        let expected = match response {
            SensorResponse::AllOrNothing => 1.0,
            SensorResponse::Count => 2.0,
        };
        assert_eq!(reading(&sim, me), expected, "{response:?}");
        // The reading changes the next step's rest length: amplitude 0.2 + (−0.1 × reading).
        sim.step(16);
        let drive = first_drive(&sim, me);
        let seg = sim.world().get::<Segments>(me).expect("segments").0[0];
        let want = sticky_feet::dynamics::oscillation::drive_at(
            &seg,
            15,
            0.1,
            [-0.1 * expected, 0.0, 0.0],
        );
        assert_eq!(drive.rest_length, want.rest_length);
        let unmodulated = 1.0 + 0.2 * (1.5f64).sin();
        assert!(
            (drive.rest_length - (1.0 + (0.2 - 0.1 * expected) * (1.5f64).sin())).abs() < 1e-12
        );
        assert!(
            drive.rest_length < unmodulated - 0.09,
            "{response:?}: {} vs {unmodulated}",
            drive.rest_length
        );
    }
}

#[test]
fn a_sensor_on_friction_steers_the_friction_of_its_segment() {
    let mut sim = sensing_world(SensorResponse::AllOrNothing);
    let mut d = watcher();
    let sensor = d.segments[0].sensor.as_mut().expect("sensor");
    sensor.target = SensorTarget::FrictionTerm;
    sensor.strength = 0.7;
    let w = sim.found_type(&d);
    let f = sim.found_type(&stick(false));
    let me = sim.spawn(
        &d,
        Pose {
            translation: DVec2::new(20.0, 10.0),
            rotation: 0.0,
        },
        w,
    );
    let food = sim.spawn(
        &stick(false),
        Pose {
            translation: DVec2::new(23.5, 10.0),
            rotation: 0.0,
        },
        f,
    );
    sim.prime_sensors();
    sim.step(1);
    // m_k = 0 and cos θ = 1 > 0: f_k = 0 + 0.7 while the sensor fires.
    assert_eq!(first_drive(&sim, me).friction_term, 0.7);
    // Its first point gains 0.7, its second loses it (clamped to 0).
    let pts = sim.points_of(me);
    assert_eq!((pts[0].friction, pts[1].friction), (0.7, 0.0));
    sim.world_mut().despawn(food);
    sim.step(1); // this step's sensing sees nothing …
    sim.step(1); // … so the next step's drive has no modulation.
    assert_eq!(first_drive(&sim, me).friction_term, 0.0);
}

#[test]
fn the_lone_ancestor_world_evolves() {
    let loaded = scenario("lone_ancestor");
    let mut sim = Simulation::from_scenario(&loaded);
    assert_eq!(sim.stages(), Stages::ALL);
    sim.step(30_000);
    let counters = *sim.world().resource::<EvolutionCounters>();
    let types = sim.world().resource::<TypeRegistry>().clone();
    assert!(
        counters.captures >= 20,
        "the ancestor's line eats: {counters:?}"
    );
    assert_eq!(
        counters.births + counters.placement_failures,
        counters.captures
    );
    assert_eq!(
        sim.creatures().len() as u64,
        100 - counters.placement_failures
    );
    // Moving creatures replace the food.
    let food_left = types.types[&1].alive;
    assert!(food_left <= 99 - 20, "food left: {food_left}");
    assert_eq!(types.types[&1].born, 99);
    // New types arose from the ancestor's line, each with a recorded parent.
    assert!(types.count() > 3, "{} types", types.count());
    for t in types.types.values().filter(|t| t.parent.is_some()) {
        let parent = t.parent.expect("mutants have parents");
        assert!(
            types.types.contains_key(&parent) && parent != 1,
            "a food parent, or one not kept: {t:?}"
        );
        assert!(!t.mutations.is_empty());
    }
    // The registry keeps exactly the founders, the types alive and their ancestors.
    let mut wanted: std::collections::BTreeSet<u32> = types
        .types
        .iter()
        .filter(|(_, t)| t.parent.is_none())
        .map(|(&i, _)| i)
        .collect();
    for (_, c) in sim.creatures() {
        let mut t = Some(c.species);
        while let Some(i) = t {
            wanted.insert(i);
            t = types.types.get(&i).and_then(|x| x.parent);
        }
    }
    assert!(
        types.count() as usize > types.types.len(),
        "no type left the registry in {} types",
        types.count()
    );
    assert_eq!(
        types
            .types
            .keys()
            .copied()
            .collect::<std::collections::BTreeSet<_>>(),
        wanted
    );
    // Every creature alive is a valid body.
    for (e, c) in sim.creatures() {
        let desc = describe_creature(sim.world(), e, "x").expect("creature");
        desc.validate()
            .unwrap_or_else(|m| panic!("creature {}: {m}", c.id));
        sticky_feet::evolution::mutation::within_ranges(&desc)
            .unwrap_or_else(|m| panic!("creature {}: {m}", c.id));
    }
}

#[test]
fn under_the_original_preset_sensors_count_and_do_not_see_across_the_seam() {
    let mut original = sticky_feet::io::scenario::Evolution::default();
    original.resolve(sticky_feet::io::scenario::Preset::Original);
    assert_eq!(
        (original.response(), original.wraps()),
        (SensorResponse::Count, false)
    );
    for (wraps, across, near) in [(true, 2.0, 2.0), (false, 0.0, 2.0)] {
        let mut sim = sensing_world_wrapping(SensorResponse::Count, wraps);
        let w = sim.found_type(&watcher());
        let f = sim.found_type(&stick(false));
        // One watcher looking across the seam (its sensor centre at x = 73 ≡ 3) and one looking
        // inside the world (centre x = 33); two hearts in front of each.
        let seam = sim.spawn(
            &watcher(),
            Pose {
                translation: DVec2::new(69.0, 10.0),
                rotation: 0.0,
            },
            w,
        );
        let inner = sim.spawn(
            &watcher(),
            Pose {
                translation: DVec2::new(29.0, 30.0),
                rotation: 0.0,
            },
            f,
        );
        for (x, y) in [(3.2, 10.2), (2.5, 10.2), (33.2, 30.2), (32.5, 30.2)] {
            sim.spawn(
                &stick(false),
                Pose {
                    translation: DVec2::new(x, y),
                    rotation: 0.0,
                },
                f,
            );
        }
        sim.prime_sensors();
        assert_eq!(reading(&sim, seam), across, "wraps: {wraps}");
        assert_eq!(reading(&sim, inner), near, "wraps: {wraps}");
    }
}

/// Every sensor's reading, read each step from the published components by brute force (each
/// sensor's centre against every other creature's heart or mouth).
fn readings_by_brute_force(
    sim: &mut Simulation,
    response: SensorResponse,
) -> Vec<((Entity, usize), f64, f64)> {
    let torus = *sim.world().resource::<Torus>();
    let creatures: Vec<Entity> = sim.creatures().into_iter().map(|(e, _)| e).collect();
    // Each creature's heart and mouth.
    let organs: Vec<(Entity, Option<DVec2>, Option<DVec2>)> = creatures
        .iter()
        .map(|&e| {
            let world = sim.world();
            let points = &world.get::<Points>(e).expect("points").0;
            let organs = world.get::<Organs>(e).expect("organs");
            let find = |i: Option<u16>| Some(points.get(usize::from(i?))?.position);
            (e, find(organs.heart), find(organs.mouth))
        })
        .collect();
    let mut out = Vec::new();
    for &me in &creatures {
        let points = sim.points_of(me);
        let world = sim.world();
        let segments = &world.get::<Segments>(me).expect("segments").0;
        let sensors = &world.get::<Sensors>(me).expect("sensors").0;
        let readings = &world.get::<SensorReadings>(me).expect("readings").0;
        for (s, ((segment, sensor), reading)) in
            segments.iter().zip(sensors).zip(readings).enumerate()
        {
            let Some(sensor) = sensor else {
                continue;
            };
            let mut want = 0.0;
            if sensor.strength != 0.0 && sensor.radius > 0.0 {
                let (pa, pb) = (
                    points[segment.a as usize].position,
                    points[segment.b as usize].position,
                );
                if let Some(centre) =
                    sticky_feet::evolution::sensing::sensor_centre(sensor, pa, pb, &torus)
                {
                    let inside = organs
                        .iter()
                        .filter(|(other, ..)| *other != me)
                        .filter_map(|&(_, heart, mouth)| match sensor.senses {
                            SensedPart::Heart => heart,
                            SensedPart::Mouth => mouth,
                            SensedPart::Plant => None,
                        })
                        .filter(|&q| {
                            torus.minimum_image(q - centre).length_squared()
                                < sensor.radius * sensor.radius
                        })
                        .count();
                    want = match response {
                        SensorResponse::AllOrNothing => f64::from(inside > 0),
                        SensorResponse::Count => inside as f64,
                    };
                }
            }
            out.push(((me, s), *reading, want));
        }
    }
    out
}

/// A sensor keeps its reading while nothing can have crossed its edge (`SensorMemo`): every
/// reading, kept or read in full, is the brute-force one, step after step in a crowded world
/// of ladders (sensors of hearts and of mouths) that captures and copies as it goes, and whose
/// creatures the host moves now and then.
#[test]
fn every_sensor_reads_what_brute_force_reads_while_the_world_evolves() {
    for response in [SensorResponse::AllOrNothing, SensorResponse::Count] {
        let evolution = Evolution {
            sensor_response: Some(response),
            ..Evolution::default()
        };
        let mut sim = Simulation::with_evolution(
            Torus::default(),
            Physics::default(),
            &evolution,
            5,
            Stages::ALL,
        );
        let desc = sticky_feet::experiments::reference::ladder();
        let species = sim.found_type(&desc);
        for _ in 0..100 {
            sim.place(&desc, Placement::Random { tries: 100 }, species);
        }
        sim.prime_sensors();
        let mut last: std::collections::HashMap<(Entity, usize), f64> = Default::default();
        let (mut changes, mut firing) = (0usize, 0usize);
        let mut captured = 0;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        for step in 0..1500 {
            if step % 25 == 0 {
                // The host moves a few creatures between calls: kept readings must not survive
                // that.
                let torus = *sim.world().resource::<Torus>();
                let all = sim.creatures();
                for _ in 0..4 {
                    let (e, _) = all[rng.random_range(0..all.len())];
                    let shift =
                        DVec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                    let mut points = sim.world_mut().get_mut::<Points>(e).expect("points");
                    for m in points.0.iter_mut() {
                        m.position = torus.wrap(m.position + shift);
                        m.previous = torus.wrap(m.previous + shift);
                    }
                }
            }
            sim.step(1);
            // Sensing comes before capture: in a step with captures the readings are of the
            // world before the prey went and the copies came.
            let captures = sim.world().resource::<EvolutionCounters>().captures;
            if std::mem::replace(&mut captured, captures) != captures {
                continue;
            }
            for (segment, got, want) in readings_by_brute_force(&mut sim, response) {
                assert_eq!(got, want, "{response:?}, step {step}, segment {segment:?}");
                if last.insert(segment, got).is_some_and(|was| was != got) {
                    changes += 1;
                }
                firing += usize::from(got > 0.0);
            }
        }
        let captures = captured;
        // Readings came and went, and creatures were eaten and copied, while it ran.
        assert!(
            changes > 1_000,
            "{response:?}: {changes} changes of reading"
        );
        assert!(firing > 50_000, "{response:?}: {firing} firing readings");
        assert!(captures > 20, "{response:?}: {captures} captures");
    }
}

/// What sensing and capture keep from step to step (`SensorMemo`, `MouthMemo`) changes no
/// result: a world in which the host touches a point before every step (which voids every
/// memo) ends in the same state, with the same captures, as one left alone.
#[test]
fn memos_kept_from_step_to_step_change_nothing() {
    let world = || {
        let mut sim = sticky_feet::experiments::reference::ladder_world(100, true, 9);
        sim.step(1);
        sim
    };
    let (mut kept, mut voided) = (world(), world());
    let (touched, _) = voided.creatures()[0];
    for _ in 0..2_000 {
        kept.step(1);
        // A write that changes nothing but marks the points changed: the next body pass sees
        // that something moved them, which voids every memo.
        if let Some(mut p) = voided.world_mut().get_mut::<Points>(touched) {
            sticky_feet::bevy_ecs::change_detection::DetectChangesMut::set_changed(&mut p);
        }
        voided.step(1);
    }
    let captures = |sim: &Simulation| sim.world().resource::<EvolutionCounters>().captures;
    assert!(captures(&kept) > 30, "{} captures", captures(&kept));
    assert_eq!(captures(&kept), captures(&voided));
    assert_eq!(kept.state_hash(), voided.state_hash());
}

/// A mouth far from every heart is passed over from step to step (`MouthMemo`), but a heart
/// that arrives next to it is caught at the next step, as is one that glides up to it.
#[test]
fn a_resting_mouth_catches_a_heart_that_arrives_or_comes_near() {
    for arrives in [true, false] {
        let mut sim = gliding_world();
        let hunter = launch(&mut sim, &stick(true), DVec2::new(30.0, 30.0), DVec2::ZERO);
        // Its mouth is at (31, 30); the prey's heart will be 0.2 past it.
        let start = if arrives {
            DVec2::new(31.2, 30.0)
        } else {
            DVec2::new(41.2, 30.0)
        };
        sim.step(50);
        assert_eq!(sim.world().resource::<EvolutionCounters>().captures, 0);
        let prey = launch(&mut sim, &stick(false), start, DVec2::ZERO);
        if !arrives {
            // Placed far away, it glides up to the mouth over 100 steps (0.1 per step).
            sim.step(20);
            assert_eq!(sim.world().resource::<EvolutionCounters>().captures, 0);
            set_velocity(&mut sim, prey, DVec2::new(-1.0, 0.0));
            sim.step(95);
            assert_eq!(
                sim.world().resource::<EvolutionCounters>().captures,
                0,
                "not yet"
            );
            sim.step(10);
        } else {
            sim.step(1);
        }
        let counters = *sim.world().resource::<EvolutionCounters>();
        assert_eq!(counters.captures, 1, "arrives: {arrives}");
        let alive: Vec<Entity> = sim.creatures().into_iter().map(|(e, _)| e).collect();
        assert!(
            alive.contains(&hunter) && !alive.contains(&prey),
            "arrives: {arrives}"
        );
    }
}

#[test]
fn a_sensor_reading_of_one_adds_every_weight_to_its_own_target() {
    // Creature 311 of the test file: its segment 3 senses hearts and drives all three targets
    // (the original's controllers: AMP 0.1, FOOT_AMP −0.2, FOOT_SHIFT 0.5, so f_k −0.5).
    let path = repo().join("tests/data/several-targets/creatures_0200000.txt");
    let file = sticky_feet::io::original::OriginalFile::parse(
        &std::fs::read_to_string(&path).expect("test file"),
        &path,
    )
    .expect("reads");
    let body = file
        .creatures
        .iter()
        .find(|c| c.individual == 311)
        .expect("creature 311")
        .body
        .clone();
    let weights = [0.1f32 as f64, -0.2f32 as f64, -0.5f32 as f64];
    let mut sim = sensing_world(SensorResponse::AllOrNothing);
    let me_type = sim.found_type(&body);
    let food_type = sim.found_type(&stick(false));
    let me = sim.spawn(
        &body,
        Pose::centred(&body, DVec2::new(35.0, 26.0), 0.0),
        me_type,
    );
    sim.prime_sensors();
    assert_eq!(reading_of(&sim, me, 3), 0.0, "alone, it reads 0");
    // A heart at the centre of segment 3's sensor.
    let torus = Torus::default();
    let points = sim.points_of(me);
    let seg = sim.world().get::<Segments>(me).expect("segments").0[3];
    let sensor = sim.world().get::<Sensors>(me).expect("sensors").0[3].expect("sensor");
    let centre = sticky_feet::evolution::sensing::sensor_centre(
        &sensor,
        points[seg.a as usize].position,
        points[seg.b as usize].position,
        &torus,
    )
    .expect("a centre");
    sim.spawn(
        &stick(false),
        Pose {
            translation: centre,
            rotation: 0.0,
        },
        food_type,
    );
    sim.prime_sensors();
    assert_eq!(reading_of(&sim, me, 3), 1.0);
    sim.step(1);
    let drive = sim.world().get::<Springs>(me).expect("springs").0[3].drive;
    let dt = Physics::default().dt;
    let at = |m: [f64; 3]| sticky_feet::dynamics::oscillation::drive_at(&seg, 0, dt, m);
    assert_eq!(drive, at(weights));
    // Each weight reaches its own target: without any one of them the drive differs.
    for k in 0..3 {
        let mut less = weights;
        less[k] = 0.0;
        assert_ne!(drive, at(less), "weight {k}");
    }
    assert_ne!(drive, at([0.0; 3]));
}

fn reading_of(sim: &Simulation, creature: Entity, segment: usize) -> f64 {
    sim.world()
        .get::<SensorReadings>(creature)
        .expect("readings")
        .0[segment]
}

#[test]
fn the_preset_chooses_what_a_target_mutation_does() {
    use sticky_feet::evolution::mutation::{MutationRules, TargetMutation};
    let dir = tempfile::tempdir().expect("temp dir");
    let ancestor = repo().join("assets/creatures/ancestor.ron");
    let rules = |preset: &str, evolution: &str| {
        let path = dir.path().join("s.ron");
        std::fs::write(
            &path,
            format!(
                "(steps: 1, preset: {preset}, evolution: ({evolution}), population: [(creature: {ancestor:?})])"
            ),
        )
        .expect("write");
        let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        *Simulation::from_scenario(&loaded)
            .world()
            .resource::<MutationRules>()
    };
    let rule = |t| MutationRules {
        sensor_targets: t,
        hinges: false,
    };
    assert_eq!(rules("Paper", ""), rule(TargetMutation::Switch));
    assert_eq!(rules("Original", ""), rule(TargetMutation::Add));
    assert_eq!(
        rules("Paper", "target_mutation: Add"),
        rule(TargetMutation::Add)
    );
    assert_eq!(
        rules("Original", "target_mutation: Switch"),
        rule(TargetMutation::Switch)
    );
}
