//! How the three physics stages — oscillation, friction accumulation, integration — pass over
//! the bodies.
//!
//! Each stage is one system in its own set
//! ([`StickyFeetSystems::Oscillation`](crate::schedule::StickyFeetSystems::Oscillation),
//! [`FrictionAccumulation`](crate::schedule::StickyFeetSystems::FrictionAccumulation),
//! [`Integration`](crate::schedule::StickyFeetSystems::Integration)), and each
//! works on one body at a time ([`crate::oscillation::oscillate_body`],
//! [`crate::friction::accumulate_body`], [`crate::integrators::step_body`]). They can pass over
//! the world in two ways, chosen by the [`BodyPass`] resource:
//!
//! - [`BodyPass::BodyByBody`] (the default): the oscillation and friction systems leave their
//!   work to the integration stage ([`DeferredStages`]), whose one pass over the world then runs,
//!   for each body, its oscillation, its friction and its step, while that body's arrays are in
//!   cache. Three passes through memory become one: the physics of 10,000 and 100,000
//!   creatures costs about a quarter less, of 100 a few per cent (BENCHMARKS.md, item 29).
//! - [`BodyPass::StageByStage`]: each system passes over every body itself. A host system placed
//!   between two physics stages that reads or writes [`crate::dense::DenseWorld`] needs this (in
//!   the body-by-body pass it would see the drives and friction of the step before).
//!
//! Both give the same bits: each body's stages run in the same order on the same numbers, and
//! no body's stage reads another body.
//!
//! [`crate::integration::IntegrationPlugin`] inserts both resources. Without it (a host that
//! integrates in its own way) there is no [`BodyPass`], and the two stages before it pass over
//! the bodies themselves.

use bevy_ecs::prelude::*;

/// How the physics stages pass over the bodies (see the [module docs](self)).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BodyPass {
    /// Oscillation, friction and integration body by body, in the integration stage's pass.
    #[default]
    BodyByBody,
    /// Each stage in its own pass over every body.
    StageByStage,
}

/// The oscillation stage's work for one step, as its system found it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillationWork {
    pub step: u64,
    pub dt: f64,
    /// Forget the rolling sin/cos (the physics changed).
    pub restart: bool,
}

/// The work of the stages before integration that waits for the integration stage's pass, in
/// [`BodyPass::BodyByBody`].
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq)]
pub struct DeferredStages {
    pub oscillation: Option<OscillationWork>,
    pub friction: bool,
}

impl DeferredStages {
    /// Whether a stage that runs now should leave its work to the integration stage: in a
    /// body-by-body pass, or once an earlier stage has (so that the stages still run in order).
    pub fn defers(&self, pass: Option<&BodyPass>) -> bool {
        match pass {
            Some(BodyPass::BodyByBody) => true,
            Some(BodyPass::StageByStage) => self.oscillation.is_some() || self.friction,
            None => false,
        }
    }

    /// The deferred work, leaving none.
    pub fn take(&mut self) -> DeferredStages {
        std::mem::take(self)
    }
}
