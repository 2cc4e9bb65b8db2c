//! Physics of single creatures: food stays put, the Figure 2 triangle waddles forward and its
//! mirror image mirrors its path, momentum is conserved without friction, the seam is invisible.

mod common;

use common::*;
use sticky_feet::bevy_ecs::entity::Entity;
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;

#[test]
fn food_does_not_move() {
    let desc = creature("food");
    // Axis-aligned, the segment is exactly at rest: nothing moves, to the bit.
    let (mut sim, e) = alone(
        &desc,
        Pose::centred(&desc, DVec2::new(20.0, 30.0), 0.0),
        Physics::default(),
    );
    let before = sim.points_of(e);
    sim.step(1000);
    assert_eq!(before, sim.points_of(e));
    assert_eq!(travel(&sim, e).displacement, DVec2::ZERO);
    // Rotated, its length is 1 only to rounding: a residual force of 1e-16 moves it no further
    // than rounding (the original measured ≤ 4·10⁻¹⁵).
    let (mut sim, e) = alone(
        &desc,
        Pose::centred(&desc, DVec2::new(20.0, 30.0), 1.234),
        Physics::default(),
    );
    sim.step(1000);
    assert!(
        travel(&sim, e).displacement.length() < 4e-15,
        "{}",
        travel(&sim, e).displacement
    );
}

#[test]
fn a_food_only_world_runs_only_the_integration_stage() {
    let food = creature("food");
    let stages = Stages::needed_by(&Physics::default(), None, [&food]);
    assert_eq!(stages.names(), vec!["integration"]);
    let ancestor = creature("ancestor");
    assert_eq!(
        Stages::needed_by(&Physics::default(), None, [&food, &ancestor]),
        Stages::PHYSICS
    );
    // Evolving, the ancestor (a mouth, and mutations that can wake its inert sensor) needs every
    // stage; food alone can never capture anything.
    let evolution = sticky_feet::io::scenario::Evolution::default();
    assert_eq!(
        Stages::needed_by(&Physics::default(), Some(&evolution), [&food, &ancestor]),
        Stages::ALL
    );
    assert_eq!(
        Stages::needed_by(&Physics::default(), Some(&evolution), [&food]).names(),
        vec!["integration"]
    );
    let frictionless = Physics {
        friction: 0.0,
        ..Physics::default()
    };
    assert_eq!(
        Stages::needed_by(&frictionless, None, [&ancestor]).names(),
        vec!["oscillation", "integration"]
    );
}

fn waddle(desc: &CreatureDesc, steps: u64) -> (Simulation, Entity) {
    // Centred on the world's horizontal midline, heading +x.
    let (mut sim, e) = alone(
        desc,
        Pose {
            translation: DVec2::new(35.0, 26.25),
            rotation: 0.0,
        },
        Physics::default(),
    );
    sim.step(steps);
    (sim, e)
}

#[test]
fn the_figure_2_triangle_waddles_forward() {
    let desc = creature("waddler");
    let (sim, e) = waddle(&desc, 10_000);
    let d = travel(&sim, e).displacement;
    // Measured: (76.590, -8.740) over 10,000 steps — forward (+x, towards the mouth), veering
    // 6.5° to the right.
    assert!(d.x > 0.0 && d.x > 5.0 * d.y.abs(), "not forward: {d}");
    assert!(
        (d.x - 76.590).abs() < 0.01 && (d.y + 8.740).abs() < 0.01,
        "{d}"
    );
}

#[test]
fn swapping_the_triangle_phases_mirrors_its_path() {
    let desc = creature("waddler");
    let mut swapped = desc.clone();
    let (p0, p1) = (swapped.segments[0].phase, swapped.segments[1].phase);
    swapped.segments[0].phase = p1;
    swapped.segments[1].phase = p0;
    let (mut a, ea) = waddle(&desc, 0);
    let (mut b, eb) = waddle(&swapped, 0);
    let midline = 26.25;
    for _ in 0..40 {
        a.step(250);
        b.step(250);
        let (pa, pb) = (a.points_of(ea), b.points_of(eb));
        // Mirroring about the midline swaps the two back corners (points 1 and 2).
        for (i, j) in [(0, 0), (1, 2), (2, 1)] {
            let (p, q) = (pa[i].position, pb[j].position);
            assert!((p.x - q.x).abs() < 1e-9, "x of point {i}: {p} vs {q}");
            assert!(
                ((p.y - midline) + (q.y - midline)).abs() < 1e-9,
                "y of point {i}: {p} vs {q}"
            );
        }
    }
    let (da, db) = (travel(&a, ea).displacement, travel(&b, eb).displacement);
    assert!(
        (da.x - db.x).abs() < 1e-9 && (da.y + db.y).abs() < 1e-9,
        "{da} vs {db}"
    );
    assert!(
        da.y.abs() > 1.0,
        "the path should veer, so that mirroring shows: {da}"
    );
}

fn momentum(sim: &Simulation, e: Entity) -> DVec2 {
    sim.points_of(e).iter().map(|p| p.velocity * p.mass).sum()
}

