//! Torsional springs (issue 29, avenue 1): the physics of a hinge, its place in creature files,
//! checkpoints, the guard and mutation, and the original format's refusal.

mod common;

use std::path::Path;

use common::scenario;
use sticky_feet::bevy_ecs::entity::Entity;
use sticky_feet::body::creature::{PointDesc, SegmentDesc};
use sticky_feet::body::hinge::Hinges;
use sticky_feet::body::hinge::angle_between;
use sticky_feet::dynamics::stability::FaultKind;
use sticky_feet::dynamics::torsion::{HingeTime, add_hinge_forces, hinge_energy};
use sticky_feet::glam::DVec2;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::prelude::*;

const INTEGRATORS: [Integrator; 5] = [
    Integrator::ModifiedEuler,
    Integrator::SemiImplicitEuler,
    Integrator::VelocityVerlet,
    Integrator::SplitExactDamping,
    Integrator::RungeKutta4,
];

/// A V of three points: joint 0 at the origin, arms to (1, 0) and (0, 1), with a hinge whose rest
/// angle is `angle` degrees, and springs of stiffness `spring` along the arms.
fn vee(angle: f64, amplitude: f64, stiffness: f64, damping: f64, spring: f64) -> CreatureDesc {
    let text = format!(
        "(name: \"vee\", points: [(x: 0.0, y: 0.0), (x: 1.0, y: 0.0), (x: 0.0, y: 1.0)],
          segments: [(a: 0, b: 1, length: 1.0, stiffness: {spring}, damping: 0.0),
                     (a: 0, b: 2, length: 1.0, stiffness: {spring}, damping: 0.0)],
          heart: 0, mouth: 1,
          hinges: [(joint: 0, a: 1, b: 2, angle_degrees: {angle}, amplitude_degrees: {amplitude},
                    frequency: 2.0, stiffness: {stiffness}, damping: {damping})])"
    );
    CreatureDesc::from_ron(&text, Path::new("vee.ron")).unwrap_or_else(|e| panic!("{e}"))
}

/// Physics with nothing but the springs and hinges: no base damping, no friction.
fn frictionless(integrator: Integrator) -> Physics {
    Physics {
        base_damping: 0.0,
        friction: 0.0,
        dt: 0.01,
        integrator,
        ..Physics::default()
    }
}

fn world_of(desc: &CreatureDesc, physics: Physics) -> (Simulation, Entity) {
    let mut sim = Simulation::new(Torus::default(), physics, 0, Stages::PHYSICS);
    let species = sim.found_type(desc);
    let e = sim.spawn(
        desc,
        Pose {
            translation: DVec2::new(30.0, 25.0),
            rotation: 0.0,
        },
        species,
    );
    (sim, e)
}

/// Gives the body's points these velocities.
fn kick(sim: &mut Simulation, e: Entity, velocities: &[DVec2]) {
    let mut points = sim.world_mut().get_mut::<Points>(e).expect("points");
    for (p, v) in points.0.iter_mut().zip(velocities) {
        p.velocity = *v;
    }
}

/// Momentum and angular momentum about the origin of the body (its positions unwrapped next to
/// point 0; the body stays far from the seams).
fn momenta(sim: &Simulation, e: Entity) -> (DVec2, f64) {
    let points = &sim.world().get::<Points>(e).expect("points").0;
    let mut p = DVec2::ZERO;
    let mut l = 0.0;
    for q in points {
        p += q.velocity * q.mass;
        l += q.position.perp_dot(q.velocity) * q.mass;
    }
    (p, l)
}

fn positions(sim: &Simulation, e: Entity) -> Vec<DVec2> {
    sim.world()
        .get::<Points>(e)
        .expect("points")
        .0
        .iter()
        .map(|p| p.position)
        .collect()
}

fn angle_of(sim: &Simulation, e: Entity) -> f64 {
    let x = positions(sim, e);
    angle_between(x[1] - x[0], x[2] - x[0])
}

