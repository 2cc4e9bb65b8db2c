//! The ECS physics step against the flat-array kernel, as the minimum of many short rounds taken
//! in turn: steadier than criterion's means on a virtual machine whose speed moves from minute to
//! minute (docs/benchmarks.md, "The machine, and how to read a figure").
//!
//! ```sh
//! cargo bench --bench ratio                 # 100, 10,000 and 100,000 ladders
//! cargo bench --bench ratio -- 10000        # the sizes given
//! ```
//!
//! For each size: the world of `ladder_world(N)` after 10 steps; then 15 rounds, each stepping
//! the kernel, the guarded kernel (the guard's shape test every 8 steps, as the ECS step runs
//! it) and the ECS physics (in calls of at most 100 steps) the same number of steps; each one's
//! best time per step, and the ECS's over each kernel's. The three start from the same state and
//! step the same steps.

use std::time::Instant;

use sticky_feet::experiments::reference::{FlatWorld, ladder_world};

/// Rounds per size; the best of each is kept.
const ROUNDS: usize = 15;

fn main() {
    let mut sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![100, 10_000, 100_000];
    }
    println!("creatures  kernel µs  guarded µs  ecs µs  ecs÷kernel  ecs÷guarded");
    for n in sizes {
        let mut sim = ladder_world(n, false, 1);
        sim.step(10);
        let mut kernel = FlatWorld::from_world(sim.world_mut());
        let mut guarded = FlatWorld::from_world(sim.world_mut()).guarded();
        // About 0.1 s of stepping per round and kind; a multiple of 8, so that each round has
        // its share of the guard's tests.
        let steps = (2_400_000 / n as u64).clamp(8, 5_000) / 8 * 8;
        let time = |f: &mut dyn FnMut()| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() / steps as f64
        };
        let mut best = [f64::MAX; 3];
        for _ in 0..ROUNDS {
            let k = time(&mut || (0..steps).for_each(|_| kernel.step()));
            let g = time(&mut || (0..steps).for_each(|_| guarded.step()));
            let e = time(&mut || {
                let mut left = steps;
                while left > 0 {
                    let call = left.min(100);
                    sim.step(call);
                    left -= call;
                }
            });
            for (b, t) in best.iter_mut().zip([k, g, e]) {
                *b = b.min(t);
            }
        }
        let [k, g, e] = best;
        println!(
            "{n:>9}  {:>9.1}  {:>10.1}  {:>6.1}  {:>10.3}  {:>11.3}",
            k * 1e6,
            g * 1e6,
            e * 1e6,
            e / k,
            e / g
        );
    }
}
