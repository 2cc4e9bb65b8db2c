//! One simulation step at 100 to 100,000 creatures of evolved size (the 10-point, 13-segment
//! ladder with 4 live sensors), against the flat-array reference kernel, on 1 and 2 threads.
//! See docs/benchmarks.md for how to run them and the results on the project's machine.
//!
//! - `physics/ecs/N`: the ECS step with only the physics stages, in calls of [`BATCH`] steps
//!   (as `stickyfeet run` and a host with `steps_per_run > 1` step: the components are read at
//!   a call's first step and written at its last);
//! - `physics/ecs_each_step/N`: the same, one call per step (components read and written at
//!   every step, as a host that looks at every step sees it);
//! - `physics/kernel/N`: the same physics on plain arrays ([`sticky_feet::experiments::reference`]);
//! - `physics/kernel_guarded/N`: the kernel with the stability guard's shape test every 8 steps,
//!   as the ECS step runs it (`FlatWorld::guarded`): the ECS's work on plain arrays, so that
//!   `physics/ecs ÷ physics/kernel_guarded` is what the layout costs;
//! - `physics/ecs_staged/N`: `physics/ecs` with each physics stage its own system
//!   ([`PhysicsPass::Staged`], a host's default; the others run the fused pass, the headless
//!   runner's): what the stages as systems cost against one pass over the bodies;
//! - `physics/ecs_2_threads/N`: the ECS physics step on 2 threads, in calls of [`BATCH`];
//! - `full/ecs/N` and `full/ecs_2_threads/N`: every stage (grid, sensing, capture, mutated
//!   copies), the world evolving as it is stepped, in calls of [`BATCH`]; both cover the same
//!   steps, the [`WINDOW`] steps from the same state, over and over (see [`Window`]);
//! - `lone_ancestor/step`: the paper's starting world (`scenarios/lone_ancestor.ron`), in calls of
//!   [`BATCH`]; `lone_ancestor/step_staged` the same, staged.
//!
//! Throughput is in creature-steps: criterion's "elem/s" is creature-steps per second, and
//! every time is for one step (a call's time divided by its steps).

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sticky_feet::base::labels::PhysicsPass;
use sticky_feet::base::parallel::Parallelism;
use sticky_feet::experiments::reference::{FlatWorld, ladder_world, ladder_world_with};
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::headless::{Assembly, Simulation};

const SIZES: [usize; 4] = [100, 1_000, 10_000, 100_000];

/// Steps per call of `Simulation::step` in the batched benchmarks: what `stickyfeet run`
/// steps at a time in a tournament, its shortest calls (otherwise up to the next census, record
/// or checkpoint row, at most 10,000).
const BATCH: u64 = 100;

fn sizes() -> Vec<usize> {
    // STICKY_FEET_BENCH_MAX=10000 leaves out the largest world (it takes a minute to build).
    let max = std::env::var("STICKY_FEET_BENCH_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(usize::MAX);
    SIZES.into_iter().filter(|&n| n <= max).collect()
}

fn threads(sim: &mut Simulation, n: usize) {
    sim.world_mut()
        .insert_resource(Parallelism::with_threads(n));
}

fn configure<'a>(
    c: &'a mut Criterion,
    name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group
}

fn physics(c: &mut Criterion) {
    let mut group = configure(c, "physics");
    for n in sizes() {
        group.throughput(Throughput::Elements(n as u64));
        let mut sim = ladder_world(n, false, 1);
        sim.step(10);
        let mut flat = FlatWorld::from_world(sim.world_mut());
        group.bench_function(BenchmarkId::new("kernel", n), |b| b.iter(|| flat.step()));
        let mut guarded = FlatWorld::from_world(sim.world_mut()).guarded();
        group.bench_function(BenchmarkId::new("kernel_guarded", n), |b| {
            b.iter(|| guarded.step())
        });
        group.bench_function(BenchmarkId::new("ecs_each_step", n), |b| {
            b.iter(|| sim.step(1))
        });
        batched(&mut group, "ecs", n, &mut sim);
        let mut staged = ladder_world_with(n, false, 1, PhysicsPass::Staged);
        staged.step(10);
        batched(&mut group, "ecs_staged", n, &mut staged);
        if n >= 1_000 {
            threads(&mut sim, 2);
            batched(&mut group, "ecs_2_threads", n, &mut sim);
        }
    }
    group.finish();
}