/// Kinetic energy, the springs' energy and the hinges' energy of the body.
fn energy(sim: &Simulation, e: Entity, desc: &CreatureDesc, spring: f64) -> f64 {
    let points = &sim.world().get::<Points>(e).expect("points").0;
    let kinetic: f64 = points
        .iter()
        .map(|p| 0.5 * p.mass * p.velocity.length_squared())
        .sum();
    let x = positions(sim, e);
    let springs: f64 = desc
        .segments
        .iter()
        .map(|s| {
            let d = (x[s.a as usize] - x[s.b as usize]).length() - s.length;
            0.5 * spring * d * d
        })
        .sum();
    let hinges = &sim.world().get::<Hinges>(e).expect("hinges").0;
    let time = HingeTime {
        hinges,
        step: 0,
        dt: 0.01,
    };
    kinetic + springs + hinge_energy(&Torus::default(), time, 0.0, &x)
}

#[test]
fn forces_sum_to_zero_have_no_torque_and_are_minus_the_energy_gradient() {
    let desc = vee(60.0, 0.0, 3.0, 0.7, 0.0);
    let (sim, e) = world_of(&desc, frictionless(Integrator::VelocityVerlet));
    let hinges = sim
        .world()
        .get::<Hinges>(e)
        .expect("a hinged body carries Hinges")
        .0
        .clone();
    assert_eq!(hinges.len(), 1);
    let time = HingeTime {
        hinges: &hinges,
        step: 0,
        dt: 0.01,
    };
    let torus = Torus::default();
    let x = [
        DVec2::new(10.0, 10.0),
        DVec2::new(11.2, 10.3),
        DVec2::new(9.6, 11.1),
    ];
    let v = [
        DVec2::new(0.1, -0.2),
        DVec2::new(-0.3, 0.05),
        DVec2::new(0.2, 0.4),
    ];
    let mut force = [DVec2::ZERO; 3];
    add_hinge_forces(&torus, time, 0.0, 3, |i| x[i], |i| v[i], true, &mut force);
    let total: DVec2 = force.iter().copied().sum();
    let torque: f64 = x.iter().zip(&force).map(|(x, f)| x.perp_dot(*f)).sum();
    assert!(force[1].length() > 0.1, "{force:?}");
    assert!(total.length() < 1e-12, "{total}");
    assert!(torque.abs() < 1e-12, "{torque}");
    // Undamped, the force is −∇E (central differences).
    let undamped = vee(60.0, 0.0, 3.0, 0.0, 0.0);
    let (sim, e) = world_of(&undamped, frictionless(Integrator::VelocityVerlet));
    let hinges = sim.world().get::<Hinges>(e).expect("hinges").0.clone();
    let time = HingeTime {
        hinges: &hinges,
        step: 0,
        dt: 0.01,
    };
    let mut force = [DVec2::ZERO; 3];
    add_hinge_forces(
        &torus,
        time,
        0.0,
        3,
        |i| x[i],
        |_| DVec2::ZERO,
        true,
        &mut force,
    );
    let h = 1e-6;
    for i in 0..3 {
        for axis in [DVec2::X, DVec2::Y] {
            let mut plus = x;
            let mut minus = x;
            plus[i] += axis * h;
            minus[i] -= axis * h;
            let gradient = (hinge_energy(&torus, time, 0.0, &plus)
                - hinge_energy(&torus, time, 0.0, &minus))
                / (2.0 * h);
            let f = force[i].dot(axis);
            assert!(
                (f + gradient).abs() < 1e-6,
                "point {i}: {f} vs {}",
                -gradient
            );
        }
    }
}

