//! The step schedule: its ordered sets, who fills each, what each reads and writes, and the
//! runner that steps it.
//!
//! One simulation step is one run of the [`SimulationStep`] schedule. It runs on the
//! single-threaded executor (the multi-threaded one costs more per step than a whole step of a
//! 100-creature world) with ambiguity detection set to `Error`, so two systems that touch the same
//! data always run in a declared order. Its sets ([`StickyFeetSystems`]) are chained in their
//! declaration order: `StepBodies` (holding `Oscillation`, `Friction` and `Integration`),
//! `GridRebuild`, `Sensing`, `Capture`, `Reproduction`, `Clock`. Which plugin fills each set, and
//! what each reads and writes, is in one table, docs/architecture.md's (`tests/stages.rs` checks
//! that it names every set the plugins register).
//!
//! The three physics sets are chained with [`crate::base::labels::PhysicsPass::Staged`] (the
//! default for a host); with [`crate::base::labels::PhysicsPass::Fused`] (the headless runner's
//! default) one system, `step_bodies`, is in all three and runs them body by body, and a host
//! system ordered between two of them stops the schedule from building.
//!
//! Creatures coming and going reach the stages through component hooks and observers: the
//! [`crate::body::BodyCount`] kept by [`crate::body::Creature`]'s hooks, the hearts and mouths
//! that came and went noted by the grid's observers ([`crate::evolution::grid::OrganChanges`]).
//!
//! A host app steps the schedule from one exclusive system, [`drive_simulation`], placed in
//! `FixedUpdate` by default or in any schedule it names with [`crate::sim::plugin::StickyFeetPlugins::in_schedule`].
//! The headless runner ([`crate::sim::headless::Simulation`]) has no driver: it runs the schedule N
//! times back to back.

use bevy_ecs::prelude::*;

use crate::base::clock::SimClock;
use crate::base::parallel::Parallelism;
use crate::body::BodyCount;

pub use crate::base::labels::{SimulationStep, StickyFeetSystems};

/// Pausing and speeding up the simulation in a host app. Read by [`drive_simulation`]; the
/// headless runner ignores it.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimulationDriver {
    /// While true the host's schedule runs but the simulation does not step.
    pub paused: bool,
    /// Simulation steps per run of the host schedule.
    pub steps_per_run: u32,
}

impl Default for SimulationDriver {
    fn default() -> Self {
        Self {
            paused: false,
            steps_per_run: 1,
        }
    }
}

/// Advances the step counter at the end of every step.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.step += 1;
}

/// Runs [`SimulationStep`] [`SimulationDriver::steps_per_run`] times, unless paused. This is the
/// one system a host app's schedule holds.
pub fn drive_simulation(world: &mut World) {
    let driver = world
        .get_resource::<SimulationDriver>()
        .copied()
        .unwrap_or_default();
    if driver.paused {
        return;
    }
    run_steps(world, u64::from(driver.steps_per_run));
}

/// Runs [`SimulationStep`] `n` times back to back, on the world's [`Parallelism`] pool if it
/// has one (so that the sequential stages' thread takes part in the parallel ones). Stops
/// early, and does not start, once the stability guard has found a fault
/// ([`crate::dynamics::stability::Instability`]). Every [`TICK_CHECK_STEPS`] steps it lets the world
/// check its change ticks, as a host app's `App::update` does.
pub fn run_steps(world: &mut World, n: u64) {
    let parallelism = world
        .get_resource::<Parallelism>()
        .cloned()
        .unwrap_or_default();
    let points = world.get_resource::<BodyCount>().map_or(0, |c| c.points);
    parallelism.install_warm(points, || {
        let mut left = n;
        while left > 0 {
            let chunk = left.min(TICK_CHECK_STEPS);
            let stopped = world.schedule_scope(SimulationStep, |world, schedule| {
                for _ in 0..chunk {
                    if world
                        .get_resource::<crate::dynamics::stability::Instability>()
                        .is_some_and(|i| i.0.is_some())
                    {
                        return true;
                    }
                    schedule.run(world);
                }
                false
            });
            // What `App::update` does for a host app: keep change ticks from wrapping (a u32
            // counter, ~10 per step) on runs of billions of steps (a no-op until enough ticks
            // have passed), and let go of the removed-component records that every despawn
            // leaves (nothing here reads them: observers see creatures go), which would
            // otherwise grow with every capture of the run.
            world.check_change_ticks();
            world.clear_trackers();
            if stopped {
                break;
            }
            left -= chunk;
        }
    });
}

/// Steps between the headless runner's calls to `World::check_change_ticks` (which only works
/// once about 500 million ticks have passed, so the call is nearly free).
pub const TICK_CHECK_STEPS: u64 = 1 << 16;
