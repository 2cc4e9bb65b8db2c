//! The evolved world, stage by stage: seed 3 of `scenarios/lone_ancestor.ron` at step 2,000,000
//! (the main job's last checkpoint, committed as `benches/data/`), and a 10,000-creature world
//! made from it (10 × 10 copies side by side in a world 10 times as wide and as high: the same
//! density, the same bodies), on one thread.
//!
//! ```sh
//! cargo bench --bench evolved                          # both worlds
//! cargo bench --bench evolved -- 100                   # the worlds of the sizes given (100, 10000)
//! cargo bench --bench evolved -- 100 --steps 3000 --rounds 1   # one pass (for callgrind)
//! cargo bench --bench evolved --features sensing-stats # and what each full reading looked at
//! ```
//!
//! Each round restores the world from the checkpoint (untimed), steps it 100 steps to warm up,
//! then times `--steps` steps (default 2,000 at 100 creatures, 200 at 10,000) in calls of 100,
//! with a clock read between the stages of every step. It prints each stage's best time over
//! the rounds (default 5) per step, and per unit of its work: sensing per live sensor (one that
//! can fire), the body pass per segment, the grid rebuild per organ in the grids, capture per
//! mouth. The rounds step the same steps from the same state, so the best of them is the
//! machine's noise taken out, not a faster part of the run.

use std::io::Read;
use std::path::Path;
use std::time::Instant;

use bevy_ecs::prelude::*;
use sticky_feet::base::parallel::Parallelism;
use sticky_feet::base::torus::Torus;
use sticky_feet::body::{Organs, Segments, Sensors};
use sticky_feet::evolution::sensing_stats;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::sim::headless::Simulation;
use sticky_feet::sim::schedule::{SimulationStep, StickyFeetSystems};

/// The committed checkpoint.
const CHECKPOINT: &str = "benches/data/lone_ancestor_seed3_step2000000.json.gz";

/// The stages timed, in step order: the sets of [`StickyFeetSystems::ALL`].
const STAGES: [&str; 6] = [
    "body pass",
    "grid",
    "sensing",
    "capture",
    "reproduction",
    "clock",
];

/// The clock read at each stage boundary, and each stage's time summed since the last reset.
#[derive(Resource, Default)]
struct StageClock {
    last: Option<Instant>,
    seconds: [f64; STAGES.len()],
}

/// The system that reads the clock at the start of stage `I` (`I` = 0: the step's start), and
/// adds the time since the last read to stage `I − 1`.
fn boundary<const I: usize>(mut clock: ResMut<StageClock>) {
    let now = Instant::now();
    if I > 0
        && let Some(last) = clock.last
    {
        clock.seconds[I - 1] += (now - last).as_secs_f64();
    }
    clock.last = (I < STAGES.len()).then_some(now);
}

/// Adds the clock's systems between the step's stages.
fn time_stages(sim: &mut Simulation) {
    use StickyFeetSystems as S;
    let app = sim.app_mut();
    app.world_mut().init_resource::<StageClock>();
    app.add_systems(
        SimulationStep,
        (
            boundary::<0>.before(S::StepBodies),
            boundary::<1>.after(S::StepBodies).before(S::GridRebuild),
            boundary::<2>.after(S::GridRebuild).before(S::Sensing),
            boundary::<3>.after(S::Sensing).before(S::Capture),
            boundary::<4>.after(S::Capture).before(S::Reproduction),
            boundary::<5>.after(S::Reproduction).before(S::Clock),
            boundary::<6>.after(S::Clock),
        )
            .chain(),
    );
}

/// The committed checkpoint, read.
fn load() -> Checkpoint {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(CHECKPOINT);
    let file = std::fs::File::open(&path).expect("the committed checkpoint opens");
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .expect("the committed checkpoint decompresses");
    Checkpoint::from_json(&text, &path).expect("the committed checkpoint loads")
}

