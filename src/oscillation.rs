//! Stage 1, oscillation: each segment's rest length and friction term for this step.
//!
//! θ = f·t + 2πp with t = step·dt (phase computed from the integer step, see [`crate::clock`]).
//! Rest length L_rest = L_seg (1 + a sin θ); friction term f_k = +m_k while cos θ > 0, else −m_k.
//! A firing sensor adds its strength to a, to m_k (before the sign) or to f_k (after it), as the
//! paper says; its reading comes from the end of the previous step, i.e. from the positions this
//! step starts from (the original program's order: sense, then move).

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

use crate::body::{Segment, SegmentDrive, Sensor, SensorReading};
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

/// The rest length and friction term of one segment at `step`, with `modulation` (what a firing
/// sensor adds to amplitude, friction magnitude and friction term; zeros for none).
#[inline]
pub fn drive_at(segment: &Segment, step: u64, dt: f64, modulation: [f64; 3]) -> SegmentDrive {
    let cycles = phase_cycles(step, cycles_per_step(segment.frequency, dt), segment.phase);
    let (sin, cos) = libm::sincos(std::f64::consts::TAU * cycles);
    let [amplitude, magnitude, term] = modulation;
    let m = segment.friction + magnitude;
    SegmentDrive {
        rest_length: segment.length * (1.0 + (segment.amplitude + amplitude) * sin),
        friction_term: if cos > 0.0 { m } else { -m } + term,
    }
}

/// A segment, its drive, and its sensor with its reading if it has one.
pub type DriveQuery = (
    &'static Segment,
    &'static mut SegmentDrive,
    Option<(&'static Sensor, &'static SensorReading)>,
);

/// Writes every segment's [`SegmentDrive`] for the current step.
pub fn oscillate(clock: Res<SimClock>, physics: Res<Physics>, mut segments: Query<DriveQuery>) {
    let (step, dt) = (clock.step, physics.dt);
    for (segment, mut drive, sensor) in &mut segments {
        let modulation = sensor.map_or([0.0; 3], |(s, r)| s.modulation(r.value));
        *drive = drive_at(segment, step, dt, modulation);
    }
}
