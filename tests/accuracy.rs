//! The work-precision report (`stickyfeet accuracy`): what it measures and how it judges.

use sticky_feet::experiments::accuracy::{AccuracyOptions, ENERGY_LIMIT, Report, Row, study};

fn report(problems: &[&str]) -> Report {
    let options = AccuracyOptions {
        problems: problems.iter().map(|p| p.to_string()).collect(),
        min_seconds: 0.0,
        ..AccuracyOptions::default()
    };
    study(&options, |_| {}).expect("the study runs")
}

/// The order fitted for `integrator` in `r`.
fn fitted_order(r: &Report, integrator: &str) -> f64 {
    r.orders
        .iter()
        .find(|o| o.integrator == integrator)
        .and_then(|o| o.fitted)
        .unwrap_or_else(|| panic!("no order for {integrator}"))
}

fn row<'a>(r: &'a Report, problem: &str, integrator: &str, dt: f64) -> &'a Row {
    r.rows
        .iter()
        .find(|x| x.problem == problem && x.integrator == integrator && (x.dt - dt).abs() < 1e-12)
        .unwrap_or_else(|| panic!("no run {problem} {integrator} {dt}"))
}

#[test]
fn cost_is_counted_in_force_evaluations_and_the_advantage_does_not_move_with_timing() {
    let (a, b) = (report(&["ancestor"]), report(&["ancestor"]));
    // One evaluation a step for the Euler methods, at least four for RK4 (more where it steps
    // onto the feet's switch times).
    assert_eq!(
        row(&a, "ancestor", "ModifiedEuler", 0.1).evaluations_per_time,
        10.0
    );
    assert_eq!(
        row(&a, "ancestor", "SemiImplicitEuler", 0.1).evaluations_per_time,
        10.0
    );
    assert!(row(&a, "ancestor", "RungeKutta4", 0.1).evaluations_per_time >= 40.0);
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!(x.evaluations_per_time, y.evaluations_per_time);
        // Fitted to the original's line in evaluations: the same figure whatever the timings.
        assert_eq!(
            x.error_advantage, y.error_advantage,
            "{} {}",
            x.integrator, x.dt
        );
        assert_eq!(x.speedup, y.speedup);
        if let Some((lo, hi)) = x.error_advantage_wall {
            assert!(lo <= hi && lo > 0.0, "{lo} {hi}");
        }
        assert!(x.micros_per_time <= x.micros_slowest);
    }
    // RK4 at the original's dt is far more accurate at equal cost.
    let rk4 = row(&a, "ancestor", "RungeKutta4", 0.1);
    assert!(rk4.error_advantage.is_some_and(|x| x > 30.0), "{rk4:?}");
    let (lo, hi) = rk4.error_advantage_wall.expect("a wall-time range");
    assert!(lo > 10.0 && hi < 1000.0, "{lo}–{hi}");
}

#[test]
fn the_crawl_speed_error_is_reported_beside_the_position_error() {
    let r = report(&["ancestor", "undamped"]);
    let speed = |i: &str| {
        row(&r, "ancestor", i, 0.1)
            .speed_error
            .expect("a speed error")
    };
    // Measured at dt 0.1 over the 25.6 time units: the original +1.25 %, RK4 +0.001 %, the
    // split method −2.07 %, velocity Verlet −0.13 %.
    assert!(
        (0.010..0.015).contains(&speed("ModifiedEuler")),
        "{}",
        speed("ModifiedEuler")
    );
    assert!(
        speed("RungeKutta4").abs() < 1e-4,
        "{}",
        speed("RungeKutta4")
    );
    assert!((-0.025..-0.015).contains(&speed("SplitExactDamping")));
    assert!(speed("VelocityVerlet").abs() < 0.005);
    // A body that does not crawl has none.
    assert!(
        r.rows
            .iter()
            .filter(|x| x.problem == "undamped")
            .all(|x| x.speed_error.is_none())
    );
}

