//! Numerical accuracy and stability: the integrators' orders, stiff and extreme bodies, the
//! instability guard, checked physics parameters, and the systems each kind of scene runs.

mod common;

use common::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sticky_feet::bevy_ecs::entity::Entity;
use sticky_feet::body::creature::{CreatureDesc, PointDesc, SegmentDesc};
use sticky_feet::body::{PointState, Points, Segment, Segments};
use sticky_feet::dynamics::stability::{FaultKind, substeps_needed};
use sticky_feet::evolution::grid::{GridEntry, PointGrid};
use sticky_feet::experiments::accuracy::{
    AccuracyOptions, Body, Problem, distance_error, simulate, study,
};
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;
use sticky_feet::sim::headless::{Simulation, Stages};

fn segment(a: u16, b: u16, length: f64) -> SegmentDesc {
    SegmentDesc {
        a,
        b,
        length,
        amplitude: 0.0,
        frequency: 0.0,
        phase: 0.0,
        friction: 0.0,
        stiffness: None,
        damping: None,
        sensor: None,
    }
}

fn body(points: &[(f64, f64, f64)], segments: Vec<SegmentDesc>) -> CreatureDesc {
    CreatureDesc {
        name: "test".into(),
        points: points
            .iter()
            .map(|&(x, y, m)| PointDesc {
                x,
                y,
                mass: Some(m),
            })
            .collect(),
        segments,
        heart: 0,
        mouth: None,
    }
}

/// A triangle of unit sides.
fn triangle(mass: f64, stiffness: f64, damping: f64) -> CreatureDesc {
    let h = 3f64.sqrt() / 2.0;
    let mut segments = vec![segment(0, 1, 1.0), segment(1, 2, 1.0), segment(2, 0, 1.0)];
    for s in &mut segments {
        s.stiffness = Some(stiffness);
        s.damping = Some(damping);
    }
    body(
        &[(0.0, 0.0, mass), (1.0, 0.0, mass), (0.5, h, mass)],
        segments,
    )
}

fn quiet(integrator: Integrator) -> Physics {
    Physics {
        friction: 0.0,
        base_damping: 0.0,
        damping: 0.0,
        integrator,
        ..Physics::default()
    }
}

/// `desc` alone at (35, 26.25) with initial velocities `kicks`.
fn kicked(desc: &CreatureDesc, physics: Physics, kicks: &[DVec2]) -> (Simulation, Entity) {
    let (mut sim, e) = alone(
        desc,
        Pose {
            translation: DVec2::new(35.0, 26.25),
            rotation: 0.0,
        },
        physics,
    );
    let world = sim.world_mut();
    let mut q = world.query::<&mut Points>();
    for mut body in q.iter_mut(world) {
        for (p, k) in body.0.iter_mut().zip(kicks.iter()) {
            p.velocity = *k;
        }
    }
    (sim, e)
}

/// Kinetic plus spring energy about the segments' base lengths.
fn energy(sim: &Simulation, e: Entity) -> f64 {
    let points = sim.points_of(e);
    let torus = Torus::default();
    let world = sim.world();
    let segments: Vec<Segment> = world
        .get::<Segments>(e)
        .map(|s| s.0.clone())
        .unwrap_or_default();
    let kinetic: f64 = points
        .iter()
        .map(|p| 0.5 * p.mass * p.velocity.length_squared())
        .sum();
    let spring: f64 = segments
        .iter()
        .map(|s| {
            let d =
                torus.minimum_image(points[s.a as usize].position - points[s.b as usize].position);
            0.5 * s.stiffness * (d.length() - s.length).powi(2)
        })
        .sum();
    kinetic + spring
}

fn all_finite(sim: &Simulation, e: Entity) -> bool {
    sim.points_of(e)
        .iter()
        .all(|p| p.position.is_finite() && p.velocity.is_finite() && p.previous.is_finite())
}

const KICKS: [DVec2; 3] = [
    DVec2::new(0.3, -0.1),
    DVec2::new(-0.2, 0.25),
    DVec2::new(0.05, 0.1),
];

#[test]
fn the_fitted_orders_are_the_nominal_ones_on_the_smooth_problem() {
    let options = AccuracyOptions {
        horizon: 6.4,
        dts: vec![0.1, 0.05, 0.025, 0.0125, 0.00625],
        min_seconds: 0.0,
        problems: vec!["smooth".into()],
    };
    let report = study(&options, |_| {}).expect("the study runs");
    assert_eq!(report.orders.len(), Integrator::ALL.len());
    for o in &report.orders {
        let fitted = o
            .fitted
            .unwrap_or_else(|| panic!("{}: no order fitted ({} runs)", o.integrator, o.points));
        assert!(
            (fitted - f64::from(o.nominal)).abs() <= 0.3,
            "{}: order {fitted:.2}, nominal {}",
            o.integrator,
            o.nominal
        );
        assert!(o.points >= 3, "{}: {} runs fitted", o.integrator, o.points);
    }
}

#[test]
fn rk4_with_switch_times_at_dt_0_1_beats_the_original_at_an_eighth_of_its_step() {
    // Work measured in force evaluations, not in wall-clock time: RK4 makes 4 per step (more
    // where it cuts a step at a switch), the original 1, so the original at dt/8 does twice the
    // work.
    for name in ["ancestor", "evolved"] {
        let problem = Problem::named(name).expect("a bundled problem");
        let body = Body::of(&problem);
        let at = |integrator, dt| Physics {
            integrator,
            dt,
            ..problem.physics
        };
        let horizon = 25.6;
        let reference = simulate(&body, &at(Integrator::RungeKutta4, 0.1 / 64.0), horizon);
        let error = |physics: Physics| {
            let run = simulate(&body, &physics, horizon);
            assert!(run.stopped_at.is_none(), "{name} {physics:?}");
            assert_eq!(run.positions.len(), reference.positions.len());
            distance_error(&run, &reference, body.mean_length()).0
        };
        let rk4 = error(at(Integrator::RungeKutta4, 0.1));
        let original = error(at(Integrator::ModifiedEuler, 0.1));
        let original_eighth = error(at(Integrator::ModifiedEuler, 0.1 / 8.0));
        assert!(rk4 < 5e-4, "{name}: RK4 at dt 0.1 is off by {rk4:e}");
        assert!(
            rk4 * 10.0 < original_eighth,
            "{name}: RK4 {rk4:e} vs the original at dt/8 {original_eighth:e}"
        );
        assert!(original_eighth < original, "{name}: the original converges");
    }
}

