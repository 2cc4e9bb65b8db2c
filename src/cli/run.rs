//! `stickyfeet run`: one scenario, from the start or resumed from a checkpoint.

use std::path::PathBuf;

use sticky_feet::base::error::{Error, Result};
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::run::{RunOptions, Start, execute};

pub struct Overrides {
    pub steps: Option<u64>,
    pub seed: Option<u64>,
    pub record_every: Option<u64>,
    pub census_every: Option<u64>,
    pub checkpoint_every: Option<u64>,
    /// Keep every type's body in bodies.jsonl.gz (`bodies_from_peak: Some(0)`).
    pub all_bodies: bool,
    pub error_estimate_every: Option<u64>,
}

impl Overrides {
    pub fn apply(&self, s: &mut sticky_feet::io::scenario::Scenario) {
        if let Some(steps) = self.steps {
            s.steps = steps;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        let o = &mut s.output;
        o.record_every = self.record_every.or(o.record_every);
        o.census_every = self.census_every.or(o.census_every);
        o.checkpoint_every = self.checkpoint_every.or(o.checkpoint_every);
        o.error_estimate_every = self.error_estimate_every.or(o.error_estimate_every);
        if self.all_bodies {
            o.bodies_from_peak = Some(0);
        }
    }
}

pub fn run(
    scenario: Option<PathBuf>,
    resume: Option<PathBuf>,
    overrides: Overrides,
    out: Option<PathBuf>,
    force: bool,
    quiet: bool,
    threads: usize,
) -> Result<()> {
    let (start, out) = match (scenario, resume) {
        (_, Some(path)) => {
            let mut checkpoint = Checkpoint::load(&path)?;
            overrides.apply(&mut checkpoint.scenario);
            // By default, into the run folder that holds `checkpoints/`.
            let out = out
                .or_else(|| path.parent()?.parent().map(PathBuf::from))
                .unwrap_or_else(|| PathBuf::from("."));
            (Start::Resume { checkpoint, path }, out)
        }
        (Some(path), None) => {
            let mut loaded = LoadedScenario::load(&path)?;
            overrides.apply(&mut loaded.scenario);
            let s = &loaded.scenario;
            let out = out
                .or_else(|| s.output.dir.as_ref().map(PathBuf::from))
                .unwrap_or_else(|| PathBuf::from("runs").join(&s.name));
            (Start::Fresh(loaded), out)
        }
        (None, None) => {
            return Err(Error::Usage(
                "name a scenario file or --resume a checkpoint".into(),
            ));
        }
    };
    let options = RunOptions {
        out: out.clone(),
        overwrite: force,
        quiet,
        threads,
    };
    let summary = execute(start, &options)?;
    // Said even with --quiet, as the stiff-damping note is.
    if let Some(warning) = summary.numerics.warning() {
        eprintln!("warning: {}: {warning}", summary.scenario_file);
    }
    if !quiet {
        eprintln!(
            "{} steps, {} creatures alive, {} captures, {} types ever; {:.2} s ({:.0} steps/s); wrote {}",
            summary.steps,
            summary.population,
            summary.captures,
            summary.types_ever,
            summary.wall_seconds,
            summary.steps_per_second,
            out.join("summary.json").display()
        );
        eprintln!(
            "draw its last step: stickyfeet render {} --out {}",
            out.display(),
            out.join("world.png").display()
        );
    }
    Ok(())
}
