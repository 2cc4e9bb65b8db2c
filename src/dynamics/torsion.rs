//! Torsional springs' physics: the forces a hinge ([`crate::body::hinge`]) puts on its three
//! points, its energy, its rest angle at a time, and what it adds to the stability bound.
//!
//! With u = x_a − x_j and w = x_b − x_j (the arms, by the minimum-image rule) the hinge's angle
//! is φ = atan2(u × w, u · w) ∈ (−π, π], and its gradients are
//!
//! * g_a = ∂φ/∂x_a = −u⊥ / |u|², g_b = ∂φ/∂x_b = w⊥ / |w|², g_j = −(g_a + g_b),
//!
//! with (x, y)⊥ = (−y, x). With δ = φ − φ_rest(t) wrapped into (−π, π] and the angle's rate
//! φ̇ = g_a · (v_a − v_j) + g_b · (v_b − v_j), the torque is τ = −k_t δ − c_t φ̇ and the forces
//! are F_i = τ g_i. They sum to zero (momentum is kept), and their torque about the joint is
//! τ (u × g_a + w × g_b) = τ (−1 + 1) = 0 (angular momentum is kept), damping included. The
//! spring part is −∇ of the energy ½ k_t δ², so an undamped hinge with a fixed rest angle keeps
//! energy under the symplectic integrators (tests/torsion.rs).
//!
//! A hinge whose arm has length 0 has no angle and puts no force.
//!
//! **Stability.** The stiffness matrix of the spring part is k_t g gᵀ (plus k_t δ ∇²φ, which
//! vanishes at rest). Its rows are bounded (Gershgorin) by k_t |g_i| Σ_j |g_j| with
//! |g_a| = 1/|u|, |g_b| = 1/|w|, |g_j| ≤ 1/|u| + 1/|w|: what [`load`] adds to point i's row
//! of the bound ω² ≤ maxᵢ 2 Σ k / mᵢ, with the arms' current rest lengths for |u| and |w|. Its
//! damping adds c_t |g_i| Σ_j |g_j| to the damping rate's row.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::base::clock::{cycles_per_step, phase_cycles};
use crate::base::torus::Torus;
use crate::body::Spring;
use crate::body::hinge::{Hinge, angle_between};

/// What the forces of a body's hinges need besides positions and velocities: the hinges, and the
/// step whose time τ the integrator asks for.
#[derive(Debug, Clone, Copy)]
pub struct HingeTime<'a> {
    pub hinges: &'a [Hinge],
    pub step: u64,
    pub dt: f64,
}

/// The hinge's rest angle φ₀ + A sin θ at τ after the start of `step`.
#[inline]
pub fn rest_angle(h: &Hinge, step: u64, dt: f64, tau: f64) -> f64 {
    if h.amplitude == 0.0 {
        return h.angle;
    }
    let start = phase_cycles(step, cycles_per_step(h.frequency, dt), h.phase);
    let u = start + h.frequency / TAU * tau;
    h.angle + h.amplitude * libm::sin(TAU * (u - u.floor()))
}

/// `angle` wrapped into (−π, π].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    let a = angle - TAU * ((angle + PI) / TAU).floor();
    // a ∈ [−π, π); −π is the same angle as π.
    if a == -PI { PI } else { a }
}

/// A hinge's arms at some positions and its angle's gradients there.
struct Arms {
    /// u = x_a − x_j and w = x_b − x_j, by the minimum-image rule.
    u: DVec2,
    w: DVec2,
    /// ∂φ/∂x_a and ∂φ/∂x_b (∂φ/∂x_j is −(g_a + g_b)).
    g_a: DVec2,
    g_b: DVec2,
}

/// The hinge's [`Arms`] at positions `x(i)` of a body of `n` points; `None` if a point is missing
/// or an arm has length 0 (no angle, no force).
#[inline]
fn arms(torus: &Torus, h: &Hinge, x: &impl Fn(usize) -> DVec2, n: usize) -> Option<Arms> {
    let (j, a, b) = (h.joint as usize, h.a as usize, h.b as usize);
    if j >= n || a >= n || b >= n {
        return None;
    }
    let xj = x(j);
    let (u, w) = (
        torus.minimum_image(x(a) - xj),
        torus.minimum_image(x(b) - xj),
    );
    let (uu, ww) = (u.length_squared(), w.length_squared());
    if uu == 0.0 || ww == 0.0 {
        return None;
    }
    Some(Arms {
        u,
        w,
        g_a: -u.perp() / uu,
        g_b: w.perp() / ww,
    })
}