#[test]
fn a_free_hinge_keeps_momentum_and_angular_momentum_under_every_integrator() {
    for integrator in INTEGRATORS {
        // A damped hinge alone (springs of stiffness 0): the arms swing, the body spins and drifts.
        let desc = vee(30.0, 0.0, 2.0, 0.3, 0.0);
        let (mut sim, e) = world_of(&desc, frictionless(integrator));
        kick(
            &mut sim,
            e,
            &[
                DVec2::new(0.05, 0.0),
                DVec2::new(0.0, 0.3),
                DVec2::new(-0.2, 0.1),
            ],
        );
        let (p0, l0) = momenta(&sim, e);
        let a0 = angle_of(&sim, e);
        sim.step(2_000);
        let (p, l) = momenta(&sim, e);
        let moved = (angle_of(&sim, e) - a0).abs();
        assert!(
            moved > 0.3,
            "{integrator:?}: the hinge closed by only {moved} rad"
        );
        assert!(
            (p - p0).length() < 1e-12,
            "{integrator:?}: momentum {p0} → {p}"
        );
        // Semi-implicit Euler and velocity Verlet keep L to rounding; the others to their order.
        let tolerance = match integrator {
            Integrator::SemiImplicitEuler | Integrator::VelocityVerlet => 1e-10,
            _ => 1e-3,
        };
        assert!(
            (l - l0).abs() < tolerance * l0.abs().max(1.0),
            "{integrator:?}: angular momentum {l0} → {l}"
        );
    }
}

#[test]
fn an_undamped_hinge_keeps_its_energy_under_the_symplectic_integrators() {
    for integrator in [Integrator::SemiImplicitEuler, Integrator::VelocityVerlet] {
        let spring = 20.0;
        let desc = vee(60.0, 0.0, 1.5, 0.0, spring);
        let (mut sim, e) = world_of(&desc, frictionless(integrator));
        kick(
            &mut sim,
            e,
            &[DVec2::ZERO, DVec2::new(0.0, 0.2), DVec2::new(-0.1, 0.0)],
        );
        let e0 = energy(&sim, e, &desc, spring);
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            sim.step(100);
            worst = worst.max((energy(&sim, e, &desc, spring) - e0).abs() / e0);
        }
        // Bounded, not drifting: 10,000 steps of a body that swings through ~30 degrees.
        let limit = if integrator == Integrator::VelocityVerlet {
            1e-3
        } else {
            2e-2
        };
        assert!(
            worst < limit,
            "{integrator:?}: relative energy error {worst}"
        );
        assert!(e0 > 0.01, "{e0}");
    }
    // The same body with damping loses energy.
    let desc = vee(60.0, 0.0, 1.5, 0.5, 20.0);
    let (mut sim, e) = world_of(&desc, frictionless(Integrator::VelocityVerlet));
    let e0 = energy(&sim, e, &desc, 20.0);
    sim.step(5_000);
    assert!(energy(&sim, e, &desc, 20.0) < 0.5 * e0);
}

#[test]
fn the_angle_follows_an_oscillating_rest_angle() {
    // A stiff, damped hinge driven through ±30 degrees about 90: the angle swings with it.
    let desc = vee(90.0, 30.0, 5.0, 1.0, 20.0);
    let (mut sim, e) = world_of(&desc, frictionless(Integrator::VelocityVerlet));
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    sim.step(2_000);
    for _ in 0..2_000 {
        sim.step(1);
        let a = angle_of(&sim, e).to_degrees();
        low = low.min(a);
        high = high.max(a);
    }
    assert!(
        high - low > 30.0,
        "the angle swung between {low} and {high}"
    );
    assert!((0.5 * (low + high) - 90.0).abs() < 10.0, "{low}..{high}");
    // Without the hinge's amplitude the angle settles at its rest angle.
    let mut still = vee(90.0, 0.0, 5.0, 1.0, 20.0);
    for s in &mut still.segments {
        s.damping = Some(0.5);
    }
    let damped = Physics {
        base_damping: 0.5,
        ..frictionless(Integrator::VelocityVerlet)
    };
    let (mut sim, e) = world_of(&still, damped);
    kick(
        &mut sim,
        e,
        &[DVec2::ZERO, DVec2::new(0.0, 0.5), DVec2::ZERO],
    );
    sim.step(20_000);
    assert!((angle_of(&sim, e).to_degrees() - 90.0).abs() < 1e-3);
}

