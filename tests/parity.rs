//! Parity with the original program: the lone ancestor's positions, speed, heading and gait
//! (`reference/original-measured.md`), under the original's constants and integrator.

mod common;

use common::*;
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;

/// (step, heart, mouth) measured by running the original program.
const ORIGINAL: [(u64, [f64; 2], [f64; 2]); 5] = [
    (
        0,
        [35.4776682445628, 26.39776010333067],
        [34.5223317554372, 26.10223989666933],
    ),
    (
        10,
        [35.49818663240743, 26.404107184474558],
        [34.44053053338391, 26.076935813425884],
    ),
    (
        100,
        [34.835096798555384, 26.19898946211651],
        [33.945038165678696, 25.92366206268975],
    ),
    (
        1000,
        [29.017649858962514, 24.39944224351939],
        [28.204068761412014, 24.147772118049737],
    ),
    (
        10000,
        [41.194530175774965, 6.512655259989771],
        [40.092940312507324, 6.171893583078549],
    ),
];

/// Half a single-precision unit in the last place at the world's scale (≈ 35): the original
/// program computed in binary32.
const SINGLE_PRECISION: f64 = 2e-6;

#[test]
fn ancestor_positions_match_the_original_program() {
    let desc = creature("ancestor");
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), Physics::default());
    let mut done = 0;
    let mut worst: f64 = 0.0;
    for (step, heart, mouth) in ORIGINAL {
        sim.step(step - done);
        done = step;
        let p = sim.points_of(e);
        for (got, want) in [(p[0].position, heart), (p[1].position, mouth)] {
            let err = (got - DVec2::from(want)).abs().max_element();
            worst = worst.max(err);
            assert!(
                err < SINGLE_PRECISION,
                "step {step}: {got} vs the original's {want:?} (error {err:e})"
            );
        }
    }
    println!("worst position error against the original: {worst:e}");
}

#[test]
fn step_one_equals_step_zero_because_the_oscillation_starts_at_sin_0() {
    let desc = creature("ancestor");
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), Physics::default());
    let before = sim.points_of(e);
    sim.step(1);
    let after = sim.points_of(e);
    for (b, a) in before.iter().zip(&after) {
        assert_eq!(b.position, a.position);
        // The rotated segment's length is 1 only to rounding, so a force of ~1e-16 remains.
        assert!(a.velocity.length() < 1e-15, "{}", a.velocity);
    }
}

#[test]
fn ancestor_crawls_mouth_first_at_the_original_speed() {
    let desc = creature("ancestor");
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), Physics::default());
    let p = sim.points_of(e);
    let heading = (p[1].position - p[0].position).normalize(); // heart → mouth
    sim.step(1000);
    let at_1000 = travel(&sim, e).displacement;
    sim.step(9000);
    let moved = travel(&sim, e).displacement - at_1000;
    let speed = moved.length() / 9.0;
    // The original: 6.742 per 1,000 steps over steps 1,000–10,000 (within 1% is parity);
    // measured here: 6.74191.
    assert!((speed - 6.742).abs() < 0.01 * 6.742, "speed {speed}");
    assert!(
        (speed - 6.74191).abs() < 0.00005,
        "speed {speed} moved from the measured 6.74191"
    );
    let along = moved.dot(heading);
    let sideways = moved.perp_dot(heading);
    assert!(along > 0.0, "crawls backwards: {moved}");
    assert!(
        sideways.abs() < 1e-6 * along,
        "drifts sideways by {sideways}"
    );
}

#[test]
fn gait_period_matches_the_segment_frequency() {
    let desc = creature("ancestor");
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), Physics::default());
    sim.step(500);
    // The heart (the trailing foot) moves only while the segment shortens: its forward motion
    // repeats once per stride. (The centre of mass moves in both halves of the stride.)
    let torus = Torus::default();
    let heading = DVec2::new(-(0.3f64).cos(), -(0.3f64).sin());
    let mut forward = Vec::new();
    let mut last = sim.points_of(e)[0].position;
    for _ in 0..6000 {
        sim.step(1);
        let now = sim.points_of(e)[0].position;
        forward.push(torus.minimum_image(now - last).dot(heading));
        last = now;
    }
    let mean = forward.iter().sum::<f64>() / forward.len() as f64;
    let power = |period: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (n, v) in forward.iter().enumerate() {
            let phase = std::f64::consts::TAU * n as f64 / period;
            re += (v - mean) * phase.cos();
            im += (v - mean) * phase.sin();
        }
        re * re + im * im
    };
    let (best, _) = (0..6000)
        .map(|k| 40.0 + k as f64 * 0.01)
        .map(|t| (t, power(t)))
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let expected = std::f64::consts::TAU / (1.0 * 0.1); // 2π/(f·dt) = 62.83 steps
    assert!(
        (best - expected).abs() < 0.05,
        "gait period {best} vs {expected}"
    );
}