/// Adds every hinge's forces at τ after the start of the step, at positions `x(i)` and
/// velocities `v(i)` of the body's `n` points, into `force` (the damping's only when `damped`:
/// the splitting integrates it exactly instead, [`damp_hinges`]).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn add_hinge_forces(
    torus: &Torus,
    time: HingeTime<'_>,
    tau: f64,
    n: usize,
    x: impl Fn(usize) -> DVec2,
    v: impl Fn(usize) -> DVec2,
    damped: bool,
    force: &mut [DVec2],
) {
    for h in time.hinges {
        let Some(Arms { u, w, g_a, g_b }) = arms(torus, h, &x, n) else {
            continue;
        };
        let (j, a, b) = (h.joint as usize, h.a as usize, h.b as usize);
        let deviation = wrap_angle(angle_between(u, w) - rest_angle(h, time.step, time.dt, tau));
        let mut torque = -h.stiffness * deviation;
        if damped && h.damping != 0.0 {
            let vj = v(j);
            let rate = g_a.dot(v(a) - vj) + g_b.dot(v(b) - vj);
            torque -= h.damping * rate;
        }
        let (f_a, f_b) = (g_a * torque, g_b * torque);
        force[a] += f_a;
        force[b] += f_b;
        force[j] -= f_a + f_b;
    }
}

/// The exact flow of each hinge's damping over `h` with its arms fixed (the splitting's, as
/// for a segment's damping): the angle's rate r = Σ g_i · v_i decays as exp(−c_t s h) with
/// s = Σ |g_i|² / m_i, each point's velocity changing by −g_i / m_i times what r lost over s.
/// Momentum is kept (Σ g_i = 0), and angular momentum (the g_i turn nothing). In file order,
/// or backward when `backward` (so that a forward and a backward pass make a symmetric step).
pub fn damp_hinges(
    torus: &Torus,
    hinges: &[Hinge],
    mass: impl Fn(usize) -> f64,
    x: &[DVec2],
    v: &mut [DVec2],
    h: f64,
    backward: bool,
) {
    let n = x.len();
    let damp = |hinge: &Hinge, v: &mut [DVec2]| {
        if hinge.damping == 0.0 {
            return;
        }
        let at = |i: usize| x[i];
        let Some(Arms { g_a, g_b, .. }) = arms(torus, hinge, &at, n) else {
            return;
        };
        let (j, a, b) = (hinge.joint as usize, hinge.a as usize, hinge.b as usize);
        let g_j = -(g_a + g_b);
        let s = g_a.length_squared() / mass(a)
            + g_b.length_squared() / mass(b)
            + g_j.length_squared() / mass(j);
        let rate = g_a.dot(v[a]) + g_b.dot(v[b]) + g_j.dot(v[j]);
        let share = rate * (1.0 - (-hinge.damping * s * h).exp()) / s;
        v[a] -= g_a * (share / mass(a));
        v[b] -= g_b * (share / mass(b));
        v[j] -= g_j * (share / mass(j));
    };
    if backward {
        hinges.iter().rev().for_each(|hinge| damp(hinge, v));
    } else {
        hinges.iter().for_each(|hinge| damp(hinge, v));
    }
}

/// The energy ½ k_t δ² of a body's hinges at positions `x` and τ after the start of the step.
pub fn hinge_energy(torus: &Torus, time: HingeTime<'_>, tau: f64, x: &[DVec2]) -> f64 {
    let at = |i: usize| x[i];
    time.hinges
        .iter()
        .filter_map(|h| {
            let Arms { u, w, .. } = arms(torus, h, &at, x.len())?;
            let deviation =
                wrap_angle(angle_between(u, w) - rest_angle(h, time.step, time.dt, tau));
            Some(0.5 * h.stiffness * deviation * deviation)
        })
        .sum()
}

/// Adds each hinge's rows of the stability bound to `load` (point by point: [stiffness,
/// damping], as [`crate::dynamics::stability`] sums segments' k_s and k_d), with the arms'
/// current rest lengths (from `springs`) for their lengths. An arm of rest length 0 gives an
/// infinite bound.
pub fn load(hinges: &[Hinge], springs: &[Spring], load: &mut [[f64; 2]]) {
    let n = load.len();
    for h in hinges {
        let (j, a, b) = (h.joint as usize, h.a as usize, h.b as usize);
        if j >= n || a >= n || b >= n {
            continue;
        }
        let arm = |k: u16| {
            springs
                .get(k as usize)
                .map_or(f64::INFINITY, |s| 1.0 / s.drive.rest_length.abs())
        };
        let (ga, gb) = (arm(h.arm_a), arm(h.arm_b));
        let gj = ga + gb;
        let sum = ga + gb + gj;
        // load sums k so that the bound is 2 Σ k / m: half the row.
        for (i, g) in [(a, ga), (b, gb), (j, gj)] {
            if h.stiffness != 0.0 {
                load[i][0] += 0.5 * h.stiffness * g * sum;
            }
            if h.damping != 0.0 {
                load[i][1] += 0.5 * h.damping * g * sum;
            }
        }
    }
}