/// `checkpoint`'s world `k` × `k` times over: copy (i, j) shifted by (i × width, j × height) in
/// a world `k` times as wide and as high, with ids of its own; each type as many times alive.
/// The copies are the same bodies in the same places, so the large world starts as the small
/// one tiled, and goes its own way as captures draw on its one random generator.
fn tiled(checkpoint: &Checkpoint, k: usize) -> Checkpoint {
    let mut out = checkpoint.clone();
    let world = checkpoint.scenario.world;
    out.scenario.world = Torus {
        width: world.width * k as f64,
        height: world.height * k as f64,
    };
    let copies = (k * k) as u64;
    out.next_id = checkpoint.next_id * copies;
    for t in out.types.values_mut() {
        t.alive *= copies;
        t.peak = t.peak.max(t.alive);
    }
    out.creatures.clear();
    for copy in 0..copies {
        let shift = glam::DVec2::new(
            (copy as usize % k) as f64 * world.width,
            (copy as usize / k) as f64 * world.height,
        );
        for c in &checkpoint.creatures {
            let mut c = c.clone();
            c.id += copy * checkpoint.next_id;
            // A body that lies across the small world's seam is taken whole (each point
            // next to the first, its previous position next to it), then shifted and wrapped
            // into the large world.
            let origin = c.points[0].point.position;
            for p in &mut c.points {
                let at = origin + world.minimum_image(p.point.position - origin);
                let was = at + world.minimum_image(p.point.previous - p.point.position);
                p.point.position = out.scenario.world.wrap(at + shift);
                p.point.previous = out.scenario.world.wrap(was + shift);
            }
            out.creatures.push(c);
        }
    }
    out.validate()
        .expect("the tiled world is a valid checkpoint");
    out
}

/// What one round's steps did: each stage's time, and the work it did, summed over the steps.
#[derive(Default, Clone, Copy)]
struct Work {
    sensors: f64,
    segments: f64,
    organs: f64,
    mouths: f64,
}

/// The live sensors (those that can fire), segments, hearts and mouths of `sim` now.
fn work_now(sim: &mut Simulation) -> Work {
    let world = sim.world_mut();
    let mut work = Work::default();
    let mut q = world.query::<(&Sensors, &Segments, &Organs)>();
    for (sensors, segments, organs) in q.iter(world) {
        work.sensors += sensors.0.iter().flatten().filter(|s| s.can_fire()).count() as f64;
        work.segments += segments.0.len() as f64;
        work.organs +=
            f64::from(u8::from(organs.heart.is_some()) + u8::from(organs.mouth.is_some()));
        work.mouths += f64::from(u8::from(organs.mouth.is_some()));
    }
    work
}

/// One round: `checkpoint` restored, warmed up, then `steps` steps timed stage by stage.
/// Returns each stage's seconds per step, and the mean work per step.
fn round(checkpoint: &Checkpoint, steps: u64) -> ([f64; STAGES.len()], Work) {
    let mut sim = checkpoint.restore();
    sim.world_mut()
        .insert_resource(Parallelism::with_threads(1));
    time_stages(&mut sim);
    let start = sim.steps_done();
    sim.step(100);
    assert_eq!(
        sim.steps_done(),
        start + 100,
        "the world stopped: {:?}",
        sim.instability()
    );
    let before = work_now(&mut sim);
    *sim.world_mut().resource_mut::<StageClock>() = StageClock::default();
    let _ = sensing_stats::take();
    let mut left = steps;
    while left > 0 {
        let call = left.min(100);
        sim.step(call);
        left -= call;
    }
    let after = work_now(&mut sim);
    let clock = sim.world().resource::<StageClock>();
    let per_step = clock.seconds.map(|s| s / steps as f64);
    let mean = |a: f64, b: f64| 0.5 * (a + b);
    let work = Work {
        sensors: mean(before.sensors, after.sensors),
        segments: mean(before.segments, after.segments),
        organs: mean(before.organs, after.organs),
        mouths: mean(before.mouths, after.mouths),
    };
    (per_step, work)
}

