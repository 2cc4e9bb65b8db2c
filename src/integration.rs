//! Stage 3, integration: spring forces, friction and damping, the integrator, the torus wrap.
//!
//! For a segment from point i to point j, with L = P_i − P_j by the minimum-image rule:
//! F_i = −(k_s(|L| − L_rest) + k_d (L̇·L)/|L|) L/|L| and F_j = −F_i. Every point also feels
//! −(c + k_f f_i) V_i (base damping c plus friction). Then a = F/m and the chosen [`Integrator`]
//! advances the point (the methods are in [`crate::integrators`]); finally each point is wrapped
//! back into the torus, and the stability guard ([`crate::stability`]) checks it.
//!
//! Creatures never collide, so each creature is integrated on its own, on its block of the
//! [`DenseWorld`] arrays (see [`crate::dense`]), on as many threads as [`Parallelism`] allows.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;

use std::sync::atomic::{AtomicBool, Ordering};

use crate::body_pass::{BodyPass, DeferredStages};
use crate::clock::SimClock;
use crate::dense::{DenseWorld, OrganPoints, Parallelism, for_each_body};
use crate::friction::accumulate_body;
use crate::grid::GridNeeds;
use crate::integrators::{Scratch, step_body};
use crate::labels::{SimulationStep, StickyFeetSystems};
use crate::oscillation::oscillate_body;
use crate::physics::{Integrator, Physics};
use crate::stability::{Instability, Unstable};
use crate::torus::Torus;

/// Fills [`StickyFeetSystems::Integration`] with [`integrate`].
pub struct IntegrationPlugin;

impl Plugin for IntegrationPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Instability>()
            .init_resource::<BodyPass>()
            .init_resource::<DeferredStages>()
            .add_systems(
                SimulationStep,
                integrate.in_set(StickyFeetSystems::Integration),
            );
    }
}

/// Force on the first point of a damped spring; the second point feels its negative.
///
/// `d` is the vector from the second point to the first, `w` their relative velocity. A spring of
/// zero current length has no direction and exerts no force.
#[inline]
pub fn spring_force(d: DVec2, w: DVec2, rest_length: f64, stiffness: f64, damping: f64) -> DVec2 {
    let length = d.length();
    if length == 0.0 {
        return DVec2::ZERO;
    }
    let magnitude = stiffness * (length - rest_length) + damping * d.dot(w) / length;
    d * (-magnitude / length)
}

/// Advances one point over `dt` under acceleration `acceleration` by one of the Euler methods
/// (modified Euler for [`Integrator::ModifiedEuler`], semi-implicit Euler for any other: the
/// other integrators are whole-body methods, in [`crate::integrators`]); returns (position,
/// velocity).
#[inline]
pub fn advance(
    integrator: Integrator,
    position: DVec2,
    velocity: DVec2,
    acceleration: DVec2,
    dt: f64,
) -> (DVec2, DVec2) {
    let new_velocity = velocity + acceleration * dt;
    let new_position = match integrator {
        Integrator::ModifiedEuler => position + (velocity + new_velocity) * (0.5 * dt),
        _ => position + new_velocity * dt,
    };
    (new_position, new_velocity)
}

/// What one run of bodies needs of its own for the integration stage's pass.
#[derive(Debug, Default)]
pub struct BodyScratch {
    integrator: Scratch,
    /// Friction sums (when the friction stage is done in this pass).
    sums: Vec<f64>,
}

/// Steps every live creature's points by one time step in the dense arrays (published to the
/// components later, in [`StickyFeetSystems::Publish`]), and keeps the first
/// [`crate::stability::Unstable`] fault in [`Instability`] (of the lowest creature id, when
/// several creatures fault at one step).
///
/// In a body-by-body pass ([`BodyPass`]) it first does, for each body, the oscillation and the
/// friction accumulation that their stages left to it ([`DeferredStages`]).
#[allow(clippy::too_many_arguments)]
pub fn integrate(
    physics: Res<Physics>,
    torus: Res<Torus>,
    clock: Res<SimClock>,
    parallelism: Res<Parallelism>,
    mut deferred: ResMut<DeferredStages>,
    mut dense: ResMut<DenseWorld>,
    mut instability: ResMut<Instability>,
    needs: Option<Res<GridNeeds>>,
    mut scratch: Local<Vec<BodyScratch>>,
) {
    let (physics, torus, step) = (*physics, *torus, clock.step);
    // The hearts and mouths are copied for the grids, when a stage builds them.
    let organs = needs.is_some_and(|n| n.capture || n.sensing);
    let DeferredStages {
        oscillation,
        friction,
    } = deferred.take();
    let faulty = AtomicBool::new(false);
    for_each_body(
        &mut dense,
        &parallelism,
        &mut scratch,
        |body, BodyScratch { integrator, sums }: &mut BodyScratch| {
            if let Some(o) = oscillation {
                oscillate_body(
                    o.step,
                    o.dt,
                    o.restart,
                    body.swings,
                    body.oscillators,
                    body.segments,
                );
            }
            if friction {
                accumulate_body(body.frictions, body.segments, sums);
            }
            let stepped = step_body(
                &physics,
                &torus,
                step,
                body.points,
                body.frictions,
                body.segments,
                (body.swings, body.oscillators),
                integrator,
            );
            let creature = body.creature;
            if organs {
                creature.organs = OrganPoints::of(creature.heart, creature.mouth, body.points);
            }
            // Its travel (the step counted here, on the pass's thread, and not by a pass over
            // every record in `publish`).
            if let Some(moved) = stepped.moved {
                creature.travel.displacement += moved;
            }
            creature.travel.steps += 1;
            creature.substeps = stepped.substeps;
            creature.fault = stepped.fault;
            if stepped.fault.is_some() {
                faulty.store(true, Ordering::Relaxed);
            }
        },
    );
    dense.organs_fresh = organs;
    dense.travel_counted = true;
    if faulty.into_inner() && instability.0.is_none() {
        let dense = &*dense;
        // The faulty creature of lowest id (not the first record: where a record sits is no
        // part of the result).
        let first = dense
            .creatures
            .iter()
            .filter(|c| c.alive)
            .filter_map(|c| c.fault.map(|f| (c, f)))
            .min_by_key(|(c, _)| c.id);
        if let Some((c, fault)) = first {
            instability.0 = Some(Box::new(Unstable::new(
                step,
                c.id,
                c.entity,
                fault,
                &physics,
                c.substeps,
                &dense.points[c.point_range()],
                &dense.segments[c.segment_range()],
            )));
        }
    }
}
