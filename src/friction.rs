//! Stage 2, friction accumulation ("sticky feet").
//!
//! Each segment adds its friction term f_k to its first point's accumulator and subtracts it from
//! its second's; each accumulator is then clamped to [0, 1]. A point at 1 is fully sticky, a point
//! at 0 slides freely (the integration stage turns f_i into the force −k_f f_i V_i).

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::body_pass::{BodyPass, DeferredStages};
use crate::dense::{DenseWorld, Parallelism, for_each_body};
use crate::labels::{SimulationStep, StickyFeetSystems};

/// Fills [`StickyFeetSystems::FrictionAccumulation`] with [`accumulate_friction`].
pub struct FrictionPlugin;

impl Plugin for FrictionPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            SimulationStep,
            accumulate_friction.in_set(StickyFeetSystems::FrictionAccumulation),
        );
    }
}

/// Writes every live point's clamped friction accumulation into the dense arrays (published to
/// [`crate::body::PointMass::friction`] after integration), or, in a body-by-body pass
/// ([`crate::body_pass::BodyPass`]), leaves that to the integration stage's pass.
pub fn accumulate_friction(
    mut dense: ResMut<DenseWorld>,
    parallelism: Res<Parallelism>,
    pass: Option<Res<BodyPass>>,
    mut deferred: Option<ResMut<DeferredStages>>,
    mut scratch: Local<Vec<Vec<f64>>>,
) {
    if let Some(deferred) = deferred.as_mut().filter(|d| d.defers(pass.as_deref())) {
        // The integration stage's pass does it, body by body.
        deferred.friction = true;
        return;
    }
    for_each_body(
        &mut dense,
        &parallelism,
        &mut scratch,
        |body, sums: &mut Vec<f64>| accumulate_body(body.frictions, body.segments, sums),
    );
}

/// The friction stage for one body: each point's clamped sum of its segments' terms, into
/// `frictions` (one per point; `sums` is scratch).
#[inline]
pub fn accumulate_body(
    frictions: &mut [f64],
    segments: &[crate::dense::DenseSegment],
    sums: &mut Vec<f64>,
) {
    sums.clear();
    sums.resize(frictions.len(), 0.0);
    for s in segments.iter() {
        let (a, b) = (s.a as usize, s.b as usize);
        if a < sums.len() && b < sums.len() {
            sums[a] += s.drive.friction_term;
            sums[b] -= s.drive.friction_term;
        }
    }
    for (f, sum) in frictions.iter_mut().zip(sums.iter()) {
        *f = sum.clamp(0.0, 1.0);
    }
}