#[test]
fn stiff_springs_and_tiny_masses_stay_bounded_with_automatic_substeps() {
    // k_s = 10⁶ and m = 0.01: dt·ω ≈ 1,400 at dt = 0.1, 700 times past the limit.
    let desc = triangle(0.01, 1e6, 0.0);
    for integrator in [
        Integrator::SemiImplicitEuler,
        Integrator::VelocityVerlet,
        Integrator::SplitExactDamping,
        Integrator::RungeKutta4,
    ] {
        let physics = Physics {
            auto_substeps: true,
            ..quiet(integrator)
        };
        let kicks: Vec<DVec2> = KICKS.iter().map(|k| *k * 10.0).collect();
        let (mut sim, e) = kicked(&desc, physics, &kicks);
        let e0 = energy(&sim, e);
        let mut energies = Vec::new();
        for _ in 0..100 {
            sim.step(5);
            assert!(sim.instability().is_none(), "{integrator:?}");
            energies.push(energy(&sim, e));
        }
        let most = energies.iter().copied().fold(0.0, f64::max);
        let least = energies.iter().copied().fold(f64::INFINITY, f64::min);
        if integrator == Integrator::RungeKutta4 {
            // RK4 near its limit loses energy, never gains it.
            assert!(
                most <= e0 * (1.0 + 1e-9),
                "{integrator:?}: {e0} → {energies:?}"
            );
        } else {
            // With h·ω at half the limit a symplectic method's energy swings in slow beats of
            // about ±25% (this body spins and stretches), but stays bounded over 500 steps.
            // First-order symplectic Euler swings by about h·ω/2; the second-order methods by
            // (h·ω)²/8.
            let band = if integrator == Integrator::SemiImplicitEuler {
                0.5
            } else {
                0.15
            };
            assert!(
                most < (1.0 + band) * e0 && least > (1.0 - band) * e0,
                "{integrator:?}: {e0} → {least}..{most}"
            );
        }
        assert!(all_finite(&sim, e));
    }
    // Without substeps every method is stopped, with the numbers in the message.
    for integrator in Integrator::ALL {
        let (mut sim, e) = kicked(&desc, quiet(integrator), &KICKS);
        sim.step(200);
        let fault = sim
            .instability()
            .unwrap_or_else(|| panic!("{integrator:?} at dt·ω ≈ 1,400 was not stopped"));
        assert_eq!(fault.entity, e);
        let message = fault.to_string();
        for part in ["dt·√(k_s/μ) = 1414.2", "k_s = 1000000", "substeps:"] {
            assert!(message.contains(part), "{integrator:?}: {message}");
        }
        if integrator == Integrator::ModifiedEuler {
            assert!(
                message.contains("integrator: SplitExactDamping"),
                "{message}"
            );
        } else {
            assert!(message.contains("dt ≤"), "{integrator:?}: {message}");
            // The suggested substeps do hold it.
            let suggested: u32 = message
                .split("substeps: ")
                .nth(1)
                .and_then(|rest| rest.split('`').next())
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("no substep count in {message}"));
            let physics = Physics {
                substeps: suggested,
                ..quiet(integrator)
            };
            let (mut sim, e) = kicked(&desc, physics, &KICKS);
            sim.step(200);
            assert!(
                sim.instability().is_none(),
                "{integrator:?} with {suggested}"
            );
            assert!(all_finite(&sim, e));
        }
        assert!(sim.steps_done() < 200, "the world kept stepping");
    }
}

#[test]
fn automatic_substeps_follow_the_stiffest_spring_and_the_strongest_damping() {
    let points = vec![
        PointState {
            position: DVec2::ZERO,
            previous: DVec2::ZERO,
            velocity: DVec2::ZERO,
            mass: 0.01,
        };
        3
    ];
    let segments: Vec<_> = [(0u16, 1u16), (1, 2), (2, 0)]
        .iter()
        .map(|&(a, b)| sticky_feet::body::Spring {
            a,
            b,
            stiffness: 1e6,
            damping: 0.0,
            drive: Default::default(),
        })
        .collect();
    let mut scratch = Default::default();
    let physics = quiet(Integrator::SemiImplicitEuler);
    // Every point has two springs: ω_max² ≤ 2·2·10⁶/0.01 = 4·10⁸, dt·ω_max = 2,000.
    let expected = (2000.0 / (0.5 * 2.0_f64)).ceil() as u32;
    assert_eq!(
        substeps_needed(&physics, &points, &segments, &mut scratch),
        expected
    );
    // RK4's limit is 2√2.
    let rk4 = Physics {
        integrator: Integrator::RungeKutta4,
        ..physics
    };
    let expected = (2000.0 / (0.5 * 2.0 * 2f64.sqrt())).ceil() as u32;
    assert_eq!(
        substeps_needed(&rk4, &points, &segments, &mut scratch),
        expected
    );
    // Friction k_f = 10⁶ needs 100,000 explicit substeps: capped at 4,096. Exact damping needs
    // none to stay stable, but as many to stay accurate (h·λ within 1): capped too.
    let sticky = Physics {
        friction: 1e6,
        ..physics
    };
    assert_eq!(
        substeps_needed(&sticky, &points, &segments, &mut scratch),
        4096
    );
    let split = Physics {
        integrator: Integrator::SplitExactDamping,
        ..sticky
    };
    assert_eq!(
        substeps_needed(&split, &points, &segments, &mut scratch),
        4096
    );
    // Without the friction, its springs decide, as for the Euler kick.
    let split = Physics {
        integrator: Integrator::SplitExactDamping,
        ..physics
    };
    assert_eq!(
        substeps_needed(&split, &points, &segments, &mut scratch),
        (2000.0 / (0.5 * 2.0_f64)).ceil() as u32
    );
}

