//! How many threads the stages may use, and how they share a pass over the creatures.
//!
//! Every creature's arithmetic runs over its own components in its own order (points by local
//! index, segments in file order), and no creature's stage reads another's state being written,
//! so the result does not depend on the order of the ECS tables or on how the creatures are
//! shared among threads: a resumed run and a run on any number of threads give the same bits as
//! one straight run on one.

use std::sync::Arc;

use bevy_ecs::prelude::*;

/// Runs of items per thread in a parallel stage: enough that the runs' uneven costs even out
/// (the thread that finishes first takes the next), few enough that handing them out costs
/// little (measured in docs/benchmarks.md).
const RUNS_PER_THREAD: usize = 16;

/// How many threads the stages may use, and from what size of world. Results are the same
/// whatever the number (see the module docs).
#[derive(Resource, Clone)]
pub struct Parallelism {
    threads: usize,
    /// Worlds with fewer live points than this run on one thread (handing work to other threads
    /// costs more than a small world's whole step).
    pub min_points: usize,
    pool: Option<Arc<rayon::ThreadPool>>,
    /// Whether the machine has a core for every thread (see [`Parallelism::install_warm`]).
    cores_enough: bool,
}

impl std::fmt::Debug for Parallelism {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Parallelism")
            .field("threads", &self.threads)
            .field("min_points", &self.min_points)
            .finish()
    }
}

impl Default for Parallelism {
    /// One thread.
    fn default() -> Self {
        Parallelism {
            threads: 1,
            min_points: 4096,
            pool: None,
            cores_enough: true,
        }
    }
}

impl Parallelism {
    /// Up to `threads` threads (0: one per core), in a pool of this world's own. Falls back to
    /// one thread if the pool cannot be made.
    pub fn with_threads(threads: usize) -> Parallelism {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = if threads == 0 { cores } else { threads };
        let pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("sticky-feet-{i}"))
                    .build()
                    .ok()
            })
            .flatten()
            .map(Arc::new);
        Parallelism {
            threads: if pool.is_some() { threads } else { 1 },
            pool,
            cores_enough: threads <= cores,
            ..Parallelism::default()
        }
    }

    /// Runs `f` on one of the pool's threads (or here, without a pool). Stepping a world inside
    /// it lets the thread that runs the sequential stages take part in the parallel ones, so a
    /// pool of N threads keeps N cores busy, not N + 1 threads on N cores.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) => pool.install(f),
            None => f(),
        }
    }

    /// As [`Parallelism::install`], and while `f` runs on a world of `points` live points that
    /// is large enough to use the other threads, they poll for work instead of going to sleep
    /// between the parallel stages.
    ///
    /// A pool thread that finds no work soon goes to sleep, and waking it costs more than a
    /// small parallel stage (docs/benchmarks.md): a step has several parallel stages with
    /// sequential ones between, so each would pay for a wake-up. Polling costs the
    /// other cores their idle time during `f`, nothing else; it is not done when the pool has
    /// more threads than the machine has cores (polling threads would take the cores from the
    /// one doing the work).
    pub fn install_warm<R: Send>(&self, points: usize, f: impl FnOnce() -> R + Send) -> R {
        match self.pool_for(points) {
            Some(pool) if self.cores_enough => pool.install(|| warm_helpers(self.threads, f)),
            _ => self.install(f),
        }
    }

    /// Threads the stages may use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The pool to use for a world of `points` live points, if more than one thread pays.
    fn pool_for(&self, points: usize) -> Option<&rayon::ThreadPool> {
        self.pool.as_deref().filter(|_| points >= self.min_points)
    }

    /// `out[i] = f(i)` for `i < n`, in parallel when the world (`points`) is large enough.
    pub fn map_into<T: Send + Default + Clone>(
        &self,
        points: usize,
        n: usize,
        out: &mut Vec<T>,
        f: impl Fn(usize) -> T + Sync,
    ) {
        out.clear();
        out.resize(n, T::default());
        match self.pool_for(points) {
            None => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = f(i);
                }
            }
            Some(pool) => {
                use rayon::prelude::*;
                let chunk = n.div_ceil(self.threads * RUNS_PER_THREAD).max(64);
                pool.install(|| {
                    out.par_chunks_mut(chunk)
                        .enumerate()
                        .for_each(|(c, slice)| {
                            for (j, o) in slice.iter_mut().enumerate() {
                                *o = f(c * chunk + j);
                            }
                        })
                });
            }
        }
    }
}

/// Runs `f` on this pool thread while the pool's `threads − 1` others poll for work
/// ([`Parallelism::install_warm`]).
fn warm_helpers<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    /// Stops the helpers however `f` ends (a panic too), so the scope can end.
    struct Stop<'a>(&'a AtomicBool);
    impl Drop for Stop<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    let stop = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    rayon::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|_| {
                started.fetch_add(1, Ordering::AcqRel);
                while !stop.load(Ordering::Acquire) {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        for _ in 0..64 {
                            std::hint::spin_loop();
                        }
                        std::thread::yield_now();
                    }
                }
            });
        }
        // Until every helper has been taken by another thread, this thread does nothing of the
        // pool's: a helper still in its own queue could be popped by `f`'s first join and poll
        // here for ever.
        while started.load(Ordering::Acquire) + 1 < threads {
            std::hint::spin_loop();
            std::thread::yield_now();
        }
        let _stop = Stop(&stop);
        f()
    })
}

