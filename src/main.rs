//! `stickyfeet`: run Sticky Feet scenarios headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use sticky_feet::base::error::{Error, Result};
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::run::{RunOptions, Start, execute};

#[derive(Parser)]
#[command(
    name = "stickyfeet",
    version,
    about = "Headless simulator of Greg Turk's Sticky Feet (2010): creatures of point masses and oscillating springs that crawl by switching friction, capture each other mouth to heart, and evolve.",
    after_help = "Examples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 200000 --checkpoint-every 100000 --record-every 1000 --out runs/demo\n  stickyfeet run --resume runs/demo/checkpoints/step_0000200000.json --steps 300000\n  stickyfeet check scenarios/lone_ancestor.ron assets/creatures/waddler.ron\n  stickyfeet render runs/demo --out world.png\n  stickyfeet replay runs/demo --out replay.html"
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
        /// Threads for the stages (0, the default: one per core). Worlds under 4,096 points use
        /// one; the results are the same whatever the number.
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
    },
    /// Run one scenario over many seeds in parallel, each in DIR/seed_NNNN; resumable, shardable.
    #[command(
        after_help = "Seeds are FIRST .. FIRST+RUNS-1. A run whose summary.json exists is skipped, so running the\nsame command again resumes an interrupted batch. --shard I/N runs every N-th seed from the I-th\n(for a cluster job array or GNU parallel on several machines, all writing to one DIR or to DIRs\nmerged later by copying their seed_NNNN folders together); --merge only rewrites DIR/batch.csv,\none row per finished run: seed,steps,population,captures,births,placement_failures,types_ever,\nlive_types,top_type,top_name,top_count,top_points,top_segments,state_hash,wall_seconds.\n\nExamples:\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 10 --out runs/batch\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 100 --shard 3/8 --out runs/batch\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 100 --out runs/batch --merge"
    )]
    Batch {
        scenario: PathBuf,
        /// Number of seeds.
        #[arg(long, default_value_t = 10)]
        runs: u64,
        /// The first seed.
        #[arg(long, default_value_t = 1)]
        first_seed: u64,
        #[arg(long)]
        steps: Option<u64>,
        /// Batch folder; default runs/<scenario name>-batch.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worlds run at once; default: the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only shard I of N (1-based), e.g. 2/4.
        #[arg(long, value_parser = sticky_feet::experiments::batch::Shard::parse)]
        shard: Option<sticky_feet::experiments::batch::Shard>,
        /// Write a checkpoint every K steps in each run.
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        checkpoint_every: Option<u64>,
        /// Only collect the finished runs into DIR/batch.csv.
        #[arg(long)]
        merge: bool,
        #[arg(long)]
        quiet: bool,
    },
    /// Run a contest (or tournament) scenario and print its captures by type and its winner.
    #[command(
        after_help = "The scenario's evolution must have `rule: Contest` (a captured creature is moved to a free\nplace; captures of other types are counted) or `rule: Tournament` (the winner is copied, the\nloser removed, until one type is left or the steps run out). Entries default to 50 copies under\nthe contest rule; `creature: \"runs/x/types.ron#N\"` takes type N of a run. Writes DIR/summary.json\nwith a `contest` section, and the rest of `run`'s outputs.\n\nExample:\n  stickyfeet contest scenarios/contest.ron --seed 2 --out runs/contest"
    )]
    Contest {
        scenario: PathBuf,
        #[arg(long)]
        steps: Option<u64>,
        #[arg(long)]
        seed: Option<u64>,
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        force: bool,
        #[arg(long)]
        quiet: bool,
        /// Threads for the stages (0, the default: one per core); the results do not depend on it.
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
    },
    /// The paper's two-tier tournament: groups of types, then the groups' winners in a final.
    #[command(
        after_help = "SOURCE is a batch folder (its runs' final most numerous types with a mouth, in seed order) or a
replication file (its `tournament:` settings, entrants from its batch in OUT/runs). Each encounter
runs in DIR/tier1_KK/ or DIR/final/ from a scenario file written there (rerun one with
`stickyfeet contest DIR/tier1_01/scenario.ron`); DIR/bracket.md and bracket.json give the bracket.
Finished encounters are skipped, so an interrupted tournament resumes.

