//! `stickyfeet run`: one scenario, from the start or resumed from a checkpoint.

use std::path::{Path, PathBuf};

use sticky_feet::base::error::{Error, Result};
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::output::RUN_PICTURES;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::run::{DrawPictures, RunOptions, Start, execute};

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

/// How `run` and `contest` write: replace a run (`--force`), draw the pictures (not
/// `--no-pictures`), quietly, on how many threads.
pub struct How {
    pub force: bool,
    pub pictures: bool,
    pub quiet: bool,
    pub threads: usize,
}

impl How {
    pub fn options(&self, out: &Path) -> RunOptions {
        RunOptions {
            out: out.to_path_buf(),
            overwrite: self.force,
            quiet: self.quiet,
            threads: self.threads,
            pictures: self
                .pictures
                .then_some(sticky_feet::pictures::run_report::draw_run_pictures as DrawPictures),
        }
    }
}

/// The closing line: where the run's pictures are (those there: a resume's are its own), or how
/// to draw its last step.
pub fn pictures_line(out: &Path) -> String {
    let there: Vec<&str> = RUN_PICTURES
        .iter()
        .copied()
        .filter(|n| out.join(n).is_file())
        .collect();
    if there.contains(&"report.html") {
        let shown: Vec<&str> = there.into_iter().filter(|&n| n != "report.html").collect();
        format!(
            "pictures: {} (shows {})",
            out.join("report.html").display(),
            shown.join(", ")
        )
    } else {
        format!(
            "draw its last step: stickyfeet render {} --out {}",
            out.display(),
            out.join("world.png").display()
        )
    }
}

pub fn run(
    scenario: Option<PathBuf>,
    resume: Option<PathBuf>,
    overrides: Overrides,
    out: Option<PathBuf>,
    how: How,
) -> Result<()> {
    let (start, out) = match (scenario, resume) {
        (_, Some(path)) => {
            let mut checkpoint = Checkpoint::load(&path)?;
            overrides.apply(&mut checkpoint.scenario);
            // By default, into the run folder that holds `checkpoints/`.
            let out = out
                .or_else(|| path.parent()?.parent().map(PathBuf::from))
                .unwrap_or_else(|| PathBuf::from("."));
            (
                Start::Resume {
                    checkpoint: Box::new(checkpoint),
                    path,
                },
                out,
            )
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
    let summary = execute(start, &how.options(&out))?;
    // Said even with --quiet, as the stiff-damping note is.
    if let Some(warning) = summary.numerics.warning() {
        eprintln!("warning: {}: {warning}", summary.scenario_file);
    }
    if !how.quiet {
        println!(
            "{} steps, {} creatures alive, {} captures, {} types ever; {:.2} s ({:.0} steps/s); wrote {}",
            summary.steps,
            summary.population,
            summary.captures,
            summary.types_ever,
            summary.wall_seconds,
            summary.steps_per_second,
            out.join("summary.json").display()
        );
        println!("{}", pictures_line(&out));
    }
    Ok(())
}