#[test]
fn creature_files_name_what_is_wrong_with_a_hinge() {
    let text = |hinges: &str| {
        format!(
            "(points: [(x: 0.0, y: 0.0), (x: 1.0, y: 0.0), (x: 0.0, y: 1.0), (x: 2.0, y: 0.0)],
              segments: [(a: 0, b: 1, length: 1.0), (a: 0, b: 2, length: 1.0), (a: 1, b: 3, length: 1.0)],
              heart: 0, hinges: [{hinges}])"
        )
    };
    let error = |hinges: &str| {
        CreatureDesc::from_ron(&text(hinges), Path::new("bad.ron"))
            .expect_err("refused")
            .to_string()
    };
    let ok = "(joint: 0, a: 1, b: 2, angle_degrees: 90.0, stiffness: 1.0)";
    let body = CreatureDesc::from_ron(&text(ok), Path::new("ok.ron")).expect("a valid hinge");
    assert_eq!(body.hinges.len(), 1);
    let e = error("(joint: 0, a: 1, b: 3, angle_degrees: 90.0, stiffness: 1.0)");
    assert!(
        e.contains("bad.ron")
            && e.contains("hinges[0]")
            && e.contains("no segment joins its joint 0 to its b = 3"),
        "{e}"
    );
    let e = error("(joint: 0, a: 1, b: 7, angle_degrees: 90.0, stiffness: 1.0)");
    assert!(e.contains("hinges[0].b = 7 names a missing point"), "{e}");
    let e = error("(joint: 0, a: 1, b: 1, angle_degrees: 90.0, stiffness: 1.0)");
    assert!(e.contains("names point 1 twice"), "{e}");
    let e = error("(joint: 0, a: 1, b: 2, angle_degrees: 200.0, stiffness: 1.0)");
    assert!(
        e.contains("angle_degrees = 200 is outside [-180, 180]"),
        "{e}"
    );
    let e = error(&format!(
        "{ok}, (joint: 0, a: 2, b: 1, angle_degrees: -90.0, stiffness: 1.0)"
    ));
    assert!(
        e.contains("hinges[1] joins the same joint and arms as hinges[0]"),
        "{e}"
    );
    let e = error("(joint: 0, a: 1, b: 2, angle_degrees: 90.0, stiffness: -1.0)");
    assert!(e.contains("bad.ron:") && e.contains("≥ 0"), "{e}");
    // Read back from the world, the body has its file's hinge, number for number.
    let (sim, e) = world_of(&body, Physics::default());
    let back =
        sticky_feet::evolution::spawn::describe_creature(sim.world(), e, "").expect("a creature");
    assert_eq!(back.hinges, body.hinges);
    // The paper's bodies have none, and their files do not mention them.
    let ancestor = common::creature("ancestor");
    assert!(ancestor.hinges.is_empty());
    assert!(!ancestor.to_ron().contains("hinges"));
    assert!(body.to_ron().contains("hinges"));
}