fn full(c: &mut Criterion) {
    let mut group = configure(c, "full");
    for n in sizes() {
        group.throughput(Throughput::Elements(n as u64));
        for (name, threads) in [("ecs", 1), ("ecs_2_threads", 2)] {
            if threads > 1 && n < 1_000 {
                continue;
            }
            // An evolving world's cost drifts as it is stepped, and a faster run steps further
            // in the same time: so each run covers the same steps, WINDOW steps from the same
            // state (the same bits on any number of threads) over and over, the world built
            // afresh (untimed) whenever it has gone WINDOW steps.
            let mut window = Window::new(n, threads);
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter_custom(|iters| window.time(iters))
            });
        }
    }
    group.finish();
}

/// Steps of the full benchmarks' window: how far a world goes before it is built again.
const WINDOW: u64 = 500;

/// A ladder world of `n` creatures on `threads` threads, stepped within the first [`WINDOW`]
/// steps after its tenth.
struct Window {
    n: usize,
    threads: usize,
    sim: Simulation,
    done: u64,
}

impl Window {
    fn new(n: usize, threads: usize) -> Window {
        Window {
            n,
            threads,
            sim: Window::fresh(n, threads),
            done: 0,
        }
    }

    fn fresh(n: usize, count: usize) -> Simulation {
        let mut sim = ladder_world(n, true, 1);
        threads(&mut sim, count);
        sim.step(10);
        sim
    }

    /// The time of `iters` steps, in calls of at most [`BATCH`], the world built afresh
    /// (outside the time) when it reaches the window's end.
    fn time(&mut self, iters: u64) -> Duration {
        let mut total = Duration::ZERO;
        let mut left = iters;
        while left > 0 {
            if self.done == WINDOW {
                self.sim = Window::fresh(self.n, self.threads);
                self.done = 0;
            }
            let k = left.min(WINDOW - self.done);
            total += time_batches(&mut self.sim, k);
            self.done += k;
            left -= k;
        }
        total
    }
}

fn lone_ancestor(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/lone_ancestor.ron");
    let loaded = LoadedScenario::load(&path).expect("the lone-ancestor scenario loads");
    let mut sim = Simulation::from_scenario(&loaded);
    let mut group = configure(c, "lone_ancestor");
    group.throughput(Throughput::Elements(100));
    group.bench_function("step", |b| {
        b.iter_custom(|iters| time_batches(&mut sim, iters))
    });
    let mut staged =
        Simulation::from_scenario_with(&loaded, Assembly::with_pass(PhysicsPass::Staged));
    group.bench_function("step_staged", |b| {
        b.iter_custom(|iters| time_batches(&mut staged, iters))
    });
    group.finish();
}

/// Benchmarks `sim` stepped in calls of [`BATCH`] steps, timed per step.
fn batched(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    n: usize,
    sim: &mut Simulation,
) {
    group.bench_function(BenchmarkId::new(name, n), |b| {
        b.iter_custom(|iters| time_batches(sim, iters))
    });
}

/// The time of `iters` steps of `sim`, run in calls of [`BATCH`] (the last call shorter).
fn time_batches(sim: &mut Simulation, iters: u64) -> Duration {
    let start = std::time::Instant::now();
    let mut left = iters;
    while left > 0 {
        let k = left.min(BATCH);
        sim.step(k);
        left -= k;
    }
    start.elapsed()
}

criterion_group!(benches, physics, full, lone_ancestor);
criterion_main!(benches);
