//! `stickyfeet accuracy`: the work-precision study of the integrators.

use sticky_feet::base::error::{Error, Result};

pub fn accuracy(
    out: &std::path::Path,
    horizon: f64,
    dts: Vec<f64>,
    problems: Vec<String>,
    min_seconds: f64,
) -> Result<()> {
    use sticky_feet::experiments::accuracy::{AccuracyOptions, SAMPLE_EVERY, study, write_report};
    let mut options = AccuracyOptions {
        horizon,
        problems,
        min_seconds,
        ..AccuracyOptions::default()
    };
    if !dts.is_empty() {
        options.dts = dts;
    }
    let whole = |x: f64| (x - x.round()).abs() < 1e-9 * x.abs().max(1.0);
    if !(horizon.is_finite() && horizon > 0.0 && whole(horizon / SAMPLE_EVERY)) {
        return Err(Error::Usage(format!(
            "--horizon {horizon}: give a positive multiple of {SAMPLE_EVERY}"
        )));
    }
    if let Some(bad) = options.dts.iter().find(|&&dt| {
        !(dt.is_finite()
            && dt > 0.0
            && whole(horizon / dt)
            && whole(SAMPLE_EVERY / dt.min(SAMPLE_EVERY)))
    }) {
        return Err(Error::Usage(format!(
            "--dts: {bad} does not divide the horizon {horizon} and {SAMPLE_EVERY} into whole steps; use 1.6 / 2^k"
        )));
    }
    if !(min_seconds.is_finite() && min_seconds >= 0.0) {
        return Err(Error::Usage(format!(
            "--min-seconds {min_seconds}: give a number ≥ 0"
        )));
    }
    let report = study(&options, |what| eprintln!("accuracy: {what}"))?;
    let written = write_report(&report, out)?;
    for o in &report.orders {
        if let Some(f) = o.fitted {
            println!(
                "{:<9} {:<18} order {f:.2} (nominal {})",
                o.problem, o.integrator, o.nominal
            );
        }
    }
    println!(
        "recommended: {} at dt = {} ({})",
        report.choice.integrator, report.choice.dt, report.choice.reason
    );
    for w in written {
        println!("wrote {}", w.display());
    }
    Ok(())
}