Examples:
  stickyfeet tournament runs/batch --out runs/batch-tournament
  stickyfeet tournament runs/batch --group 5 --copies 10 --steps 200000 --out runs/t5"
    )]
    Tournament {
        source: PathBuf,
        /// Types per first-tier encounter.
        #[arg(long, default_value_t = 10)]
        group: usize,
        /// Copies of each type in an encounter.
        #[arg(long, default_value_t = 10)]
        copies: u32,
        /// Step cap of an encounter (then the most numerous type wins, reported as such).
        #[arg(long, default_value_t = 500_000)]
        steps: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output folder; default SOURCE/tournament.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Encounters run at once; default: the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        #[arg(long)]
        quiet: bool,
    },
    /// The paper's whole study: lone-ancestor runs, a between-generation contest per run, the
    /// tournament over the runs' final winners, and a report.
    #[command(
        after_help = "FILE is a replication file (scenarios/replication.ron: the world, runs, steps, contest and
tournament settings). Writes DIR/runs/seed_NNNN (the runs), DIR/contests/seed_NNNN (one
contest each: the most numerous type at 25% of the run against the one at 100%), DIR/tournament/,
and DIR/report/: report.md and report.json (later / earlier / tie counts, the share of later wins
with Wilson's 95% interval), contests.csv (seed,early_step,early_type,early_name,late_step,
late_type,late_name,early_captures,late_captures,outcome), figure5.svg/.png (captures by the
earlier against the later creature, diagonal drawn), bracket.md, winners.svg/.png (the entrants'
bodies, the champion first). Everything finished is kept, so running it again resumes.

Examples:
  stickyfeet replicate scenarios/replication.ron --out runs/replication
  stickyfeet replicate scenarios/replication.ron --runs 10 --steps 400000 --out runs/small"
    )]
    Replicate {
        file: PathBuf,
        /// Runs instead of the file's `runs` (the paper: 100).
        #[arg(long)]
        runs: Option<u64>,
        /// Steps per run instead of the file's (the paper: 2,000,000).
        #[arg(long)]
        steps: Option<u64>,
        /// Steps per contest instead of the file's.
        #[arg(long)]
        contest_steps: Option<u64>,
        /// Step cap of a tournament encounter instead of the file's.
        #[arg(long)]
        tournament_steps: Option<u64>,
        /// Output folder; default runs/<name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worlds run at once; default: the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        #[arg(long)]
        quiet: bool,
    },
    /// Measure bodies alone: speed, heading, and how far their sensors turn them towards a heart.
    #[command(
        after_help = "PATH is a creature file, a run folder (its types.ron and summary.json), a checkpoint, or an\noriginal program's creature file (one row per species).
Columns: type, name, alive (at the end of the run), points, segments, speed (centre-of-mass
displacement per 1,000 steps over the second half of --steps), heading (degrees from the
heart→mouth direction, 0 = mouth first), sensor_turn (degrees closer to a heart placed at its
first live sensor after 300 steps; blank: no live sensor).