impl Parallelism {
    /// Runs `a` and `b`, side by side when the world (`points`) is large enough.
    pub fn join<A: Send, B: Send>(
        &self,
        points: usize,
        a: impl FnOnce() -> A + Send,
        b: impl FnOnce() -> B + Send,
    ) -> (A, B) {
        match self.pool_for(points) {
            None => (a(), b()),
            Some(pool) => pool.install(|| rayon::join(a, b)),
        }
    }
}

impl Parallelism {
    /// Calls `f(item, scratch)` for every item of `items` (a query's items: each one creature's
    /// components), on the threads allowed when the world (`points`) is large enough, each run
    /// of items with its own `scratch` (kept by the caller, so that buffers in it keep their
    /// capacity from step to step). Returns how many scratches were used, in item order.
    ///
    /// On one thread the items are visited as they come; on several they are first listed (the
    /// one allocation of a parallel pass).
    pub fn for_each_item<T: Send, S: Default + Send>(
        &self,
        points: usize,
        items: impl Iterator<Item = T>,
        scratch: &mut Vec<S>,
        f: impl Fn(T, &mut S) + Sync,
    ) -> usize {
        self.for_each_item_ahead(points, items, scratch, None::<fn(&T, &T)>, f)
    }

    /// As [`Parallelism::for_each_item`], calling `ahead(item, next)` (if any) before `f` is
    /// called on `item`: where a pass asks the memory for the next creature's components
    /// ([`prefetch`]) while it computes on this one's.
    pub fn for_each_item_ahead<T: Send, S: Default + Send>(
        &self,
        points: usize,
        items: impl Iterator<Item = T>,
        scratch: &mut Vec<S>,
        ahead: Option<impl Fn(&T, &T) + Sync>,
        f: impl Fn(T, &mut S) + Sync,
    ) -> usize {
        let looks_ahead = ahead.is_some();
        let ahead = |item: &T, next: &T| {
            if let Some(a) = &ahead {
                a(item, next);
            }
        };
        let Some(pool) = self.pool_for(points) else {
            if scratch.is_empty() {
                scratch.push(S::default());
            }
            let s = &mut scratch[0];
            if !looks_ahead {
                // Internal iteration: the ECS's own loop over its tables, the fastest there is.
                items.for_each(|item| f(item, s));
                return 1;
            }
            // Each item is held back by one, so that the one after it is seen first.
            let mut held: Option<T> = None;
            items.for_each(|next| {
                if let Some(item) = held.replace(next) {
                    if let Some(n) = &held {
                        ahead(&item, n);
                    }
                    f(item, s);
                }
            });
            if let Some(item) = held {
                f(item, s);
            }
            return 1;
        };
        let mut listed: Vec<Option<T>> = items.map(Some).collect();
        let parts = (self.threads * RUNS_PER_THREAD).min(listed.len()).max(1);
        if scratch.len() < parts {
            scratch.resize_with(parts, S::default);
        }
        let chunk = listed.len().div_ceil(parts).max(1);
        let used = listed.len().div_ceil(chunk);
        let (f, ahead) = (&f, &ahead);
        pool.scope(|scope| {
            let mut rest: &mut [Option<T>] = &mut listed;
            for s in scratch.iter_mut().take(used) {
                let (run, tail) = rest.split_at_mut(chunk.min(rest.len()));
                rest = tail;
                scope.spawn(move |_| {
                    for k in 0..run.len() {
                        if let (Some(item), Some(Some(n))) = (&run[k], run.get(k + 1)) {
                            ahead(item, n);
                        }
                        if let Some(item) = run[k].take() {
                            f(item, s);
                        }
                    }
                });
            }
        });
        used
    }
}

/// Asks the memory for the cache lines of `items` (a hint: it changes nothing but how soon
/// they are there when read).
#[inline]
pub fn prefetch<T>(items: &[T]) {
    prefetch_bytes(items, std::mem::size_of_val(items));
}

/// Asks the memory for the first `bytes` bytes of `item` (at most all of it), as [`prefetch`].
#[inline]
pub fn prefetch_bytes<T: ?Sized>(item: &T, bytes: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        let start = (item as *const T).cast::<u8>();
        let bytes = bytes.min(std::mem::size_of_val(item));
        let mut offset = 0;
        while offset < bytes {
            // SAFETY: a prefetch is a hint and never faults, whatever the address; this one is
            // inside `items`.
            unsafe {
                std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                    start.add(offset).cast(),
                )
            };
            offset += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (item, bytes);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two threads that poll for work while a closure runs: its joins are run, their halves on
    /// both threads, and the closure's panic comes out of `install_warm` (which would hang if
    /// the helpers were not told to stop).
    #[test]
    fn warm_helpers_take_work_and_stop_on_a_panic() {
        let mut p = Parallelism::with_threads(2);
        p.min_points = 0;
        p.cores_enough = true;
        let (sum, threads) = p.install_warm(1, || {
            let mut seen = std::collections::BTreeSet::new();
            let mut sum = 0u64;
            for i in 0..200u64 {
                let ((a, ta), (b, tb)) = rayon::join(
                    || {
                        std::thread::sleep(std::time::Duration::from_micros(50));
                        (i, rayon::current_thread_index())
                    },
                    || (2 * i, rayon::current_thread_index()),
                );
                sum += a + b;
                seen.extend([ta, tb]);
            }
            (sum, seen.len())
        });
        assert_eq!(sum, 3 * (0..200).sum::<u64>());
        assert_eq!(
            threads, 2,
            "both threads should have run halves of the joins"
        );
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            p.install_warm(1, || panic!("a stage failed"))
        }));
        assert!(outcome.is_err());
        // The pool is usable afterwards.
        assert_eq!(p.install_warm(1, || rayon::join(|| 1, || 2)), (1, 2));
    }
}