/// The value after `flag` among the arguments, if given.
fn option(args: &[String], flag: &str) -> Option<u64> {
    let at = args.iter().position(|a| a == flag)?;
    args.get(at + 1)?.parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps_given = option(&args, "--steps");
    let rounds = option(&args, "--rounds").unwrap_or(5).max(1);
    let mut sizes: Vec<usize> = args
        .iter()
        .enumerate()
        .filter(|(i, _)| *i == 0 || !args[i - 1].starts_with("--"))
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![100, 10_000];
    }
    let base = load();
    for n in sizes {
        let k = ((n as f64 / base.creatures.len() as f64).sqrt().round() as usize).max(1);
        let checkpoint = if k == 1 {
            base.clone()
        } else {
            tiled(&base, k)
        };
        let creatures = checkpoint.creatures.len();
        let steps = steps_given.unwrap_or(if creatures > 1_000 { 200 } else { 2_000 });
        let mut best = [f64::MAX; STAGES.len()];
        let mut work = Work::default();
        for _ in 0..rounds {
            let (times, w) = round(&checkpoint, steps);
            for (b, t) in best.iter_mut().zip(times) {
                *b = b.min(t);
            }
            work = w;
        }
        report(creatures, steps, rounds, &best, &work);
    }
}

/// Prints one world's table: each stage's best µs per step, its share, and its cost per unit.
fn report(creatures: usize, steps: u64, rounds: u64, best: &[f64], work: &Work) {
    let total: f64 = best.iter().sum();
    println!(
        "{creatures} creatures (seed 3 at step 2,000,000{}), {steps} steps, best of {rounds} rounds; \
         per step: {:.0} live sensors, {:.0} segments, {:.0} organs, {:.0} mouths",
        if creatures > 100 { ", tiled" } else { "" },
        work.sensors,
        work.segments,
        work.organs,
        work.mouths
    );
    println!("  stage          µs/step  share  ns per unit");
    for (i, (name, t)) in STAGES.iter().zip(best).enumerate() {
        let unit = match i {
            0 => Some((work.segments, "segment-step")),
            1 => Some((work.organs, "organ-step")),
            2 => Some((work.sensors, "sensor-step")),
            3 => Some((work.mouths, "mouth-step")),
            _ => None,
        };
        let per = unit.map_or(String::new(), |(u, what)| {
            format!("{:>8.1} per {what}", t * 1e9 / u.max(1.0))
        });
        println!(
            "  {name:<13} {:>8.2}  {:>4.1} %  {per}",
            t * 1e6,
            100.0 * t / total
        );
    }
    println!(
        "  all            {:>8.2}           {:>8.1} per creature-step",
        total * 1e6,
        total * 1e9 / creatures as f64
    );
    if let Some(s) = sensing_stats::take() {
        // The last round's counts.
        let per = |x: u64| x as f64 / steps as f64;
        let reads = s.reads.max(1) as f64;
        println!(
            "  sensing per step: {:.1} probes, {:.1} kept, {:.1} kept after changes near, {:.1} read in full \
             ({:.1} % firing); per full reading {:.2} cells, {:.2} candidates ({:.2} own), {:.3} inside",
            per(s.probes),
            per(s.kept),
            per(s.kept_after_changes),
            per(s.reads),
            100.0 * s.firing as f64 / reads,
            s.cells as f64 / reads,
            s.candidates as f64 / reads,
            s.own as f64 / reads,
            s.inside as f64 / reads,
        );
        println!(
            "  full readings per step: {:.1} bound lost ({:.1} of them to the parts' travel alone), \
             {:.1} parts came or went near, {:.1} parts moved, {:.1} not kept",
            per(s.lost_bound),
            per(s.lost_to_travel),
            per(s.lost_to_changes),
            per(s.lost_to_moved),
            per(s.unheld),
        );
    }
}
