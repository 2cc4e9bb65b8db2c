//! Stage 1, oscillation: each segment's rest length and friction term for this step.
//!
//! θ = f·t + 2πp with t = step·dt (phase computed from the integer step, see [`crate::base::clock`];
//! sin θ and cos θ advance by rotation between exact evaluations, see [`Oscillator`]).
//! Rest length L_rest = L_seg (1 + a sin θ); friction term f_k = +m_k while cos θ > 0, else −m_k.
//! A firing sensor adds its strength to a, to m_k (before the sign) or to f_k (after it), as the
//! paper says; its reading comes from the end of the previous step, i.e. from the positions this
//! step starts from (the original program's order: sense, then move).

use bevy_ecs::prelude::*;

use crate::base::clock::{cycles_per_step, phase_cycles};
use crate::body::{
    Segment, SegmentDrive, Segments, SensorReadings, Sensors, Spring, modulation_of,
};

/// The oscillation stage's state of a body, segment by segment in file order: one component,
/// so that the body pass streams through one list of them, not two.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Oscillation {
    /// Each segment's [`Swing`]: its oscillation with what its sensor adds at its last reading.
    /// Derived from [`crate::body::Segments`], [`crate::body::Sensors`] and
    /// [`crate::body::SensorReadings`] by the body pass whenever one of them changed.
    pub swings: crate::body::PerSegment<Swing>,
    /// Each segment's [`Oscillator`], advanced step by step.
    pub oscillators: crate::body::PerSegment<Oscillator>,
}

/// Steps between exact evaluations of a segment's sin θ and cos θ; in between they advance by
/// one rotation per step (4 multiplications instead of a `sincos`). Each block starts afresh from
/// the exact phase, so the error stays below about 10⁻¹⁴ at any step count and does not depend
/// on when a creature was born or a run resumed.
pub const RESYNC_STEPS: u64 = 64;

/// sin θ and cos θ of a segment at `step`, advanced from one step to the next by a rotation and
/// taken afresh from the exact phase at every multiple of [`RESYNC_STEPS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    sin: f64,
    cos: f64,
    step_sin: f64,
    step_cos: f64,
    /// The step `sin` and `cos` are for; `u64::MAX` for none.
    at: u64,
}

impl Default for Oscillator {
    fn default() -> Self {
        Oscillator::UNSET
    }
}

impl Oscillator {
    /// No value yet: the next [`Oscillator::advance_to`] computes from the exact phase.
    pub const UNSET: Oscillator = Oscillator {
        sin: 0.0,
        cos: 1.0,
        step_sin: 0.0,
        step_cos: 1.0,
        at: u64::MAX,
    };

    /// (sin θ, cos θ) of `segment` at `step`: one rotation from the previous step's value, or,
    /// at a block start or with no previous value, the exact value at the block start rotated
    /// forward. The result is a function of (segment, step, dt) alone.
    ///
    /// Always inlined, the exact evaluation kept out of line (`Oscillator::resync`, at one
    /// step in [`RESYNC_STEPS`]): left to the compiler, the whole of it was sometimes a call per
    /// segment and step.
    #[inline(always)]
    pub fn advance_to(&mut self, frequency: f64, phase: f64, step: u64, dt: f64) -> (f64, f64) {
        if self.at != u64::MAX
            && step == self.at.wrapping_add(1)
            && !step.is_multiple_of(RESYNC_STEPS)
        {
            self.rotate();
        } else if self.at != step {
            self.resync(frequency, phase, step, dt);
        }
        self.at = step;
        (self.sin, self.cos)
    }

    /// The exact value at the start of `step`'s block, rotated forward to `step`.
    #[cold]
    #[inline(never)]
    fn resync(&mut self, frequency: f64, phase: f64, step: u64, dt: f64) {
        let c = cycles_per_step(frequency, dt);
        let start = step - step % RESYNC_STEPS;
        let (sin, cos) = libm::sincos(std::f64::consts::TAU * phase_cycles(start, c, phase));
        let (step_sin, step_cos) = libm::sincos(std::f64::consts::TAU * c);
        *self = Oscillator {
            sin,
            cos,
            step_sin,
            step_cos,
            at: start,
        };
        for _ in start..step {
            self.rotate();
        }
    }

