//! `stickyfeet batch`: one scenario over many seeds, one world per worker, each run in its own
//! folder `DIR/seed_NNNN/`. A run whose `summary.json` exists is finished and skipped, so an
//! interrupted batch resumes where it stopped; `--shard I/N` runs every N-th seed starting at
//! the I-th, so that machines can share a batch; `DIR/batch.csv` collects every finished run
//! (written after each batch, and by `--merge` alone).
//!
//! A seed folder counts as this batch's only if the run it holds is this scenario at that seed
//! ([`crate::sim::run::run_identity`]) and, when finished, ran this batch's steps; a folder holding
//! any other run is an error, never skipped, merged or replaced.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::base::error::{Error, Result};
use crate::io::output::write_atomic;
use crate::io::population::LoadedScenario;
use crate::sim::run::{RunOptions, Start, execute};

/// One shard of a batch: seeds whose position `k` in the list has `k % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (1-based I).
    pub fn parse(text: &str) -> std::result::Result<Shard, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}`: a shard is I/N, for example 2/4"))?;
        let (i, n): (usize, usize) = (
            i.trim()
                .parse()
                .map_err(|_| format!("`{i}` is not a whole number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("`{n}` is not a whole number"))?,
        );
        if n == 0 || i == 0 || i > n {
            return Err(format!("shard {i}/{n}: I must be from 1 to N"));
        }
        Ok(Shard {
            index: i - 1,
            count: n,
        })
    }
}

pub use crate::io::recording::finished_runs;

/// The folder of one run of a batch.
pub fn run_dir(out: &Path, seed: u64) -> PathBuf {
    out.join(format!("seed_{seed:04}"))
}

/// What a seed folder holds for a batch of `loaded` (`--steps` applied).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeedRun {
    /// No run, or an interrupted run of this batch: to be run.
    Todo,
    /// This batch's run, finished.
    Finished,
}

/// Checks the run in `dir` against this batch's run at `seed`.
pub fn seed_run(loaded: &LoadedScenario, seed: u64, dir: &Path) -> Result<SeedRun> {
    let mut one = loaded.scenario.clone();
    one.seed = seed;
    let held = crate::sim::run::HeldRun::read(dir)?;
    let other = |what: String, other_steps: bool| {
        Err(Error::Usage(format!(
            "{}: holds {what}, not this batch's run (scenario `{}`, seed {seed}, {} steps): use another --out for this batch{}",
            dir.display(),
            one.name,
            one.steps,
            if other_steps {
                ", or give the --steps it was run with"
            } else {
                ""
            }
        )))
    };
    let another = || format!("a run of another scenario or seed ({})", held.label());
    // An interrupted run is this batch's to redo only if it is this batch's.
    if held.is_run_of(&one) == Some(false) {
        return other(another(), false);
    }
    if !held.finished {
        return Ok(SeedRun::Todo);
    }
    if held.is_run_of(&one) != Some(true) {
        return other(another(), false);
    }
    if held.steps != Some(one.steps) {
        return other(
            format!(
                "a run of {} steps",
                held.steps.map_or("?".into(), |s| s.to_string())
            ),
            true,
        );
    }
    Ok(SeedRun::Finished)
}

/// Runs the shard's unfinished seeds with `jobs` workers; returns (ran, skipped). Every seed
/// folder is checked first ([`seed_run`]): one holding another run stops the batch before
/// anything runs.
pub fn run_batch(
    loaded: &LoadedScenario,
    seeds: &[u64],
    shard: Shard,
    out: &Path,
    jobs: usize,
    on_done: &(dyn Fn(u64) + Sync),
) -> Result<(usize, usize)> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create the batch folder", e))?;
    let mine: Vec<u64> = seeds
        .iter()
        .enumerate()
        .filter(|(k, _)| k % shard.count == shard.index)
        .map(|(_, &s)| s)
        .collect();
    let mut todo = Vec::new();
    let mut done = Vec::new();
    for &seed in &mine {
        match seed_run(loaded, seed, &run_dir(out, seed))? {
            SeedRun::Todo => todo.push(seed),
            SeedRun::Finished => done.push(seed),
        }
    }
    let queue = Mutex::new(todo.clone());
    let failure: Mutex<Option<Error>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(todo.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let next = queue.lock().ok().and_then(|mut q| {
                        if q.is_empty() {
                            None
                        } else {
                            Some(q.remove(0))
                        }
                    });
                    let Some(seed) = next else { break };
                    let mut one = loaded.clone();
                    one.scenario.seed = seed;
                    let options = RunOptions {
                        out: run_dir(out, seed),
                        // A folder without a summary holds an interrupted run of this batch
                        // (checked above): start it afresh.
                        overwrite: true,
                        quiet: true,
                        // One world per worker, one thread per world.
                        threads: 1,
                        pictures: None,
                    };
                    if let Err(e) = execute(Start::Fresh(one), &options) {
                        if let Ok(mut f) = failure.lock() {
                            f.get_or_insert(e);
                        }
                        break;
                    }
                    on_done(seed);
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    Ok((todo.len(), done.len()))
}

const BATCH_HEADER: &str = "seed,steps,population,captures,births,placement_failures,types_ever,live_types,top_type,top_name,top_count,top_points,top_segments,state_hash,wall_seconds";

/// Writes `out/batch.csv`: one row per finished run in `out`, by seed, each checked to be a run
/// of this batch ([`seed_run`]). Returns the row count.
pub fn merge(out: &Path, loaded: &LoadedScenario) -> Result<usize> {
    // Shards that end at once write it in turn.
    let lock = crate::io::lock::FolderLock::wait(out)?;
    let mut rows: Vec<(u64, String)> = Vec::new();
    let entries = std::fs::read_dir(out).map_err(|e| Error::io(out, "read the batch folder", e))?;
    for entry in entries {
        let path = entry
            .map_err(|e| Error::io(out, "read the batch folder", e))?
            .path();
        let Some(seed) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("seed_"))
            .and_then(|n| n.parse::<u64>().ok())
        else {
            continue;
        };
        if seed_run(loaded, seed, &path)? != SeedRun::Finished {
            continue; // unfinished
        }
        let summary = path.join("summary.json");
        let text = crate::base::input::read_text(&summary, "read")?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::input(&summary, Some((e.line(), e.column())), e.to_string()))?;
        let top = &v["most_numerous"];
        let field = |x: &serde_json::Value| match x {
            serde_json::Value::Null => String::new(),
            serde_json::Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        rows.push((
            seed,
            [
                seed.to_string(),
                field(&v["steps"]),
                field(&v["population"]),
                field(&v["captures"]),
                field(&v["births"]),
                field(&v["placement_failures"]),
                field(&v["types_ever"]),
                field(&v["live_types"]),
                field(&top["type"]),
                field(&top["name"]),
                field(&top["count"]),
                field(&top["points"]),
                field(&top["segments"]),
                field(&v["state_hash"]),
                field(&v["wall_seconds"]),
            ]
            .join(","),
        ));
    }
    rows.sort_by_key(|r| r.0);
    let mut text = String::from(BATCH_HEADER);
    text.push('\n');
    for (_, r) in &rows {
        text.push_str(r);
        text.push('\n');
    }
    write_atomic(&out.join("batch.csv"), text.as_bytes())?;
    lock.release()?;
    Ok(rows.len())
}
