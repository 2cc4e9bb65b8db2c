//! Whole runs and studies, as the command line makes them: `run` and `resume` call the
//! library's `sim::run::execute` (what `stickyfeet run` calls), `contest` the same under a
//! contest's rules, `batch` and `replicate` the library's batch and replication. Each writes the
//! same folder as its command (without the pictures: as with `--no-pictures`) and returns what
//! it reports, as JSON text (`summary.json`'s, `report.json`'s) that the Python half decodes.
//! The interpreter is released while they run; a callback is called with it held.

use std::path::PathBuf;
use std::sync::Mutex;

use pyo3::prelude::*;
use sticky_feet::base::error::Error;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::io::scenario::{Rule, Scenario};
use sticky_feet::sim::run::{RunOptions, Start, Summary, execute};

use crate::errors::{to_py, usage};

/// What a run may change in its scenario, as the command line's flags do.
#[derive(Debug, Clone, Copy, Default)]
struct Overrides {
    steps: Option<u64>,
    seed: Option<u64>,
    census_every: Option<u64>,
    record_every: Option<u64>,
    checkpoint_every: Option<u64>,
}

impl Overrides {
    fn apply(&self, s: &mut Scenario) {
        if let Some(steps) = self.steps {
            s.steps = steps;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        let o = &mut s.output;
        o.census_every = self.census_every.or(o.census_every);
        o.record_every = self.record_every.or(o.record_every);
        o.checkpoint_every = self.checkpoint_every.or(o.checkpoint_every);
    }
}

/// The folder a fresh run of `s` writes when none is given: the scenario's `output.dir`, or
/// `runs/<name>` (as the command line).
fn default_out(s: &Scenario) -> PathBuf {
    s.output
        .dir
        .as_ref()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("runs").join(&s.name))
}

fn options(out: PathBuf, overwrite: bool, threads: usize) -> RunOptions {
    RunOptions {
        out,
        overwrite,
        quiet: true,
        threads,
        pictures: None,
    }
}

/// Runs `start` with the interpreter released; the summary as JSON text.
fn execute_json(py: Python<'_>, start: Start, options: RunOptions) -> PyResult<String> {
    let summary: Summary = py.detach(move || execute(start, &options)).map_err(to_py)?;
    json(&summary)
}

fn json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| usage(format!("cannot encode the result: {e}")))
}

/// Runs scenario `scenario` to its end into folder `out` (default: the scenario's
/// `output.dir`, or `runs/<name>`), as `stickyfeet run --no-pictures --quiet` with the same
/// flags; returns `summary.json`'s text. `overwrite` is `--force`.
#[pyfunction]
#[pyo3(signature = (scenario, out=None, steps=None, seed=None, overwrite=false, census_every=None, record_every=None, checkpoint_every=None, threads=0))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: PathBuf,
    out: Option<PathBuf>,
    steps: Option<u64>,
    seed: Option<u64>,
    overwrite: bool,
    census_every: Option<u64>,
    record_every: Option<u64>,
    checkpoint_every: Option<u64>,
    threads: usize,
) -> PyResult<String> {
    let mut loaded = LoadedScenario::load(&scenario).map_err(to_py)?;
    Overrides {
        steps,
        seed,
        census_every,
        record_every,
        checkpoint_every,
    }
    .apply(&mut loaded.scenario);
    let out = out.unwrap_or_else(|| default_out(&loaded.scenario));
    execute_json(py, Start::Fresh(loaded), options(out, overwrite, threads))
}

/// Resumes the run of checkpoint `checkpoint` (to `steps` in all, or its scenario's), into its
/// own run folder by default, as `stickyfeet run --resume`; returns `summary.json`'s text.
#[pyfunction]
#[pyo3(signature = (checkpoint, out=None, steps=None, overwrite=false, threads=0))]
pub fn resume(
    py: Python<'_>,
    checkpoint: PathBuf,
    out: Option<PathBuf>,
    steps: Option<u64>,
    overwrite: bool,
    threads: usize,
) -> PyResult<String> {
    let mut saved = Checkpoint::load(&checkpoint).map_err(to_py)?;
    Overrides {
        steps,
        ..Default::default()
    }
    .apply(&mut saved.scenario);
    let out = out
        .or_else(|| checkpoint.parent()?.parent().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("."));
    let start = Start::Resume {
        checkpoint: Box::new(saved),
        path: checkpoint,
    };
    execute_json(py, start, options(out, overwrite, threads))
}

/// Runs a contest or tournament scenario (`evolution: (rule: Contest)` or `Tournament`) as
/// `stickyfeet contest --no-pictures`; returns `summary.json`'s text (its `contest` says who
/// won).
#[pyfunction]
#[pyo3(signature = (scenario, out=None, steps=None, seed=None, overwrite=false, threads=0))]
pub fn contest(
    py: Python<'_>,
    scenario: PathBuf,
    out: Option<PathBuf>,
    steps: Option<u64>,
    seed: Option<u64>,
    overwrite: bool,
    threads: usize,
) -> PyResult<String> {
    let mut loaded = LoadedScenario::load(&scenario).map_err(to_py)?;
    if !matches!(
        loaded.scenario.evolution.map(|e| e.rule),
        Some(Rule::Contest | Rule::Tournament)
    ) {
        return Err(to_py(Error::input(
            &scenario,
            None,
            "not a contest: give the scenario `evolution: (rule: Contest)` or `(rule: Tournament)`",
        )));
    }
    Overrides {
        steps,
        seed,
        ..Default::default()
    }
    .apply(&mut loaded.scenario);
    let out = out.unwrap_or_else(|| default_out(&loaded.scenario));
    execute_json(py, Start::Fresh(loaded), options(out, overwrite, threads))
}

