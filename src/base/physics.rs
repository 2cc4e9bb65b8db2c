//! The physical constants of a world and the choice of integrator.
//!
//! Every default is the value of Turk's original program (`reference/turk-original.md` §1); those
//! values are known to evolve.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::base::bounds::{non_negative, positive};

/// How positions and velocities are advanced over one time step (the methods themselves are in
/// [`crate::dynamics::integrators`]; `stickyfeet accuracy` measures them against each other).
///
/// The two Euler methods hold the step's rest lengths and friction (computed by the oscillation
/// and friction stages at the step's start) over the whole step, as the original program does.
/// The other three follow the continuous model: rest lengths at the times they evaluate forces,
/// friction as the piecewise-constant function of time it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Integrator {
    /// The original program's "modified Euler": v' = v + dt·a, x' = x + dt·(v + v')/2.
    /// First order. Without damping it gains energy at any time step.
    #[default]
    ModifiedEuler,
    /// Semi-implicit (symplectic) Euler: v' = v + dt·a, x' = x + dt·v'. First order.
    SemiImplicitEuler,
    /// Velocity Verlet: x' = x + dt·v + dt²/2·a, v' = v + dt/2·(a + a'), with a' evaluated at
    /// the predicted velocity v + dt·a (the forces depend on velocity). Second order on smooth
    /// problems; first order across friction switches, like every method that does not step
    /// onto them.
    VelocityVerlet,
    /// A symmetric (Strang) splitting: the linear point friction and base damping, then each
    /// segment's damping, solved exactly (v ← v·exp(−c·h)) over half a step, around a Verlet
    /// step of the spring forces, then the damping again in reverse order. The friction's
    /// integral over each half step is exact, switches included, so it stays second order on the
    /// crawling problem and is stable for any friction or damping.
    SplitExactDamping,
    /// Classical fourth-order Runge–Kutta that cuts each step at the friction switch times
    /// (known in advance from each segment's phase and frequency), so that friction is constant
    /// on every piece. Fourth order; the reference the others are measured against.
    RungeKutta4,
}