    /// (sin θ, cos θ) if the oscillator holds the value for `step`.
    #[inline]
    pub fn at_step(&self, step: u64) -> Option<(f64, f64)> {
        (self.at == step).then_some((self.sin, self.cos))
    }

    /// (sin, cos) of the angle it turns by per step, f·dt (valid once it holds a value).
    #[inline]
    pub fn step_rotation(&self) -> (f64, f64) {
        (self.step_sin, self.step_cos)
    }

    #[inline(always)]
    fn rotate(&mut self) {
        let (s, c) = (self.sin, self.cos);
        self.sin = s * self.step_cos + c * self.step_sin;
        self.cos = c * self.step_cos - s * self.step_sin;
    }
}

/// What the oscillation stage reads of a segment at every step: its base length, frequency and
/// phase, and its amplitude and friction magnitude with what its sensor adds to them at its last
/// reading already added, and the friction term the sensor adds (see [`Swing::of`]). Sensing
/// works the sums out again when a reading changes; the stage reads this alone (48 bytes, not
/// the whole [`Segment`] and the modulation: these arrays are streamed every step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    pub length: f64,
    /// a plus the sensor's amplitude modulation.
    pub amplitude: f64,
    /// m_k plus the sensor's friction-magnitude modulation.
    pub magnitude: f64,
    /// The sensor's friction-term modulation.
    pub term: f64,
    pub frequency: f64,
    pub phase: f64,
}

impl Swing {
    /// `segment` with `modulation` (what a firing sensor adds to amplitude, friction magnitude
    /// and friction term; zeros for none).
    #[inline]
    pub fn of(segment: &Segment, modulation: [f64; 3]) -> Swing {
        let [amplitude, magnitude, term] = modulation;
        Swing {
            length: segment.length,
            amplitude: segment.amplitude + amplitude,
            magnitude: segment.friction + magnitude,
            term,
            frequency: segment.frequency,
            phase: segment.phase,
        }
    }

    /// Each of a body's segments with what its sensor adds at its last reading: the swings the
    /// body pass keeps in [`Oscillation`] (and step doubling works out afresh).
    pub fn all_of<'a>(
        segments: &'a Segments,
        sensors: &'a Sensors,
        readings: &'a SensorReadings,
    ) -> impl Iterator<Item = Swing> + 'a {
        segments
            .0
            .iter()
            .enumerate()
            .map(|(k, s)| Swing::of(s, modulation_of(sensors, readings, k)))
    }

    /// The rest length and friction term when the phase has sine `sin` and cosine `cos`.
    #[inline(always)]
    pub fn drive(&self, sin: f64, cos: f64) -> SegmentDrive {
        let m = self.magnitude;
        SegmentDrive {
            rest_length: self.length * (1.0 + self.amplitude * sin),
            friction_term: if cos > 0.0 { m } else { -m } + self.term,
        }
    }
}

/// The rest length and friction term of one segment at `step`, exactly as the oscillation stage
/// computes them, with `modulation` (see [`Swing::of`]).
pub fn drive_at(segment: &Segment, step: u64, dt: f64, modulation: [f64; 3]) -> SegmentDrive {
    let swing = Swing::of(segment, modulation);
    let mut oscillator = Oscillator::UNSET;
    let (sin, cos) = oscillator.advance_to(swing.frequency, swing.phase, step, dt);
    swing.drive(sin, cos)
}

/// The oscillation stage for one body: every segment's drive at `step` (`restart`: forget the
/// rolling sin/cos, as after a change of dt).
///
/// Always inlined: into the body pass's loop (out of line, as `#[inline]` left it, a call per
/// body with its frame, and its lists passed through memory; in 1d3de51 it was inlined).
#[inline(always)]
pub fn oscillate_body(
    step: u64,
    dt: f64,
    restart: bool,
    swings: &[Swing],
    oscillators: &mut [Oscillator],
    segments: &mut [Spring],
) {
    for ((w, o), s) in swings
        .iter()
        .zip(oscillators.iter_mut())
        .zip(segments.iter_mut())
    {
        if restart {
            *o = Oscillator::UNSET;
        }
        let (sin, cos) = o.advance_to(w.frequency, w.phase, step, dt);
        s.drive = w.drive(sin, cos);
    }
}
