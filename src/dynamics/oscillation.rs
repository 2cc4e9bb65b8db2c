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
    pub oscillators: Oscillators,
}

/// Steps between exact evaluations of a segment's sin θ and cos θ; in between they advance by
/// one rotation per step (4 multiplications instead of a `sincos`). Each block starts afresh from
/// the exact phase, so the error stays below about 10⁻¹⁴ at any step count and does not depend
/// on when a creature was born or a run resumed.
pub const RESYNC_STEPS: u64 = 64;

/// sin θ and cos θ of one segment at some step, with the rotation by one step's angle that
/// advances them ([`Oscillators`] keeps which step that is, one for all of a body's segments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    sin: f64,
    cos: f64,
    step_sin: f64,
    step_cos: f64,
}

impl Oscillator {
    /// The value at `step` of a segment of `frequency` and `phase`: the exact value at the start
    /// of `step`'s block, rotated forward to `step`. A function of (segment, step, dt) alone.
    #[inline]
    pub fn exact(frequency: f64, phase: f64, step: u64, dt: f64) -> Oscillator {
        let c = cycles_per_step(frequency, dt);
        let start = step - step % RESYNC_STEPS;
        let (sin, cos) = libm::sincos(std::f64::consts::TAU * phase_cycles(start, c, phase));
        let (step_sin, step_cos) = libm::sincos(std::f64::consts::TAU * c);
        let mut o = Oscillator {
            sin,
            cos,
            step_sin,
            step_cos,
        };
        for _ in start..step {
            o.rotate();
        }
        o
    }

    /// (sin θ, cos θ).
    #[inline]
    pub fn sin_cos(&self) -> (f64, f64) {
        (self.sin, self.cos)
    }

    /// (sin, cos) of the angle it turns by per step, f·dt.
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

/// The [`Oscillator`]s of a body's segments, in segment order, all holding their values for one
/// step: advanced together step by step by a rotation, and taken afresh from the exact phase at
/// every multiple of [`RESYNC_STEPS`] (or with no previous values). One step number for the body,
/// not one per segment: these lists are streamed every step.
#[derive(Debug, Clone, PartialEq)]
#[repr(C)]
pub struct Oscillators {
    /// The step the values are for; `u64::MAX` for none. First (`repr(C)`), so that the body
    /// pass's look-ahead, asking for the first bytes, has it.
    at: u64,
    each: crate::body::PerSegment<Oscillator>,
}

impl Default for Oscillators {
    fn default() -> Self {
        Oscillators {
            at: u64::MAX,
            each: Default::default(),
        }
    }
}

impl Oscillators {
    /// `segments` oscillators with no value yet: the next [`oscillate_body`] computes them from
    /// the exact phase.
    pub fn unset(segments: usize) -> Oscillators {
        let mut o = Oscillators::default();
        o.reset(segments);
        o
    }

    /// Forgets the values, keeping room for `segments` segments.
    pub fn reset(&mut self, segments: usize) {
        const NONE: Oscillator = Oscillator {
            sin: 0.0,
            cos: 1.0,
            step_sin: 0.0,
            step_cos: 1.0,
        };
        self.at = u64::MAX;
        self.each.clear();
        self.each.resize(segments, NONE);
    }

    /// How many segments' oscillators there are.
    #[inline]
    pub fn len(&self) -> usize {
        self.each.len()
    }

    /// Whether there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.each.is_empty()
    }

    /// The oscillators, whatever step they hold values for (if any).
    #[inline]
    pub fn values(&self) -> &[Oscillator] {
        &self.each
    }

    /// The oscillators, if they hold the values for `step`.
    #[inline]
    pub fn at_step(&self, step: u64) -> Option<&[Oscillator]> {
        (self.at == step).then_some(&self.each[..])
    }

    /// Whether the values for `step` are one rotation from the ones held: they are for the
    /// step before, and `step` does not start a block.
    #[inline(always)]
    fn rolls_to(&self, step: u64) -> bool {
        self.at != u64::MAX && step == self.at.wrapping_add(1) && !step.is_multiple_of(RESYNC_STEPS)
    }

    /// [`oscillate_body`] at a step the values are not one rotation from the ones held (the
    /// first, a block's start, a `restart`, or the step they are for already): the exact values
    /// (unless they are for `step` already), and the drives from them. Out of line: one step in
    /// [`RESYNC_STEPS`].
    #[cold]
    #[inline(never)]
    fn exact_drives(
        &mut self,
        restart: bool,
        swings: &[Swing],
        step: u64,
        dt: f64,
        segments: &mut [Spring],
    ) {
        if restart || self.at != step {
            for (o, w) in self.each.iter_mut().zip(swings) {
                *o = Oscillator::exact(w.frequency, w.phase, step, dt);
            }
            self.at = step;
        }
        for ((w, o), s) in swings.iter().zip(&self.each).zip(segments.iter_mut()) {
            s.drive = w.drive(o.sin, o.cos);
        }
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
    let (sin, cos) = Oscillator::exact(swing.frequency, swing.phase, step, dt).sin_cos();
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
    oscillators: &mut Oscillators,
    segments: &mut [Spring],
) {
    if restart || !oscillators.rolls_to(step) {
        return oscillators.exact_drives(restart, swings, step, dt, segments);
    }
    oscillators.at = step;
    for ((w, o), s) in swings
        .iter()
        .zip(oscillators.each.iter_mut())
        .zip(segments.iter_mut())
    {
        o.rotate();
        s.drive = w.drive(o.sin, o.cos);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three segments of different frequencies and phases.
    fn segments() -> Vec<Segment> {
        [(0.9, 0.125), (1.7, 0.5), (0.31, 0.875)]
            .iter()
            .map(|&(frequency, phase)| Segment {
                a: 0,
                b: 1,
                length: 1.0,
                amplitude: 0.3,
                frequency,
                phase,
                friction: 0.5,
                stiffness: 1.0,
                damping: 0.1,
            })
            .collect()
    }

    #[test]
    fn a_body_s_oscillators_give_the_exact_drives_whatever_the_call_pattern() {
        // Rolled step by step, started afresh at each block (steps 64, 128, …), after a gap,
        // after a restart and when called twice at one step, every drive is `drive_at`'s, bit
        // for bit: the values are a function of (segment, step, dt) alone.
        let dt = 0.1;
        let segments = segments();
        let swings: Vec<Swing> = segments.iter().map(|s| Swing::of(s, [0.0; 3])).collect();
        let mut springs: Vec<Spring> = segments
            .iter()
            .map(|s| Spring::of(s, SegmentDrive::default()))
            .collect();
        let mut oscillators = Oscillators::unset(segments.len());
        let calls = (5..150u64)
            .map(|s| (s, false))
            .chain([(149, false), (171, false), (172, true), (173, false)])
            .chain((174..300).map(|s| (s, false)));
        let mut rolled = 0;
        for (step, restart) in calls {
            rolled += usize::from(!restart && oscillators.rolls_to(step));
            oscillate_body(step, dt, restart, &swings, &mut oscillators, &mut springs);
            for (s, spring) in segments.iter().zip(&springs) {
                assert_eq!(spring.drive, drive_at(s, step, dt, [0.0; 3]), "step {step}");
            }
            assert_eq!(oscillators.at_step(step).map(<[_]>::len), Some(3));
        }
        // 275 calls, all rolled but 8: the first (5), the block starts 64, 128, 192 and 256,
        // the repeat (149), the gap (171), the restart (172).
        assert_eq!(rolled, 275 - 8);
    }
}
