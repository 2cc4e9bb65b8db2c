//! Stage 3, integration: spring forces, friction and damping, the integrator, the torus wrap.
//!
//! For a segment from point i to point j, with L = P_i − P_j by the minimum-image rule:
//! F_i = −(k_s(|L| − L_rest) + k_d (L̇·L)/|L|) L/|L| and F_j = −F_i. Every point also feels
//! −(c + k_f f_i) V_i (base damping c plus friction). Then a = F/m and the chosen [`Integrator`]
//! advances the point (the methods are in [`crate::dynamics::integrators`]); finally each point is wrapped
//! back into the torus, and the stability guard ([`crate::dynamics::stability`]) checks it.
//!
//! Creatures never collide, so each creature is integrated on its own, in the body pass
//! ([`crate::dynamics::body_pass`]), on as many threads as [`crate::base::parallel::Parallelism`] allows.

use glam::DVec2;

use crate::base::physics::Integrator;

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
/// other integrators are whole-body methods, in [`crate::dynamics::integrators`]); returns (position,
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