impl Integrator {
    /// All integrators, in the order they are documented.
    pub const ALL: [Integrator; 5] = [
        Integrator::ModifiedEuler,
        Integrator::SemiImplicitEuler,
        Integrator::VelocityVerlet,
        Integrator::SplitExactDamping,
        Integrator::RungeKutta4,
    ];

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::ModifiedEuler => "ModifiedEuler",
            Integrator::SemiImplicitEuler => "SemiImplicitEuler",
            Integrator::VelocityVerlet => "VelocityVerlet",
            Integrator::SplitExactDamping => "SplitExactDamping",
            Integrator::RungeKutta4 => "RungeKutta4",
        }
    }

    /// The order of the global error on a smooth problem.
    pub fn nominal_order(self) -> u32 {
        match self {
            Integrator::ModifiedEuler | Integrator::SemiImplicitEuler => 1,
            Integrator::VelocityVerlet | Integrator::SplitExactDamping => 2,
            Integrator::RungeKutta4 => 4,
        }
    }

    /// The largest stable h·ω for an undamped spring of angular frequency ω (h the time step
    /// or substep): 2 for the Euler kick and Verlet, 2√2 for RK4. Modified Euler is given the
    /// Euler kick's 2, though without damping it gains energy at any h (see
    /// [`crate::dynamics::stability`]).
    pub fn spring_limit(self) -> f64 {
        match self {
            Integrator::RungeKutta4 => 2.0 * std::f64::consts::SQRT_2,
            _ => 2.0,
        }
    }

    /// The largest stable h·ω of a vibration damped at up to h·λ = `h_lambda`, from the method's
    /// stability region for x'' = −ω²x − λx' (one step of it is a 2×2 map whose eigenvalues must
    /// lie within the unit circle): semi-implicit Euler needs (h·ω)² + 2h·λ < 4; velocity
    /// Verlet (a' at the predicted velocity) (h·ω)² < 3 + (h·λ − 1)² and
    /// (h·ω)² < 8/(h·λ) − 4 + 2h·λ, taken at the worst h·λ up to `h_lambda` (its region narrows
    /// to √3 at h·λ = 1 and widens again, and a body's vibrations are damped at any rate up to its
    /// bound). The others: [`Self::spring_limit`] (modified Euler's own bound is its growth
    /// number, in [`crate::dynamics::stability::euler_gain`]).
    pub fn spring_limit_at(self, h_lambda: f64) -> f64 {
        let b = h_lambda.max(0.0);
        let squared = match self {
            Integrator::SemiImplicitEuler => 4.0 - 2.0 * b,
            Integrator::VelocityVerlet => {
                let narrowest = if b >= 1.0 {
                    3.0
                } else {
                    3.0 + (b - 1.0) * (b - 1.0)
                };
                let closing = if b > 0.0 {
                    8.0 / b - 4.0 + 2.0 * b
                } else {
                    f64::INFINITY
                };
                narrowest.min(closing)
            }
            _ => return self.spring_limit(),
        };
        if squared.is_nan() {
            return f64::NAN;
        }
        squared.clamp(0.0, 4.0).sqrt()
    }

    /// The largest h·λ at which this method's damping stays accurate: its stability limit, but
    /// 2 for [`Integrator::SplitExactDamping`]. Solving damping exactly is stable at any h·λ, but
    /// far past 1 it wipes the velocity every step, so that the step's move shrinks to F·h²/2m
    /// and the sticky/slippery difference fades: the ancestor at mass 0.01 crawls 4 % too slowly
    /// at h·λ = 2 and 1 % at h·λ = 1 (`auto_substeps` keeps h·λ within half this, as for the
    /// stability limits).
    pub fn damping_accuracy_limit(self) -> f64 {
        match self {
            Integrator::SplitExactDamping => 2.0,
            _ => self.damping_limit(),
        }
    }

    /// The largest h·λ of spring damping (λ = the segments' part of the body's damping rate) at
    /// which this method stays accurate: its stability limit, but 0.6 for
    /// [`Integrator::SplitExactDamping`]. The splitting integrates point friction exactly, but a
    /// stiff, heavily damped spring's slow relaxation only to first order in h·λ: the ancestor at
    /// k_s = 1,000 and k_d = 100 crawls 35 % too slowly at h·λ = 2, 11 % at 1, 3 % at 0.5,
    /// 0.8 % at 0.25 (about 11 %·(h·λ)², so 4 % at this limit and 1 % at half of it, as point
    /// damping at h·λ = 2 and 1).
    pub fn spring_damping_accuracy_limit(self) -> f64 {
        match self {
            Integrator::SplitExactDamping => 0.6,
            _ => self.damping_limit(),
        }
    }

    /// How much of its damping limits a step uses with h·λ of point damping `point` and of
    /// spring damping `spring`: `point` over [`Self::damping_accuracy_limit`] plus `spring` over
    /// [`Self::spring_damping_accuracy_limit`]. For the explicit methods, whose two limits are the
    /// stability limit, the whole h·λ over it; for the splitting, a measure of its accuracy (1:
    /// about 4 % slow).
    pub fn damping_use(self, point: f64, spring: f64) -> f64 {
        point / self.damping_accuracy_limit() + spring / self.spring_damping_accuracy_limit()
    }

    /// The largest stable h·λ for a linear damping of rate λ = c/m, or infinity when the method
    /// solves damping exactly.
    pub fn damping_limit(self) -> f64 {
        match self {
            Integrator::SplitExactDamping => f64::INFINITY,
            Integrator::RungeKutta4 => 2.785,
            _ => 2.0,
        }
    }

    /// Whether this method evaluates rest lengths and friction within the step (the continuous
    /// model) rather than holding the step-start values.
    pub fn follows_switches(self) -> bool {
        matches!(
            self,
            Integrator::VelocityVerlet | Integrator::SplitExactDamping | Integrator::RungeKutta4
        )
    }
}

/// Physical constants shared by every creature of a world.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Physics {
    /// Time step. Original: 0.1.
    #[serde(deserialize_with = "positive")]
    pub dt: f64,
    /// Spring stiffness k_s of segments that do not set their own. Original: 5.
    #[serde(deserialize_with = "non_negative")]
    pub stiffness: f64,
    /// Spring damping k_d of segments that do not set their own. Original: 0.5.
    #[serde(deserialize_with = "non_negative")]
    pub damping: f64,
    /// Friction coefficient k_f: a point with friction accumulation f_i feels −k_f f_i V_i.
    /// Original: 10.
    #[serde(deserialize_with = "non_negative")]
    pub friction: f64,
    /// Viscous damping felt by every point, sticky or not: −c V_i. Original: 0.5.
    #[serde(deserialize_with = "non_negative")]
    pub base_damping: f64,
    /// Point mass of points that do not set their own. Original: 1.
    #[serde(deserialize_with = "positive")]
    pub mass: f64,
    /// How a step is integrated.
    pub integrator: Integrator,
    /// Substeps per step: each step is integrated as this many steps of dt / substeps (the
    /// Euler methods keep the step's rest lengths and friction over all of them). 1 to 4096.
    #[serde(deserialize_with = "crate::base::bounds::substep_count")]
    pub substeps: u32,
    /// Instead of a fixed count, give each creature each step as many substeps as its stiffest
    /// spring and strongest damping need to stay within the integrator's stability limit (see
    /// [`crate::dynamics::stability::substeps_needed`]), at least `substeps`. (Modified Euler gains
    /// energy on undamped vibrations at any substep, so this cannot make it stable on stiff,
    /// lightly damped springs: use another integrator there.)
    pub auto_substeps: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            dt: 0.1,
            stiffness: 5.0,
            damping: 0.5,
            friction: 10.0,
            base_damping: 0.5,
            mass: 1.0,
            integrator: Integrator::ModifiedEuler,
            substeps: 1,
            auto_substeps: false,
        }
    }
}