#[test]
fn the_guard_and_the_substep_rule_count_a_hinge() {
    use sticky_feet::dynamics::stability::{preflight, substeps_needed};
    let physics = Physics {
        auto_substeps: true,
        ..Physics::default()
    };
    let soft = vee(90.0, 0.0, 0.1, 0.0, 5.0);
    let stiff = vee(90.0, 0.0, 4000.0, 0.0, 5.0);
    let need = |desc: &CreatureDesc| {
        let (sim, e) = world_of(desc, physics);
        let world = sim.world();
        let points = &world.get::<Points>(e).expect("points").0;
        let springs: Vec<_> = world
            .get::<Segments>(e)
            .expect("segments")
            .0
            .iter()
            .map(|s| {
                sticky_feet::body::Spring::of(
                    s,
                    sticky_feet::body::SegmentDrive {
                        rest_length: s.length,
                        friction_term: 0.0,
                    },
                )
            })
            .collect();
        let hinges = &world.get::<Hinges>(e).expect("hinges").0;
        substeps_needed(&physics, points, &springs, hinges, &mut Vec::new())
    };
    let plain = CreatureDesc {
        hinges: Vec::new(),
        ..soft.clone()
    };
    let springs_alone = {
        let (sim, e) = world_of(&plain, physics);
        let world = sim.world();
        let points = &world.get::<Points>(e).expect("points").0;
        let springs: Vec<_> = world.get::<Springs>(e).expect("springs").0.to_vec();
        substeps_needed(&physics, points, &springs, &[], &mut Vec::new())
    };
    assert_eq!(need(&soft), springs_alone);
    assert!(
        need(&stiff) > 4 * springs_alone,
        "{} vs {springs_alone}",
        need(&stiff)
    );
    // Stepped with those substeps, the stiff hinge stays whole under the integrators that keep
    // an undamped spring stable (modified Euler gains energy at any step without damping, a
    // hinge's as a segment's: the guard stops that run, naming the stretched segment); at one
    // substep the preflight refuses it.
    for integrator in [
        Integrator::SemiImplicitEuler,
        Integrator::VelocityVerlet,
        Integrator::RungeKutta4,
        Integrator::ModifiedEuler,
    ] {
        let (mut sim, e) = world_of(
            &stiff,
            Physics {
                integrator,
                ..physics
            },
        );
        kick(
            &mut sim,
            e,
            &[DVec2::ZERO, DVec2::new(0.0, 0.5), DVec2::ZERO],
        );
        sim.step(2_000);
        if integrator == Integrator::ModifiedEuler {
            let fault = sim.instability().expect("modified Euler runs away").fault;
            assert!(
                matches!(fault.kind, FaultKind::Stretched { .. }),
                "{fault:?}"
            );
            continue;
        }
        assert!(
            sim.instability().is_none(),
            "{integrator:?}: {:?}",
            sim.instability()
        );
        assert!((angle_of(&sim, e).to_degrees() - 90.0).abs() < 1.0);
    }
    let (mut fixed, _) = world_of(&stiff, Physics::default());
    let refused = preflight(fixed.world_mut()).expect("beyond the limits at one substep");
    assert_eq!(refused.creature, 0);
}

#[test]
fn a_checkpoint_carries_hinges_and_resumes_to_the_same_bits() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let hinged = vee(100.0, 25.0, 2.0, 0.2, 5.0);
    std::fs::write(dir.path().join("vee.ron"), hinged.to_ron()).expect("write the creature");
    let text = std::fs::read_to_string(common::repo().join("scenarios/ancestor_alone.ron"))
        .expect("the scenario");
    let text = text.replace("../assets/creatures/ancestor.ron", "vee.ron");
    assert!(text.contains("vee.ron"), "{text}");
    let path = dir.path().join("scenario.ron");
    std::fs::write(&path, &text).expect("write the scenario");
    let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut straight = Simulation::from_scenario(&loaded);
    let mut first = Simulation::from_scenario(&loaded);
    straight.step(3_000);
    first.step(1_500);
    let checkpoint = Checkpoint::capture(&mut first, &loaded.scenario, "scenario.ron");
    assert!(checkpoint.creatures.iter().all(|c| c.hinges.len() == 1));
    let saved = dir.path().join("step.json");
    checkpoint.save(&saved).unwrap_or_else(|e| panic!("{e}"));
    let mut resumed = Checkpoint::load(&saved)
        .unwrap_or_else(|e| panic!("{e}"))
        .restore();
    resumed.step(1_500);
    assert_eq!(straight.state_hash(), resumed.state_hash());
    // The hinge moved the body: without it the same world ends elsewhere.
    let plain = CreatureDesc {
        hinges: Vec::new(),
        ..hinged.clone()
    };
    std::fs::write(dir.path().join("vee.ron"), plain.to_ron()).expect("write the creature");
    let mut without =
        Simulation::from_scenario(&LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}")));
    without.step(3_000);
    assert_ne!(straight.state_hash(), without.state_hash());
    // The original program's format has no hinges: export refuses, naming the creature.
    let error = sticky_feet::io::import::export_original(&saved)
        .expect_err("refused")
        .to_string();
    assert!(
        error.contains("torsional spring") && error.contains("step.json"),
        "{error}"
    );
}

