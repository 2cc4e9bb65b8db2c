//! The plugins a host app adds: [`StickyFeetPlugins`], the group of every stage's plugin, and
//! [`SimulationCorePlugin`], which creates the step schedule the others fill.
//!
//! The stage plugins are in their folders' plugin files ([`crate::dynamics::plugin`],
//! [`crate::evolution::plugin`]); which set each fills, and what each stage reads and writes, is
//! in [`crate::sim::schedule`].

use bevy_app::{App, FixedUpdate, Last, Plugin, PluginGroup, PluginGroupBuilder};
use bevy_ecs::intern::Interned;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor};

use crate::base::clock::SimClock;
use crate::base::labels::{HostDriven, PhysicsPass, SimulationStep, StickyFeetSystems};
use crate::base::parallel::Parallelism;
use crate::base::physics::Physics;
use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::BodyCount;
use crate::dynamics::plugin::{
    BodyPassPlugin, FrictionPlugin, IntegrationPlugin, OscillationPlugin,
};
use crate::evolution::plugin::{CapturePlugin, ReproductionPlugin, SensingPlugin};
use crate::evolution::species::TypeRegistry;
use crate::sim::schedule::{SimulationDriver, advance_clock, drive_simulation};
use crate::sim::stall::{StallWatch, warn_if_stalled};

/// Creates the [`SimulationStep`] schedule and its sets, inserts the world resources that are
/// missing ([`Torus`], [`Physics`], [`SimClock`], [`SimRng`], [`TypeRegistry`]), adds the body
/// pass for its [`PhysicsPass`], and, unless headless, adds [`drive_simulation`] to the host
/// schedule.
pub struct SimulationCorePlugin {
    host_schedule: Option<Interned<dyn ScheduleLabel>>,
    pass: PhysicsPass,
}

impl Plugin for SimulationCorePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Torus>()
            .init_resource::<Physics>()
            .init_resource::<SimClock>()
            .init_resource::<SimRng>()
            .init_resource::<TypeRegistry>()
            .init_resource::<SimulationDriver>()
            .init_resource::<BodyCount>()
            .init_resource::<Parallelism>();
        if self.host_schedule.is_some() {
            app.init_resource::<HostDriven>();
        }

        let mut schedule = Schedule::new(SimulationStep);
        schedule
            .set_executor(SingleThreadedExecutor::new())
            .set_build_settings(ScheduleBuildSettings {
                ambiguity_detection: LogLevel::Error,
                ..Default::default()
            })
            .add_systems(advance_clock.in_set(StickyFeetSystems::Clock));
        // Chain the sets in step order.
        for pair in StickyFeetSystems::ALL.windows(2) {
            schedule.configure_sets(pair[0].before(pair[1]));
        }
        app.add_schedule(schedule);
        app.add_plugins(BodyPassPlugin { pass: self.pass });

        if let Some(host) = self.host_schedule {
            app.add_systems(host, drive_simulation);
            // Says so, once, if the host schedule never runs (src/sim/stall.rs).
            app.init_resource::<StallWatch>()
                .add_systems(Last, warn_if_stalled);
        }
    }
}

/// The plugins of the simulation, one per stage, in the style of Bevy physics plugin groups.
///
/// ```
/// use bevy_app::{App, FixedUpdate, PluginGroup};
/// use sticky_feet::prelude::*;
///
/// // Step in FixedUpdate (the default) with every stage:
/// App::new().add_plugins(StickyFeetPlugins::default());
/// // Step in another schedule, without friction:
/// App::new().add_plugins(
///     StickyFeetPlugins::default()
///         .in_schedule(bevy_app::Update)
///         .build()
///         .disable::<FrictionPlugin>(),
/// );
/// // The three physics stages fused into one pass over the bodies (same results; no host
/// // system can run between them):
/// App::new().add_plugins(StickyFeetPlugins::default().with_pass(PhysicsPass::Fused));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct StickyFeetPlugins {
    host_schedule: Option<Interned<dyn ScheduleLabel>>,
    pass: PhysicsPass,
}

impl Default for StickyFeetPlugins {
    /// Stepped once per run of the host's `FixedUpdate`, each physics stage its own system.
    fn default() -> Self {
        Self {
            host_schedule: Some(FixedUpdate.intern()),
            pass: PhysicsPass::Staged,
        }
    }
}

impl StickyFeetPlugins {
    /// Stepped once per run of the host schedule `label`.
    pub fn in_schedule(mut self, label: impl ScheduleLabel) -> Self {
        self.host_schedule = Some(label.intern());
        self
    }

    /// No driver system: the owner runs [`SimulationStep`] itself (as the headless runner does).
    pub fn headless() -> Self {
        Self {
            host_schedule: None,
            ..Self::default()
        }
    }

    /// Runs the physics stages as `pass` says: each its own system ([`PhysicsPass::Staged`],
    /// the default) or all three in one pass over the bodies ([`PhysicsPass::Fused`]).
    pub fn with_pass(mut self, pass: PhysicsPass) -> Self {
        self.pass = pass;
        self
    }
}

impl PluginGroup for StickyFeetPlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(SimulationCorePlugin {
                host_schedule: self.host_schedule,
                pass: self.pass,
            })
            .add(OscillationPlugin)
            .add(FrictionPlugin)
            .add(IntegrationPlugin)
            .add(SensingPlugin)
            .add(CapturePlugin)
            .add(ReproductionPlugin)
    }
}
