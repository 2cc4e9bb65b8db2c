//! No allocation per step in steady state: a step in which nothing is born or dies allocates
//! nothing, with every stage running (grid, sensing, capture).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use sticky_feet::evolution::reproduction::EvolutionCounters;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global, and counts any thread's allocations: the checks run one after the
/// other in one test, so that no other test (nor the harness reporting one) allocates while
/// one of them counts.
#[test]
fn steady_steps_allocate_nothing() {
    a_step_without_births_or_deaths_allocates_nothing();
    every_integrator_steps_without_allocating_once_warm();
}

fn a_step_without_births_or_deaths_allocates_nothing() {
    // 100 hunting ladders with live sensors, every stage on.
    let mut sim = sticky_feet::experiments::reference::ladder_world(100, true, 4);
    sim.step(300);
    let mut quiet_steps = 0;
    let mut busy_steps = 0;
    for _ in 0..600 {
        let captures = sim.world().resource::<EvolutionCounters>().captures;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        sim.step(1);
        let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;
        let now = sim.world().resource::<EvolutionCounters>().captures;
        // The step after a capture registers the child: it may grow buffers too.
        if now == captures {
            if allocated == 0 {
                quiet_steps += 1;
            } else {
                busy_steps += 1;
            }
        }
    }
    assert!(
        quiet_steps >= 400,
        "{quiet_steps} quiet steps, {busy_steps} allocating"
    );
    // Only steps that register a child born in the step before may allocate.
    let captures = sim.world().resource::<EvolutionCounters>().captures;
    assert!(
        busy_steps as u64 <= captures,
        "{busy_steps} capture-free steps allocated ({captures} captures in all)"
    );
}

fn every_integrator_steps_without_allocating_once_warm() {
    use sticky_feet::prelude::{Integrator, Physics};
    for integrator in Integrator::ALL {
        for auto_substeps in [false, true] {
            let mut sim = sticky_feet::experiments::reference::ladder_world(50, false, 2);
            let physics = Physics {
                integrator,
                auto_substeps,
                ..Physics::default()
            };
            sim.world_mut().insert_resource(physics);
            // Warm-up: buffers reach their size, and friction switches come and go.
            sim.step(200);
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            sim.step(300);
            let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;
            assert!(sim.instability().is_none(), "{integrator:?}");
            assert_eq!(
                allocated, 0,
                "{integrator:?} (auto substeps {auto_substeps}) allocated {allocated} times in 300 steps"
            );
        }
    }
}
