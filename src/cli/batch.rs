//! `stickyfeet batch`: many seeds of one scenario.

use std::path::PathBuf;

use sticky_feet::base::error::{Error, Result};
use sticky_feet::io::population::LoadedScenario;

use crate::cli::cores;
use crate::cli::run::Overrides;

#[allow(clippy::too_many_arguments)]
pub fn batch(
    path: &std::path::Path,
    (first, runs): (u64, u64),
    steps: Option<u64>,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<sticky_feet::experiments::batch::Shard>,
    checkpoint_every: Option<u64>,
    merge_only: bool,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::batch::{Shard, merge, run_batch};
    let mut loaded = LoadedScenario::load(path)?;
    let overrides = Overrides {
        steps,
        seed: None,
        record_every: None,
        census_every: None,
        checkpoint_every,
        all_bodies: false,
        error_estimate_every: None,
    };
    overrides.apply(&mut loaded.scenario);
    let out = out
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-batch", loaded.scenario.name)));
    if runs == 0 {
        return Err(Error::Usage("--runs must be at least 1".into()));
    }
    let Some(last) = first.checked_add(runs - 1) else {
        return Err(Error::Usage(format!(
            "--first-seed {first} with --runs {runs}: the last seed would pass 2^64 - 1 ({}); choose a smaller --first-seed",
            u64::MAX
        )));
    };
    if !merge_only {
        let seeds: Vec<u64> = (first..=last).collect();
        let shard = shard.unwrap_or(Shard::WHOLE);
        let jobs = cores(jobs);
        let mine = seeds
            .iter()
            .enumerate()
            .filter(|(k, _)| k % shard.count == shard.index)
            .count();
        let bar = sticky_feet::io::progress::bar(mine as u64, quiet);
        let started = std::time::Instant::now();
        let (ran, skipped) = run_batch(&loaded, &seeds, shard, &out, jobs, &|_| bar.inc(1))?;
        bar.finish_and_clear();
        if !quiet {
            println!(
                "{ran} runs in {:.1} s ({skipped} already finished, skipped) with {jobs} workers",
                started.elapsed().as_secs_f64()
            );
        }
    }
    let rows = merge(&out, &loaded)?;
    if !quiet {
        println!(
            "{rows} finished runs in {}",
            out.join("batch.csv").display()
        );
    }
    Ok(())
}
