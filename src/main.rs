//! `stickyfeet`: run Sticky Feet scenarios headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

use cli::pictures::Formats;

use sticky_feet::base::error::Error;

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
        after_help = "Writes DIR/summary.json; for an evolving world also census.csv, events.csv, types.csv (every type, one row each) and bodies.jsonl.gz (the bodies of founders, of types that reached 5 creatures and of those alive at the end; every body with --all-bodies or --record-every); energy.csv and energy_events.csv under the energy model (evolution.energy); positions.csv with --record-every; checkpoints/step_N.json at the end and every --checkpoint-every steps. At the end it draws world.png, lineage.png, captures.png, speed.png, energy.png and gallery.png (those the run has) and report.html, which shows them with the summary's figures (not with --no-pictures).\n\nExamples:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 200000 --seed 7 --checkpoint-every 50000 --out runs/seed7\n  stickyfeet run --resume runs/seed7/checkpoints/step_0000100000.json --steps 400000"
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
        /// Write a checkpoint every K steps (one is written at the end in any case).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        checkpoint_every: Option<u64>,
        /// Keep every type's body in bodies.jsonl.gz, not only those of types that mattered.
        #[arg(long)]
        all_bodies: bool,
        /// Every K steps, estimate one body's error per step by step doubling (one step of h
        /// against two of h/2, on copies: no result changes) into census.csv and summary.json.
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
        error_estimate_every: Option<u64>,
        /// Replace a run already in the output folder.
        #[arg(long)]
        force: bool,
        /// Draw no pictures or report.html at the end.
        #[arg(long)]
        no_pictures: bool,
        /// No progress bar or closing line, even on a terminal.
        #[arg(long)]
        quiet: bool,
        /// Threads for the stages (0, the default: one per core). Worlds under 4,096 points use
        /// one; the results are the same whatever the number.
        #[arg(long, value_name = "N", default_value_t = 0, value_parser = parse_threads)]
        threads: usize,
    },
    /// Run one scenario over many seeds in parallel, each in DIR/seed_NNNN; resumable, shardable.
    #[command(
        after_help = "Seeds are FIRST .. FIRST+RUNS-1. A run whose summary.json exists is skipped, so running the\nsame command again resumes an interrupted batch. --shard I/N runs every N-th seed from the I-th\n(for a cluster job array or GNU parallel on several machines, all writing to one DIR or to DIRs\nmerged later by copying their seed_NNNN folders together); --merge only rewrites DIR/batch.csv,\none row per finished run: seed,steps,population,captures,births,placement_failures,types_ever,\nlive_types,top_type,top_name,top_count,top_points,top_segments,state_hash,wall_seconds.\n\nExamples:\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 10 --steps 100000 --out runs/batch\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 100 --steps 100000 --shard 3/8 --out runs/batch\n  stickyfeet batch scenarios/lone_ancestor.ron --runs 100 --steps 100000 --out runs/batch --merge"
    )]
    Batch {
        scenario: PathBuf,
        /// Number of seeds (at most 1,000,000).
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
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
        #[arg(long, value_parser = parse_threads)]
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
        after_help = "The scenario's evolution must have `rule: Contest` (a captured creature is moved to a free\nplace; captures of other types are counted) or `rule: Tournament` (the winner is copied, the\nloser removed, until one type is left or the steps run out). Entries default to 50 copies under\nthe contest rule; `creature: \"runs/x/types.csv#N\"` takes type N of a run. Writes DIR/summary.json\nwith a `contest` section, and the rest of `run`'s outputs, its pictures included (not with\n--no-pictures).\n\nExample:\n  stickyfeet contest scenarios/contest.ron --seed 2 --out runs/contest"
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
        /// Draw no pictures or report.html at the end.
        #[arg(long)]
        no_pictures: bool,
        #[arg(long)]
        quiet: bool,
        /// Threads for the stages (0, the default: one per core); the results do not depend on it.
        #[arg(long, value_name = "N", default_value_t = 0, value_parser = parse_threads)]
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
  stickyfeet tournament runs/batch --steps 100000 --out runs/batch-tournament
  stickyfeet tournament runs/batch --group 5 --copies 10 --steps 50000 --out runs/t5"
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
        #[arg(long, value_parser = parse_threads)]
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

--phase runs|contests|tournament|report does one phase, --shard I/N its every N-th unit from the
I-th (for a cluster's job array or GNU parallel; see docs/cluster.md); a phase whose inputs have
not finished refuses and names them. A sharded tournament plays its first-tier groups; the final is
played by the tournament phase without --shard. --status shows each phase's progress (PATH: FILE
with --out, or the replication's folder).

Examples:
  stickyfeet replicate scenarios/replication.ron --out runs/replication
  stickyfeet replicate scenarios/replication.ron --runs 4 --steps 100000 --contest-steps 20000 --tournament-steps 20000 --out runs/small
  stickyfeet replicate scenarios/replication.ron --out runs/replication --phase runs --shard 3/10
  stickyfeet replicate runs/replication --status"
    )]
    Replicate {
        /// The replication file (with --status: or the replication's folder).
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// Do only this phase: runs, contests, tournament or report.
        #[arg(long, value_parser = sticky_feet::experiments::phase::Phase::parse)]
        phase: Option<sticky_feet::experiments::phase::Phase>,
        /// With --phase: only shard I of N (1-based) of its units, e.g. 2/4.
        #[arg(long, requires = "phase", value_parser = sticky_feet::experiments::batch::Shard::parse)]
        shard: Option<sticky_feet::experiments::batch::Shard>,
        /// Show what each phase has done and what is missing; runs nothing.
        #[arg(long, conflicts_with_all = ["phase", "shard"])]
        status: bool,
        /// Runs instead of the file's `runs` (the paper: 100; at most 100,000).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        runs: Option<u64>,
        /// Steps per run instead of the file's (the paper: 2,000,000).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        steps: Option<u64>,
        /// Steps per contest instead of the file's.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        contest_steps: Option<u64>,
        /// Step cap of a tournament encounter instead of the file's.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        tournament_steps: Option<u64>,
        /// Output folder; default runs/<name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worlds run at once; default: the number of cores.
        #[arg(long, value_parser = parse_threads)]
        jobs: Option<usize>,
        #[arg(long)]
        quiet: bool,
    },
    /// The same study under several rules (the paper's future work), and a tournament across them.
    #[command(
        after_help = "Each FILE is a replication file, one arm of the study: its world scenario switches a rule on\n(scenarios/study_energy.ron: the energy model; study_mating.ron: sexual reproduction;\nstudy_torsion.ron: torsional springs) or leaves the paper's world (scenarios/study_paper.ron).\nFor each arm, DIR/<arm>/ holds the whole replication (runs, contests under the paper's contest\nrule, tournament, report/), and its runs' final winners are measured alone (points, segments,\nlive sensors, hinges, speed, sensor turn; the first step at which a kept type turns towards a\nheart). Then every arm's final winners meet in\nDIR/cross/ (the first arm's tournament settings). DIR/report.md and DIR/study.json give each\nfigure with its 95% interval and each arm's difference from the first (its p-value, and Holm's\ncorrection over the measures); DIR/winners.csv one row per run. Everything finished is kept, so\nrunning it again resumes.\n\n--phase runs|contests|tournament|report [--shard I/N] does one phase of every arm (the tournament\nphase: each arm's and the cross-rule tournament's groups; without --shard their finals too), as\n`replicate --phase` does (docs/cluster.md). Much below 10 runs of 400,000 steps most runs keep their leading type\n(\"same type\" ties, no contest) and the figures are empty: the first example only tries it.\n\nExamples:\n  stickyfeet study scenarios/study_paper.ron scenarios/study_energy.ron --runs 2 --steps 20000 --contest-steps 5000 --tournament-steps 5000 --out runs/study-small\n  stickyfeet study scenarios/study_paper.ron scenarios/study_energy.ron --out runs/study"
    )]
    Study {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Do only this phase: runs, contests, tournament or report.
        #[arg(long, value_parser = sticky_feet::experiments::phase::Phase::parse)]
        phase: Option<sticky_feet::experiments::phase::Phase>,
        /// With --phase: only shard I of N (1-based) of its units, e.g. 2/4.
        #[arg(long, requires = "phase", value_parser = sticky_feet::experiments::batch::Shard::parse)]
        shard: Option<sticky_feet::experiments::batch::Shard>,
        /// Runs per arm instead of the files' (the paper: 100; at most 100,000).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        runs: Option<u64>,
        /// Steps per run instead of the files' (the paper: 2,000,000).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        steps: Option<u64>,
        /// Steps per contest instead of the files'.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        contest_steps: Option<u64>,
        /// Step cap of a tournament encounter instead of the files'.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        tournament_steps: Option<u64>,
        /// Output folder; default runs/study.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worlds run at once; default: the number of cores.
        #[arg(long, value_parser = parse_threads)]
        jobs: Option<usize>,
        #[arg(long)]
        quiet: bool,
    },
    /// Measure bodies alone: speed, heading, and how far their sensors turn them towards a heart.
    #[command(
        after_help = "PATH is a creature file, a run folder (its types.csv and summary.json), a checkpoint, or an\noriginal program's creature file (one row per species, its first creature; --per-creature: one\nrow per creature of a checkpoint or an original file).
