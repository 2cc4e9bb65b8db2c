//! Stage 1, oscillation: each segment's rest length and friction term for this step.
//!
//! θ = f·t + 2πp with t = step·dt (phase computed from the integer step, see [`crate::clock`]).
//! Rest length L_rest = L_seg (1 + a sin θ); friction term f_k = +m_k while cos θ > 0, else −m_k.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::body::{Segment, SegmentDrive};
use crate::clock::{SimClock, cycles_per_step, phase_cycles};
use crate::physics::Physics;
use crate::schedule::{SimulationStep, StickyFeetSystems};

/// Fills [`StickyFeetSystems::Oscillation`] with [`oscillate`].
pub struct OscillationPlugin;

impl Plugin for OscillationPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            SimulationStep,
            oscillate.in_set(StickyFeetSystems::Oscillation),
        );
    }
}

/// The rest length and friction term of one segment at `step`.
#[inline]
pub fn drive_at(segment: &Segment, step: u64, dt: f64) -> SegmentDrive {
    let cycles = phase_cycles(step, cycles_per_step(segment.frequency, dt), segment.phase);
    let (sin, cos) = libm::sincos(std::f64::consts::TAU * cycles);
    SegmentDrive {
        rest_length: segment.length * (1.0 + segment.amplitude * sin),
        friction_term: if cos > 0.0 {
            segment.friction
        } else {
            -segment.friction
        },
    }
}

/// Writes every segment's [`SegmentDrive`] for the current step.
pub fn oscillate(
    clock: Res<SimClock>,
    physics: Res<Physics>,
    mut segments: Query<(&Segment, &mut SegmentDrive)>,
) {
    let (step, dt) = (clock.step, physics.dt);
    for (segment, mut drive) in &mut segments {
        *drive = drive_at(segment, step, dt);
    }
}