Examples:
  stickyfeet speed assets/creatures/ancestor.ron
  stickyfeet speed runs/lone_ancestor --top 5"
    )]
    Speed {
        path: PathBuf,
        /// Steps each body is simulated alone.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// For a run: the most numerous types alive at the end (and the founders).
        #[arg(long, default_value_t = 10)]
        top: usize,
    },
    /// Read an original program's creature file into creature files and a scenario.
    #[command(
        after_help = "Writes DIR/creatures/s<species>-i<individual>.ron for every creature and DIR/scenario.ron,\nwhich recreates the world (its width, height width·3/4 as in the original, every creature where\nit was, each species one type, preset Original). Nothing is written if any line is bad.\n\nExample:\n  stickyfeet import tests/data/turk-files/run24-creatures_2000000.txt --out imports/run24"
    )]
    Import {
        file: PathBuf,
        /// Output folder; default imports/<file stem>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Read a creature whose mouth sits on its heart without its mouth, instead of refusing it.
        #[arg(long)]
        drop_mouth_on_heart: bool,
        /// Replace an existing output folder.
        #[arg(long)]
        force: bool,
    },
    /// Write a checkpoint's creatures, or the types alive at the end of a run, in the original format.
    #[command(
        after_help = "PATH is a checkpoint (its creatures as they are) or a run folder (one creature per type\nalive at the end, in its body's rest shape). The original reads back a world whose height is\n3/4 of its width; another height is warned about.\n\nExamples:\n  stickyfeet export runs/demo/checkpoints/step_0000200000.json --out creatures_0200000.txt\n  stickyfeet export runs/demo --out types.txt"
    )]
    Export {
        path: PathBuf,
        /// Output file; default standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Draw a world as the paper does: segments, sticky points larger, mouth open, heart red.
    #[command(
        after_help = "PATH is a run folder (its positions.csv frame at --step, default the last; else its checkpoint\nat that step) or a checkpoint file. One colour per type (food grey); --sensors draws where each\nsensor looks; trails are the hearts' paths over the last --trail recorded frames (0: none).\nThe file's extension picks the format: .svg or .png.\n\nExamples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 200000 --record-every 1000 --out runs/demo\n  stickyfeet render runs/demo --out world.png\n  stickyfeet render runs/demo --step 100000 --sensors --trail 0 --out world.svg\n  stickyfeet render runs/demo/checkpoints/step_0000200000.json --out world.png"
    )]
    Render {
        path: PathBuf,
        /// The step to draw (default: the last recorded).
        #[arg(long)]
        step: Option<u64>,
        /// Picture file, .svg or .png.
        #[arg(long)]
        out: PathBuf,
        /// Draw each sensor as a dashed circle where it looks.
        #[arg(long)]
        sensors: bool,
        /// Trail length in recorded frames (0: no trails).
        #[arg(long, default_value_t = 10)]
        trail: usize,
        /// Pixels per world unit.
        #[arg(long, default_value_t = 12.0)]
        scale: f64,
    },
    /// Draw the bodies of a run's most numerous types, or of each run's winner in a batch.
    #[command(
        after_help = "PATH is a run folder (its --top most numerous types with a mouth alive at the end) or a batch\nfolder (the most numerous such type of each seed_NNNN run, as in the paper's Figure 4). Each body\nis drawn at rest, at one scale for all, turned to crawl up the page, labelled with its type,\nsolo speed per 1,000 steps, captures, count alive and size.\n\nExamples:\n  stickyfeet gallery runs/demo --top 10 --out gallery.png\n  stickyfeet gallery runs/batch --columns 10 --out winners.svg"
    )]
    Gallery {
        path: PathBuf,
        /// Picture file, .svg or .png.
        #[arg(long)]
        out: PathBuf,
        /// Most bodies drawn.
        #[arg(long, default_value_t = 10)]
        top: usize,
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
        columns: u64,
        /// Draw each sensor where it looks.
        #[arg(long)]
        sensors: bool,
    },
    /// Plot a run: lineage (Muller) plot, captures and births over time, speed of the top type.
    #[command(
        after_help = "Writes DIR/lineage, DIR/captures and DIR/speed, each as .svg and .png (or --format). The\nlineage plot nests each type's band inside its parent's; populations are rebuilt from types.ron\nand events.csv. The speed plot measures the most numerous type with a mouth, alone.\n\nExample:\n  stickyfeet plot runs/demo --out runs/demo/plots"
    )]
    Plot {
        run: PathBuf,
        /// Output folder; default RUN/plots.
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Formats::Both)]
        format: Formats,
    },
    /// Write one self-contained HTML file that plays a recorded run in a browser.
    #[command(
        after_help = "The run must have recorded positions (run --record-every K). The page has play/pause,\nspeed, a scrubber, trails and sensors on or off, and shows a clicked creature's type, parent and\nparameters; it needs no network. Open it with any browser; FILE#frame=K opens it paused at frame K.\n\nExample:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 100000 --record-every 500 --out runs/short\n  stickyfeet replay runs/short --out replay.html"
    )]
    Replay {
        run: PathBuf,
        /// HTML file to write.
        #[arg(long)]
        out: PathBuf,
        /// Most frames kept (evenly spaced, always the last).
        #[arg(long, default_value_t = 2000)]
        max_frames: usize,
    },
    /// Work-precision report: every integrator at a sweep of dt on four one-body problems, error against run time.
    #[command(
        after_help = "Problems: ancestor and evolved (crawling, the original's physics), smooth (the evolved body\nwithout friction: no switches) and undamped (unactuated, kicked, energy conserved). Each integrator\nruns at dt = 1.6, 0.8, ..., 0.1/64 (or --dts) against RK4 with switch times at 1/16 of the finest\ndt. Writes DIR/accuracy.md (fitted orders, comparison with the original at dt = 0.1, every run,\nthe recommendation), DIR/accuracy.csv (problem,integrator,dt,steps,stable,position_error,\ncentre_error,energy_drift,micros_per_time,error_advantage,speedup), DIR/accuracy.json, and DIR/accuracy-PROBLEM.svg/.png\n(log-log error against run time). Run times are wall-clock: run it on an idle machine.\n\nExample:\n  stickyfeet accuracy --out docs/accuracy"
    )]
    Accuracy {
        /// Output folder.
        #[arg(long, default_value = "accuracy")]
        out: PathBuf,
        /// Simulated time of each run (a multiple of 1.6 and of every dt).
        #[arg(long, default_value_t = 25.6)]
        horizon: f64,
        /// Time steps to sweep, comma-separated (default 1.6 down to 0.1/64 by halves).
        #[arg(long, value_delimiter = ',')]
        dts: Vec<f64>,
        /// Problems to run, comma-separated (default all: ancestor,evolved,smooth,undamped).
        #[arg(long, value_delimiter = ',')]
        problems: Vec<String>,
        /// Least wall time per timing, in seconds.
        #[arg(long, default_value_t = 0.03)]
        min_seconds: f64,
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
            threads,
        } => {
            let outputs = Overrides {
                steps,
                seed,
                record_every,
                census_every,
                checkpoint_every,
            };
            run(scenario, resume, outputs, out, force, quiet, threads)
        }
        Command::Check { files } => check(&files),
        Command::Batch {
            scenario,
            runs,
            first_seed,
            steps,
            out,
            jobs,
            shard,
            checkpoint_every,
            merge,
            quiet,
        } => batch(
            &scenario,
            (first_seed, runs),
            steps,
            out,
            jobs,
            shard,
            checkpoint_every,
            merge,
            quiet,
        ),
        Command::Contest {
            scenario,
            steps,
            seed,
            out,
            force,
            quiet,
            threads,
        } => contest(scenario, steps, seed, out, force, quiet, threads),
        Command::Speed { path, steps, top } => speed(&path, steps, top),
        Command::Tournament {
            source,
            group,
            copies,
            steps,
            seed,
            out,
            jobs,
            quiet,
        } => tournament(
            &source,
            sticky_feet::experiments::replication::TournamentSpec {
                group,
                copies,
                steps,
                seed,
            },
            out,
            jobs,
            quiet,
        ),
        Command::Replicate {
            file,
            runs,
            steps,
            contest_steps,
            tournament_steps,
            out,
            jobs,
            quiet,
        } => replicate(
            &file,
            (runs, steps, contest_steps, tournament_steps),
            out,
            jobs,
            quiet,
        ),
        Command::Import {
            file,
            out,
            drop_mouth_on_heart,
            force,
        } => import(&file, out, drop_mouth_on_heart, force),
        Command::Export { path, out } => export(&path, out),
        Command::Render {
            path,
            step,
            out,
            sensors,
            trail,
            scale,
        } => render(&path, step, &out, sensors, trail, scale),
        Command::Gallery {
            path,
            out,
            top,
            columns,
            sensors,
        } => gallery(&path, &out, top, columns as usize, sensors),
        Command::Plot { run, out, format } => plot(&run, out, format),
        Command::Replay {
            run,
            out,
            max_frames,
        } => replay(&run, &out, max_frames),
        Command::Accuracy {
            out,
            horizon,
            dts,
            problems,
            min_seconds,
        } => accuracy(&out, horizon, dts, problems, min_seconds),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                Error::Input { .. } | Error::Usage(_) => ExitCode::from(2),
                Error::Io { .. } => ExitCode::from(1),
                Error::Unstable { .. } => ExitCode::from(3),
            }
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Formats {
    Svg,
    Png,
    Both,
}

