//! Torsional springs ("hinges"), the first avenue of the paper's future work: an angular spring
//! at a point shared by two segments, pulling the angle between them toward a rest angle that
//! oscillates like a segment's rest length. Off in the paper's world: a body has hinges only if
//! its creature file (or a mutation that adds them) gives it some.
//!
//! In a creature file, beside `points` and `segments`:
//!
//! ```ron
//! hinges: [(joint: 1, a: 0, b: 2, angle_degrees: 90.0, amplitude_degrees: 30.0,
//!           frequency: 1.0, stiffness: 2.0, damping: 0.1)],
//! ```
//!
//! The hinge at `joint` measures the angle φ from the arm joint → `a` to the arm joint → `b`
//! (anticlockwise, in (−180°, 180°]); both arms must be segments of the body. Its rest angle is
//! φ_rest(t) = φ₀ + A sin θ(t), θ = f t + 2π p, as a segment's rest length is
//! L_seg (1 + a sin θ); while the sensor on the arm joint–`a` fires, `sensed_degrees` times its
//! reading is added to A. The physics ([`crate::dynamics::torsion`]) turns its torque into forces
//! on the three points that sum to zero and have no torque about any point, so momentum and
//! angular momentum are kept.

use serde::{Deserialize, Serialize};

use crate::base::bounds::{finite, non_negative, unit_interval};

/// A torsional spring as a creature file writes it (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeDesc {
    /// The point the two arms share.
    pub joint: u16,
    /// The far end of the first arm (the segment joint–a).
    pub a: u16,
    /// The far end of the second arm (the segment joint–b).
    pub b: u16,
    /// Rest angle φ₀ from arm a to arm b, degrees anticlockwise, in [−180, 180].
    #[serde(deserialize_with = "finite")]
    pub angle_degrees: f64,
    /// Amplitude A of the rest angle's oscillation, degrees, ≥ 0.
    #[serde(default, deserialize_with = "non_negative")]
    pub amplitude_degrees: f64,
    /// Angular frequency f ≥ 0 (radians per unit time), as a segment's.
    #[serde(default, deserialize_with = "non_negative")]
    pub frequency: f64,
    /// Phase p in cycles, in [0, 1].
    #[serde(default, deserialize_with = "unit_interval")]
    pub phase: f64,
    /// Stiffness k_t ≥ 0: torque per radian of the angle's deviation (force × length).
    #[serde(deserialize_with = "non_negative")]
    pub stiffness: f64,
    /// Damping c_t ≥ 0: torque per radian per unit time of the angle's rate.
    #[serde(default, deserialize_with = "non_negative")]
    pub damping: f64,
    /// Degrees added to the amplitude per unit of the reading of the sensor on the arm joint–a
    /// (if that segment has one).
    #[serde(default, deserialize_with = "finite")]
    pub sensed_degrees: f64,
    /// Historical marking (sexual reproduction, [`crate::evolution::crossover`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mark: Option<u64>,
}

/// A hinge as the physics uses it: indices, radians, and the arms' segment indices (and the
/// degrees it was written with, so that a body read back gives its file's numbers exactly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hinge {
    pub joint: u16,
    pub a: u16,
    pub b: u16,
    /// The segments joint–a and joint–b (the first of each pair in file order).
    pub arm_a: u16,
    pub arm_b: u16,
    pub stiffness: f64,
    pub damping: f64,
    /// φ₀, radians.
    pub angle: f64,
    /// A, radians, as written.
    pub base_amplitude: f64,
    /// A with the sensor's addition at its last reading, radians (what the physics uses).
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
    /// Radians added to A per unit of arm a's sensor reading.
    pub sensed: f64,
    /// φ₀, A and the sensor's addition as written, degrees.
    pub degrees: [f64; 3],
}

/// A creature's hinges, in file order. Only bodies that have hinges carry it.
#[derive(bevy_ecs::component::Component, Debug, Clone, Default, PartialEq)]
pub struct Hinges(pub Vec<Hinge>);

impl Hinges {
    /// The hinges of a body that may carry none (`None`: an empty list).
    #[inline]
    pub fn of(hinges: Option<&Hinges>) -> &[Hinge] {
        hinges.map_or(&[], |h| &h.0)
    }
}