#[test]
fn mutation_keeps_a_hinged_body_valid() {
    use rand::SeedableRng;
    use sticky_feet::evolution::mutation::{mutate_child, within_ranges};
    let mut body = vee(90.0, 20.0, 1.0, 0.1, 5.0);
    // A longer body, so that deletions and fusions meet the hinge's arms.
    body.points.push(PointDesc {
        x: 1.0,
        y: 1.0,
        mass: None,
        mark: None,
    });
    body.segments.push(SegmentDesc {
        a: 1,
        b: 3,
        ..body.segments[0].clone()
    });
    body.segments.push(SegmentDesc {
        a: 2,
        b: 3,
        ..body.segments[0].clone()
    });
    body.validate().expect("valid");
    let (mut kept, mut lost) = (0, 0);
    for seed in 0..2_000u64 {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut child = body.clone();
        for _ in 0..5 {
            mutate_child(&mut child, &mut rng);
        }
        within_ranges(&child).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        if child.hinges.is_empty() {
            lost += 1;
        } else {
            kept += 1;
        }
    }
    assert!(kept > 100 && lost > 10, "kept {kept}, lost {lost}");
}

#[test]
fn the_paper_world_has_no_hinges() {
    let mut sim = Simulation::from_scenario(&scenario("lone_ancestor"));
    sim.step(200);
    let mut q = sim.world_mut().query::<&Hinges>();
    assert_eq!(q.iter(sim.world()).count(), 0);
}

#[test]
fn torsion_mutations_add_remove_and_change_hinges_and_keep_bodies_valid() {
    use rand::SeedableRng;
    use sticky_feet::evolution::mutation::{
        HINGE_MAX_STIFFNESS, Mutation, MutationRules, try_mutate_once_with, within_ranges,
    };
    let rules = MutationRules {
        hinges: true,
        ..MutationRules::default()
    };
    let mut seen = std::collections::BTreeMap::new();
    let mut most = 0;
    for seed in 0..200u64 {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut body = common::creature("ancestor");
        for generation in 0..60 {
            let m = try_mutate_once_with(&mut body, rules, &mut rng).expect("a mutation");
            *seen.entry(m).or_insert(0usize) += 1;
            within_ranges(&body).unwrap_or_else(|e| panic!("seed {seed}, {generation}: {m}: {e}"));
            most = most.max(body.hinges.len());
            for h in &body.hinges {
                assert!(h.stiffness <= HINGE_MAX_STIFFNESS && h.amplitude_degrees < 45.0);
            }
        }
        // Every body stays one a world can step.
        let (mut sim, e) = world_of(&body, Physics::default());
        sim.step(50);
        assert!(
            positions(&sim, e).iter().all(|p| p.is_finite()),
            "seed {seed}"
        );
    }
    for kind in Mutation::HINGES {
        assert!(seen.contains_key(&kind), "never saw {kind}: {seen:?}");
    }
    assert!(most >= 3, "at most {most} hinges");
    // About a quarter of the mutations are the hinges' category.
    let total: usize = seen.values().sum();
    let hinge: usize = Mutation::HINGES.iter().filter_map(|k| seen.get(k)).sum();
    let share = hinge as f64 / total as f64;
    assert!((0.15..0.3).contains(&share), "{share}");
    // Under the paper's rules no mutation makes a hinge.
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let mut body = common::creature("ancestor");
    for _ in 0..2_000 {
        let m = try_mutate_once_with(&mut body, MutationRules::default(), &mut rng)
            .expect("a mutation");
        assert!(!Mutation::HINGES.contains(&m));
    }
    assert!(body.hinges.is_empty());
}

