//! The labels every stage names: the [`SimulationStep`] schedule and its ordered sets
//! [`StickyFeetSystems`]. They sit at the bottom of the crate so that each stage's plugin can
//! name its set without depending on the plugin group that gathers the stages; which plugin fills
//! which set, and what each set does, is in [`crate::schedule`].

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;

/// The schedule that holds one simulation step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct SimulationStep;

/// The stages of a step, chained in declaration order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StickyFeetSystems {
    /// New and removed creatures, and every part written by someone other than the stages,
    /// copied into the dense arrays the stages compute on.
    Gather,
    /// Rest length L_seg (1 + a sin θ) and friction term ±m_k of every segment.
    Oscillation,
    /// Each point's friction accumulation f_i: the sum of its segments' terms, clamped to [0, 1].
    FrictionAccumulation,
    /// Spring forces, friction and damping, the integrator, and the torus wrap.
    Integration,
    /// The uniform grid over the torus used by sensing and capture.
    GridRebuild,
    /// Which sensors fire, and their effect on their segments.
    Sensing,
    /// Mouth–heart captures along the step's paths.
    Capture,
    /// The stepped state written back from the dense arrays to the components, in the steps
    /// where someone can see them ([`crate::dense::Publishing`]).
    Publish,
    /// Removal of captured creatures and placement of the winners' copies.
    Reproduction,
    /// The step counter advances; always last.
    Clock,
}

impl StickyFeetSystems {
    /// Every set, in step order.
    pub const ALL: [StickyFeetSystems; 10] = [
        StickyFeetSystems::Gather,
        StickyFeetSystems::Oscillation,
        StickyFeetSystems::FrictionAccumulation,
        StickyFeetSystems::Integration,
        StickyFeetSystems::GridRebuild,
        StickyFeetSystems::Sensing,
        StickyFeetSystems::Capture,
        StickyFeetSystems::Publish,
        StickyFeetSystems::Reproduction,
        StickyFeetSystems::Clock,
    ];
}
