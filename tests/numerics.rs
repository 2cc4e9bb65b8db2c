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
        mark: None,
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
                mark: None,
                x,
                y,
                mass: Some(m),
            })
            .collect(),
        segments,
        heart: 0,
        mouth: None,
        hinges: Vec::new(),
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
            assert!(message.contains("`dt: "), "{integrator:?}: {message}");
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
        substeps_needed(&physics, &points, &segments, &[], &mut scratch),
        expected
    );
    // RK4's limit is 2√2.
    let rk4 = Physics {
        integrator: Integrator::RungeKutta4,
        ..physics
    };
    let expected = (2000.0 / (0.5 * 2.0 * 2f64.sqrt())).ceil() as u32;
    assert_eq!(
        substeps_needed(&rk4, &points, &segments, &[], &mut scratch),
        expected
    );
    // Friction k_f = 10⁶ needs 100,000 explicit substeps: capped at 4,096. Exact damping needs
    // none to stay stable, but as many to stay accurate (h·λ within 1): capped too.
    let sticky = Physics {
        friction: 1e6,
        ..physics
    };
    assert_eq!(
        substeps_needed(&sticky, &points, &segments, &[], &mut scratch),
        4096
    );
    let split = Physics {
        integrator: Integrator::SplitExactDamping,
        ..sticky
    };
    assert_eq!(
        substeps_needed(&split, &points, &segments, &[], &mut scratch),
        4096
    );
    // Without the friction, its springs decide, as for the Euler kick.
    let split = Physics {
        integrator: Integrator::SplitExactDamping,
        ..physics
    };
    assert_eq!(
        substeps_needed(&split, &points, &segments, &[], &mut scratch),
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
    let torus = Torus::default();
    // The free point's angular momentum about the sticky one, (x₁ − x₀) × v₁: the spring's
    // force (stiffness and damping) is along the segment, so it changes only as the sticky
    // point moves; 1 × 0.3 − 0 × 0.1 = 0.3 at the start.
    let spin = |sim: &Simulation| {
        let p = sim.points_of(e);
        torus
            .minimum_image(p[1].position - p[0].position)
            .perp_dot(p[1].velocity)
    };
    let mut spins = Vec::new();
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
        spins.push(spin(&sim));
    }
    assert!(sim.instability().is_none());
    // Without substeps it moves 0.05 (h·λ = 10⁵: the exact damping wipes the sticky point's
    // velocity every step, but the spring's kick still moves it by h²F/2m, where the model's
    // point creeps at F/k_f). That slide, and the drift, fall as 1/substeps.
    let drift = spins.iter().map(|s| (s - 0.3).abs()).fold(0.0, f64::max);
    assert!(drift < 0.1, "{drift}");
    let drift_with = |substeps| {
        let (mut sim, _) = kicked(
            &desc,
            Physics {
                substeps,
                ..physics
            },
            &kicks,
        );
        let mut most: f64 = 0.0;
        for _ in 0..500 {
            sim.step(1);
            most = most.max((spin(&sim) - 0.3).abs());
        }
        most
    };
    let (coarse, fine) = (drift_with(512), drift_with(4096));
    assert!(
        (coarse / fine / 8.0 - 1.0).abs() < 0.2,
        "8 times the substeps: {coarse} / {fine}"
    );
    assert!(fine < 1e-4, "the angular momentum moved by {fine} of 0.3");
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
        // The points start on a line, unkicked, so they stay on it, and every force is
        // viscous but the springs': the body comes to rest where the springs balance. With
        // point 2 at 0, point 1 at x₁ and point 0 at x₀ (the zero-length spring stretched by
        // s = x₀ − x₁), equal stiffness: at point 1, s = x₁ − 1; at point 0, s = 1.2 − x₀; so
        // s = 0.2/3, x₁ = 16/15, x₀ = 17/15. A zero-length spring that never pulled its
        // coincident ends apart again (no force at zero length) would leave s = 0.2, the whole
        // misfit taken by the 1.2 segment.
        let p = sim.points_of(e);
        let gap = |i: usize, j: usize| {
            Torus::default()
                .minimum_image(p[i].position - p[j].position)
                .length()
        };
        for (i, j, want) in [(0, 1, 1.0 / 15.0), (1, 2, 16.0 / 15.0), (0, 2, 17.0 / 15.0)] {
            assert!(
                (gap(i, j) - want).abs() < 1e-6,
                "{integrator:?}: points {i}–{j} are {} apart, not {want}",
                gap(i, j)
            );
        }
    }
}

