//! Stage 3, integration: spring forces, friction and damping, the integrator, the torus wrap.
//!
//! For a segment from point i to point j, with L = P_i − P_j by the minimum-image rule:
//! F_i = −(k_s(|L| − L_rest) + k_d (L̇·L)/|L|) L/|L| and F_j = −F_i. Every point also feels
//! −(c + k_f f_i) V_i (base damping c plus friction). Then a = F/m and the chosen [`Integrator`]
//! advances the point; finally each point is wrapped back into the torus.
//!
//! Creatures never collide, so each creature is integrated on its own, on its block of the
//! [`DenseWorld`] arrays (see [`crate::dense`]), on as many threads as [`Parallelism`] allows.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::dense::{DensePoint, DenseSegment, DenseWorld, Parallelism, for_each_body};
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

/// Steps every live creature's points by one time step in the dense arrays (published to the
/// components right after, in [`StickyFeetSystems::Publish`]).
pub fn integrate(
    physics: Res<Physics>,
    torus: Res<Torus>,
    parallelism: Res<Parallelism>,
    mut dense: ResMut<DenseWorld>,
    mut scratch: Local<Vec<Vec<DVec2>>>,
) {
    let (physics, torus) = (*physics, *torus);
    for_each_body(
        &mut dense,
        &parallelism,
        &mut scratch,
        |body, force: &mut Vec<DVec2>| {
            let creature = body.creature;
            let moved = step_body(&physics, &torus, body.points, body.segments, force);
            creature.moved = moved.unwrap_or(DVec2::ZERO);
            creature.moved_valid = moved.is_some();
        },
    );
}

/// One time step of one body: spring forces (segments in order), friction and damping, the
/// integrator, the wrap. Returns the mass-weighted displacement of the body, or `None` if it has
/// no mass. `force` is scratch space.
#[inline]
pub fn step_body(
    physics: &Physics,
    torus: &Torus,
    points: &mut [DensePoint],
    segments: &[DenseSegment],
    force: &mut Vec<DVec2>,
) -> Option<DVec2> {
    let n = points.len();
    force.clear();
    force.resize(n, DVec2::ZERO);
    for s in segments {
        let (a, b) = (s.a as usize, s.b as usize);
        if a >= n || b >= n {
            continue;
        }
        let d = torus.minimum_image(points[a].position - points[b].position);
        let w = points[a].velocity - points[b].velocity;
        let f = spring_force(d, w, s.drive.rest_length, s.stiffness, s.damping);
        force[a] += f;
        force[b] -= f;
    }
    let dt = physics.dt;
    let mut moved = DVec2::ZERO;
    let mut total_mass = 0.0;
    for (p, f) in points.iter_mut().zip(force.iter()) {
        let damping = physics.base_damping + physics.friction * p.friction;
        let acceleration = (*f - p.velocity * damping) / p.mass;
        let (position, velocity) =
            advance(physics.integrator, p.position, p.velocity, acceleration, dt);
        moved += (position - p.position) * p.mass;
        total_mass += p.mass;
        p.previous = p.position;
        p.position = torus.wrap(position);
        p.velocity = velocity;
    }
    (total_mass > 0.0).then(|| moved / total_mass)
}