#[test]
fn momentum_is_conserved_without_friction_and_damping() {
    let desc = creature("waddler");
    for integrator in Integrator::ALL {
        let physics = Physics {
            friction: 0.0,
            base_damping: 0.0,
            integrator,
            ..Physics::default()
        };
        let (mut sim, e) = alone(
            &desc,
            Pose {
                translation: DVec2::new(35.0, 26.25),
                rotation: 0.7,
            },
            physics,
        );
        // Unequal masses and a kick.
        let kicks = [
            DVec2::new(0.3, -0.1),
            DVec2::new(-0.05, 0.2),
            DVec2::new(0.1, 0.4),
        ];
        let masses = [1.0, 2.5, 0.5];
        let world = sim.world_mut();
        let mut q = world.query::<&mut Points>();
        for mut body in q.iter_mut(world) {
            for (i, p) in body.0.iter_mut().enumerate() {
                p.velocity = kicks[i];
                p.mass = masses[i];
            }
        }
        let start = momentum(&sim, e);
        // Modified Euler gains energy without damping and this body flies apart after about
        // 1,500 steps (the stability guard stops it: see tests/numerics.rs), so it is held to
        // 1,000.
        let chunk = if integrator == Integrator::ModifiedEuler {
            50
        } else {
            500
        };
        for k in 1..=20 {
            sim.step(chunk);
            assert!(sim.instability().is_none(), "{integrator:?}");
            let now = momentum(&sim, e);
            // Round-off only: at most about one unit in the last place of |p| per step.
            let bound = (chunk * k) as f64 * f64::EPSILON * start.length();
            assert!(
                (now - start).length() < bound,
                "{integrator:?}: {start} → {now}"
            );
        }
        // The centre of mass drifts uniformly: momentum / total mass × time.
        let expected = start / 4.0 * ((20 * chunk) as f64 * 0.1);
        let got = travel(&sim, e).displacement;
        assert!(
            (got - expected).length() < 1e-9,
            "{integrator:?}: {got} vs {expected}"
        );
    }
}

#[test]
fn a_creature_crossing_the_seam_moves_as_it_does_away_from_it() {
    // Rotations that make each creature crawl towards +x, +y (the ancestor's mouth is at -x in
    // its file, the waddler's at +x).
    for (name, heading) in [("ancestor", 0.3 + std::f64::consts::PI), ("waddler", 0.6)] {
        let desc = creature(name);
        let (mut inner, ei) = alone(
            &desc,
            Pose::centred(&desc, DVec2::new(20.0, 20.0), heading),
            Physics::default(),
        );
        // Starts 1 unit before the corner, so it crosses both seams within the run.
        let (mut seam, es) = alone(
            &desc,
            Pose::centred(&desc, DVec2::new(69.0, 52.0), heading),
            Physics::default(),
        );
        let offset = DVec2::new(49.0, 32.0);
        let torus = Torus::default();
        let mut crossed = [false, false];
        for _ in 0..100 {
            inner.step(50);
            seam.step(50);
            for (p, q) in inner.points_of(ei).iter().zip(seam.points_of(es)) {
                let d = torus.minimum_image(q.position - p.position - offset);
                assert!(
                    d.length() < 1e-9,
                    "{name}: {} vs {} off by {d}",
                    p.position,
                    q.position
                );
                assert!((p.velocity - q.velocity).length() < 1e-9);
                crossed[0] |= q.position.x < 10.0;
                crossed[1] |= q.position.y < 10.0;
            }
        }
        assert_eq!(crossed, [true, true], "{name} never crossed the seams");
        let (a, b) = (
            travel(&inner, ei).displacement,
            travel(&seam, es).displacement,
        );
        assert!((a - b).length() < 1e-9, "{name}: {a} vs {b}");
    }
}

#[test]
fn spawning_and_reading_back_gives_the_same_description() {
    for name in ["ancestor", "food", "waddler"] {
        let desc = creature(name);
        // The file's coordinates are near the origin; move it inside the world exactly.
        let mut inside = desc.clone();
        for p in &mut inside.points {
            p.x += 10.0;
            p.y += 10.0;
        }
        let (sim, e) = alone(&inside, Pose::IDENTITY, Physics::default());
        let back = describe_creature(sim.world(), e, &inside.name).expect("a creature");
        assert_eq!(back, inside, "{name}");
        // And through RON text.
        let text = back.to_ron();
        let again =
            CreatureDesc::from_ron(&text, std::path::Path::new("roundtrip.ron")).expect("valid");
        assert_eq!(again, inside, "{name}: {text}");
    }
}

#[test]
fn despawning_a_creature_despawns_its_parts() {
    let desc = creature("waddler");
    let (mut sim, e) = alone(
        &desc,
        Pose {
            translation: DVec2::new(30.0, 30.0),
            rotation: 0.0,
        },
        Physics::default(),
    );
    let world = sim.world_mut();
    assert_eq!(world.get::<Points>(e).expect("points").0.len(), 3);
    assert_eq!(world.get::<Segments>(e).expect("segments").0.len(), 3);
    let sensors = &world.get::<Sensors>(e).expect("sensors").0;
    assert_eq!(sensors.iter().flatten().count(), 2);
    assert!(world.get::<Organs>(e).expect("organs").mouth.is_some());
    // The creature is one entity: despawning it leaves nothing behind.
    let before = world.entities().count_spawned();
    world.despawn(e);
    assert_eq!(world.query::<&Points>().iter(world).count(), 0);
    assert_eq!(world.entities().count_spawned(), before - 1);
}