#[test]
fn large_spring_damping_is_solved_exactly_by_the_splitting() {
    // k_d = 10⁴ between unit masses: dt·k_d·(1/m_a + 1/m_b) = 2,000 at dt = 0.1.
    let mut s = segment(0, 1, 1.0);
    s.damping = Some(1e4);
    let desc = body(&[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)], vec![s]);
    let kicks = [DVec2::new(0.5, 0.2), DVec2::new(-0.5, 0.1)];
    let (mut sim, e) = kicked(&desc, quiet(Integrator::SplitExactDamping), &kicks);
    let momentum = |sim: &Simulation| -> DVec2 {
        sim.points_of(e)
            .iter()
            .map(|p| p.velocity * p.mass)
            .sum::<DVec2>()
    };
    let p0 = momentum(&sim);
    sim.step(1);
    let points = sim.points_of(e);
    let axis = (points[0].position - points[1].position).normalize();
    let along = (points[0].velocity - points[1].velocity).dot(axis);
    assert!(
        along.abs() < 1e-6,
        "relative velocity along the spring {along}"
    );
    assert!((momentum(&sim) - p0).length() < 1e-12);
    sim.step(999);
    assert!(sim.instability().is_none());
    assert!(all_finite(&sim, e));
    // The original's method is stopped, and told about the splitting.
    let (mut sim, _) = kicked(&desc, quiet(Integrator::ModifiedEuler), &kicks);
    sim.step(100);
    let message = sim
        .instability()
        .expect("modified Euler is stopped")
        .to_string();
    assert!(message.contains("SplitExactDamping"), "{message}");
}

#[test]
fn velocities_decay_monotonically_under_huge_friction() {
    // f = 0, phase 0: cos θ = 1 always, so point 0 is fully sticky (f_0 = +1) and point 1 free.
    let mut s = segment(0, 1, 1.0);
    s.friction = 1.0;
    let desc = body(&[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)], vec![s]);
    let physics = Physics {
        friction: 1e6,
        base_damping: 0.0,
        integrator: Integrator::SplitExactDamping,
        ..Physics::default()
    };
    let kicks = [DVec2::new(0.7, -0.4), DVec2::new(0.1, 0.3)];
    let (mut sim, e) = kicked(&desc, physics, &kicks);
    let mut last = f64::INFINITY;
    for step in 0..500 {
        sim.step(1);
        let points = sim.points_of(e);
        let speed = points[0].velocity.length();
        assert!(speed <= last, "step {step}: {last} → {speed}");
        assert!(
            speed < 1e-12,
            "step {step}: the sticky point slides at {speed}"
        );
        last = speed;
        assert!(points[1].velocity.is_finite());
    }
    assert!(sim.instability().is_none());
    // The whole body's kinetic energy decays too (every motion is damped).
    let both = Physics {
        base_damping: 1e6,
        ..physics
    };
    let (mut sim, e) = kicked(&desc, both, &kicks);
    let mut last = energy(&sim, e);
    for step in 0..200 {
        sim.step(1);
        let now = energy(&sim, e);
        assert!(now <= last + 1e-15, "step {step}: {last} → {now}");
        last = now;
    }
}

#[test]
fn zero_length_segments_and_coincident_points_stay_finite() {
    // Points 0 and 1 coincide and are joined by a zero-length segment; point 2 pulls on both.
    let mut zero = segment(0, 1, 0.0);
    zero.amplitude = 0.3;
    zero.frequency = 1.0;
    zero.friction = 1.0;
    let desc = body(
        &[(0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (1.0, 0.0, 1.0)],
        vec![zero, segment(1, 2, 1.0), segment(2, 0, 1.2)],
    );
    for integrator in Integrator::ALL {
        let physics = Physics {
            integrator,
            ..Physics::default()
        };
        let (mut sim, e) = kicked(&desc, physics, &[]);
        sim.step(2000);
        assert!(sim.instability().is_none(), "{integrator:?}");
        assert!(all_finite(&sim, e), "{integrator:?}");
    }
}

#[test]
fn amplitudes_at_and_past_one_keep_every_number_finite() {
    // At a ≥ 1 the rest length reaches zero and below: the spring pulls its ends through each
    // other.
    for amplitude in [0.99, 1.0, 1.5] {
        let mut desc = creature("ancestor");
        for s in &mut desc.segments {
            s.amplitude = amplitude;
        }
        for integrator in Integrator::ALL {
            let physics = Physics {
                integrator,
                ..Physics::default()
            };
            let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), physics);
            sim.step(5000);
            assert!(
                sim.instability().is_none(),
                "a = {amplitude}, {integrator:?}"
            );
            assert!(all_finite(&sim, e), "a = {amplitude}, {integrator:?}");
            // The body stays a body: its points within a few segment lengths of each other.
            let p = sim.points_of(e);
            let spread = Torus::default()
                .minimum_image(p[0].position - p[1].position)
                .length();
            assert!(spread < 5.0, "a = {amplitude}, {integrator:?}: {spread}");
        }
    }
}