fn render(
    path: &std::path::Path,
    step: Option<u64>,
    out: &std::path::Path,
    sensors: bool,
    trail: usize,
    scale: f64,
) -> Result<()> {
    use sticky_feet::pictures::render::{RenderOptions, draw_scene};
    sticky_feet::pictures::canvas::ImageFormat::of(out)?;
    if !(scale.is_finite() && scale > 0.0 && scale <= 200.0) {
        return Err(Error::Usage(format!(
            "--scale {scale}: give pixels per world unit, more than 0 and at most 200"
        )));
    }
    sticky_feet::io::output::check_not_input(out, &[path])?;
    let scene = sticky_feet::pictures::scene::Scene::load(path, step, trail)?;
    let options = RenderOptions {
        scale,
        sensors,
        trails: trail > 0,
        caption: true,
    };
    draw_scene(&scene, &options).save(out)?;
    eprintln!(
        "step {}: {} creatures; wrote {}",
        scene.step,
        scene.creatures.len(),
        out.display()
    );
    Ok(())
}

fn gallery(
    path: &std::path::Path,
    out: &std::path::Path,
    top: usize,
    columns: usize,
    sensors: bool,
) -> Result<()> {
    use sticky_feet::pictures::gallery::{GalleryOptions, draw_gallery, entries};
    sticky_feet::pictures::canvas::ImageFormat::of(out)?;
    let entries = entries(path, top.max(1))?;
    let title = format!(
        "{}: {} bodies",
        path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        ),
        entries.len()
    );
    let options = GalleryOptions {
        columns,
        sensors,
        ..GalleryOptions::default()
    };
    draw_gallery(&title, &entries, &options).save(out)?;
    eprintln!("{} bodies; wrote {}", entries.len(), out.display());
    Ok(())
}

