//! The physical constants of a world and the choice of integrator.
//!
//! Every default is the value of Turk's original program (`reference/turk-original.md` §1); those
//! values are known to evolve.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bounds::{non_negative, positive};

/// How positions and velocities are advanced over one time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Integrator {
    /// The original program's "modified Euler": v' = v + dt·a, x' = x + dt·(v + v')/2.
    #[default]
    ModifiedEuler,
    /// Semi-implicit (symplectic) Euler: v' = v + dt·a, x' = x + dt·v'.
    SemiImplicitEuler,
}

impl Integrator {
    /// All integrators, in the order they are documented.
    pub const ALL: [Integrator; 2] = [Integrator::ModifiedEuler, Integrator::SemiImplicitEuler];

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::ModifiedEuler => "ModifiedEuler",
            Integrator::SemiImplicitEuler => "SemiImplicitEuler",
        }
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
        }
    }
}