#[test]
fn oscillations_at_f_dt_pi_and_two_pi() {
    let desc = creature("ancestor");
    let with_frequency = |f: f64| {
        let mut d = desc.clone();
        for s in &mut d.segments {
            s.frequency = f;
            s.phase = 0.25;
        }
        d
    };
    let run = |d: &CreatureDesc, integrator| {
        let physics = Physics {
            integrator,
            ..Physics::default()
        };
        let (mut sim, e) = alone(d, original_ancestor_pose(d), physics);
        sim.step(3000);
        assert!(sim.instability().is_none());
        assert!(all_finite(&sim, e));
        sim.points_of(e)
    };
    let dt = Physics::default().dt;
    // f·dt = 2π: the step-start sampling of the Euler methods sees the same phase every step,
    // so the body moves exactly as with f = 0 (aliasing); RK4 resolves the oscillation.
    let still = with_frequency(0.0);
    let aliased = with_frequency(std::f64::consts::TAU / dt);
    for integrator in [Integrator::ModifiedEuler, Integrator::SemiImplicitEuler] {
        let (a, b) = (run(&still, integrator), run(&aliased, integrator));
        for (p, q) in a.iter().zip(&b) {
            assert!(
                (p.position - q.position).length() < 1e-9,
                "{integrator:?}: {} vs {}",
                p.position,
                q.position
            );
        }
    }
    let (a, b) = (
        run(&still, Integrator::RungeKutta4),
        run(&aliased, Integrator::RungeKutta4),
    );
    let apart = (a[0].position - b[0].position).length();
    assert!(apart > 1e-3, "RK4 should see the oscillation: {apart}");
    // f·dt = π: every method stays finite (checked in `run`).
    let nyquist = with_frequency(std::f64::consts::PI / dt);
    for integrator in Integrator::ALL {
        run(&nyquist, integrator);
    }
}

#[test]
fn a_body_on_the_seam_moves_as_it_does_inside_for_every_integrator() {
    let desc = creature("ancestor");
    for integrator in Integrator::ALL {
        let physics = Physics {
            integrator,
            ..Physics::default()
        };
        let run = |centre: DVec2| {
            let (mut sim, e) = alone(&desc, Pose::centred(&desc, centre, 0.3), physics);
            sim.step(600);
            travel(&sim, e).displacement
        };
        let inside = run(DVec2::new(20.0, 20.0));
        // Straddling the corner of the torus.
        let seam = run(DVec2::new(0.2, 52.4));
        assert!(
            (inside - seam).length() < 1e-9,
            "{integrator:?}: {inside} vs {seam}"
        );
    }
}

#[test]
fn ten_thousand_creatures_in_one_grid_cell_are_found_as_brute_force_finds_them() {
    let torus = Torus::default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let centre = DVec2::new(69.9, 0.1);
    let radius = 0.5;
    let entries: Vec<GridEntry> = (0..10_000u64)
        .map(|i| {
            let p = torus.wrap(
                centre + DVec2::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)),
            );
            still_entry(i, p)
        })
        .collect();
    let mut grid = PointGrid::default();
    grid.configure(&torus, radius, entries.len());
    grid.rebuild(entries.iter().copied());
    for _ in 0..50 {
        let q = torus
            .wrap(centre + DVec2::new(rng.random_range(-0.8..0.8), rng.random_range(-0.8..0.8)));
        let r = rng.random_range(0.05..0.6);
        let (brute, found) = near_both_ways(&grid, &entries, &torus, q, r);
        assert_eq!(found, brute, "query {q} radius {r}");
    }
}

#[test]
fn a_nan_in_one_point_stops_the_world_and_names_it() {
    let desc = creature("ancestor");
    let mut sim = Simulation::new(Torus::default(), Physics::default(), 0, Stages::PHYSICS);
    let species = sim.found_type(&desc);
    let mut creatures = Vec::new();
    for k in 0..10 {
        let pose = Pose::centred(&desc, DVec2::new(5.0 + 6.0 * k as f64, 20.0), 0.3);
        creatures.push(sim.spawn(&desc, pose, species));
    }
    sim.step(50);
    let victim = creatures[6];
    let world = sim.world_mut();
    if let Some(mut points) = world.get_mut::<Points>(victim) {
        points.0[1].velocity.x = f64::NAN;
    }
    sim.step(100);
    assert_eq!(sim.steps_done(), 51, "the world stopped after the bad step");
    let fault = sim.instability().expect("the NaN is caught");
    assert_eq!(fault.entity, victim);
    // The NaN reaches point 0 through the spring's damping in the same step; the first bad
    // point is named.
    assert!(fault.fault.point < 2);
    assert_eq!(fault.fault.kind, FaultKind::NonFinite);
    assert_eq!(fault.step, 50);
    let message = fault.to_string();
    assert!(
        message.contains("step 50") && message.contains("not a finite number"),
        "{message}"
    );
    // The other creatures are untouched.
    for &c in creatures.iter().filter(|&&c| c != victim) {
        assert!(all_finite(&sim, c));
    }
    assert!(sim.try_step(1).is_err());
}

/// The ancestor alone with no damping or friction at all, under `integrator` (its segment
/// swings its rest length between 0.8 and 1.2).
fn undamped_ancestor(integrator: Integrator) -> (Simulation, Entity) {
    let desc = creature("ancestor");
    alone(&desc, original_ancestor_pose(&desc), quiet(integrator))
}

/// The segment length of a two-point body.
fn span(sim: &Simulation, e: Entity) -> f64 {
    let p = sim.points_of(e);
    Torus::default()
        .minimum_image(p[0].position - p[1].position)
        .length()
}

