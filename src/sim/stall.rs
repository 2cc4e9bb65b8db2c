//! A warning, given once, when a host app's simulation does not step: by default
//! [`crate::sim::plugin::StickyFeetPlugins`] steps in `FixedUpdate`, which a plain `App` runs only
//! as bevy_time's fixed clock advances (never without `TimePlugin`; with it, at 64 Hz of real
//! time, so a tight loop of `app.update()` may see no step at all).

use bevy_ecs::prelude::*;

use crate::base::clock::SimClock;
use crate::sim::schedule::SimulationDriver;

/// Unpaused app updates after which a clock that has not moved is warned about.
pub const STALL_UPDATES: u32 = 100;

/// What the warning says (on standard error).
pub const STALL_MESSAGE: &str = "sticky-feet: 100 app updates and the simulation has not stepped. StickyFeetPlugins::default() steps in FixedUpdate, which runs only as bevy_time's fixed clock advances: add bevy_time's TimePlugin (and, for one step per update, insert TimeUpdateStrategy::FixedTimesteps(1)), or step in a schedule that runs every update: StickyFeetPlugins::default().in_schedule(Update). docs/embedding.md has a whole host.";

/// The watch on the clock: the step first seen, unpaused updates since, and whether the
/// warning was given.
#[derive(Resource, Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct StallWatch {
    pub first_step: Option<u64>,
    pub updates: u32,
    pub warned: bool,
    /// The clock has moved: nothing more to watch.
    pub moved: bool,
}

/// Counts the unpaused updates while [`SimClock`] stays where it was first seen, and warns once
/// ([`STALL_MESSAGE`]) after [`STALL_UPDATES`]. Run in `Last`.
pub fn warn_if_stalled(
    clock: Res<SimClock>,
    driver: Res<SimulationDriver>,
    mut watch: ResMut<StallWatch>,
) {
    if watch.moved || watch.warned {
        return;
    }
    let first = *watch.first_step.get_or_insert(clock.step);
    if clock.step != first {
        watch.moved = true;
        return;
    }
    if driver.paused || driver.steps_per_run == 0 {
        return;
    }
    watch.updates += 1;
    if watch.updates >= STALL_UPDATES {
        watch.warned = true;
        eprintln!("{STALL_MESSAGE}");
    }
}