fn plot(run: &std::path::Path, out: Option<PathBuf>, format: Formats) -> Result<()> {
    use sticky_feet::pictures::canvas::ImageFormat;
    let formats = match format {
        Formats::Svg => vec![ImageFormat::Svg],
        Formats::Png => vec![ImageFormat::Png],
        Formats::Both => vec![ImageFormat::Svg, ImageFormat::Png],
    };
    let out = out.unwrap_or_else(|| run.join("plots"));
    let written = sticky_feet::pictures::run_plots::write_run_plots(run, &out, &formats)?;
    for w in written {
        println!("{}", w.display());
    }
    Ok(())
}

fn replay(run: &std::path::Path, out: &std::path::Path, max_frames: usize) -> Result<()> {
    sticky_feet::io::output::check_not_input(out, &[run])?;
    let html = sticky_feet::pictures::replay::replay_html(run, max_frames.max(1))?;
    sticky_feet::io::output::write_atomic(out, html.as_bytes())?;
    eprintln!("wrote {} ({} KiB)", out.display(), html.len() / 1024);
    Ok(())
}

fn accuracy(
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
            eprintln!(
                "{:<9} {:<18} order {f:.2} (nominal {})",
                o.problem, o.integrator, o.nominal
            );
        }
    }
    eprintln!(
        "recommended: {} at dt = {} ({})",
        report.choice.integrator, report.choice.dt, report.choice.reason
    );
    for w in written {
        eprintln!("wrote {}", w.display());
    }
    Ok(())
}

struct Overrides {
    steps: Option<u64>,
    seed: Option<u64>,
    record_every: Option<u64>,
    census_every: Option<u64>,
    checkpoint_every: Option<u64>,
}