#[test]
fn the_torsion_world_evolves_hinges_and_a_contest_refuses_the_setting() {
    let loaded = scenario("torsion");
    let mut sim = Simulation::from_scenario(&loaded);
    sim.step(60_000);
    let mut q = sim.world_mut().query::<&Hinges>();
    let hinged = q.iter(sim.world()).count();
    assert!(hinged > 0, "no creature with a hinge after 60,000 steps");
    // The same world without the setting is the paper's, creature for creature.
    let text = std::fs::read_to_string(common::repo().join("scenarios/torsion.ron"))
        .expect("the scenario");
    assert!(text.contains("torsion: true"));
    let dir = tempfile::tempdir().expect("a temporary folder");
    let write = |name: &str, text: &str| {
        let text = text.replace(
            "../assets",
            &common::repo().join("assets").to_string_lossy(),
        );
        let out = dir.path().join(name);
        std::fs::write(&out, text).expect("write");
        out
    };
    let contest = write(
        "contest.ron",
        &text.replace("torsion: true", "torsion: true, rule: Contest"),
    );
    let error = LoadedScenario::load(&contest)
        .expect_err("refused")
        .to_string();
    assert!(
        error.contains("contest.ron")
            && error.contains("`evolution.torsion` works under the lone-ancestor rule only"),
        "{error}"
    );
    let off = write("off.ron", &text.replace("torsion: true", "torsion: false"));
    let mut paper =
        Simulation::from_scenario(&LoadedScenario::load(&off).unwrap_or_else(|e| panic!("{e}")));
    let mut lone = Simulation::from_scenario(&scenario("lone_ancestor"));
    paper.step(20_000);
    lone.step(20_000);
    assert_eq!(paper.state_hash(), lone.state_hash());
}

#[test]
fn the_stiffest_hinge_mutation_makes_holds_under_the_original_step() {
    use sticky_feet::evolution::mutation::{HINGE_DAMPING_RATIO, HINGE_MAX_STIFFNESS};
    // The paper's physics (modified Euler, dt 0.1), arms at the shortest rest length a body can
    // reach (0.3), the stiffest hinge with its damping: the run stays whole. Undamped, it runs
    // away.
    for (damping, holds) in [
        (HINGE_MAX_STIFFNESS * HINGE_DAMPING_RATIO, true),
        (0.0, false),
    ] {
        let mut desc = vee(90.0, 45.0, HINGE_MAX_STIFFNESS, damping, 5.0);
        desc.points[1].x = 0.3;
        desc.points[2].y = 0.3;
        for s in &mut desc.segments {
            s.length = 0.3;
            s.damping = None;
        }
        let (mut sim, e) = world_of(&desc, Physics::default());
        kick(
            &mut sim,
            e,
            &[DVec2::ZERO, DVec2::new(0.0, 0.2), DVec2::new(0.2, 0.0)],
        );
        sim.step(20_000);
        assert_eq!(
            sim.instability().is_none(),
            holds,
            "damping {damping}: {:?}",
            sim.instability()
        );
    }
}

#[test]
fn a_firing_sensor_on_the_first_arm_adds_to_the_amplitude() {
    let mut desc = vee(90.0, 10.0, 1.0, 0.1, 5.0);
    desc.hinges[0].sensed_degrees = 20.0;
    let (mut sim, e) = world_of(&desc, frictionless(Integrator::VelocityVerlet));
    sim.step(1);
    let amplitude = |sim: &Simulation| sim.world().get::<Hinges>(e).expect("hinges").0[0].amplitude;
    assert!((amplitude(&sim) - 10f64.to_radians()).abs() < 1e-15);
    // Arm a is segment 0 (joint 0 to point 1); a reading of 1 there adds 20 degrees, one on the
    // other arm nothing.
    for (segment, reading, expected) in [
        (0, 1.0, 30.0),
        (1, 1.0, 10.0),
        (0, 2.0, 50.0),
        (0, 0.0, 10.0),
    ] {
        let mut readings = sim
            .world_mut()
            .get_mut::<SensorReadings>(e)
            .expect("readings");
        readings.0.iter_mut().for_each(|r| *r = 0.0);
        readings.0[segment] = reading;
        sim.step(1);
        let got = amplitude(&sim).to_degrees();
        assert!(
            (got - expected).abs() < 1e-9,
            "segment {segment} reading {reading}: {got}"
        );
    }
}