/// The angle from `u` to `w`, anticlockwise, in (−π, π].
#[inline]
pub fn angle_between(u: glam::DVec2, w: glam::DVec2) -> f64 {
    libm::atan2(u.perp_dot(w), u.dot(w))
}

/// The segment joining `p` and `q` (either way round), the first in file order.
pub fn segment_between(segments: &[(u16, u16)], p: u16, q: u16) -> Option<u16> {
    segments
        .iter()
        .position(|&(a, b)| (a, b) == (p, q) || (a, b) == (q, p))
        .and_then(|k| u16::try_from(k).ok())
}

impl Hinge {
    /// Sets the amplitude the physics uses to the written one plus what the sensor on arm a
    /// adds at its reading (`readings` by segment index).
    #[inline]
    pub fn follow(&mut self, readings: &crate::body::SensorReadings) {
        let reading = readings.0.get(self.arm_a as usize).copied().unwrap_or(0.0);
        self.amplitude = self.base_amplitude + self.sensed * reading;
    }
}

impl HingeDesc {
    /// Its joint and its pair of arms, the pair in either order: two hinges of one body may not
    /// share it.
    pub fn key(&self) -> (u16, u16, u16) {
        (self.joint, self.a.min(self.b), self.a.max(self.b))
    }

    /// The physics' hinge, its arms found among `segments` (end pairs by segment index); `None`
    /// if an arm is missing (which [`HingeDesc::check`] refuses).
    pub fn to_hinge(&self, segments: &[(u16, u16)]) -> Option<Hinge> {
        let amplitude = self.amplitude_degrees.to_radians();
        Some(Hinge {
            joint: self.joint,
            a: self.a,
            b: self.b,
            arm_a: segment_between(segments, self.joint, self.a)?,
            arm_b: segment_between(segments, self.joint, self.b)?,
            stiffness: self.stiffness,
            damping: self.damping,
            angle: self.angle_degrees.to_radians(),
            base_amplitude: amplitude,
            amplitude,
            frequency: self.frequency,
            phase: self.phase,
            sensed: self.sensed_degrees.to_radians(),
            degrees: [
                self.angle_degrees,
                self.amplitude_degrees,
                self.sensed_degrees,
            ],
        })
    }

    /// The description of a spawned hinge.
    pub fn from_hinge(h: &Hinge) -> HingeDesc {
        HingeDesc {
            joint: h.joint,
            a: h.a,
            b: h.b,
            angle_degrees: h.degrees[0],
            amplitude_degrees: h.degrees[1],
            frequency: h.frequency,
            phase: h.phase,
            stiffness: h.stiffness,
            damping: h.damping,
            sensed_degrees: h.degrees[2],
            mark: None,
        }
    }

    /// What is wrong with hinge `k` of a body of `n` points with these segments' ends, if
    /// anything: one line naming the field.
    pub fn check(&self, k: usize, n: usize, segments: &[(u16, u16)]) -> Result<(), String> {
        for (field, i) in [("joint", self.joint), ("a", self.a), ("b", self.b)] {
            if i as usize >= n {
                return Err(format!(
                    "hinges[{k}].{field} = {i} names a missing point: the body has {n} points, numbered 0 to {}",
                    n.saturating_sub(1)
                ));
            }
        }
        if self.a == self.b || self.a == self.joint || self.b == self.joint {
            return Err(format!(
                "hinges[{k}] names point {} twice (joint {}, a {}, b {}): a hinge needs a joint and two other points",
                if self.a == self.b { self.a } else { self.joint },
                self.joint,
                self.a,
                self.b
            ));
        }
        for (field, end) in [("a", self.a), ("b", self.b)] {
            if segment_between(segments, self.joint, end).is_none() {
                return Err(format!(
                    "hinges[{k}]: no segment joins its joint {} to its {field} = {end}: a hinge sits where two segments meet; add the segment or move the hinge",
                    self.joint
                ));
            }
        }
        if !(-180.0..=180.0).contains(&self.angle_degrees) {
            return Err(format!(
                "hinges[{k}].angle_degrees = {} is outside [-180, 180]: give the rest angle from arm a to arm b, anticlockwise",
                self.angle_degrees
            ));
        }
        Ok(())
    }
}
