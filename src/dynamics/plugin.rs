//! What the physics adds to an app: the body pass and the three stage plugins that switch its
//! stages on.
//!
//! | plugin | adds |
//! |---|---|
//! | [`BodyPassPlugin`] (part of [`crate::sim::plugin::SimulationCorePlugin`]) | [`refresh_bodies`], then [`step_bodies`], in [`StickyFeetSystems::StepBodies`]; the resources [`BodyStages`], [`Instability`], [`NumericsRecord`], [`PartsMoved`]; [`Oscillation`] and [`GuardMemo`] on every [`Creature`] |
//! | [`OscillationPlugin`] | stage 1 ([`oscillate_body`]) in the body pass |
//! | [`FrictionPlugin`] | stage 2 ([`accumulate_body`]) in the body pass |
//! | [`IntegrationPlugin`] | stage 3 ([`crate::dynamics::integrators::step_body`]) in the body pass |
//!
//! The three stages are one system, the body pass ([`crate::dynamics::body_pass`] says why), so a
//! stage plugin adds no system of its own: it switches its stage on in [`BodyStages`], and a
//! host that disables it (`StickyFeetPlugins::default().build().disable::<FrictionPlugin>()`)
//! runs the pass without that stage.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::base::labels::{BodyStages, SimulationStep, StickyFeetSystems};
use crate::body::{Creature, PartsMoved};
use crate::dynamics::body_pass::{refresh_bodies, step_bodies};
use crate::dynamics::numerics::NumericsRecord;
use crate::dynamics::oscillation::Oscillation;
use crate::dynamics::stability::{GuardMemo, Instability};
#[cfg(doc)]
use crate::dynamics::{friction::accumulate_body, oscillation::oscillate_body};

/// Fills [`StickyFeetSystems::StepBodies`] with [`refresh_bodies`] and then [`step_bodies`]. Part
/// of [`crate::sim::plugin::SimulationCorePlugin`]; the stages it runs are those whose plugins
/// switched them on in [`BodyStages`].
pub struct BodyPassPlugin;

impl Plugin for BodyPassPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<BodyStages>()
            .init_resource::<Instability>()
            .init_resource::<NumericsRecord>()
            .init_resource::<PartsMoved>()
            .register_required_components::<Creature, Oscillation>()
            .register_required_components::<Creature, GuardMemo>()
            .add_systems(
                SimulationStep,
                (refresh_bodies, step_bodies)
                    .chain()
                    .in_set(StickyFeetSystems::StepBodies),
            );
    }
}

/// Switches the oscillation stage on in the body pass
/// ([`crate::base::labels::StickyFeetSystems::StepBodies`], which runs [`oscillate_body`]).
pub struct OscillationPlugin;

impl Plugin for OscillationPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.oscillation = true);
    }
}

/// Switches the friction stage on in the body pass
/// ([`crate::base::labels::StickyFeetSystems::StepBodies`], which runs [`accumulate_body`]).
pub struct FrictionPlugin;

impl Plugin for FrictionPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.friction = true);
    }
}

/// Switches the integration stage on in the body pass
/// ([`crate::base::labels::StickyFeetSystems::StepBodies`], which runs
/// [`crate::dynamics::integrators::step_body`]).
pub struct IntegrationPlugin;

impl Plugin for IntegrationPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.integration = true);
    }
}
