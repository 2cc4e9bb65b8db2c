//! Stage 2, friction accumulation ("sticky feet").
//!
//! Each segment adds its friction term f_k to its first point's accumulator and subtracts it from
//! its second's; each accumulator is then clamped to [0, 1]. A point at 1 is fully sticky, a point
//! at 0 slides freely (the integration stage turns f_i into the force −k_f f_i V_i).

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::body::{PointMass, Points, Segment, SegmentDrive, Segments};
use crate::schedule::{SimulationStep, StickyFeetSystems};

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

/// Writes every point's clamped friction accumulation [`PointMass::friction`].
pub fn accumulate_friction(
    creatures: Query<(&Points, &Segments)>,
    segments: Query<(&Segment, &SegmentDrive)>,
    mut points: Query<&mut PointMass>,
    mut sums: Local<Vec<f64>>,
) {
    for (body_points, body_segments) in &creatures {
        sums.clear();
        sums.resize(body_points.entities().len(), 0.0);
        for (segment, drive) in segments.iter_many(body_segments.entities()).flatten() {
            sums[segment.a as usize] += drive.friction_term;
            sums[segment.b as usize] -= drive.friction_term;
        }
        let mut iter = points.iter_many_mut(body_points.entities());
        while let Some(fetched) = iter.fetch_next() {
            let Ok(mut point) = fetched else { continue };
            point.friction = sums[point.index as usize].clamp(0.0, 1.0);
        }
    }
}
