//! Stage 3, integration: spring forces, friction and damping, the integrator, the torus wrap.
//!
//! For a segment from point i to point j, with L = P_i − P_j by the minimum-image rule:
//! F_i = −(k_s(|L| − L_rest) + k_d (L̇·L)/|L|) L/|L| and F_j = −F_i. Every point also feels
//! −(c + k_f f_i) V_i (base damping c plus friction). Then a = F/m and the chosen [`Integrator`]
//! advances the point; finally each point is wrapped back into the torus.
//!
//! Creatures never collide, so each creature is integrated on its own: its points are gathered
//! into dense scratch arrays (by their local index), stepped, and written back.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::body::{PointMass, Points, Segment, SegmentDrive, Segments, Travel};
use crate::physics::{Integrator, Physics};
use crate::schedule::{SimulationStep, StickyFeetSystems};
use crate::torus::Torus;

/// Fills [`StickyFeetSystems::Integration`] with [`integrate`].
pub struct IntegrationPlugin;

impl Plugin for IntegrationPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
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

/// Advances one point over `dt` under acceleration `acceleration`; returns (position, velocity).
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
        Integrator::SemiImplicitEuler => position + new_velocity * dt,
    };
    (new_position, new_velocity)
}

/// Dense per-creature arrays, reused across creatures and steps (no allocation in steady state).
#[derive(Default)]
pub struct BodyScratch {
    position: Vec<DVec2>,
    velocity: Vec<DVec2>,
    mass: Vec<f64>,
    friction: Vec<f64>,
    force: Vec<DVec2>,
}

impl BodyScratch {
    fn reset(&mut self, n: usize) {
        self.position.clear();
        self.position.resize(n, DVec2::ZERO);
        self.velocity.clear();
        self.velocity.resize(n, DVec2::ZERO);
        self.mass.clear();
        self.mass.resize(n, 1.0);
        self.friction.clear();
        self.friction.resize(n, 0.0);
        self.force.clear();
        self.force.resize(n, DVec2::ZERO);
    }
}

/// Steps every creature's points by one time step.
pub fn integrate(
    physics: Res<Physics>,
    torus: Res<Torus>,
    mut creatures: Query<(&Points, &Segments, &mut Travel)>,
    segments: Query<(&Segment, &SegmentDrive)>,
    mut points: Query<&mut PointMass>,
    mut scratch: Local<BodyScratch>,
) {
    let dt = physics.dt;
    for (body_points, body_segments, mut travel) in &mut creatures {
        let s = &mut *scratch;
        s.reset(body_points.entities().len());
        for point in points.iter_many(body_points.entities()).flatten() {
            let i = point.index as usize;
            s.position[i] = point.position;
            s.velocity[i] = point.velocity;
            s.mass[i] = point.mass;
            s.friction[i] = point.friction;
        }

        for (segment, drive) in segments.iter_many(body_segments.entities()).flatten() {
            let (a, b) = (segment.a as usize, segment.b as usize);
            let d = torus.minimum_image(s.position[a] - s.position[b]);
            let w = s.velocity[a] - s.velocity[b];
            let f = spring_force(d, w, drive.rest_length, segment.stiffness, segment.damping);
            s.force[a] += f;
            s.force[b] -= f;
        }

        let mut moved = DVec2::ZERO;
        let mut total_mass = 0.0;
        let mut iter = points.iter_many_mut(body_points.entities());
        while let Some(fetched) = iter.fetch_next() {
            let Ok(mut point) = fetched else { continue };
            let i = point.index as usize;
            let damping = physics.base_damping + physics.friction * s.friction[i];
            let acceleration = (s.force[i] - s.velocity[i] * damping) / s.mass[i];
            let (position, velocity) = advance(
                physics.integrator,
                s.position[i],
                s.velocity[i],
                acceleration,
                dt,
            );
            moved += (position - s.position[i]) * s.mass[i];
            total_mass += s.mass[i];
            point.previous = point.position;
            point.position = torus.wrap(position);
            point.velocity = velocity;
        }
        if total_mass > 0.0 {
            travel.displacement += moved / total_mass;
        }
        travel.steps += 1;
    }
}