#[test]
fn an_undamped_body_is_stopped_as_it_stretches_not_when_it_is_garbage() {
    // Modified Euler gains a factor √(1 + (h·ω)²/2) ≈ 1.025 of amplitude per step on the
    // undamped ancestor (h·ω = 0.316). Before the shape test the guard stopped it at step 338,
    // when a point jumped a quarter of the world; its segment (longest rest length 1.2) had
    // passed twice its rest length at step 128.
    let (mut sim, e) = undamped_ancestor(Integrator::ModifiedEuler);
    let mut longest: f64 = 0.0;
    for _ in 0..1000u64 {
        sim.step(1);
        longest = longest.max(span(&sim, e));
        if sim.instability().is_some() {
            break;
        }
    }
    let fault = sim.instability().expect("the guard stops it").clone();
    // Measured: the energy test stops it at step 159 (15.460 against the 14.4 its spring would
    // hold stretched by twice its longest rest length, 1.2), its segment at most 3.4 long.
    assert_eq!(fault.step, 159);
    match fault.fault.kind {
        FaultKind::Energy { energy, limit } => {
            assert!((limit - 14.4).abs() < 1e-9, "{limit}");
            assert!((energy - 15.46).abs() < 5e-4, "{energy}");
        }
        other => panic!("{other:?}"),
    }
    assert!((longest - 3.4).abs() < 0.05, "{longest}");
    let message = fault.to_string();
    for part in [
        "the simulation became unstable at step 159: creature 0, point 0: the body's energy is 15.460",
        "in a scene with no damping at all",
        "`integrator: SemiImplicitEuler`",
        "base_damping ≥",
    ] {
        assert!(message.contains(part), "{message} lacks {part}");
    }
    // The base damping it names holds it (modified Euler is stable while h·ω²/2 < λ).
    let base: f64 = message
        .split("base_damping ≥ ")
        .nth(1)
        .and_then(|rest| rest.trim_end_matches('.').parse().ok())
        .unwrap_or_else(|| panic!("no base damping in {message}"));
    let desc = creature("ancestor");
    let damped = Physics {
        damping: 0.0,
        base_damping: base,
        ..quiet(Integrator::ModifiedEuler)
    };
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), damped);
    sim.step(5000);
    assert!(sim.instability().is_none(), "base_damping {base}");
    assert!(span(&sim, e) < 1.3, "{}", span(&sim, e));
    // A symplectic method keeps the same undamped, driven body bounded and is never stopped.
    let (mut sim, e) = undamped_ancestor(Integrator::SemiImplicitEuler);
    let mut longest: f64 = 0.0;
    for _ in 0..5000 {
        sim.step(1);
        longest = longest.max(span(&sim, e));
    }
    assert!(sim.instability().is_none());
    assert!(longest < 1.3, "{longest}");
}

