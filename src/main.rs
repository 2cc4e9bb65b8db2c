//! `stickyfeet`: run Sticky Feet scenarios headless.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use sticky_feet::creature::CreatureDesc;
use sticky_feet::error::{Error, Result};
use sticky_feet::headless::Simulation;
use sticky_feet::output::{PositionRecorder, SUMMARY, Summary, prepare_out_dir, write_atomic};
use sticky_feet::scenario::LoadedScenario;

#[derive(Parser)]
#[command(
    name = "stickyfeet",
    version,
    about = "Headless simulator of Greg Turk's Sticky Feet (2010): creatures of point masses and oscillating springs that crawl by switching friction.",
    after_help = "Examples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 20000 --out runs/demo\n  stickyfeet check scenarios/lone_ancestor.ron assets/creatures/waddler.ron"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write DIR/summary.json (and DIR/positions.csv with --record-every).
    #[command(
        after_help = "Example:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 20000 --seed 7 --out runs/demo --record-every 100"
    )]
    Run {
        /// Scenario file (RON).
        scenario: PathBuf,
        /// Steps to run instead of the scenario's `steps`.
        #[arg(long)]
        steps: Option<u64>,
        /// Seed instead of the scenario's `seed`.
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder; default: the scenario's `output.dir`, else runs/<scenario name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write every point's position to positions.csv every K steps (and at step 0).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        record_every: Option<u64>,
        /// Replace a run already in the output folder.
        #[arg(long)]
        force: bool,
        /// No progress bar even on a terminal.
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
            steps,
            seed,
            out,
            record_every,
            force,
            quiet,
        } => run(&scenario, steps, seed, out, record_every, force, quiet),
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

fn run(
    path: &Path,
    steps: Option<u64>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    record_every: Option<u64>,
    force: bool,
    quiet: bool,
) -> Result<()> {
    let mut loaded = LoadedScenario::load(path)?;
    let scenario = &mut loaded.scenario;
    if let Some(steps) = steps {
        scenario.steps = steps;
    }
    if let Some(seed) = seed {
        scenario.seed = seed;
    }
    if record_every.is_some() {
        scenario.output.record_every = record_every;
    }
    if scenario.output.record_every == Some(0) {
        return Err(Error::input(
            path,
            None,
            "output.record_every is 0: give a number of steps ≥ 1, or leave it out",
        ));
    }
    let out = out
        .or_else(|| scenario.output.dir.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));
    let total = scenario.steps;
    let every = scenario.output.record_every;

    prepare_out_dir(&out, force)?;
    let mut sim = Simulation::from_scenario(&loaded);
    let mut recorder = match every {
        Some(_) => Some(PositionRecorder::create(&out)?),
        None => None,
    };
    if let Some(r) = recorder.as_mut() {
        r.record(&mut sim)?;
    }

    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {human_pos}/{human_len} steps  {per_sec}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    };
    let chunk = every.unwrap_or(1000).clamp(1, 10_000);
    let started = Instant::now();
    let mut done = 0;
    while done < total {
        let n = chunk.min(total - done);
        sim.step(n);
        done += n;
        if let (Some(r), Some(k)) = (recorder.as_mut(), every)
            && done % k == 0
        {
            r.record(&mut sim)?;
        }
        bar.set_position(done);
    }
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(r) = recorder {
        r.finish()?;
    }

    let creatures = sim.reports();
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION"),
        scenario: loaded.scenario.name.clone(),
        scenario_file: path.display().to_string(),
        seed: loaded.scenario.seed,
        steps: total,
        dt: loaded.scenario.physics.dt,
        integrator: loaded.scenario.physics.integrator.name(),
        stages: sim.stages().names(),
        wall_seconds: wall,
        steps_per_second: if wall > 0.0 { total as f64 / wall } else { 0.0 },
        population: creatures.len(),
        placement_failures: sim.placement_failures,
        state_hash: format!("{:016x}", sim.state_hash()),
        creatures,
    };
    let json = serde_json::to_vec_pretty(&summary)
        .map_err(|e| Error::Usage(format!("cannot encode the summary: {e}")))?;
    let summary_path = out.join(SUMMARY);
    write_atomic(&summary_path, &json)?;
    if !quiet {
        eprintln!(
            "{} steps of {} creatures in {:.2} s ({:.0} steps/s); wrote {}",
            total,
            summary.population,
            wall,
            summary.steps_per_second,
            summary_path.display()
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
                "{}: scenario `{}` is valid: {} creatures of {} kinds, {} steps",
                file.display(),
                loaded.scenario.name,
                loaded.requested_population(),
                loaded.creatures.len(),
                loaded.scenario.steps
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