#[test]
fn a_run_whose_energy_blows_up_is_unstable_where_energy_is_conserved() {
    let r = report(&["undamped"]);
    // Modified Euler gains energy at any dt without damping: at dt 0.025 its energy grew about
    // a hundredfold while its points were still within a segment length of the reference.
    let me = row(&r, "undamped", "ModifiedEuler", 0.025);
    assert!(me.energy_drift.is_some_and(|d| d > ENERGY_LIMIT), "{me:?}");
    assert!(!me.stable);
    // The symplectic methods keep it bounded there.
    for i in ["SemiImplicitEuler", "VelocityVerlet"] {
        let x = row(&r, "undamped", i, 0.025);
        assert!(x.stable && x.energy_drift.is_some_and(|d| d < 0.1), "{x:?}");
    }
}

#[test]
fn off_its_rest_shape_the_undamped_body_shows_each_methods_order() {
    let r = report(&["undamped"]);
    let order = |i: &str| fitted_order(&r, i);
    // From its rest shape, semi-implicit Euler's error matched velocity Verlet's to four digits
    // (a fitted 1.90); now each has its own order.
    assert!(
        (order("SemiImplicitEuler") - 1.0).abs() < 0.25,
        "{}",
        order("SemiImplicitEuler")
    );
    assert!(
        (order("VelocityVerlet") - 2.0).abs() < 0.25,
        "{}",
        order("VelocityVerlet")
    );
    let (sie, vv) = (
        row(&r, "undamped", "SemiImplicitEuler", 0.025),
        row(&r, "undamped", "VelocityVerlet", 0.025),
    );
    let (a, b) = (
        sie.position_error.expect("error"),
        vv.position_error.expect("error"),
    );
    assert!(a > 3.0 * b, "{a} vs {b}");
}

#[cfg(feature = "pictures")]
#[test]
fn unstable_runs_are_drawn_at_their_steps_cost() {
    use sticky_feet::experiments::accuracy::plot;
    let r = report(&["ancestor"]);
    let p = plot(&r, "ancestor");
    let marks: Vec<(f64, f64)> = p
        .notes
        .iter()
        .filter(|n| n.2.starts_with('×'))
        .map(|n| (n.0, n.1))
        .collect();
    let unstable = r.rows.iter().filter(|x| !x.stable).count();
    assert!(unstable >= 5);
    assert_eq!(marks.len(), unstable);
    // The original's marks come first, one row, in the sweep's order; the x of each is its
    // method's µs per step ÷ its dt, so between two of them it moves by log₁₀ of their dts'
    // ratio.
    let dts: Vec<f64> = r
        .rows
        .iter()
        .filter(|x| x.integrator == "ModifiedEuler" && !x.stable)
        .map(|x| x.dt)
        .collect();
    assert!(dts.len() >= 2, "{dts:?}");
    for (k, w) in marks[..dts.len()].windows(2).enumerate() {
        let moved = w[1].0 - w[0].0;
        assert!(
            (moved - (dts[k] / dts[k + 1]).log10()).abs() < 1e-9,
            "{w:?}"
        );
        assert_eq!(w[0].1, w[1].1, "one row per method");
    }
    // Every mark lies inside the frame: no stable run's error is above the strip.
    let top = r
        .rows
        .iter()
        .filter_map(|x| x.stable.then_some(x.position_error?.log10()))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(marks.iter().all(|m| m.1 > top && m.0.is_finite()));
}

#[test]
fn driven_hinges_keep_each_methods_order() {
    // Hinges enter every force evaluation at its own time: a method that took a hinge's rest
    // angle at the wrong time would fall to first order.
    let r = report(&["hinged"]);
    let order = |i: &str| fitted_order(&r, i);
    for (integrator, nominal) in [
        ("SemiImplicitEuler", 1.0),
        ("VelocityVerlet", 2.0),
        ("SplitExactDamping", 2.0),
        ("RungeKutta4", 4.0),
    ] {
        let got = order(integrator);
        assert!((got - nominal).abs() < 0.3, "{integrator}: order {got}");
    }
}