#[test]
fn the_stretch_test_stops_a_segment_past_six_times_the_longest_rest_length() {
    use sticky_feet::dynamics::stability::{STRETCH_LIMIT, shape_fault};
    assert_eq!(STRETCH_LIMIT, 6.0);
    let desc = body(
        &[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0), (2.0, 0.0, 1.0)],
        vec![segment(0, 1, 1.0), segment(1, 2, 0.5)],
    );
    let (mut sim, e) = alone(&desc, Pose::IDENTITY, Physics::default());
    sim.step(8);
    assert!(sim.instability().is_none());
    // Point 2 pulled to 6.1 from point 1: past 6 × 1 (the longest rest length), though the
    // world's quarter (13.125) is far off.
    let torus = Torus::default();
    let stretched = |x: f64| {
        let mut points: Vec<PointState> = sim
            .world()
            .get::<Points>(e)
            .map(|p| p.0.to_vec())
            .unwrap_or_default();
        points[2].position = points[1].position + DVec2::new(x, 0.0);
        let springs: Vec<sticky_feet::body::Spring> = sim
            .world()
            .get::<sticky_feet::body::Springs>(e)
            .map(|s| s.0.to_vec())
            .unwrap_or_default();
        shape_fault(&torus, &points, &springs, &[], false)
    };
    assert_eq!(stretched(5.9), None);
    match stretched(6.1).map(|f| f.kind) {
        Some(FaultKind::Stretched {
            segment,
            length,
            limit,
            world,
        }) => {
            assert_eq!(segment, 1);
            assert!((length - 6.1).abs() < 1e-9 && (limit - 6.0).abs() < 1e-12);
            assert!(!world);
        }
        other => panic!("{other:?}"),
    }
    // In a world whose shorter side is 8, a quarter of it (2) is the tighter limit.
    let small = Torus {
        width: 8.0,
        height: 20.0,
    };
    let points = [
        PointState {
            position: DVec2::new(1.0, 1.0),
            previous: DVec2::new(1.0, 1.0),
            velocity: DVec2::ZERO,
            mass: 1.0,
        },
        PointState {
            position: DVec2::new(3.5, 1.0),
            previous: DVec2::new(3.5, 1.0),
            velocity: DVec2::ZERO,
            mass: 1.0,
        },
    ];
    let spring = sticky_feet::body::Spring {
        a: 0,
        b: 1,
        stiffness: 5.0,
        damping: 0.5,
        drive: sticky_feet::body::SegmentDrive {
            rest_length: 1.0,
            ..Default::default()
        },
    };
    match shape_fault(&small, &points, &[spring], &[], false).map(|f| f.kind) {
        Some(FaultKind::Stretched { limit, world, .. }) => {
            assert!(world && (limit - 2.0).abs() < 1e-12, "{limit}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unstable_run_exits_with_one_clear_error_and_keeps_its_rows() {
    // Within every limit at the start, so it runs until the guard stops it.
    let dir = tempfile::tempdir().expect("temp dir");
    let creature = repo().join("assets/creatures/ancestor.ron");
    std::fs::write(
        dir.path().join("undamped.ron"),
        format!(
            r#"(
    name: "undamped",
    steps: 2000,
    physics: (damping: 0.0, friction: 0.0, base_damping: 0.0),
    population: [(creature: "{}", placement: At(x: 35.0, y: 26.25, angle_degrees: 17.188733853924695))],
    output: (record_every: 1),
)
"#,
            creature.display()
        ),
    )
    .expect("write");
    let out = std::process::Command::new(bin())
        .args(["run", "undamped.ron", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "undamped.ron: the simulation became unstable at step 159: creature 0, point 0",
        "dt·√(k_s/μ) = 0.316",
        "ModifiedEuler is stable below h·ω = 2.000",
        "`integrator: SemiImplicitEuler`",
    ] {
        assert!(err.contains(part), "{err} lacks {part}");
    }
    // The rows up to the failure are kept; nothing claims the run finished.
    let positions =
        std::fs::read_to_string(dir.path().join("out/positions.csv")).expect("positions kept");
    assert!(positions.lines().count() > 2, "{positions}");
    assert!(!dir.path().join("out/summary.json").exists());
}

/// The lone-ancestor world's scenario text with `physics` for its physics, creature paths
/// absolute.
fn lone_ancestor_with(physics: &str) -> String {
    let text = std::fs::read_to_string(repo().join("scenarios/lone_ancestor.ron")).expect("read");
    let start = text.find("physics: (").expect("physics");
    let end = start + text[start..].find("),").expect("end of physics") + 2;
    format!("{}physics: {physics},{}", &text[..start], &text[end..])
        .replace("\"../assets", &format!("\"{}/assets", repo().display()))
}

fn preflight_of(text: &str) -> Option<sticky_feet::dynamics::stability::Unstable> {
    let loaded = LoadedScenario::from_ron(text, std::path::Path::new("s.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    Simulation::from_scenario(&loaded).preflight()
}

#[test]
fn a_scene_beyond_its_integrators_limits_is_refused_before_any_output() {
    // At dt = 0.2 the ancestor's sticky points damp at (c + k_f)/m = 10.5: h·λ = 2.1, past the
    // Euler methods' 2. Before the preflight it ran 85 steps, captured and bred from garbage.
    let dir = tempfile::tempdir().expect("temp dir");
    let coarse = lone_ancestor_with("(dt: 0.2)");
    std::fs::write(dir.path().join("coarse.ron"), &coarse).expect("write");
    let out = stickyfeet(
        &["run", "coarse.ron", "--out", "out", "--steps", "300"],
        dir.path(),
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "coarse.ron: the simulation would be unstable from step 0: creature 0's stability numbers exceed the limits of ModifiedEuler",
        "h·λ = 2.100 for its strongest damping",
        "h = dt/substeps = 0.2/1 = 0.2",
        "Fix: `integrator: SplitExactDamping` with `substeps: 3` or `auto_substeps: true` (or SemiImplicitEuler or VelocityVerlet with `substeps: 3`)",
    ] {
        assert!(err.contains(part), "{err} lacks {part}");
    }
    assert!(!dir.path().join("out").exists(), "nothing is written");
    let found = preflight_of(&coarse).expect("refused");
    assert_eq!(
        (found.creature, found.fault.kind),
        (0, FaultKind::BeyondLimits)
    );
    assert!(
        (found.numbers.damping - 2.1).abs() < 1e-12,
        "{:?}",
        found.numbers
    );
    // Each fix it names is accepted, and the substeps make the original's method stable too.
    for fixed in [
        "(dt: 0.2, integrator: SplitExactDamping)",
        "(dt: 0.2, integrator: SemiImplicitEuler, substeps: 3)",
        "(dt: 0.2, integrator: VelocityVerlet, substeps: 3)",
        "(dt: 0.2, substeps: 2)",
        "(dt: 0.2, integrator: SemiImplicitEuler, auto_substeps: true)",
    ] {
        assert!(
            preflight_of(&lone_ancestor_with(fixed)).is_none(),
            "{fixed}"
        );
    }
    std::fs::write(
        dir.path().join("fixed.ron"),
        lone_ancestor_with("(dt: 0.2, substeps: 2)"),
    )
    .expect("write");
    let out = stickyfeet(
        &[
            "run",
            "fixed.ron",
            "--out",
            "fixed",
            "--steps",
            "300",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // The stiff ancestor (k_s = 10⁶: dt·√(k_s/μ) = 141) is refused before its first step too.
    let stiff = lone_ancestor_with("(stiffness: 1000000.0)");
    let message = preflight_of(&stiff).expect("refused").to_string();
    assert!(message.contains("dt·√(k_s/μ) = 141.421"), "{message}");
    // Every shipped scenario is within its limits.
    for entry in std::fs::read_dir(repo().join("scenarios")).expect("scenarios") {
        let path = entry.expect("entry").path();
        let Ok(loaded) = LoadedScenario::load(&path) else {
            continue;
        };
        let found = Simulation::from_scenario(&loaded).preflight();
        assert!(
            found.is_none(),
            "{}: {}",
            path.display(),
            found.map(|f| f.to_string()).unwrap_or_default()
        );
    }
}

/// Every `dt ≤ X` in `message` with the substeps named after it (`substeps: N`, "with no
/// substeps", or those used now).
fn numbers_after(message: &str, prefix: &str) -> Vec<f64> {
    message
        .split(prefix)
        .skip(1)
        .filter_map(|rest| {
            let end = rest
                .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                .unwrap_or(rest.len());
            rest[..end].trim_end_matches('.').parse().ok()
        })
        .collect()
}

#[test]
fn every_hint_can_be_followed_and_every_label_says_what_it_shows() {
    // k_s = 10¹²: dt·ω ≈ 1.4·10⁵, past what 4,096 substeps can hold.
    let mut s = segment(0, 1, 1.0);
    s.stiffness = Some(1e12);
    let desc = body(&[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)], vec![s]);
    let pose = Pose::centred(&desc, DVec2::new(35.0, 26.25), 0.0);
    let refusal = |physics: Physics| {
        let (mut sim, _) = alone(&desc, pose, physics);
        sim.preflight().map(|u| u.to_string())
    };
    for integrator in Integrator::ALL {
        for auto_substeps in [false, true] {
            if integrator == Integrator::ModifiedEuler && auto_substeps {
                continue;
            }
            let physics = Physics {
                integrator,
                auto_substeps,
                ..Physics::default()
            };
            let message = refusal(physics).unwrap_or_else(|| panic!("{integrator:?}"));
            let substeps = numbers_after(&message, "substeps: ");
            assert!(
                substeps.iter().all(|&n| (1.0..=4096.0).contains(&n)),
                "{message}"
            );
            if auto_substeps {
                assert!(!message.contains("auto_substeps: true"), "{message}");
            }
            // The dt it names, with 4,096 substeps, is within the limits.
            let dts = numbers_after(&message, "dt ≤ ");
            assert!(!dts.is_empty(), "{message}");
            let followed = Physics {
                dt: dts[0],
                substeps: 4096,
                integrator: if integrator == Integrator::ModifiedEuler {
                    Integrator::SplitExactDamping
                } else {
                    integrator
                },
                ..physics
            };
            assert_eq!(refusal(followed), None, "{message}");
        }
    }
    // The segment's number is at dt, the body's at h = dt/substeps, each labelled so.
    let mut s = segment(0, 1, 1.0);
    s.stiffness = Some(1e6);
    let desc = body(&[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)], vec![s]);
    let physics = Physics {
        integrator: Integrator::SemiImplicitEuler,
        substeps: 10,
        ..Physics::default()
    };
    let (mut sim, _) = alone(&desc, pose, physics);
    let message = sim.preflight().expect("refused").to_string();
    for part in [
        "dt·√(k_s/μ) = 141.421",
        "h·ω_max = 14.142 for the whole body",
        "h = dt/substeps = 0.1/10 = 0.01",
        "Fix: set `substeps: 142` (or `auto_substeps: true`)",
        "with the 10 substeps used now",
    ] {
        assert!(message.contains(part), "{message} lacks {part}");
    }
    let followed = Physics {
        substeps: 142,
        ..physics
    };
    let (mut sim, _) = alone(&desc, pose, followed);
    assert!(sim.preflight().is_none());
    // Modified Euler with automatic substeps and nothing to damp is refused at load: no
    // substep count holds it.
    let undamped =
        lone_ancestor_with("(damping: 0.0, friction: 0.0, base_damping: 0.0, auto_substeps: true)");
    let err = LoadedScenario::from_ron(&undamped, std::path::Path::new("u.ron"))
        .expect_err("refused")
        .to_string();
    assert!(
        err.starts_with("u.ron: physics: `auto_substeps: true` cannot make `integrator: ModifiedEuler` stable here"),
        "{err}"
    );
    assert!(err.contains("SplitExactDamping"), "{err}");
    for accepted in [
        "(damping: 0.0, friction: 0.0, base_damping: 0.5, auto_substeps: true)",
        "(damping: 0.0, friction: 0.0, base_damping: 0.0, auto_substeps: true, integrator: VelocityVerlet)",
    ] {
        LoadedScenario::from_ron(&lone_ancestor_with(accepted), std::path::Path::new("u.ron"))
            .unwrap_or_else(|e| panic!("{accepted}: {e}"));
    }
}

#[test]
fn bad_physics_parameters_are_rejected_when_the_scenario_loads() {
    for (physics, expect) in [
        ("(substeps: 0)", "substeps is a whole number from 1 to 4096"),
        (
            "(substeps: 5000)",
            "substeps is a whole number from 1 to 4096",
        ),
        ("(dt: 0.0)", "finite number > 0"),
        ("(stiffness: -1.0)", "out of range"),
        ("(integrator: Leapfrog)", "Leapfrog"),
    ] {
        let dir = tempfile::tempdir().expect("temp dir");
        let creature = repo().join("assets/creatures/ancestor.ron");
        std::fs::write(
            dir.path().join("s.ron"),
            format!(
                "(\n    name: \"s\",\n    steps: 10,\n    physics: {physics},\n    population: [(creature: \"{}\")],\n)\n",
                creature.display()
            ),
        )
        .expect("write");
        let out = std::process::Command::new(bin())
            .args(["check", "s.ron"])
            .current_dir(dir.path())
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{physics}: {err}");
        assert!(err.contains("s.ron:4:"), "{physics}: no line in {err}");
        assert!(err.contains(expect), "{physics}: {err}");
    }
}

#[test]
fn each_scene_runs_only_the_systems_it_needs() {
    use sticky_feet::base::labels::BodyStages;
    let names = |scenario_name: &str| {
        let mut sim = Simulation::from_scenario(&scenario(scenario_name));
        sim.step(1);
        sim.system_names()
    };
    let every_body_stage = BodyStages {
        oscillation: true,
        friction: true,
        integration: true,
    };
    let mut physics = Simulation::from_scenario(&scenario("ancestor_alone"));
    physics.step(1);
    assert_eq!(
        physics.system_names(),
        ["refresh_bodies", "step_bodies", "advance_clock"],
        "physics-only scene"
    );
    assert_eq!(physics.body_stages(), every_body_stage);
    let full = names("lone_ancestor");
    for system in [
        "step_bodies",
        "rebuild_grids",
        "sense",
        "detect_captures",
        "reproduce",
        "advance_clock",
    ] {
        assert!(full.contains(&system.to_string()), "{system} in {full:?}");
    }
    // A contest relocates its prey and copies nothing: no reproduction (and so no mutation).
    let contest = names("contest");
    assert!(
        !contest.contains(&"reproduce".to_string()),
        "contest: {contest:?}"
    );
    assert!(contest.len() < full.len() + 2, "{contest:?}");
    // Food alone needs integration only.
    let food = creature("food");
    let mut sim = Simulation::new(
        Torus::default(),
        Physics::default(),
        0,
        Stages::needed_by(&Physics::default(), None, [&food]),
    );
    let species = sim.found_type(&food);
    sim.spawn(
        &food,
        Pose::centred(&food, DVec2::new(9.0, 9.0), 0.0),
        species,
    );
    sim.step(1);
    assert_eq!(
        sim.system_names(),
        ["refresh_bodies", "step_bodies", "advance_clock"]
    );
    assert_eq!(
        sim.body_stages(),
        BodyStages {
            integration: true,
            ..BodyStages::default()
        }
    );
}

#[test]
fn the_accuracy_command_writes_its_report_and_refuses_bad_sweeps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |args: &[&str]| {
        std::process::Command::new(bin())
            .arg("accuracy")
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run")
    };
    let out = run(&[
        "--out",
        "acc",
        "--problems",
        "ancestor,undamped",
        "--dts",
        "0.2,0.1,0.05",
        "--horizon",
        "25.6",
        "--min-seconds",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let acc = dir.path().join("acc");
    let csv = std::fs::read_to_string(acc.join("accuracy.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "problem,integrator,dt,steps,stable,position_error,centre_error,energy_drift,micros_per_time,error_advantage,speedup,speed_error,evaluations_per_time,micros_slowest,error_advantage_wall_low,error_advantage_wall_high,extrapolated"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 2 problems × 5 integrators × 3 time steps.
    assert_eq!(rows.len(), 30);
    for r in &rows {
        assert_eq!(r.len(), 17, "{r:?}");
        let dt: f64 = r[2].parse().expect("dt");
        assert_eq!(
            r[3].parse::<u64>().expect("steps"),
            (25.6 / dt).round() as u64
        );
        // Energy drift only for the conservative problem, and for every run of it that the
        // guard did not stop (those have no errors at all).
        let finished = !r[5].is_empty();
        assert_eq!(!r[7].is_empty(), r[0] == "undamped" && finished, "{r:?}");
    }
    // The original is unstable at dt = 0.2 on the crawling ancestor (sticky damping rate 10.5).
    assert!(
        rows.iter().any(|r| r[0] == "ancestor"
            && r[1] == "ModifiedEuler"
            && r[2] == "0.2"
            && r[4] == "false"),
        "{csv}"
    );
    let md = std::fs::read_to_string(acc.join("accuracy.md")).expect("md");
    assert!(
        md.contains("**Recommended:") && md.contains("## Fitted orders"),
        "{md}"
    );
    for p in ["ancestor", "undamped"] {
        for ext in ["svg", "png"] {
            assert!(
                acc.join(format!("accuracy-{p}.{ext}")).exists(),
                "{p}.{ext}"
            );
        }
    }
    // A dt that does not divide the sample interval into whole steps, and an unknown problem.
    let bad = run(&["--out", "bad", "--dts", "0.3"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--dts: 0.3"));
    let bad = run(&["--out", "bad", "--problems", "pendulum", "--dts", "0.1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no problem called `pendulum`"));
    assert!(
        !dir.path().join("bad").exists(),
        "nothing written for bad input"
    );
}

#[test]
fn the_splitting_takes_substeps_for_stiff_damping_and_says_when_it_has_none() {
    use sticky_feet::sim::measure::solo_motion;
    let ancestor = creature("ancestor");
    for mass in [0.01, 0.001] {
        let at = |integrator, substeps, auto_substeps| Physics {
            mass,
            integrator,
            substeps,
            auto_substeps,
            ..Physics::default()
        };
        // Converged: RK4 with h·λ about 0.25 (λ = 10.5/m), or the cap.
        let fine = ((0.1 * 10.5 / mass / 0.25) as u32).min(4096);
        let reference =
            solo_motion(&ancestor, at(Integrator::RungeKutta4, fine, false), 2000).speed;
        let split = solo_motion(&ancestor, at(Integrator::SplitExactDamping, 1, true), 2000).speed;
        // Before, auto_substeps counted only the springs: at mass 0.01 it crawled at 0.6 of 5.6.
        assert!(
            (split / reference - 1.0).abs() < 0.02,
            "mass {mass}: {split} against {reference}"
        );
        assert!(reference > 5.0, "{reference}");
    }
    // With substeps for its springs only (h·ω = 0.79) such a world runs, and `run` says it is
    // in that regime (h·λ = 0.025 · 10.5/0.01).
    let dir = tempfile::tempdir().expect("temp dir");
    let ancestor_file = repo().join("assets/creatures/ancestor.ron");
    std::fs::write(
        dir.path().join("s.ron"),
        format!(
            "(steps: 20, physics: (mass: 0.01, integrator: SplitExactDamping, substeps: 4), population: [(creature: {ancestor_file:?})])"
        ),
    )
    .expect("write");
    let out = stickyfeet(&["run", "s.ron", "--out", "r", "--quiet"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("warning: ")
            && err.contains("h·λ = 26.25")
            && err.contains("auto_substeps: true"),
        "{err}"
    );
    // With auto_substeps it says nothing.
    std::fs::write(
        dir.path().join("t.ron"),
        format!(
            "(steps: 20, physics: (mass: 0.01, integrator: SplitExactDamping, auto_substeps: true), population: [(creature: {ancestor_file:?})])"
        ),
    )
    .expect("write");
    let out = stickyfeet(&["run", "t.ron", "--out", "t", "--quiet"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}