Columns: type, name, alive (at the end of the run), points, segments, speed (centre-of-mass
displacement per 1,000 steps over the second half of --steps), pace (path length per 1,000
steps, in chords of 50), heading (direction of that displacement from the heart→mouth direction
averaged over the same steps on the circle, degrees in (-180, 180]: 0 mouth first, ±180 tail
first; as the figures measured from the original are), sensor_turn (degrees closer to a heart
placed at its first live sensor after 300 steps; blank: no live sensor).

Examples:
  stickyfeet speed assets/creatures/ancestor.ron
  stickyfeet speed runs/demo --top 5
  stickyfeet speed tests/data/turk-files/run24-creatures_2000000.txt --per-creature"
    )]
    Speed {
        path: PathBuf,
        /// Steps each body is simulated alone.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// For a run: the most numerous types alive at the end (and the founders).
        #[arg(long, default_value_t = 10)]
        top: usize,
        /// One row per creature (of a checkpoint or an original file), not per type.
        #[arg(long)]
        per_creature: bool,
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
        /// Read a creature whose mouth sits on its heart without its mouth (by default it is kept
        /// there, as the original has it; the scenario written says `preset: Original`).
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
        after_help = "PATH is a run folder (its positions.csv frame at --step, default the last; else its checkpoint\nat that step) or a checkpoint file. One colour per type (food grey); --sensors draws where each\nsensor looks; trails are the hearts' paths over the last --trail recorded frames (0: none).\nThe file's extension picks the format: .svg or .png.\n\nExamples:\n  stickyfeet render runs/demo --out last.png\n  stickyfeet render runs/demo --step 100000 --sensors --trail 0 --out step100000.svg\n  stickyfeet render runs/demo/checkpoints/step_0000200000.json --out step200000.png"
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
        after_help = "Writes DIR/lineage, DIR/captures and DIR/speed, each as .svg and .png (or --format). The\nlineage plot nests each type's band inside its parent's; populations are rebuilt from types.csv\nand events.csv. The speed plot measures the most numerous type with a mouth, alone. A contest or\ntournament has only the captures plot (of other types, per census interval, from census.csv).\n\nExample:\n  stickyfeet plot runs/demo --out runs/demo/plots"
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
        after_help = "The run must have recorded positions (run --record-every K). The page has play/pause,\nspeed, a scrubber, trails and sensors on or off, and shows a clicked creature's type, parent and\nparameters; it needs no network. Open it with any browser; FILE#frame=K opens it paused at frame K.\n\nExample:\n  stickyfeet run scenarios/lone_ancestor.ron --steps 100000 --record-every 500 --out runs/short\n  stickyfeet replay runs/short --out short.html"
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
    /// Watch a world live in a window: run, pause, step, inspect (the `viewer` feature).
    #[cfg(not(feature = "viewer"))]
    #[command(
        disable_help_flag = true,
        after_help = "This build has no window: build it with the `viewer` feature (it needs OpenGL and a display):\n  cargo build --release --locked --features viewer\nthen ./target/release/stickyfeet view scenarios/lone_ancestor.ron. Without it: render, gallery and\nreplay draw a run (docs/cli.md#stickyfeet-view)."
    )]
    View {
        /// Anything `view` takes; this build only says how to get it.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
        args: Vec<String>,
    },
    /// Watch a world live in a window: run, pause, step, inspect (the `viewer` feature).
    #[cfg(feature = "viewer")]
    #[command(
        after_help = "PATH is a scenario (.ron), a checkpoint (.json, going on as run --resume would) or a run\nfolder (its last checkpoint). Frames, worlds and creatures are written to --out, under new names.\nIt needs a display; on a machine without one, run it under Xvfb (xvfb-run).\n\nKeys:\n  space  run / pause          s  single step         f  fast (no drawing between steps)\n      x  sensors              t  trails              d  info overlay\n      p  save a PNG frame     w  write the world (checkpoint and original-format file)\n      r  read creatures       i  back to the initial world\n      e  export the selected creature   c  follow it   0  fit the whole world\n    h ?  help                 q  quit\nClick a creature to select it; drag to pan, wheel to zoom.\n\nExamples:\n  stickyfeet view scenarios/lone_ancestor.ron\n  stickyfeet view runs/lone_ancestor --steps-per-frame 100\n  stickyfeet view scenarios/lone_ancestor.ron --until 5000 --screenshot frame.png"
    )]
    View {
        path: PathBuf,
        /// Seed instead of the scenario's (not with a checkpoint, which carries its generator).
        #[arg(long)]
        seed: Option<u64>,
        /// Threads for the simulation (0: every core).
        #[arg(long, default_value_t = 1, value_parser = parse_threads)]
        threads: usize,
        /// Steps per frame; default: as many as fit about 12 ms of each frame.
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
        steps_per_frame: Option<u32>,
        /// Start paused.
        #[arg(long)]
        paused: bool,
        /// Run to step N, then pause.
        #[arg(long, value_name = "N")]
        until: Option<u64>,
        /// Once paused (at --until, if given), save the window as this PNG (and a .json beside it
        /// saying what it shows), then quit.
        #[arg(long, value_name = "FILE")]
        screenshot: Option<PathBuf>,
        /// Folder for frames (p), worlds (w) and creatures (e).
        #[arg(long, default_value = "view")]
        out: PathBuf,
        /// Window size in points, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x800", value_parser = parse_size)]
        size: (f32, f32),
        /// Start with the sensors drawn (x).
        #[arg(long)]
        sensors: bool,
        /// Start with the trails drawn (t).
        #[arg(long)]
        trails: bool,
        /// Start with creature ID selected and followed.
        #[arg(long, value_name = "ID")]
        select: Option<u64>,
    },
    /// Work-precision report: every integrator at a sweep of dt on five one-body problems, error against run time.
    #[command(
        after_help = "Problems: ancestor and evolved (crawling, the original's physics), smooth (the evolved body\nwithout friction: no switches) and undamped (unactuated, kicked, energy conserved). Each integrator\nruns at dt = 1.6, 0.8, ..., 0.1/64 (or --dts) against RK4 with switch times at 1/16 of the finest\ndt. Writes DIR/accuracy.md (fitted orders, comparison with the original at dt = 0.1, every run,\nthe recommendation), DIR/accuracy.csv (one row per run: errors, energy\ndrift, crawl-speed error, cost in force evaluations and in µs; docs/cli.md lists its columns), DIR/accuracy.json, and DIR/accuracy-PROBLEM.svg/.png\n(log-log error against run time). Run times are wall-clock: run it on an idle machine.\n\nExample:\n  stickyfeet accuracy --out docs/accuracy"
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
    /// Check scenario, creature and replication files and run folders without running anything.
    #[command(
        after_help = "A run folder is checked whole: its checkpoints load, its tables hold every row its last\ncheckpoint records, its census ends at its summary's step, no temporary file is left in a\nfinished run, no other command is writing it; each problem says what to do.\n\nExamples:\n  stickyfeet check scenarios/lone_ancestor.ron assets/creatures/ancestor.ron\n  stickyfeet check runs/demo"
    )]
    Check {
        /// Scenario, creature or replication files, or run folders (a file with a `population`
        /// is taken as a scenario).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// `--threads` and `--jobs`: a count of at most 1,024 (more threads than that would only wait on
/// each other; a mistyped 100000 would take minutes to start).
fn parse_threads(text: &str) -> Result<usize, String> {
    let n: usize = text
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number"))?;
    if n > 1024 {
        return Err(format!(
            "{n} is more than 1024; give the number of cores or fewer"
        ));
    }
    Ok(n)
}

/// What `view` says in a build without the `viewer` feature.
#[cfg(not(feature = "viewer"))]
const VIEW_NOT_BUILT: &str = "`view` is not in this build: it needs the `viewer` feature (eframe, OpenGL, a display). Build it with `cargo build --release --locked --features viewer` and run ./target/release/stickyfeet view PATH; without a window, `render`, `gallery` and `replay` draw a run";

/// `WIDTHxHEIGHT`, both positive.
#[cfg(feature = "viewer")]
fn parse_size(text: &str) -> Result<(f32, f32), String> {
    let bad = || format!("`{text}` is not a size: give WIDTHxHEIGHT in points, e.g. 1280x800");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (f32, f32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if w >= 200.0 && h >= 150.0 && w.is_finite() && h.is_finite() {
        Ok((w, h))
    } else {
        Err(format!(
            "`{text}` is too small: a window needs at least 200x150 points"
        ))
    }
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
            all_bodies,
            error_estimate_every,
            force,
            no_pictures,
            quiet,
            threads,
        } => {
            let outputs = cli::run::Overrides {
                steps,
                seed,
                record_every,
                census_every,
                checkpoint_every,
                all_bodies,
                error_estimate_every,
            };
            let how = cli::run::How {
                force,
                pictures: !no_pictures,
                quiet,
                threads,
            };
            cli::run::run(scenario, resume, outputs, out, how)
        }
        Command::Check { files } => cli::check::check(&files),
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
        } => cli::batch::batch(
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
            no_pictures,
            quiet,
            threads,
        } => {
            let how = cli::run::How {
                force,
                pictures: !no_pictures,
                quiet,
                threads,
            };
            cli::contest::contest(scenario, steps, seed, out, how)
        }
        Command::Speed {
            path,
            steps,
            top,
            per_creature,
        } => cli::speed::speed(&path, steps, top, per_creature),
        Command::Tournament {
            source,
            group,
            copies,
            steps,
            seed,
            out,
            jobs,
            quiet,
        } => cli::contest::tournament(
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
            phase,
            shard,
            status,
            runs,
            steps,
            contest_steps,
            tournament_steps,
            out,
            jobs,
            quiet,
        } => cli::replicate::replicate(
            &file,
            sticky_feet::experiments::replication::Overrides {
                runs,
                steps,
                contest_steps,
                tournament_steps,
            },
            out,
            cli::replicate::Which {
                phase,
                shard,
                status,
            },
            jobs,
            quiet,
        ),
        Command::Study {
            files,
            phase,
            shard,
            runs,
            steps,
            contest_steps,
            tournament_steps,
            out,
            jobs,
            quiet,
        } => cli::replicate::study(
            &files,
            sticky_feet::experiments::replication::Overrides {
                runs,
                steps,
                contest_steps,
                tournament_steps,
            },
            out,
            cli::replicate::Which {
                phase,
                shard,
                status: false,
            },
            jobs,
            quiet,
        ),
        Command::Import {
            file,
            out,
            drop_mouth_on_heart,
            force,
        } => cli::import::import(&file, out, drop_mouth_on_heart, force),
        Command::Export { path, out } => cli::import::export(&path, out),
        #[cfg(not(feature = "viewer"))]
        Command::View { .. } => Err(Error::Usage(VIEW_NOT_BUILT.into())),
        #[cfg(feature = "viewer")]
        Command::View {
            path,
            seed,
            threads,
            steps_per_frame,
            paused,
            until,
            screenshot,
            out,
            size,
            sensors,
            trails,
            select,
        } => cli::view::view(
            &path,
            seed,
            threads,
            &sticky_feet::viewer::app::ViewOptions {
                steps_per_frame,
                paused,
                until,
                screenshot,
                out_dir: out,
                size,
                sensors,
                trails,
                select,
            },
        ),
        Command::Render {
            path,
            step,
            out,
            sensors,
            trail,
            scale,
        } => cli::pictures::render(&path, step, &out, sensors, trail, scale),
        Command::Gallery {
            path,
            out,
            top,
            columns,
            sensors,
        } => cli::pictures::gallery(&path, &out, top, columns as usize, sensors),
        Command::Plot { run, out, format } => cli::pictures::plot(&run, out, format),
        Command::Replay {
            run,
            out,
            max_frames,
        } => cli::pictures::replay(&run, &out, max_frames),
        Command::Accuracy {
            out,
            horizon,
            dts,
            problems,
            min_seconds,
        } => cli::accuracy::accuracy(&out, horizon, dts, problems, min_seconds),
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
