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
    /// Oscillation (rest length L_seg (1 + a sin θ) and friction term ±m_k of every segment),
    /// friction accumulation (each point's f_i, the sum of its segments' terms clamped to
    /// [0, 1]) and integration (spring forces, friction and damping, the integrator, the torus
    /// wrap), body by body ([`crate::dynamics::body_pass`]).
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
}

/// Which of the physics stages the body pass runs ([`StickyFeetSystems::StepBodies`]): each
/// stage's plugin switches its own on, so a stage whose plugin is left out does not run.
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
