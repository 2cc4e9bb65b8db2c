//! `stickyfeet`: run Sticky Feet scenarios headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use sticky_feet::checkpoint::Checkpoint;
use sticky_feet::creature::CreatureDesc;
use sticky_feet::error::{Error, Result};
use sticky_feet::run::{RunOptions, Start, execute};
use sticky_feet::scenario::LoadedScenario;

#[derive(Parser)]
#[command(
    name = "stickyfeet",
    version,
    about = "Headless simulator of Greg Turk's Sticky Feet (2010): creatures of point masses and oscillating springs that crawl by switching friction, capture each other mouth to heart, and evolve.",
    after_help = "Examples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 200000 --out runs/demo\n  stickyfeet run --resume runs/demo/checkpoints/step_0000100000.json\n  stickyfeet check scenarios/lone_ancestor.ron assets/creatures/waddler.ron"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (or resume a checkpoint) and write its outputs to DIR.
    #[command(
        after_help = "Writes DIR/summary.json; for an evolving world also census.csv, events.csv and types.ron; positions.csv with --record-every; checkpoints/step_N.json with --checkpoint-every.\n\nExamples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 200000 --seed 7 --out runs/demo --checkpoint-every 50000\n  stickyfeet run --resume runs/demo/checkpoints/step_0000100000.json"
    )]
    Run {
        /// Scenario file (RON).
        #[arg(required_unless_present = "resume", conflicts_with = "resume")]
        scenario: Option<PathBuf>,
        /// Continue from a checkpoint instead; by default into the run folder that holds it.
        #[arg(long, value_name = "CHECKPOINT")]
        resume: Option<PathBuf>,
        /// Total steps instead of the scenario's `steps` (a resumed run goes on to this step).
        #[arg(long)]
        steps: Option<u64>,
        /// Seed instead of the scenario's `seed`.
        #[arg(long, conflicts_with = "resume")]
        seed: Option<u64>,
        /// Output folder; default: the scenario's `output.dir`, else runs/<scenario name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write every point's position to positions.csv every K steps (and at step 0).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        record_every: Option<u64>,
        /// Write a census.csv row every K steps (default 10000).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        census_every: Option<u64>,
        /// Write a checkpoint every K steps (and at the end).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        checkpoint_every: Option<u64>,
        /// Replace a run already in the output folder.
        #[arg(long)]
        force: bool,
        /// No progress bar or closing line, even on a terminal.
        #[arg(long)]
        quiet: bool,
    },
    /// Check scenario and creature files without running anything; print one line per file.
    #[command(
        after_help = "Example:\n  stickyfeet check scenarios/lone_ancestor.ron assets/creatures/ancestor.ron"
    )]
    Check {
        /// Scenario or creature files (a file with a `population` is taken as a scenario).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            resume,
            steps,
            seed,
            out,
            record_every,
            census_every,
            checkpoint_every,
            force,
            quiet,
        } => {
            let outputs = Overrides {
                steps,
                seed,
                record_every,
                census_every,
                checkpoint_every,
            };
            run(scenario, resume, outputs, out, force, quiet)
        }
        Command::Check { files } => check(&files),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                Error::Input { .. } | Error::Usage(_) => ExitCode::from(2),
                Error::Io { .. } => ExitCode::from(1),
            }
        }
    }
}

struct Overrides {
    steps: Option<u64>,
    seed: Option<u64>,
    record_every: Option<u64>,
    census_every: Option<u64>,
    checkpoint_every: Option<u64>,
}

impl Overrides {
    fn apply(&self, s: &mut sticky_feet::scenario::Scenario) {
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
    }
}

fn run(
    scenario: Option<PathBuf>,
    resume: Option<PathBuf>,
    overrides: Overrides,
    out: Option<PathBuf>,
    force: bool,
    quiet: bool,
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
    };
    let summary = execute(start, &options)?;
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
    }
    Ok(())
}

fn check(files: &[PathBuf]) -> Result<()> {
    for file in files {
        let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, "read", e))?;
        if text.contains("population") {
            let loaded = LoadedScenario::from_ron(&text, file)?;
            println!(
                "{}: scenario `{}` is valid: {} creatures of {} kinds, {} steps{}",
                file.display(),
                loaded.scenario.name,
                loaded.requested_population(),
                loaded.creatures.len(),
                loaded.scenario.steps,
                if loaded.scenario.evolution.is_some() {
                    ", evolving"
                } else {
                    ""
                }
            );
        } else {
            let desc = CreatureDesc::from_ron(&text, file)?;
            println!(
                "{}: creature `{}` is valid: {} points, {} segments, {}",
                file.display(),
                desc.name,
                desc.points.len(),
                desc.segments.len(),
                if desc.mouth.is_some() {
                    "mouth and heart"
                } else {
                    "heart, no mouth"
                }
            );
        }
    }
    Ok(())
}
