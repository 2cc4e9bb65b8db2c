//! The labels every stage names: the [`SimulationStep`] schedule and its ordered sets
//! [`StickyFeetSystems`]. They sit at the bottom of the crate so that each stage's plugin can
//! name its set without depending on the plugin group that gathers the stages; which plugin fills
//! which set, and what each set does, is in [`crate::sim::schedule`].

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;

/// The schedule that holds one simulation step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct SimulationStep;

/// The stages of a step, chained in declaration order. Which plugin fills each, and what each
/// reads and writes, is in [`crate::sim::schedule`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StickyFeetSystems {
    /// The physics of the step: [`StickyFeetSystems::Oscillation`], then
    /// [`StickyFeetSystems::Friction`], then [`StickyFeetSystems::Integration`], after the
    /// system that brings what they derive up to date and before the one that traces the organs'
    /// paths and the travel.
    StepBodies,
    /// The uniform grids over the torus used by sensing and capture.
    GridRebuild,
    /// Which sensors fire, and their effect on their segments.
    Sensing,
    /// Mouth–heart captures along the step's paths.
    Capture,
    /// Removal of captured creatures and placement of the winners' copies.
    Reproduction,
    /// The step counter advances; always last.
    Clock,
    /// Stage 1, inside [`StickyFeetSystems::StepBodies`]: every segment's rest length
    /// L_seg (1 + a sin θ) and friction term ±m_k for this step, into `Springs`.
    Oscillation,
    /// Stage 2, inside [`StickyFeetSystems::StepBodies`]: each point's friction f_i, the sum of
    /// its segments' terms clamped to [0, 1], into `Frictions`.
    Friction,
    /// Stage 3, inside [`StickyFeetSystems::StepBodies`]: spring forces, friction and damping,
    /// the integrator and the torus wrap, into `Points`; the stability guard.
    Integration,
}

impl StickyFeetSystems {
    /// Every set, in step order.
    pub const ALL: [StickyFeetSystems; 6] = [
        StickyFeetSystems::StepBodies,
        StickyFeetSystems::GridRebuild,
        StickyFeetSystems::Sensing,
        StickyFeetSystems::Capture,
        StickyFeetSystems::Reproduction,
        StickyFeetSystems::Clock,
    ];

    /// The physics sets inside [`StickyFeetSystems::StepBodies`], in step order (chained unless
    /// the pass is [`PhysicsPass::Fused`]).
    pub const PHYSICS: [StickyFeetSystems; 3] = [
        StickyFeetSystems::Oscillation,
        StickyFeetSystems::Friction,
        StickyFeetSystems::Integration,
    ];
}

/// How the physics stages run.
///
/// * [`PhysicsPass::Staged`] (the default): each stage is its own system in its own set
///   ([`StickyFeetSystems::Oscillation`], [`StickyFeetSystems::Friction`],
///   [`StickyFeetSystems::Integration`], chained), so a host can run a system between two of
///   them or replace one (disable its plugin, add a system to its set).
/// * [`PhysicsPass::Fused`]: one system, the body pass ([`crate::dynamics::body_pass`]), runs
///   the three stages body by body while each body is in cache: the same bits, faster in worlds
///   too large for the caches. That system is in all three sets, so a host system ordered
///   between two of them is a dependency cycle, refused when the schedule is built, and a system
///   added to one of them conflicts with it (an ambiguity, refused too).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum PhysicsPass {
    #[default]
    Staged,
    Fused,
}

impl PhysicsPass {
    /// The pass the app's [`crate::sim::plugin::SimulationCorePlugin`] chose (staged when none
    /// did).
    pub fn of(app: &bevy_app::App) -> PhysicsPass {
        app.world()
            .get_resource::<PhysicsPass>()
            .copied()
            .unwrap_or_default()
    }
}

/// Which of the paper's physics stages are in the app: each stage's plugin switches its own on,
/// so a stage whose plugin is left out does not run (the fused body pass reads this; in the
/// staged pass each plugin adds its own system).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BodyStages {
    pub oscillation: bool,
    pub friction: bool,
    pub integration: bool,
}

impl BodyStages {
    /// Switches a stage on in `app` (what the physics plugins call).
    pub fn switch_on(app: &mut bevy_app::App, stage: impl FnOnce(&mut BodyStages)) {
        stage(&mut app.world_mut().get_resource_or_init::<BodyStages>());
    }
}

/// Present when a host's schedule steps the simulation
/// ([`crate::sim::schedule::drive_simulation`]): the messages the stages write
/// ([`crate::evolution::capture::Capture`], [`crate::evolution::reproduction::Birth`]) are then
/// aged with the host's own messages (Bevy's `App::add_message`: once per frame that ran the
/// simulation), not once per step, so that a host that reads them once a frame sees every one,
/// whatever [`crate::sim::schedule::SimulationDriver::steps_per_run`].
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct HostDriven;
