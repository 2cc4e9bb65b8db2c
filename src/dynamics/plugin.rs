//! What the physics adds to an app: the body pass and the three stage plugins.
//!
//! | plugin | adds |
//! |---|---|
//! | [`BodyPassPlugin`] (part of [`crate::sim::plugin::SimulationCorePlugin`]) | [`refresh_bodies`] first in [`StickyFeetSystems::StepBodies`]; then, staged, [`trace_bodies`] after [`StickyFeetSystems::Integration`], or, fused, [`step_bodies`] in all three physics sets; the resources [`BodyStages`], [`Instability`], [`NumericsRecord`], [`PartsMoved`]; [`Oscillation`] and [`GuardMemo`] on every [`Creature`] |
//! | [`OscillationPlugin`] | stage 1: [`oscillate`] in [`StickyFeetSystems::Oscillation`] (fused: [`oscillate_body`] in the body pass) |
//! | [`FrictionPlugin`] | stage 2: [`accumulate_frictions`] in [`StickyFeetSystems::Friction`] (fused: [`accumulate_body`] in the body pass) |
//! | [`IntegrationPlugin`] | stage 3: [`integrate`] in [`StickyFeetSystems::Integration`] (fused: [`crate::dynamics::integrators::step_body`] in the body pass) |
//!
//! A stage is replaced in the style of Bevy physics plugin groups: disable its plugin and add
//! one whose system is in the stage's set
//! (`StickyFeetPlugins::default().build().disable::<FrictionPlugin>().add(MyFriction)`); the
//! other stages run as before. Each plugin also switches its stage on in [`BodyStages`], the
//! record of which of the paper's stages are in the app (what the fused pass runs).

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::base::labels::{BodyStages, PhysicsPass, SimulationStep, StickyFeetSystems};
use crate::body::{Creature, PartsMoved};
use crate::dynamics::body_pass::{refresh_bodies, step_bodies};
use crate::dynamics::numerics::NumericsRecord;
use crate::dynamics::oscillation::Oscillation;
use crate::dynamics::stability::{GuardMemo, Instability};
use crate::dynamics::stages::{accumulate_frictions, integrate, oscillate, trace_bodies};
#[cfg(doc)]
use crate::dynamics::{friction::accumulate_body, oscillation::oscillate_body};

/// Fills [`StickyFeetSystems::StepBodies`]: [`refresh_bodies`] first, then the physics sets
/// (chained when [`PhysicsPass::Staged`], each filled by its stage's plugin; holding the one
/// [`step_bodies`] when [`PhysicsPass::Fused`]), then, staged, [`trace_bodies`]. Part of
/// [`crate::sim::plugin::SimulationCorePlugin`], which names the pass.
pub struct BodyPassPlugin {
    pub pass: PhysicsPass,
}

impl Plugin for BodyPassPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.pass)
            .init_resource::<BodyStages>()
            .init_resource::<Instability>()
            .init_resource::<NumericsRecord>()
            .init_resource::<PartsMoved>()
            .register_required_components::<Creature, Oscillation>()
            .register_required_components::<Creature, GuardMemo>();
        let [oscillation, friction, integration] = StickyFeetSystems::PHYSICS;
        let in_pass = StickyFeetSystems::StepBodies;
        let refresh = refresh_bodies.in_set(in_pass).before(oscillation);
        match self.pass {
            PhysicsPass::Staged => app
                .configure_sets(
                    SimulationStep,
                    (oscillation, friction, integration).chain().in_set(in_pass),
                )
                .add_systems(
                    SimulationStep,
                    (refresh, trace_bodies.in_set(in_pass).after(integration)),
                ),
            // Not chained: one system in sets in an order would have to run before itself.
            PhysicsPass::Fused => app
                .configure_sets(
                    SimulationStep,
                    (oscillation, friction, integration).in_set(in_pass),
                )
                .add_systems(
                    SimulationStep,
                    (
                        refresh,
                        step_bodies
                            .in_set(oscillation)
                            .in_set(friction)
                            .in_set(integration),
                    ),
                ),
        };
    }
}

/// Adds `system` to `set` unless the pass is fused (whose body pass runs the stage itself).
fn add_stage<M>(
    app: &mut App,
    set: StickyFeetSystems,
    system: impl IntoScheduleConfigs<bevy_ecs::system::ScheduleSystem, M>,
) {
    if PhysicsPass::of(app) == PhysicsPass::Staged {
        app.add_systems(SimulationStep, system.in_set(set));
    }
}

/// Stage 1, oscillation: [`oscillate`] in [`StickyFeetSystems::Oscillation`] (fused:
/// [`oscillate_body`] in the body pass).
pub struct OscillationPlugin;

impl Plugin for OscillationPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.oscillation = true);
        add_stage(app, StickyFeetSystems::Oscillation, oscillate);
    }
}

/// Stage 2, friction accumulation: [`accumulate_frictions`] in [`StickyFeetSystems::Friction`]
/// (fused: [`accumulate_body`] in the body pass).
pub struct FrictionPlugin;

impl Plugin for FrictionPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.friction = true);
        add_stage(app, StickyFeetSystems::Friction, accumulate_frictions);
    }
}

/// Stage 3, integration: [`integrate`] in [`StickyFeetSystems::Integration`] (fused:
/// [`crate::dynamics::integrators::step_body`] in the body pass).
pub struct IntegrationPlugin;

impl Plugin for IntegrationPlugin {
    fn build(&self, app: &mut App) {
        BodyStages::switch_on(app, |s| s.integration = true);
        add_stage(app, StickyFeetSystems::Integration, integrate);
    }
}