impl Overrides {
    fn apply(&self, s: &mut sticky_feet::io::scenario::Scenario) {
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

/// Checks every file, printing a line for each (the valid ones on standard output, the others'
/// errors on standard error); fails if any failed: with that error if one did, else with a
/// count (exit 2).
fn check(files: &[PathBuf]) -> Result<()> {
    let mut errors: Vec<Error> = files.iter().filter_map(|f| check_one(f).err()).collect();
    match errors.len() {
        0 => Ok(()),
        1 => Err(errors.remove(0)),
        n => {
            for e in &errors {
                eprintln!("error: {e}");
            }
            Err(Error::Usage(format!(
                "{n} of {} files failed the check",
                files.len()
            )))
        }
    }
}

fn check_one(file: &std::path::Path) -> Result<()> {
    {
        let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, "read", e))?;
        if text.contains("tournament:") && text.contains("contest:") {
            let r = sticky_feet::experiments::replication::Replication::load(file)?;
            let world = file
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(&r.world);
            let loaded = LoadedScenario::load(&world)?;
            println!(
                "{}: replication `{}` is valid: {} runs of {} steps of `{}`",
                file.display(),
                r.name,
                r.runs,
                r.steps.unwrap_or(loaded.scenario.steps),
                loaded.scenario.name
            );
        } else if text.contains("population") {
            let loaded = LoadedScenario::from_ron(&text, file)?;
            println!(
                "{}: scenario `{}` is valid: {} of {}, {} steps{}",
                file.display(),
                loaded.scenario.name,
                count(loaded.requested_population(), "creature", "creatures"),
                count(loaded.founding_types() as u64, "kind", "kinds"),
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

/// `n` and the word for one or for many.
fn count(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

fn speed(path: &std::path::Path, steps: u64, top: usize) -> Result<()> {
    use sticky_feet::base::physics::Physics;
    use sticky_feet::evolution::species::TypeInfo;
    use sticky_feet::sim::measure::{sensor_turn, solo_motion};

    if steps < 2 {
        return Err(Error::Usage(format!(
            "--steps {steps}: a speed is measured over the second half of the steps; give at least 2 (default 2000)"
        )));
    }
    // A lone creature file has no count alive: its column is left blank.
    let mut counted = true;
    let (physics, types): (Physics, Vec<(u32, TypeInfo)>) = if path.is_dir() {
        let summary_path = path.join("summary.json");
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| Error::io(&summary_path, "read the run's summary", e))?;
        #[derive(serde::Deserialize)]
        struct Head {
            physics: Physics,
        }
        let head: Head = serde_json::from_str(&text).map_err(|e| {
            Error::input(&summary_path, Some((e.line(), e.column())), e.to_string())
        })?;
        (
            head.physics,
            sticky_feet::sim::run::load_types(&path.join("types.ron"))?,
        )
    } else if let Ok(text) = std::fs::read_to_string(path)
        && sticky_feet::io::original::OriginalFile::recognise(&text)
    {
        // An original creature file: one row per species (its first individual), `alive` its
        // number of individuals. Mouths on hearts are dropped (they do not move a body).
        let file = sticky_feet::io::original::OriginalFile::parse_with(&text, path, true)?;
        let mut types: Vec<(u32, TypeInfo)> = Vec::new();
        for (c, body) in file.bodies() {
            let species = c.species.max(0) as u32;
            match types.iter_mut().find(|(s, _)| *s == species) {
                Some((_, t)) => t.alive += 1,
                None => types.push((
                    species,
                    TypeInfo {
                        name: format!("s{species}"),
                        parent: Some(species),
                        description: body,
                        mutations: Vec::new(),
                        first_step: 0,
                        extinct_step: None,
                        alive: 1,
                        peak: 1,
                        born: 1,
                        captures: 0,
                    },
                )),
            }
        }
        (Physics::default(), types)
    } else if path.extension().is_some_and(|x| x == "json") {
        let cp = Checkpoint::load(path)?;
        let types = cp
            .types
            .into_iter()
            .enumerate()
            .map(|(i, t)| (i as u32, t))
            .collect();
        (cp.scenario.physics, types)
    } else {
        let desc = CreatureDesc::load(path)?;
        let info = TypeInfo {
            name: desc.name.clone(),
            parent: None,
            description: desc,
            mutations: Vec::new(),
            first_step: 0,
            extinct_step: None,
            alive: 0,
            peak: 0,
            born: 0,
            captures: 0,
        };
        counted = false;
        (Physics::default(), vec![(0, info)])
    };
    let mut chosen: Vec<&(u32, TypeInfo)> = types.iter().filter(|(_, t)| t.alive > 0).collect();
    chosen.sort_by(|a, b| b.1.alive.cmp(&a.1.alive).then(a.0.cmp(&b.0)));
    chosen.truncate(top);
    for founder in types.iter().filter(|(_, t)| t.parent.is_none()) {
        if !chosen.iter().any(|c| c.0 == founder.0) {
            chosen.push(founder);
        }
    }
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    // A closed pipe (`| head`) ends the listing quietly.
    let _ = writeln!(
        out,
        "type\tname\talive\tpoints\tsegments\tspeed\tpace\theading\tsensor_turn"
    );
    for (index, t) in chosen {
        let d = &t.description;
        let motion = solo_motion(d, physics, steps);
        let turn = sensor_turn(d, physics, 300);
        let line = writeln!(
            out,
            "{index}\t{}\t{}\t{}\t{}\t{:.3}\t{:.3}\t{}\t{}",
            t.name,
            if counted {
                t.alive.to_string()
            } else {
                String::new()
            },
            d.points.len(),
            d.segments.len(),
            motion.speed,
            motion.pace,
            motion
                .heading_degrees
                .map_or(String::new(), |h| format!("{h:.1}")),
            turn.map_or(String::new(), |x| format!("{x:.1}")),
        );
        if line.is_err() {
            break;
        }
    }
    Ok(())
}

fn import(
    file: &std::path::Path,
    out: Option<PathBuf>,
    drop_mouth: bool,
    force: bool,
) -> Result<()> {
    use sticky_feet::io::original::OriginalFile;
    let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, "read", e))?;
    let original = OriginalFile::parse_with(&text, file, drop_mouth)?;
    let stem = file
        .file_stem()
        .map_or_else(|| "import".into(), |s| s.to_string_lossy().into_owned());
    let out = out.unwrap_or_else(|| PathBuf::from("imports").join(&stem));
    let summary = sticky_feet::io::import::write_import(&original, file, &out, force)?;
    for c in original.creatures.iter().filter(|c| c.dropped_mouth) {
        eprintln!(
            "note: {}:{}: creature {} (species {}) had its mouth on its heart; read without a mouth",
            file.display(),
            c.line,
            c.individual,
            c.species
        );
    }
    println!("{summary}");
    Ok(())
}

fn export(path: &std::path::Path, out: Option<PathBuf>) -> Result<()> {
    let (file, warning) = sticky_feet::io::import::export_original(path)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let text = file.write();
    match out {
        Some(out) => {
            sticky_feet::io::output::check_not_input(&out, &[path])?;
            sticky_feet::io::output::write_atomic(&out, text.as_bytes())?;
            eprintln!(
                "{} in the original format; wrote {}",
                count(file.creatures.len() as u64, "creature", "creatures"),
                out.display()
            );
            Ok(())
        }
        None => {
            use std::io::Write;
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
            Ok(())
        }
    }
}

fn contest(
    path: PathBuf,
    steps: Option<u64>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    force: bool,
    quiet: bool,
    threads: usize,
) -> Result<()> {
    use sticky_feet::io::scenario::Rule;
    let mut loaded = LoadedScenario::load(&path)?;
    match loaded.scenario.evolution.map(|e| e.rule) {
        Some(Rule::Contest | Rule::Tournament) => {}
        _ => {
            return Err(Error::input(
                &path,
                None,
                "not a contest: give the scenario `evolution: (rule: Contest)` or `(rule: Tournament)`",
            ));
        }
    }
    let overrides = Overrides {
        steps,
        seed,
        record_every: None,
        census_every: None,
        checkpoint_every: None,
    };
    overrides.apply(&mut loaded.scenario);
    let s = &loaded.scenario;
    let out = out
        .or_else(|| s.output.dir.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("runs").join(&s.name));
    let options = RunOptions {
        out: out.clone(),
        overwrite: force,
        quiet,
        threads,
    };
    let summary = execute(Start::Fresh(loaded), &options)?;
    if let Some(c) = &summary.contest {
        let captures: Vec<String> = c.captures.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!(
            "captures: {}; winner: {} ({}); wrote {}",
            captures.join(", "),
            c.winner.as_deref().unwrap_or("none, a tie"),
            c.decided_by,
            out.join("summary.json").display()
        );
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn batch(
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
            eprintln!(
                "{ran} runs in {:.1} s ({skipped} already finished, skipped) with {jobs} workers",
                started.elapsed().as_secs_f64()
            );
        }
    }
    let rows = merge(&out, &loaded)?;
    if !quiet {
        eprintln!(
            "{rows} finished runs in {}",
            out.join("batch.csv").display()
        );
    }
    Ok(())
}

fn cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn tournament(
    source: &std::path::Path,
    spec: sticky_feet::experiments::replication::TournamentSpec,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::replication::{batch_winners, run_tournament};
    if spec.group < 2 || spec.copies == 0 || spec.steps == 0 {
        return Err(Error::Usage(
            "--group must be at least 2, --copies and --steps at least 1".into(),
        ));
    }
    if !source.is_dir() {
        return Err(Error::Usage(format!(
            "{}: not a batch folder (a folder of seed_NNNN runs)",
            source.display()
        )));
    }
    let entrants = batch_winners(source)?;
    let out = out.unwrap_or_else(|| source.join("tournament"));
    let groups = entrants.len().div_ceil(spec.group) as u64;
    let bar = sticky_feet::io::progress::bar(groups + u64::from(groups > 1), quiet);
    let bracket = run_tournament(&entrants, &spec, &out, cores(jobs), &|| bar.inc(1))?;
    bar.finish_and_clear();
    if !quiet {
        eprintln!(
            "{} entrants, {} first-tier encounters; champion: {}; wrote {}",
            entrants.len(),
            bracket.tier1.len(),
            bracket.champion,
            out.join("bracket.md").display()
        );
    }
    Ok(())
}

struct Bars {
    quiet: bool,
    bar: std::sync::Mutex<Option<sticky_feet::io::progress::Bar>>,
}

impl sticky_feet::experiments::replication::Progress for Bars {
    fn stage(&self, name: &str, total: u64) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(old) = b.take() {
                old.finish_and_clear();
            }
            if !self.quiet {
                eprintln!("{name}: {total}");
            }
            *b = Some(sticky_feet::io::progress::bar(total, self.quiet));
        }
    }
    fn tick(&self) {
        if let Ok(b) = self.bar.lock()
            && let Some(b) = b.as_ref()
        {
            b.inc(1);
        }
    }
}