#[test]
fn amplitudes_at_and_past_one_swing_as_the_converged_reference_does() {
    // At a ≥ 1 the rest length reaches zero and below: the spring pulls its ends through each
    // other. Every method stays stable and finite, and the segment swings as in the continuous
    // model: the longest it gets over two cycles after 5,000 steps is within 3 % of RK4 with 16
    // substeps (converged: with 32 it is within 0.1 % of that), the size of the first-order
    // methods' position error at dt = 0.1 (a few hundredths of a segment length, README). The
    // crawl itself is not resolved at dt = 0.1 at a ≥ 1 by any method (RK4 is 10–140 % off
    // the reference's distance), so it is not compared.
    for amplitude in [0.99, 1.0, 1.5] {
        let mut desc = creature("ancestor");
        for s in &mut desc.segments {
            s.amplitude = amplitude;
        }
        let longest_swing = |integrator, substeps| {
            let physics = Physics {
                integrator,
                substeps,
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
            // The longest the segment gets over the next two cycles (f = 1: 2π/dt steps each).
            let mut longest: f64 = 0.0;
            for _ in 0..126 {
                sim.step(1);
                let p = sim.points_of(e);
                let l = Torus::default()
                    .minimum_image(p[0].position - p[1].position)
                    .length();
                longest = longest.max(l);
            }
            longest
        };
        let reference = longest_swing(Integrator::RungeKutta4, 16);
        let finer = longest_swing(Integrator::RungeKutta4, 32);
        assert!(
            (reference - finer).abs() < 1e-3 * reference,
            "a = {amplitude}: the reference is not converged: {reference} vs {finer}"
        );
        // Past its rest length's peak L(1 + a) by the swing's overshoot.
        assert!(reference > 1.0 + amplitude, "a = {amplitude}: {reference}");
        for integrator in Integrator::ALL {
            let longest = longest_swing(integrator, 1);
            assert!(
                (longest - reference).abs() < 0.03 * reference,
                "a = {amplitude}, {integrator:?}: the segment reaches {longest}, the reference \
                 {reference}"
            );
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
    // f·dt = π: every method stays finite and stable on the crawling ancestor (in `run`).
    let nyquist = with_frequency(std::f64::consts::PI / dt);
    for integrator in Integrator::ALL {
        run(&nyquist, integrator);
    }
}

/// A lone spring (two unit masses 1 apart, rest length L = 1, amplitude 0.2, phase 1/4 so that
/// the drive starts at its peak), without friction or point damping, driven at frequency f, on
/// the x axis: it stays on it, and its length x obeys μx'' = −k_s(x − L(1 + a sin θ)) − k_d x'
/// (μ = 1/2). Returns its length at the ends of the last `keep` of `steps` steps.
fn driven_spring(
    f: f64,
    integrator: Integrator,
    substeps: u32,
    steps: u64,
    keep: usize,
) -> Vec<f64> {
    let mut s = segment(0, 1, 1.0);
    s.amplitude = 0.2;
    s.frequency = f;
    s.phase = 0.25;
    let desc = body(&[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)], vec![s]);
    let physics = Physics {
        friction: 0.0,
        base_damping: 0.0,
        integrator,
        substeps,
        ..Physics::default()
    };
    let (mut sim, e) = kicked(&desc, physics, &[]);
    sim.step(steps - keep as u64);
    let mut lengths = Vec::with_capacity(keep);
    for _ in 0..keep {
        sim.step(1);
        let p = sim.points_of(e);
        lengths.push(
            Torus::default()
                .minimum_image(p[0].position - p[1].position)
                .length(),
        );
    }
    assert!(sim.instability().is_none(), "{integrator:?}");
    lengths
}

/// The driven spring of [`driven_spring`] in the continuous model, in its steady state: its
/// length at time t, L + aLω² Im[e^{iθ(t)} / (ω² − f² + iγf)] with θ(t) = f·t + π/2, ω² = k_s/μ
/// and γ = k_d/μ (an amplitude of ω²aL/√((ω² − f²)² + (γf)²) about L).
fn driven_length(f: f64, t: f64) -> f64 {
    let p = Physics::default();
    let (omega2, gamma) = (p.stiffness / 0.5, p.damping / 0.5);
    let (re, im) = (omega2 - f * f, gamma * f);
    let theta = f * t + std::f64::consts::FRAC_PI_2;
    1.0 + 0.2 * omega2 * (theta.sin() * re - theta.cos() * im) / (re * re + im * im)
}

/// The largest difference between `lengths` (the ends of the last of `steps` steps) and the
/// continuous steady state, over the continuous amplitude.
fn off_continuous(f: f64, steps: u64, lengths: &[f64]) -> f64 {
    let p = Physics::default();
    let (omega2, gamma) = (p.stiffness / 0.5, p.damping / 0.5);
    let amplitude = omega2 * 0.2 / ((omega2 - f * f).powi(2) + (gamma * f).powi(2)).sqrt();
    let first = steps - lengths.len() as u64 + 1;
    lengths
        .iter()
        .enumerate()
        .map(|(j, x)| (x - driven_length(f, (first + j as u64) as f64 * p.dt)).abs() / amplitude)
        .fold(0.0, f64::max)
}

fn mean_and_amplitude(lengths: &[f64]) -> (f64, f64) {
    let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
    let amplitude = lengths.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max);
    (mean, amplitude)
}

#[test]
fn a_spring_driven_at_f_dt_pi_aliases_as_each_method_predicts() {
    // At f·dt = π and phase 1/4 the step-start drive alternates L(1 ± a). Semi-implicit Euler
    // (v' = v + h(−ω²(x − r) − γv), x' = x + hv') then settles into x = L + X(−1)ⁿ with
    // |X| = h²ω²aL / (4 − 2hγ − h²ω²); modified Euler (x' = x + h(v + v')/2) into a velocity
    // that alternates while the length stays at L exactly (X = 0). The continuous answer
    // (`driven_length`) is an oscillation of amplitude ω²aL/√((ω² − f²)² + (γf)²) about L,
    // which RK4 with 8 substeps (h·f = π/8) follows within 1 % of that amplitude.
    let p = Physics::default();
    let (h, omega2, gamma) = (p.dt, p.stiffness / 0.5, p.damping / 0.5);
    let f = std::f64::consts::PI / h;
    let (mean, amplitude) =
        mean_and_amplitude(&driven_spring(f, Integrator::SemiImplicitEuler, 1, 3000, 2));
    let want = h * h * omega2 * 0.2 / (4.0 - 2.0 * h * gamma - h * h * omega2);
    assert!(
        (amplitude - want).abs() < 1e-9 * want.max(1.0) && (mean - 1.0).abs() < 1e-9,
        "semi-implicit Euler: mean {mean}, amplitude {amplitude}, want 1 and {want}"
    );
    let (mean, amplitude) =
        mean_and_amplitude(&driven_spring(f, Integrator::ModifiedEuler, 1, 3000, 2));
    assert!(
        amplitude < 1e-9 && (mean - 1.0).abs() < 1e-9,
        "modified Euler: mean {mean}, amplitude {amplitude}, want 1 and 0"
    );
    let off = off_continuous(
        f,
        3000,
        &driven_spring(f, Integrator::RungeKutta4, 8, 3000, 40),
    );
    assert!(
        off < 0.01,
        "RK4 is {off} of the amplitude off the continuous spring"
    );
}

#[test]
fn a_spring_driven_at_f_dt_two_pi_is_held_at_its_peak_by_the_euler_methods() {
    // At f·dt = 2π the Euler methods see the drive at its peak every step: the spring settles
    // at L(1 + a) = 1.2 and stays there. The continuous spring oscillates about L
    // (`driven_length`): RK4 with 16 substeps (h·f = π/8) follows it within 1 % of its
    // amplitude.
    let f = std::f64::consts::TAU / Physics::default().dt;
    for integrator in [Integrator::ModifiedEuler, Integrator::SemiImplicitEuler] {
        let (mean, amplitude) = mean_and_amplitude(&driven_spring(f, integrator, 1, 3000, 10));
        assert!(
            (mean - 1.2).abs() < 1e-9 && amplitude < 1e-9,
            "{integrator:?}: mean {mean}, amplitude {amplitude}, want 1.2 and 0"
        );
    }
    let off = off_continuous(
        f,
        3000,
        &driven_spring(f, Integrator::RungeKutta4, 16, 3000, 20),
    );
    assert!(
        off < 0.01,
        "RK4 is {off} of the amplitude off the continuous spring"
    );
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
        "`base_damping: ",
    ] {
        assert!(message.contains(part), "{message} lacks {part}");
    }
    // The base damping it names holds it (modified Euler is stable while h·ω²/2 < λ).
    let base: f64 = message
        .split("`base_damping: ")
        .nth(1)
        .and_then(|rest| rest.split('`').next())
        .and_then(|n| n.parse().ok())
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
    use sticky_feet::dynamics::stability::{STRETCH_LIMIT, shape_check};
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
        shape_check(&torus, &points, &springs, &[], false).fault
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
    match shape_check(&small, &points, &[spring], &[], false)
        .fault
        .map(|f| f.kind)
    {
        Some(FaultKind::Stretched { limit, world, .. }) => {
            assert!(world && (limit - 2.0).abs() < 1e-12, "{limit}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unstable_run_exits_with_one_clear_error_and_keeps_its_rows() {
    let dir = tempfile::tempdir().expect("temp dir");
    let ancestor = repo().join("assets/creatures/ancestor.ron");
    let scene = |name: &str, creature: &std::path::Path, physics: &str| {
        std::fs::write(
            dir.path().join(format!("{name}.ron")),
            format!(
                r#"(
    name: "{name}",
    steps: 2000,
    physics: {physics},
    population: [(creature: "{}", placement: At(x: 35.0, y: 26.25, angle_degrees: 17.188733853924695))],
    output: (record_every: 1),
)
"#,
                creature.display()
            ),
        )
        .expect("write");
    };
    // Undamped under modified Euler: it gains energy at any dt, which the preflight predicts
    // (it ran to step 159 before the guard stopped it).
    scene(
        "undamped",
        &ancestor,
        "(damping: 0.0, friction: 0.0, base_damping: 0.0)",
    );
    let out = stickyfeet(&["run", "undamped.ron", "--out", "u"], dir.path());
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    for part in [
        "undamped.ron: the simulation would be unstable from step 0",
        "growth number h·ω_max²/2 over the damping its stiffest vibration is sure of = inf",
        "`integrator: SemiImplicitEuler`",
    ] {
        assert!(err.contains(part), "{err} lacks {part}");
    }
    assert!(!dir.path().join("u").exists());
    // Within every limit at the start, but far from its rest shape (points 1 apart on a
    // segment of rest length 0.01 to 0.012), so it runs until the guard stops it.
    let text = std::fs::read_to_string(&ancestor).expect("read");
    let short = dir.path().join("short.ron");
    std::fs::write(&short, text.replace("length: 1.0,", "length: 0.01,")).expect("write");
    scene("far", &short, "()");
    let out = std::process::Command::new(bin())
        .args(["run", "far.ron", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "far.ron: the simulation became unstable at step 7: creature 0, point 0: its segment 0 is 0.088 long, beyond the guard's stretch limit of 0.072",
        "dt·√(k_s/μ) = 0.316",
        "ModifiedEuler is stable below h·ω = 2.000",
        "a body far from its rest shape",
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
    // At dt = 0.2 the ancestor's sticky points damp at (c + k_f)/m = 10.5 and its segment at
    // 2k_d/m = 1: h·λ = 2.3, past the Euler methods' 2. Before the preflight it ran 85 steps, captured and bred from garbage.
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
        "h·λ = 2.300 for its damping (points 2.100 + springs 0.200)",
        "h = dt/substeps = 0.2/1 = 0.2",
        "Fix, any one of these in the scenario's physics: `substeps: 3`; `dt: 0.0666`; `integrator: SplitExactDamping, substeps: 3`; `integrator: SplitExactDamping, auto_substeps: true`; `integrator: SemiImplicitEuler, substeps: 3`",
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
        (found.numbers.damping - 2.3).abs() < 1e-12,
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

/// `physics` with the fields of one hint (`dt: 0.05, substeps: 3`, as printed) written in.
fn with_fields(mut physics: Physics, fields: &str) -> Physics {
    for field in fields.split(", ") {
        let (key, value) = field.split_once(": ").unwrap_or_else(|| panic!("{fields}"));
        let number = || {
            value
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("{fields}: {e}"))
        };
        match key {
            "dt" => physics.dt = number(),
            "base_damping" => physics.base_damping = number(),
            "substeps" => physics.substeps = number() as u32,
            "auto_substeps" => physics.auto_substeps = value == "true",
            "integrator" => {
                physics.integrator = Integrator::ALL
                    .into_iter()
                    .find(|i| i.name() == value)
                    .unwrap_or_else(|| panic!("{fields}"))
            }
            _ => panic!("a hint sets {key}: {fields}"),
        }
    }
    physics
}

/// The backticked fragments of `text` (each a hint's physics fields).
fn backticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// The hints of a refusal: the fragments of its "Fix, any one of these" sentence.
fn refusal_hints(message: &str) -> Vec<&str> {
    let (_, fix) = message
        .split_once("Fix, any one of these in the scenario's physics:")
        .unwrap_or_else(|| panic!("no fix in {message}"));
    backticked(&fix[..fix.find("`.").map_or(fix.len(), |i| i + 1)])
}

/// The ancestor alone under `physics`: accepted by the preflight (and, under the splitting,
/// without a note that it is inaccurate), and 1,000 steps run without the guard stopping it.
fn accepted_and_runs(physics: Physics, label: &str) {
    let ancestor = creature("ancestor");
    let pose = original_ancestor_pose(&ancestor);
    let (mut sim, _) = alone(&ancestor, pose, physics);
    if let Some(refused) = sim.preflight() {
        panic!("{label}: refused: {refused}");
    }
    if let Some(note) = sim.stiff_damping_note() {
        panic!("{label}: {note}");
    }
    if let Err(stopped) = sim.try_step(1000) {
        panic!("{label}: {stopped}");
    }
}

#[test]
fn every_hint_the_program_prints_is_accepted_and_runs_1000_steps() {
    let ancestor = creature("ancestor");
    let pose = original_ancestor_pose(&ancestor);
    let scene = |dt, stiffness, damping, integrator, auto_substeps| Physics {
        dt,
        stiffness,
        damping,
        integrator,
        auto_substeps,
        ..Physics::default()
    };
    use Integrator::*;
    let mut scenes = Vec::new();
    // h·λ at and past the Euler kick's 2 (issue 46, item 1): k_d = 97.5 with friction (2.055)
    // and k_d = 100 alone (2.0).
    for integrator in [ModifiedEuler, SemiImplicitEuler, VelocityVerlet] {
        scenes.push(scene(0.01, 5.0, 97.5, integrator, false));
        scenes.push(Physics {
            friction: 0.0,
            base_damping: 0.0,
            ..scene(0.01, 5.0, 100.0, integrator, false)
        });
    }
    // Modified Euler's own bound at k_s = 1,000 (item 2), and stiff springs with stiff spring
    // damping, sent to the splitting (item 3).
    for auto_substeps in [false, true] {
        scenes.push(scene(0.1, 1000.0, 0.5, ModifiedEuler, auto_substeps));
    }
    scenes.push(scene(0.1, 1000.0, 100.0, ModifiedEuler, false));
    scenes.push(scene(0.1, 1000.0, 100.0, SemiImplicitEuler, false));
    // k_s = 10¹²: dt·ω ≈ 1.4·10⁵, past what 4,096 substeps can hold, for every integrator
    // (with and without automatic substeps in turn, to keep the test short).
    for (integrator, auto_substeps) in [
        (ModifiedEuler, false),
        (ModifiedEuler, true),
        (SemiImplicitEuler, true),
        (VelocityVerlet, false),
        (SplitExactDamping, true),
        (RungeKutta4, false),
    ] {
        scenes.push(scene(0.1, 1e12, 0.5, integrator, auto_substeps));
    }
    let mut followed = 0;
    for physics in scenes {
        let (mut sim, _) = alone(&ancestor, pose, physics);
        let message = sim
            .preflight()
            .unwrap_or_else(|| panic!("{physics:?} is accepted"))
            .to_string();
        let hints = refusal_hints(&message);
        assert!(!hints.is_empty(), "{message}");
        for hint in hints {
            if physics.auto_substeps {
                assert_ne!(hint, "auto_substeps: true", "{message}");
            }
            let label = format!("{hint} (from {message})");
            accepted_and_runs(with_fields(physics, hint), &label);
            followed += 1;
        }
    }
    // The splitting's notes (items 3 and 4): stiff spring damping at dt = 0.01, and masses of
    // 10⁻⁶ even with automatic substeps, where 4,096 are too few and a dt is named.
    for physics in [
        scene(0.01, 1000.0, 100.0, SplitExactDamping, false),
        Physics {
            mass: 1e-6,
            ..scene(0.1, 5.0, 0.5, SplitExactDamping, true)
        },
    ] {
        let (mut sim, _) = alone(&ancestor, pose, physics);
        assert!(sim.preflight().is_none(), "{physics:?}");
        let note = sim
            .stiff_damping_note()
            .unwrap_or_else(|| panic!("no note for {physics:?}"));
        let hints = backticked(&note);
        assert!(!hints.is_empty(), "{note}");
        for hint in hints {
            accepted_and_runs(with_fields(physics, hint), &format!("{hint} (from {note})"));
            followed += 1;
        }
    }
    assert!(followed > 30, "{followed} hints");
}

#[test]
fn a_damping_number_at_its_limit_is_refused_and_point_and_spring_damping_add() {
    let ancestor = creature("ancestor");
    let pose = original_ancestor_pose(&ancestor);
    // k_d = 97.5 with the original's friction: (c + k_f)/m = 10.5 and 2k_d/m = 195 add to
    // h·λ = 2.055 at dt = 0.01 (the larger alone, 1.95, was accepted and blew up at step 2,343).
    let physics = Physics {
        dt: 0.01,
        damping: 97.5,
        integrator: Integrator::SemiImplicitEuler,
        ..Physics::default()
    };
    let (mut sim, _) = alone(&ancestor, pose, physics);
    let refused = sim.preflight().expect("refused");
    assert!(
        (refused.numbers.damping - 2.055).abs() < 1e-12,
        "{:?}",
        refused.numbers
    );
    assert!(
        refused
            .to_string()
            .contains("h·λ = 2.055 for its damping (points 0.105 + springs 1.950)"),
        "{refused}"
    );
    // At exactly 2 (k_d = 100 alone) it is refused: 2 is not below 2 (these blew up by step 343).
    for integrator in [
        Integrator::ModifiedEuler,
        Integrator::SemiImplicitEuler,
        Integrator::VelocityVerlet,
    ] {
        let at = |damping| Physics {
            dt: 0.01,
            damping,
            friction: 0.0,
            base_damping: 0.0,
            integrator,
            ..Physics::default()
        };
        let (mut sim, _) = alone(&ancestor, pose, at(100.0));
        let refused = sim.preflight().expect("refused at 2");
        assert_eq!(refused.numbers.damping, 2.0, "{integrator:?}");
        // Just below, it is accepted and runs.
        let (mut sim, _) = alone(&ancestor, pose, at(99.0));
        assert!(sim.preflight().is_none(), "{integrator:?}");
        if integrator != Integrator::ModifiedEuler {
            sim.try_step(3000)
                .unwrap_or_else(|e| panic!("{integrator:?}: {e}"));
        }
    }
}

#[test]
fn modified_euler_is_refused_where_its_growth_beats_its_damping() {
    // k_s = 1,000 with automatic substeps: 5 substeps hold h·ω_max = 0.89 within the kick's
    // limit, but h·ω²/2 = 20 against a damping of 1.5 (c/m + 2k_d/m): it was accepted and
    // stopped at step 15.
    let ancestor = creature("ancestor");
    let pose = original_ancestor_pose(&ancestor);
    let physics = Physics {
        stiffness: 1000.0,
        auto_substeps: true,
        ..Physics::default()
    };
    let (mut sim, _) = alone(&ancestor, pose, physics);
    let refused = sim.preflight().expect("refused");
    assert_eq!(refused.substeps, 5);
    // 2,000 = ω² of the segment; the damping it is sure of is c/m + (k_d/k_s)·ω² = 1.5.
    assert!(
        (refused.numbers.gain - 0.02 * 2000.0 / 2.0 / 1.5).abs() < 1e-9,
        "{:?}",
        refused.numbers
    );
    // The substeps it names hold it: ⌈0.1 · 2000 / 1.5⌉ = 134 (half the growth number's limit).
    let message = refused.to_string();
    assert!(message.contains("`substeps: 134`"), "{message}");
    let (mut sim, _) = alone(
        &ancestor,
        pose,
        Physics {
            substeps: 134,
            ..physics
        },
    );
    assert!(sim.preflight().is_none());
    sim.try_step(1000).expect("stable");
    // The paper's scene (k_d/k_s = 0.1 ≥ h/2) is accepted with a small growth number.
    let (mut sim, _) = alone(&ancestor, pose, Physics::default());
    assert!(sim.preflight().is_none());
}

#[test]
fn the_splittings_automatic_substeps_keep_a_stiffly_damped_spring_accurate() {
    use sticky_feet::sim::measure::solo_motion;
    // k_s = 1,000, k_d = 100 at dt = 0.1: 20 substeps (h·λ = 1 of spring damping) crawled 11 %
    // too slowly, with no word. Its spring damping counts at its own accuracy limit now.
    let ancestor = creature("ancestor");
    let at = |integrator, substeps, auto_substeps| Physics {
        stiffness: 1000.0,
        damping: 100.0,
        integrator,
        substeps,
        auto_substeps,
        ..Physics::default()
    };
    // Converged: RK4 at h·λ ≈ 0.05 (λ = 10.5 + 200).
    let reference = solo_motion(&ancestor, at(Integrator::RungeKutta4, 400, false), 2000).speed;
    let split = solo_motion(&ancestor, at(Integrator::SplitExactDamping, 1, true), 2000).speed;
    assert!(
        (split / reference - 1.0).abs() < 0.015,
        "{split} against {reference}"
    );
    // The old count is slow, and said to be.
    let twenty = solo_motion(
        &ancestor,
        at(Integrator::SplitExactDamping, 20, false),
        2000,
    )
    .speed;
    assert!(twenty / reference < 0.95, "{twenty} against {reference}");
    let pose = original_ancestor_pose(&ancestor);
    let (mut sim, _) = alone(
        &ancestor,
        pose,
        at(Integrator::SplitExactDamping, 20, false),
    );
    let note = sim.stiff_damping_note().expect("a note");
    assert!(note.contains("and 1 for spring damping"), "{note}");
}

#[test]
fn every_label_says_what_it_shows() {
    let pose = Pose::centred(
        &body(
            &[(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)],
            vec![segment(0, 1, 1.0)],
        ),
        DVec2::new(35.0, 26.25),
        0.0,
    );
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
        "Fix, any one of these in the scenario's physics: `substeps: 142`; `auto_substeps: true`; `dt: 0.00704, substeps: 10`",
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

// The record of the numerics met (`summary.json`'s `numerics`, census.csv's last columns), the
// warning near a limit, and the step-doubling estimate.

#[test]
fn the_record_holds_the_numbers_met_at_the_substeps_used() {
    // A triangle of masses m = 0.1, k_s = 100, k_d = 1: each point has two segments, so the
    // body's bound is ω_max² = 2·2k_s/m = 4,000, and its damping 2·2k_d/m = 40. At dt = 0.1,
    // dt·ω_max = 6.32 and dt·λ = 4: automatic substeps keep both within half of semi-implicit
    // Euler's limit of 2, so ⌈6.32⌉ = 7 substeps, and h = dt/7.
    let (m, k, kd) = (0.1, 100.0, 1.0);
    let physics = Physics {
        auto_substeps: true,
        damping: kd,
        ..quiet(Integrator::SemiImplicitEuler)
    };
    let (mut sim, _) = kicked(&triangle(m, k, kd), physics, &KICKS);
    sim.step(100);
    let record = sim.numerics();
    let dt = physics.dt;
    let substeps = (dt * (4.0 * k / m).sqrt()).ceil() as u32;
    assert_eq!(substeps, 7);
    assert_eq!((record.met.substeps_min, record.met.substeps_max), (7, 7));
    let h = dt / f64::from(substeps);
    let (h_omega, h_lambda) = (h * (4.0 * k / m).sqrt(), h * 4.0 * kd / m);
    assert!((record.met.h_omega - h_omega).abs() < 1e-12, "{record:?}");
    assert!((record.met.h_lambda - h_lambda).abs() < 1e-12, "{record:?}");
    // Every step checked, the shape tested every 8th (steps 8, 16, …, 96).
    assert_eq!((record.guard_steps, record.shape_checks), (100, 12));
    assert_eq!(record.since, 0);
}

/// The longest segment of every creature of `sim` in its body's longest rest length (L·(1 + |a|)
/// of its longest segment, a sensor's addition to a included, or a longer current rest length),
/// found afresh.
fn longest_stretch(sim: &mut Simulation) -> f64 {
    use sticky_feet::body::Springs;
    use sticky_feet::dynamics::oscillation::Oscillation;
    let torus = *sim.world().resource::<Torus>();
    let world = sim.world_mut();
    let mut q = world.query::<(&Points, &Springs, &Oscillation)>();
    let mut most: f64 = 0.0;
    for (points, springs, oscillation) in q.iter(world) {
        let rest = springs
            .0
            .iter()
            .zip(oscillation.swings.iter())
            .map(|(s, w)| {
                s.drive
                    .rest_length
                    .max(w.length * (1.0 + w.amplitude.abs()))
            })
            .fold(0.0, f64::max);
        for s in springs.0.iter() {
            let d = torus
                .minimum_image(points.0[s.a as usize].position - points.0[s.b as usize].position);
            if rest > 0.0 {
                most = most.max(d.length() / rest);
            }
        }
    }
    most
}

#[test]
fn the_record_of_a_world_is_what_its_shape_tests_saw() {
    // The lone-ancestor world, seed 3: its stretch recomputed by brute force after every 8th
    // step (when the guard's shape test runs) is the record's, and its numbers are the
    // ancestor's: mass 1, k_s = 5 on its one segment (h·ω_max = 0.1·√(2·5)) and sticky points
    // damped at c + k_f = 10.5 with its segment's 2k_d/m = 1 (h·λ = 1.15), until a mutation adds
    // segments.
    let mut loaded = scenario("lone_ancestor");
    loaded.scenario.seed = 3;
    let mut sim = Simulation::from_scenario(&loaded);
    let mut most: f64 = 0.0;
    for _ in 0..250 {
        sim.step(8);
        most = most.max(longest_stretch(&mut sim));
    }
    let record = sim.numerics();
    assert!(
        (record.met.stretch - most).abs() < 1e-12 * most,
        "{} vs {most}",
        record.met.stretch
    );
    // Its segment swings between L(1 − a) and L(1 + a) = 1.2 and lags its rest length: it
    // stays within its longest rest length but not much below it.
    assert!((0.8..1.25).contains(&most), "{most}");
    assert!(
        (record.met.stretch_of_limit - most / 6.0).abs() < 1e-12,
        "{record:?}"
    );
    assert!(
        (record.met.h_lambda - 1.15).abs() < 1e-12,
        "{}",
        record.met.h_lambda
    );
    assert!(record.met.h_omega >= 0.1 * 10f64.sqrt() - 1e-15);
    assert_eq!((record.guard_steps, record.shape_checks), (2000, 250));
}

#[test]
fn a_run_that_comes_near_a_limit_says_so_at_its_end() {
    // The lone-ancestor world at dt = 0.16: its points and segment damp at h·λ = 0.16 × 11.5 =
    // 1.84, 92 % of modified Euler's limit of 2 (the preflight accepts it): a warning. At
    // dt = 0.13, 0.13 × 11.5 = 1.495 (75 %): none.
    let dir = tempfile::tempdir().expect("temp dir");
    for (dt, warns) in [("0.16", true), ("0.13", false)] {
        let file = format!("near_{dt}.ron");
        std::fs::write(
            dir.path().join(&file),
            lone_ancestor_with(&format!("(dt: {dt})")),
        )
        .expect("write");
        let out = format!("out_{dt}");
        let o = stickyfeet(
            &["run", &file, "--steps", "400", "--out", &out, "--quiet"],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let text = stderr(&o);
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(&out).join("summary.json")).expect("read"),
        )
        .expect("json");
        let n = &summary["numerics"];
        let dt: f64 = dt.parse().expect("dt");
        let h_lambda = n["h_lambda_max"].as_f64().expect("h_lambda_max");
        assert!((h_lambda - dt * 11.5).abs() < 1e-12, "{n}");
        assert!((n["h_lambda_of_limit"].as_f64().expect("ratio") - dt * 11.5 / 2.0).abs() < 1e-12);
        assert_eq!(n["h_lambda_limit"], 2.0);
        assert_eq!(n["h_lambda_limit_is"], "stability");
        assert_eq!(n["steps_checked"], 400);
        assert_eq!(n["shape_checks"], 50);
        assert_eq!(n["warn_from"], 0.8);
        if warns {
            assert!(
                text.contains(&format!(
                    "warning: {file}: the run came within 80 % of a limit: h·λ reached 1.84 (92 % of the stability limit 2)"
                )),
                "{text}"
            );
            assert_eq!(
                text.lines().filter(|l| l.starts_with("warning:")).count(),
                1
            );
        } else {
            assert!(!text.contains("warning:"), "{text}");
        }
    }
}

#[test]
fn a_resumed_run_keeps_the_record_and_census_of_an_uninterrupted_one() {
    // Checkpoints at step 1,300, between census rows (every 500) and between shape tests
    // (every 8): the running maxima of the interval and of the run come from the checkpoint.
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("lone_ancestor.ron");
    let common = [
        "--census-every",
        "500",
        "--error-estimate-every",
        "250",
        "--quiet",
    ];
    let run = |args: &[&str]| {
        let mut all: Vec<&str> = args.to_vec();
        all.extend_from_slice(&common);
        // A resumed run has the checkpoint's seed.
        if !args.contains(&"--resume") {
            all.extend_from_slice(&["--seed", "3"]);
        }
        let o = stickyfeet(&all, dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(&["run", &s, "--steps", "3000", "--out", "straight"]);
    run(&[
        "run",
        &s,
        "--steps",
        "1300",
        "--checkpoint-every",
        "1300",
        "--out",
        "resumed",
    ]);
    let ckpt = dir.path().join("resumed/checkpoints/step_0000001300.json");
    let ckpt = ckpt.to_str().expect("utf-8");
    run(&["run", "--resume", ckpt, "--steps", "3000"]);
    // The same run on 3 threads, and without the estimates.
    run(&[
        "run",
        &s,
        "--steps",
        "3000",
        "--threads",
        "3",
        "--out",
        "threads",
    ]);
    let plain = stickyfeet(
        &[
            "run",
            &s,
            "--seed",
            "3",
            "--steps",
            "3000",
            "--census-every",
            "500",
            "--quiet",
            "--out",
            "plain",
        ],
        dir.path(),
    );
    assert!(plain.status.success(), "{}", stderr(&plain));
    let read = |run: &str, file: &str| {
        std::fs::read_to_string(dir.path().join(run).join(file)).expect("output file")
    };
    let summary = |run: &str| -> serde_json::Value {
        serde_json::from_str(&read(run, "summary.json")).expect("json")
    };
    let straight = summary("straight");
    for other in ["resumed", "threads"] {
        assert_eq!(straight["numerics"], summary(other)["numerics"], "{other}");
        assert!(
            read("straight", "census.csv") == read(other, "census.csv"),
            "{other}"
        );
    }
    // The estimates change nothing of the run.
    assert_eq!(straight["state_hash"], summary("plain")["state_hash"]);
    let n = &straight["numerics"];
    assert_eq!(n["step_error_estimates"], 12);
    assert_eq!(summary("plain")["numerics"]["step_error_estimates"], 0);
    assert!(summary("plain")["numerics"]["step_error_max"].is_null());
    // Every census row after the first has a stretch, and an estimate (every 250 steps: two
    // per row); the first row has neither.
    let census = read("straight", "census.csv");
    let header = census.lines().next().expect("header");
    assert!(
        header.ends_with(",top_count,max_stretch,step_error,step_error_ratio"),
        "{header}"
    );
    let rows: Vec<Vec<&str>> = census
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 7);
    assert_eq!(&rows[0][8..], ["0", "", ""]);
    let mut most: f64 = 0.0;
    for row in &rows[1..] {
        let stretch: f64 = row[8].parse().expect("stretch");
        let error: f64 = row[9].parse().expect("step error");
        assert!(stretch > 0.8 && error > 0.0, "{row:?}");
        most = most.max(stretch);
    }
    assert_eq!(most, n["stretch_max"].as_f64().expect("stretch_max"));
    // A checkpoint of format 2 (before the record) still resumes: its record starts there.
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ckpt).expect("read")).expect("json");
    assert_eq!(old["format"], 3);
    old["format"] = 2.into();
    old.as_object_mut().expect("object").remove("numerics");
    std::fs::write(dir.path().join("old.json"), old.to_string()).expect("write");
    run(&[
        "run", "--resume", "old.json", "--steps", "3000", "--out", "from_old",
    ]);
    let from_old = summary("from_old");
    assert_eq!(from_old["state_hash"], straight["state_hash"]);
    assert_eq!(from_old["numerics"]["since_step"], 1300);
    assert_eq!(from_old["numerics"]["steps_checked"], 1700);
}

#[test]
fn the_step_doubling_estimate_takes_the_runs_own_step_on_copies() {
    let mut loaded = scenario("lone_ancestor");
    loaded.scenario.seed = 3;
    let mut sim = Simulation::from_scenario(&loaded);
    sim.step(777);
    let before = sim.state_hash();
    let estimate = sim.estimate_step_error().expect("an estimate");
    assert_eq!(sim.state_hash(), before, "the estimate changed the world");
    assert_eq!(estimate.step, 777);
    // The ancestor (id 0, the only creature with a mouth so far).
    assert_eq!(estimate.creature, 0);
    assert_eq!(estimate.substeps, 1);
    sim.step(1);
    let (e, _) = sim
        .creatures()
        .into_iter()
        .find(|(_, c)| c.id == 0)
        .expect("the ancestor");
    let now: Vec<DVec2> = sim.points_of(e).iter().map(|p| p.position).collect();
    assert_eq!(
        now, estimate.once,
        "the estimate's step at h is the run's own, bit for bit"
    );
    assert_eq!(estimate.size, 1.0);
    assert!(
        estimate.difference > 0.0 && estimate.difference < 1e-3,
        "{estimate:?}"
    );
    assert_eq!(sim.numerics().estimates.count, 1);
}

#[test]
fn the_step_doubling_difference_shrinks_with_the_methods_local_order() {
    // One step of a method of order p has a local error C·h^(p+1); step doubling measures
    // (1 − 2^−p)·C·h^(p+1), so halving dt divides it by 2^(p+1): by 4 for semi-implicit Euler
    // (p = 1), by 8 for velocity Verlet (p = 2) and by 32 for RK4 (p = 4), on the smooth
    // problem (the kicked triangle, no friction switches).
    for (integrator, order) in [
        (Integrator::SemiImplicitEuler, 1),
        (Integrator::VelocityVerlet, 2),
        (Integrator::RungeKutta4, 4),
    ] {
        let difference = |dt: f64| {
            let physics = Physics {
                dt,
                damping: 0.5,
                ..quiet(integrator)
            };
            let (mut sim, _) = kicked(&triangle(1.0, 5.0, 0.5), physics, &KICKS);
            // From the state at t = 0.5, away from the rest shape.
            sim.step((0.5 / dt).round() as u64);
            sim.estimate_step_error().expect("an estimate").difference
        };
        let (coarse, fine) = (difference(0.1), difference(0.05));
        let ratio = coarse / fine;
        let want = 2f64.powi(order + 1);
        assert!(
            (ratio / want - 1.0).abs() < 0.2,
            "{integrator:?}: {coarse} / {fine} = {ratio}, want {want}"
        );
    }
}