/// Calls a Python callback from the library's worker threads, taking the interpreter for each
/// call; the first exception it raises is kept and raised when the work is done.
struct Callback {
    function: Option<Py<PyAny>>,
    error: Mutex<Option<PyErr>>,
}

impl Callback {
    fn new(function: Option<Bound<'_, PyAny>>) -> Callback {
        Callback {
            function: function.map(Bound::unbind),
            error: Mutex::new(None),
        }
    }

    fn call<A: for<'py> pyo3::call::PyCallArgs<'py>>(&self, args: A) {
        let Some(f) = &self.function else {
            return;
        };
        Python::attach(|py| {
            if let Err(e) = f.call1(py, args)
                && let Ok(mut slot) = self.error.lock()
                && slot.is_none()
            {
                *slot = Some(e);
            }
        });
    }

    /// The work's result, unless the callback raised.
    fn finish<T>(self, result: PyResult<T>) -> PyResult<T> {
        let value = result?;
        match self.error.into_inner().ok().flatten() {
            Some(e) => Err(e),
            None => Ok(value),
        }
    }
}

/// Runs scenario `scenario` once per seed `first_seed .. first_seed + runs - 1`, each into
/// `out/seed_NNNN`, on `jobs` workers (0: one per core), and writes `out/batch.csv`, as
/// `stickyfeet batch`; a finished seed is skipped, so calling it again resumes. `callback(seed)`
/// is called as each run finishes. Returns the number of rows of `batch.csv`.
#[pyfunction]
#[pyo3(signature = (scenario, out, runs, first_seed=1, steps=None, jobs=0, callback=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch(
    py: Python<'_>,
    scenario: PathBuf,
    out: PathBuf,
    runs: u64,
    first_seed: u64,
    steps: Option<u64>,
    jobs: usize,
    callback: Option<Bound<'_, PyAny>>,
) -> PyResult<usize> {
    use sticky_feet::experiments::batch::{Shard, merge, run_batch};
    let mut loaded = LoadedScenario::load(&scenario).map_err(to_py)?;
    Overrides {
        steps,
        ..Default::default()
    }
    .apply(&mut loaded.scenario);
    if runs == 0 {
        return Err(usage("runs must be at least 1"));
    }
    let Some(last) = first_seed.checked_add(runs - 1) else {
        return Err(usage(format!(
            "first_seed {first_seed} with runs {runs}: the last seed would pass 2^64 - 1; choose a smaller first_seed"
        )));
    };
    let seeds: Vec<u64> = (first_seed..=last).collect();
    let jobs = cores(jobs);
    let callback = Callback::new(callback);
    let result = py.detach(|| {
        run_batch(&loaded, &seeds, Shard::WHOLE, &out, jobs, &|seed| {
            callback.call((seed,))
        })?;
        merge(&out, &loaded)
    });
    callback.finish(result.map_err(to_py))
}

/// Runs the paper's whole replication study of replication file `file` (`scenarios/
/// replication.ron`) into `out` (default `runs/<name>`), as `stickyfeet replicate`: its
/// lone-ancestor runs, the between-generation contests and the tournament. `runs`, `steps`,
/// `contest_steps` and `tournament_steps` replace the file's. `callback(stage, done, total)` is
/// called as each piece of work finishes. Returns `report/report.json`'s text.
#[pyfunction]
#[pyo3(signature = (file, out=None, runs=None, steps=None, contest_steps=None, tournament_steps=None, jobs=0, callback=None))]
#[allow(clippy::too_many_arguments)]
pub fn replicate(
    py: Python<'_>,
    file: PathBuf,
    out: Option<PathBuf>,
    runs: Option<u64>,
    steps: Option<u64>,
    contest_steps: Option<u64>,
    tournament_steps: Option<u64>,
    jobs: usize,
    callback: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    use sticky_feet::experiments::phase::replicate;
    use sticky_feet::experiments::replication::{Overrides, Replication};
    let mut config = Replication::load(&file).map_err(to_py)?;
    Overrides {
        runs,
        steps,
        contest_steps,
        tournament_steps,
    }
    .apply_to(&mut config);
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&config.name));
    let progress = Stages {
        callback: Callback::new(callback),
        at: Mutex::new((String::new(), 0, 0)),
    };
    let result = py.detach(|| replicate(&config, &file, &out, cores(jobs), &progress));
    let report = progress.callback.finish(result.map_err(to_py))?;
    json(&report)
}

/// A replication's progress, told to a Python callback.
struct Stages {
    callback: Callback,
    /// The stage, pieces done, pieces in all.
    at: Mutex<(String, u64, u64)>,
}

impl sticky_feet::experiments::replication::Progress for Stages {
    fn stage(&self, name: &str, total: u64) {
        if let Ok(mut at) = self.at.lock() {
            *at = (name.to_string(), 0, total);
        }
    }

    fn tick(&self) {
        let now = self.at.lock().ok().map(|mut at| {
            at.1 += 1;
            at.clone()
        });
        if let Some((stage, done, total)) = now {
            self.callback.call((stage, done, total));
        }
    }
}

/// Workers for `jobs` (0: one per core), as the command line counts them.
fn cores(jobs: usize) -> usize {
    if jobs > 0 {
        jobs
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}
