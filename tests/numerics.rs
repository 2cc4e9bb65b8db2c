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
    // Friction k_f = 10⁶ needs 100,000 explicit substeps: capped at 4,096; exact damping needs
    // none for it.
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

#[test]
fn an_unstable_run_exits_with_one_clear_error_and_keeps_its_rows() {
    let dir = tempfile::tempdir().expect("temp dir");
    let creature = repo().join("assets/creatures/ancestor.ron");
    std::fs::write(
        dir.path().join("stiff.ron"),
        format!(
            r#"(
    name: "stiff",
    steps: 2000,
    physics: (stiffness: 1000000.0),
    population: [(creature: "{}", placement: At(x: 35.0, y: 26.25, angle_degrees: 17.0))],
    output: (record_every: 1),
)
"#,
            creature.display()
        ),
    )
    .expect("write");
    let out = std::process::Command::new(bin())
        .args(["run", "stiff.ron", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "stiff.ron: the simulation became unstable at step",
        "creature 0",
        "dt·√(k_s/μ) = 141.421",
        "ModifiedEuler is stable below h·ω = 2.000",
        "`integrator: SplitExactDamping`",
        "substeps:",
    ] {
        assert!(err.contains(part), "{err} lacks {part}");
    }
    // The rows up to the failure are kept; nothing claims the run finished.
    let positions =
        std::fs::read_to_string(dir.path().join("out/positions.csv")).expect("positions kept");
    assert!(positions.lines().count() > 2, "{positions}");
    assert!(!dir.path().join("out/summary.json").exists());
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
            "problem,integrator,dt,steps,stable,position_error,centre_error,energy_drift,micros_per_time,error_advantage,speedup"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 2 problems × 5 integrators × 3 time steps.
    assert_eq!(rows.len(), 30);
    for r in &rows {
        assert_eq!(r.len(), 11, "{r:?}");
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