fn replicate(
    file: &std::path::Path,
    (runs, steps, contest_steps, tournament_steps): (
        Option<u64>,
        Option<u64>,
        Option<u64>,
        Option<u64>,
    ),
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::replication::{Replication, replicate};
    let mut config = Replication::load(file)?;
    if let Some(r) = runs {
        config.runs = r.max(1);
    }
    if steps.is_some() {
        config.steps = steps;
    }
    if let Some(s) = contest_steps {
        config.contest.steps = s.max(1);
    }
    if let Some(s) = tournament_steps {
        config.tournament.steps = s.max(1);
    }
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&config.name));
    let bars = Bars {
        quiet,
        bar: std::sync::Mutex::new(None),
    };
    let report = replicate(&config, file, &out, cores(jobs), &bars)?;
    if let Ok(mut b) = bars.bar.lock()
        && let Some(b) = b.take()
    {
        b.finish_and_clear();
    }
    if !quiet {
        let (lo, hi) = report.later_share_95;
        eprintln!(
            "{} runs: later won {}, earlier {}, ties {} (share of later wins {:.2}, 95% {:.2}–{:.2}); champion {}; {:.0} s; wrote {}",
            report.runs,
            report.later_wins,
            report.earlier_wins,
            report.ties,
            report.later_share,
            lo,
            hi,
            report.champion,
            report.wall_seconds,
            out.join("report").display()
        );
    }
    Ok(())
}
