//! Mutation of creature descriptions: what a child may inherit changed from its parent.
//!
//! A child is mutated with probability [`MUTATION_PROBABILITY`] (paper: 0.1); a mutated child gets
//! one mutation and then another while a draw is below [`MUTATE_AGAIN`] (paper: 0.4), so it gets
//! n mutations with probability 0.6 · 0.4ⁿ⁻¹ ([`mutate_child`]). Each mutation ([`mutate_once`])
//! picks a category, segment : sensor : body = 1 : 1 : 1 (original), then a kind inside it. A kind
//! that cannot apply to this body (or that would leave it unchanged) is re-picked inside the same
//! category, as the original re-picks its topology operations, so the category weights hold.
//! New values are fresh draws, never perturbations of the old value.
//!
//! | category | kind ([`Mutation`]) | weight | new value / rule | from |
//! |---|---|---|---|---|
//! | segment | `segment_length` | 1/5 | L ∈ U[0.5, 1.5) | original |
//! | segment | `segment_amplitude` | 1/5 | a ∈ U[0, 0.2) | original |
//! | segment | `segment_frequency` | 1/5 | f ∈ U[0, 1.0) | original |
//! | segment | `segment_friction` | 1/5 | m_k ∈ U[0, 1) | original |
//! | segment | `segment_phase` | 1/5 | p from {0, ½} (2/8 each), {⅓, ⅔, ¼, ¾} (1/8 each), redrawn while equal to the current p (1 counts as 0) | set: original; category: paper (the original files it under behaviour) |
//! | sensor | `sensor_copy` | 5/12 | the whole sensor of a random other segment whose sensor differs | paper (the original copies only the controllers) |
//! | sensor | `sensor_angle` | 1/12 | U[0, 360) degrees | original |
//! | sensor | `sensor_radius` | 1/12 | U[0.3, 4.0) | original |
//! | sensor | `sensor_distance` | 1/12 | U[0.5, 6.0) | original |
//! | sensor | `sensor_sensed_part` | 1/12 | heart ↔ mouth | original |
//! | sensor | `sensor_target_amplitude` | 1/12 | target a, strength U[−0.2, 0.2): the sensor's only target ([`TargetMutation::Switch`]) or one more ([`TargetMutation::Add`]) | switch: paper; add: original (`preset: Original`); range: original |
//! | sensor | `sensor_target_friction_term` | 1/12 | target f_k, strength U[−1, 1) | as above |
//! | sensor | `sensor_target_friction_magnitude` | 1/12 | target m_k, strength U[−1, 1) | as above |
//! | body | `move_mouth` / `move_heart` | 1/6 (½ each) | to a uniform point that is neither organ; food (no mouth): the heart | paper; this project keeps the organs apart |
//! | body | `delete_segment` | 1/6 | a random segment, if the rest stays connected and no organ is lost; orphaned points go | paper (the original never deletes the first three) |
//! | body | `add_dangling_segment` | 1/6 | copy of a random segment, from a random point at angle U[0, 2π) | original |
//! | body | `fuse_dangling_ends` | 1/6 | two ends with different neighbours become one point; an organ on the dropped end moves to the kept one, never onto the other organ | original, organs kept apart |
//! | body | `connect_dangling_ends` | 1/6 | new segment, L = the ends' distance clamped to [0.5, 1.5], a = 0 with ½ | original, but the actual distance (the original takes a template's L) |
//! | body | `add_triangle` | 1/6 | apex over a segment, sides U[0.5, 1.5) or the base (½ each) | original, but with a true unit perpendicular and the centroid of the other points (the original divides by the clamped length and weights points by valence) |
//!
//! Details:
//! - A sensor mutation on a segment without a sensor first gives it the ancestor's inert sensor
//!   ([`ANCESTOR_SENSOR`]: 140°, distance 3, radius 1.7, senses hearts, strength 0).
//! - The target kinds follow [`MutationRules::sensor_targets`]. `Switch` (the paper's "switch what
//!   the sensor modifies") makes the new target the sensor's only one. `Add` (the original's,
//!   which turns one more of a segment's three controllers to SENSOR and leaves the others be)
//!   sets the new target's strength and keeps the others; the sensor's targets are then kept in
//!   the original's controller order (amplitude, friction magnitude, friction term), without the
//!   ones of strength 0, as `import` reads them.
//! - The copy kind applies only to bodies of two or more segments, and only if another segment
//!   has a sensor different from this one's.
//! - Add dangling, connect and triangle need room: at most [`MAX_SEGMENTS`] segments (original).
//! - In the triangle, the segment `s` is one of up to 20 random tries with an end of valence < 3.
//!   - The base is its current length clamped to [0.5, 1.5]; the side n is U[0.5, 1.5) or the
//!     base (½ each), and n = base if n < base/2.
//!   - The apex is the midpoint ± √(n² − base²/4) along the unit perpendicular, the candidate
//!     farther from the centroid of the other points (the `+` one on a tie or with no other point).
//!   - Both new segments point apex → end or end → apex (½) and copy a, f, p and m_k from `s`,
//!     and k_s, k_d and the sensor from one random segment.
//!   - With ½, one of them gets its sensor mirrored (angle → 360° − angle); with 0.75,
//!     `s.friction = 0`.
//! - New points copy the mass field of the point they grow from (`None` stays `None`).
//!   Stiffness, damping and sensors are copied from a template segment, never invented.
//! - Mouth and heart stay on different existing points, and the body stays connected.
//! - No kind joins two points at the same place by a segment of length > 0 (connect or fuse
//!   onto coincident points, or a new length for a zero-length segment between them): such a
//!   spring has no direction, and creature files refuse it; a kind that would is re-picked.
//! - The name is kept; the caller names the new type.
//!
//! Every draw comes from the [`Xoshiro256PlusPlus`] passed in, in a fixed order, and the
//! trigonometry is `libm`'s, so the same generator state gives the same body, bit for bit.

use std::fmt;
use std::ops::Range;

use bevy_ecs::prelude::Resource;
use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::body::creature::{CreatureDesc, HingeDesc, PointDesc, SegmentDesc, SensorDesc};
use crate::body::hinge::segment_between;
use crate::body::{Modulation, MoreTargets, SensedPart, SensorTarget};

/// Most segments a body may have; growth mutations stop there (original).
pub const MAX_SEGMENTS: usize = 15;

/// Probability that a child is mutated (paper).
pub const MUTATION_PROBABILITY: f64 = 0.1;
/// After each mutation, probability of another one (paper).
pub const MUTATE_AGAIN: f64 = 0.4;

/// New segment base length L.
pub const LENGTH_RANGE: Range<f64> = 0.5..1.5;
/// New amplitude a.
pub const AMPLITUDE_RANGE: Range<f64> = 0.0..0.2;
/// New angular frequency f.
pub const FREQUENCY_RANGE: Range<f64> = 0.0..1.0;
/// New friction magnitude m_k.
pub const FRICTION_RANGE: Range<f64> = 0.0..1.0;
/// New sensor angle, degrees.
pub const SENSOR_ANGLE_RANGE: Range<f64> = 0.0..360.0;
/// New sensor radius.
pub const SENSOR_RADIUS_RANGE: Range<f64> = 0.3..4.0;
/// New sensor distance.
pub const SENSOR_DISTANCE_RANGE: Range<f64> = 0.5..6.0;
/// New strength of a sensor switched to the amplitude.
pub const AMPLITUDE_STRENGTH_RANGE: Range<f64> = -0.2..0.2;
/// New strength of a sensor switched to the friction term or the friction magnitude.
pub const FRICTION_STRENGTH_RANGE: Range<f64> = -1.0..1.0;
/// Bounds of a length taken from the body's current shape (connect, triangle base).
pub const CLAMPED_LENGTH: (f64, f64) = (0.5, 1.5);
/// The phase mutation draws one of these eight equally likely entries (so 0 and ½ are twice as
/// likely as the others), again while it equals the current phase (original).
pub const PHASES: [f64; 8] = [0.0, 0.0, 0.5, 0.5, 1.0 / 3.0, 2.0 / 3.0, 0.25, 0.75];
/// The ancestor's sensor, inert (strength 0); a segment without a sensor gets it before a
/// sensor mutation (original).
pub const ANCESTOR_SENSOR: SensorDesc = SensorDesc {
    mark: None,
    angle_degrees: 140.0,
    distance: 3.0,
    radius: 1.7,
    senses: SensedPart::Heart,
    strength: 0.0,
    target: SensorTarget::Amplitude,
    also: MoreTargets::NONE,
};

/// What the three "target" kinds do to a sensor that already drives a target.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TargetMutation {
    /// The new target becomes the sensor's only one (the paper).
    #[default]
    Switch,
    /// The new target is added (or its strength redrawn) and the others kept (the original
    /// program).
    Add,
}

/// Where the mutation rules of the paper and the original program differ, the ones in force
/// (a resource of an evolving world; the scenario's preset chooses).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MutationRules {
    pub sensor_targets: TargetMutation,
    /// Mutations may add, remove and change torsional springs (a fourth category, beside
    /// segments, sensors and the body's structure; its constants are the `HINGE_*` ones); off
    /// in the paper's rules.
    pub hinges: bool,
}

/// Random segments the triangle mutation tries before it gives up (original).
const TRIANGLE_TRIES: usize = 20;
/// Probability that the triangle mutation sets the base segment's friction magnitude to 0.
const TRIANGLE_ZERO_FRICTION: f64 = 0.75;
/// Category picks before [`try_mutate_once`] falls back to a sensed-part switch.
const CATEGORY_ATTEMPTS: usize = 64;
/// Kind picks inside one category before another category is picked.
const KIND_ATTEMPTS: usize = 64;

/// One applied mutation, for event logs (`Display` and serde give its snake_case name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mutation {
    SegmentLength,
    SegmentAmplitude,
    SegmentFrequency,
    SegmentFriction,
    SegmentPhase,
    SensorCopy,
    SensorAngle,
    SensorRadius,
    SensorDistance,
    SensorSensedPart,
    SensorTargetAmplitude,
    SensorTargetFrictionTerm,
    SensorTargetFrictionMagnitude,
    MoveMouth,
    MoveHeart,
    DeleteSegment,
    AddDanglingSegment,
    FuseDanglingEnds,
    ConnectDanglingEnds,
    AddTriangle,
    AddHinge,
    RemoveHinge,
    HingeAngle,
    HingeAmplitude,
    HingePhase,
    HingeStiffness,
    HingeSensed,
}

impl Mutation {
    /// Every kind the paper's rules make, in declaration order (the hinges' are [`Mutation::HINGES`]).
    pub const ALL: [Mutation; 20] = [
        Mutation::SegmentLength,
        Mutation::SegmentAmplitude,
        Mutation::SegmentFrequency,
        Mutation::SegmentFriction,
        Mutation::SegmentPhase,
        Mutation::SensorCopy,
        Mutation::SensorAngle,
        Mutation::SensorRadius,
        Mutation::SensorDistance,
        Mutation::SensorSensedPart,
        Mutation::SensorTargetAmplitude,
        Mutation::SensorTargetFrictionTerm,
        Mutation::SensorTargetFrictionMagnitude,
        Mutation::MoveMouth,
        Mutation::MoveHeart,
        Mutation::DeleteSegment,
        Mutation::AddDanglingSegment,
        Mutation::FuseDanglingEnds,
        Mutation::ConnectDanglingEnds,
        Mutation::AddTriangle,
    ];

    /// The kinds that add, remove or change torsional springs ([`MutationRules::hinges`]).
    pub const HINGES: [Mutation; 7] = [
        Mutation::AddHinge,
        Mutation::RemoveHinge,
        Mutation::HingeAngle,
        Mutation::HingeAmplitude,
        Mutation::HingePhase,
        Mutation::HingeStiffness,
        Mutation::HingeSensed,
    ];

    /// The short snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            Mutation::SegmentLength => "segment_length",
            Mutation::SegmentAmplitude => "segment_amplitude",
            Mutation::SegmentFrequency => "segment_frequency",
            Mutation::SegmentFriction => "segment_friction",
            Mutation::SegmentPhase => "segment_phase",
            Mutation::SensorCopy => "sensor_copy",
            Mutation::SensorAngle => "sensor_angle",
            Mutation::SensorRadius => "sensor_radius",
            Mutation::SensorDistance => "sensor_distance",
            Mutation::SensorSensedPart => "sensor_sensed_part",
            Mutation::SensorTargetAmplitude => "sensor_target_amplitude",
            Mutation::SensorTargetFrictionTerm => "sensor_target_friction_term",
            Mutation::SensorTargetFrictionMagnitude => "sensor_target_friction_magnitude",
            Mutation::MoveMouth => "move_mouth",
            Mutation::MoveHeart => "move_heart",
            Mutation::DeleteSegment => "delete_segment",
            Mutation::AddDanglingSegment => "add_dangling_segment",
            Mutation::FuseDanglingEnds => "fuse_dangling_ends",
            Mutation::ConnectDanglingEnds => "connect_dangling_ends",
            Mutation::AddTriangle => "add_triangle",
            Mutation::AddHinge => "add_hinge",
            Mutation::RemoveHinge => "remove_hinge",
            Mutation::HingeAngle => "hinge_angle",
            Mutation::HingeAmplitude => "hinge_amplitude",
            Mutation::HingePhase => "hinge_phase",
            Mutation::HingeStiffness => "hinge_stiffness",
            Mutation::HingeSensed => "hinge_sensed",
        }
    }
}

impl fmt::Display for Mutation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Draws whether a child is mutated (one U[0,1) draw < [`MUTATION_PROBABILITY`]) and, if so,
/// applies 1 + k mutations, each further one with probability [`MUTATE_AGAIN`], so
/// P(n) = 0.6 · 0.4ⁿ⁻¹. Returns the applied mutations in order; empty means unmutated.
///
/// A body no mutation can change (a lone point without segments) stays as it is, and the list
/// stops where a mutation could not be applied.
pub fn mutate_child(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Vec<Mutation> {
    let mut applied = Vec::new();
    if rng.random::<f64>() >= MUTATION_PROBABILITY {
        return applied;
    }
    while let Some(m) = try_mutate_once(desc, rng) {
        applied.push(m);
        if rng.random::<f64>() >= MUTATE_AGAIN {
            break;
        }
    }
    applied
}

/// Applies exactly one mutation that changes the body and returns its kind. Kinds that cannot
/// apply are re-picked, a bounded number of times, then a sensed-part switch (which always
/// applies) is made. A valid body stays valid and within [`within_ranges`].
///
/// # Panics
///
/// If the body has no segment (a lone point), which no mutation can change; use
/// [`try_mutate_once`] where such bodies may occur.
pub fn mutate_once(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Mutation {
    try_mutate_once(desc, rng)
        .expect("mutate_once needs a body with at least one segment: a lone point cannot mutate")
}

/// As [`mutate_once`], but returns `None`, with `desc` unchanged, for a body no mutation can
/// change (one without segments).
pub fn try_mutate_once(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    try_mutate_once_with(desc, MutationRules::default(), rng)
}

/// As [`try_mutate_once`], under `rules` (the paper's are [`MutationRules::default`]).
pub fn try_mutate_once_with(
    desc: &mut CreatureDesc,
    rules: MutationRules,
    rng: &mut Xoshiro256PlusPlus,
) -> Option<Mutation> {
    if desc.segments.is_empty() {
        return None;
    }
    for _ in 0..CATEGORY_ATTEMPTS {
        let categories = if rules.hinges { 4 } else { 3 };
        let category = rng.random_range(0..categories);
        for _ in 0..KIND_ATTEMPTS {
            let picked = attempt(desc, rng, |desc, rng| match category {
                0 => mutate_segment(desc, rng),
                1 => mutate_sensor(desc, rules.sensor_targets, rng),
                2 => mutate_body(desc, rng),
                _ => mutate_hinge(desc, rng),
            });
            if picked.is_some() {
                return picked;
            }
        }
    }
    // Unreachable in practice (the segment category always applies); keeps the promise anyway.
    attempt(desc, rng, |desc, rng| {
        let k = rng.random_range(0..desc.segments.len());
        let sensor = desc.segments[k].sensor.get_or_insert(ANCESTOR_SENSOR);
        sensor.senses = other_part(sensor.senses);
        Some(Mutation::SensorSensedPart)
    })
}

/// Checks a description against [`CreatureDesc::validate`], the segment limit and the ranges a
/// creature file may hold (every mutation stays inside them): 1 to [`MAX_SEGMENTS`] segments;
/// finite points; lengths, amplitudes, frequencies and friction magnitudes finite and ≥ 0;
/// phases in [0, 1]; stiffness and damping finite and ≥ 0 and masses finite and > 0 where given;
/// sensor radius and distance finite and ≥ 0, angle and strength finite.
pub fn within_ranges(desc: &CreatureDesc) -> Result<(), String> {
    use crate::base::text::short;
    desc.validate()?;
    let n = desc.segments.len();
    if n == 0 {
        return Err("the body has no segment: a mutable creature needs at least one".into());
    }
    if n > MAX_SEGMENTS {
        return Err(format!("{n} segments is too many: at most {MAX_SEGMENTS}"));
    }
    let finite = |v: f64| v.is_finite();
    let non_negative = |v: f64| v.is_finite() && v >= 0.0;
    for (i, p) in desc.points.iter().enumerate() {
        if !(finite(p.x) && finite(p.y)) {
            return Err(format!(
                "points[{i}] = ({}, {}) is not finite",
                short(p.x),
                short(p.y)
            ));
        }
        if let Some(m) = p.mass
            && !(m.is_finite() && m > 0.0)
        {
            return Err(format!(
                "points[{i}].mass = {}: it must be finite and > 0",
                short(m)
            ));
        }
    }
    for (k, s) in desc.segments.iter().enumerate() {
        let checks = [
            ("length", s.length, non_negative(s.length)),
            ("amplitude", s.amplitude, non_negative(s.amplitude)),
            ("frequency", s.frequency, non_negative(s.frequency)),
            ("phase", s.phase, (0.0..=1.0).contains(&s.phase)),
            ("friction", s.friction, non_negative(s.friction)),
            (
                "stiffness",
                s.stiffness.unwrap_or(0.0),
                s.stiffness.is_none_or(non_negative),
            ),
            (
                "damping",
                s.damping.unwrap_or(0.0),
                s.damping.is_none_or(non_negative),
            ),
        ];
        if let Some((field, v, _)) = checks.iter().find(|c| !c.2) {
            return Err(format!(
                "segments[{k}].{field} = {} is out of range",
                short(*v)
            ));
        }
        if let Some(sensor) = &s.sensor {
            let checks = [
                (
                    "angle_degrees",
                    sensor.angle_degrees,
                    finite(sensor.angle_degrees),
                ),
                ("distance", sensor.distance, non_negative(sensor.distance)),
                ("radius", sensor.radius, non_negative(sensor.radius)),
                ("strength", sensor.strength, finite(sensor.strength)),
            ];
            if let Some((field, v, _)) = checks.iter().find(|c| !c.2) {
                return Err(format!(
                    "segments[{k}].sensor.{field} = {} is out of range",
                    short(*v)
                ));
            }
            if let Some((i, m)) = sensor
                .also
                .as_slice()
                .iter()
                .enumerate()
                .find(|(_, m)| !finite(m.strength))
            {
                return Err(format!(
                    "segments[{k}].sensor.also[{i}].strength = {} is out of range",
                    short(m.strength)
                ));
            }
        }
    }
    for (k, h) in desc.hinges.iter().enumerate() {
        let checks = [
            ("angle_degrees", h.angle_degrees, finite(h.angle_degrees)),
            (
                "amplitude_degrees",
                h.amplitude_degrees,
                non_negative(h.amplitude_degrees),
            ),
            ("frequency", h.frequency, non_negative(h.frequency)),
            ("phase", h.phase, (0.0..=1.0).contains(&h.phase)),
            ("stiffness", h.stiffness, non_negative(h.stiffness)),
            ("damping", h.damping, non_negative(h.damping)),
            ("sensed_degrees", h.sensed_degrees, finite(h.sensed_degrees)),
        ];
        if let Some((field, v, _)) = checks.iter().find(|c| !c.2) {
            return Err(format!(
                "hinges[{k}].{field} = {} is out of range",
                short(*v)
            ));
        }
    }
    Ok(())
}

/// Runs one kind; keeps its result only if it applied and changed the body, and joined no two
/// coincident points with a segment of length > 0 that were not so joined before (connecting
/// or fusing onto coincident points, or lengthening a zero-length segment between them: a
/// spring without direction); else restores `desc`.
fn attempt(
    desc: &mut CreatureDesc,
    rng: &mut Xoshiro256PlusPlus,
    kind: impl FnOnce(&mut CreatureDesc, &mut Xoshiro256PlusPlus) -> Option<Mutation>,
) -> Option<Mutation> {
    let before = desc.clone();
    let applied = kind(desc, rng);
    if applied.is_some() {
        drop_broken_hinges(desc);
    }
    match applied {
        Some(m)
            if !desc.same_body(&before)
                && (desc.coincident_segment().is_none()
                    || before.coincident_segment().is_some()) =>
        {
            debug_assert!(
                before.validate().is_err() || desc.validate().is_ok(),
                "{m} made an invalid body: {:?}",
                desc.validate()
            );
            Some(m)
        }
        _ => {
            *desc = before;
            None
        }
    }
}

/// Drops the hinges a body change left without both arms (a segment deleted or moved): a hinge
/// lives where two segments meet.
fn drop_broken_hinges(desc: &mut CreatureDesc) {
    if desc.hinges.is_empty() {
        return;
    }
    let ends = desc.segment_ends();
    let n = desc.points.len();
    desc.hinges.retain(|h| h.check(0, n, &ends).is_ok());
}

// ---------------------------------------------------------------------------------------------
// Segment properties

fn mutate_segment(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    if desc.segments.is_empty() {
        return None;
    }
    let k = rng.random_range(0..desc.segments.len());
    let s = &mut desc.segments[k];
    Some(match rng.random_range(0..5u32) {
        0 => {
            s.length = rng.random_range(LENGTH_RANGE);
            Mutation::SegmentLength
        }
        1 => {
            s.amplitude = rng.random_range(AMPLITUDE_RANGE);
            Mutation::SegmentAmplitude
        }
        2 => {
            s.frequency = rng.random_range(FREQUENCY_RANGE);
            Mutation::SegmentFrequency
        }
        3 => {
            s.friction = rng.random_range(FRICTION_RANGE);
            Mutation::SegmentFriction
        }
        _ => {
            s.phase = new_phase(s.phase, rng);
            Mutation::SegmentPhase
        }
    })
}

/// A phase from [`PHASES`], redrawn while it equals `current` (1 counts as equal to 0). Each
/// draw is new with probability ≥ 6/8, so the loop ends.
fn new_phase(current: f64, rng: &mut Xoshiro256PlusPlus) -> f64 {
    loop {
        let p = PHASES[rng.random_range(0..PHASES.len())];
        if p != current && !(p == 0.0 && current == 1.0) {
            return p;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Sensors

fn mutate_sensor(
    desc: &mut CreatureDesc,
    targets: TargetMutation,
    rng: &mut Xoshiro256PlusPlus,
) -> Option<Mutation> {
    let n = desc.segments.len();
    if n == 0 {
        return None;
    }
    let k = rng.random_range(0..n);
    // Weights: copy 5, then seven kinds of weight 1.
    let kind = rng.random_range(0..12u32);
    if kind < 5 {
        let own = &desc.segments[k].sensor;
        let donors: Vec<usize> = (0..n)
            .filter(|&j| {
                // (A copy of an equal sensor would change nothing but its mark.)
                j != k
                    && desc.segments[j]
                        .sensor
                        .as_ref()
                        .is_some_and(|donor| own.as_ref().is_none_or(|own| !own.same_as(donor)))
            })
            .collect();
        if donors.is_empty() {
            return None;
        }
        let j = donors[rng.random_range(0..donors.len())];
        desc.segments[k].sensor = desc.segments[j].sensor.clone();
        return Some(Mutation::SensorCopy);
    }
    let sensor = desc.segments[k].sensor.get_or_insert(ANCESTOR_SENSOR);
    Some(match kind {
        5 => {
            sensor.angle_degrees = rng.random_range(SENSOR_ANGLE_RANGE);
            Mutation::SensorAngle
        }
        6 => {
            sensor.radius = rng.random_range(SENSOR_RADIUS_RANGE);
            Mutation::SensorRadius
        }
        7 => {
            sensor.distance = rng.random_range(SENSOR_DISTANCE_RANGE);
            Mutation::SensorDistance
        }
        8 => {
            sensor.senses = other_part(sensor.senses);
            Mutation::SensorSensedPart
        }
        9 => {
            let strength = rng.random_range(AMPLITUDE_STRENGTH_RANGE);
            set_target(sensor, SensorTarget::Amplitude, strength, targets);
            Mutation::SensorTargetAmplitude
        }
        10 => {
            let strength = rng.random_range(FRICTION_STRENGTH_RANGE);
            set_target(sensor, SensorTarget::FrictionTerm, strength, targets);
            Mutation::SensorTargetFrictionTerm
        }
        _ => {
            let strength = rng.random_range(FRICTION_STRENGTH_RANGE);
            set_target(sensor, SensorTarget::FrictionMagnitude, strength, targets);
            Mutation::SensorTargetFrictionMagnitude
        }
    })
}

/// Makes `sensor` drive `target` with `strength`: as its only target (`Switch`), or beside the
/// others it drives (`Add`: they are then listed in controller order, those of strength 0 left
/// out).
fn set_target(sensor: &mut SensorDesc, target: SensorTarget, strength: f64, rule: TargetMutation) {
    let mut strengths = [None; 3];
    if rule == TargetMutation::Add {
        for m in sensor.drives().filter(|m| m.strength != 0.0) {
            strengths[m.target.slot()] = Some(m.strength);
        }
    }
    strengths[target.slot()] = Some(strength);
    let mut drives = SensorTarget::ALL
        .into_iter()
        .zip(strengths)
        .filter_map(|(target, s)| s.map(|strength| Modulation { target, strength }));
    // `target` is among them, so there is a first.
    let first = drives.next().unwrap_or(Modulation { target, strength });
    sensor.target = first.target;
    sensor.strength = first.strength;
    sensor.also = MoreTargets::NONE;
    for m in drives {
        // At most three targets: two after the first.
        sensor.also.push(m);
    }
}

fn other_part(part: SensedPart) -> SensedPart {
    match part {
        SensedPart::Heart => SensedPart::Mouth,
        SensedPart::Mouth | SensedPart::Plant => SensedPart::Heart,
    }
}

/// 360° − angle, in [0, 360).
fn mirrored_angle(angle_degrees: f64) -> f64 {
    let a = (360.0 - angle_degrees).rem_euclid(360.0);
    // rem_euclid rounds a tiny negative value up to 360.
    if a >= 360.0 { 0.0 } else { a }
}

// ---------------------------------------------------------------------------------------------
// Body plan

fn mutate_body(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    match rng.random_range(0..6u32) {
        0 => move_organ(desc, rng),
        1 => delete_segment(desc, rng),
        2 => add_dangling_segment(desc, rng),
        3 => fuse_dangling_ends(desc, rng),
        4 => connect_dangling_ends(desc, rng),
        _ => add_triangle(desc, rng),
    }
}

/// A point index as stored; bodies within the segment limit have at most 16 points.
fn index(i: usize) -> u16 {
    u16::try_from(i).expect("a connected body of at most 15 segments has at most 16 points")
}

fn position(desc: &CreatureDesc, i: u16) -> (f64, f64) {
    let p = &desc.points[i as usize];
    (p.x, p.y)
}

fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    (dx * dx + dy * dy).sqrt()
}

/// Number of segment ends at each point.
fn valences(desc: &CreatureDesc) -> Vec<usize> {
    let mut v = vec![0; desc.points.len()];
    for s in &desc.segments {
        v[s.a as usize] += 1;
        v[s.b as usize] += 1;
    }
    v
}

fn joined(desc: &CreatureDesc, i: u16, j: u16) -> bool {
    desc.segments
        .iter()
        .any(|s| (s.a == i && s.b == j) || (s.a == j && s.b == i))
}

/// Removes point `i`, which no segment, heart or mouth may name, and renumbers the rest.
fn remove_point(desc: &mut CreatureDesc, i: u16) {
    debug_assert!(desc.heart != i && desc.mouth != Some(i));
    debug_assert!(desc.segments.iter().all(|s| s.a != i && s.b != i));
    desc.points.remove(i as usize);
    let shift = |j: &mut u16| {
        if *j > i {
            *j -= 1;
        }
    };
    for s in &mut desc.segments {
        shift(&mut s.a);
        shift(&mut s.b);
    }
    shift(&mut desc.heart);
    if let Some(m) = &mut desc.mouth {
        shift(m);
    }
    desc.hinges.retain(|h| h.joint != i && h.a != i && h.b != i);
    for h in &mut desc.hinges {
        shift(&mut h.joint);
        shift(&mut h.a);
        shift(&mut h.b);
    }
}

/// Moves the mouth or the heart (½ each; only the heart if there is no mouth) to a random point
/// that is neither.
fn move_organ(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    let free: Vec<u16> = (0..desc.points.len())
        .map(index)
        .filter(|&i| i != desc.heart && Some(i) != desc.mouth)
        .collect();
    if free.is_empty() {
        return None;
    }
    let mouth = desc.mouth.is_some() && rng.random::<f64>() < 0.5;
    let to = free[rng.random_range(0..free.len())];
    if mouth {
        desc.mouth = Some(to);
        Some(Mutation::MoveMouth)
    } else {
        desc.heart = to;
        Some(Mutation::MoveHeart)
    }
}

/// Deletes a random segment if at least one stays, no organ is left without a segment and the
/// rest still joins every remaining point; points left without a segment are removed.
fn delete_segment(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    if desc.segments.len() < 2 {
        return None;
    }
    let k = rng.random_range(0..desc.segments.len());
    let mut next = desc.clone();
    next.segments.remove(k);
    let valence = valences(&next);
    let orphans: Vec<u16> = (0..valence.len())
        .filter(|&i| valence[i] == 0)
        .map(index)
        .collect();
    if orphans
        .iter()
        .any(|&i| i == next.heart || Some(i) == next.mouth)
    {
        return None;
    }
    for &i in orphans.iter().rev() {
        remove_point(&mut next, i);
    }
    if next.first_unconnected_point().is_some() {
        return None;
    }
    *desc = next;
    Some(Mutation::DeleteSegment)
}

/// Copies a random segment onto a random point, ending at a new point at the template's length in
/// a random direction.
fn add_dangling_segment(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    if desc.segments.is_empty() || desc.segments.len() + 1 > MAX_SEGMENTS {
        return None;
    }
    let template = desc.segments[rng.random_range(0..desc.segments.len())].clone();
    let from = index(rng.random_range(0..desc.points.len()));
    let theta = rng.random_range(0.0..std::f64::consts::TAU);
    let outward = rng.random::<f64>() < 0.5;
    let (sin, cos) = libm::sincos(theta);
    let base = &desc.points[from as usize];
    let new = PointDesc {
        mark: None,
        x: base.x + template.length * cos,
        y: base.y + template.length * sin,
        mass: base.mass,
    };
    let to = index(desc.points.len());
    desc.points.push(new);
    let (a, b) = if outward { (from, to) } else { (to, from) };
    desc.segments.push(SegmentDesc { a, b, ..template });
    Some(Mutation::AddDanglingSegment)
}

/// For each dangling point (valence 1), its one neighbour.
fn dangling(desc: &CreatureDesc) -> Vec<(u16, u16)> {
    let valence = valences(desc);
    (0..desc.points.len())
        .filter(|&i| valence[i] == 1)
        .map(|i| {
            let i = index(i);
            let s = desc
                .segments
                .iter()
                .find(|s| s.a == i || s.b == i)
                .expect("a point of valence 1 has a segment");
            (i, if s.a == i { s.b } else { s.a })
        })
        .collect()
}

/// Merges a dangling point into another one whose neighbour differs: the dropped point's segment
/// now ends at the kept point, which keeps its place; an organ on the dropped point moves with
/// it, unless it would land on the other organ.
fn fuse_dangling_ends(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    let ends = dangling(desc);
    let organ = |i: u16| i == desc.heart || Some(i) == desc.mouth;
    let mut pairs = Vec::new();
    for &(keep, keep_nb) in &ends {
        for &(drop, drop_nb) in &ends {
            if keep != drop
                && keep_nb != drop
                && keep_nb != drop_nb
                && !(organ(keep) && organ(drop))
            {
                pairs.push((keep, drop));
            }
        }
    }
    if pairs.is_empty() {
        return None;
    }
    let (keep, drop) = pairs[rng.random_range(0..pairs.len())];
    for s in &mut desc.segments {
        if s.a == drop {
            s.a = keep;
        }
        if s.b == drop {
            s.b = keep;
        }
    }
    if desc.heart == drop {
        desc.heart = keep;
    }
    if desc.mouth == Some(drop) {
        desc.mouth = Some(keep);
    }
    remove_point(desc, drop);
    Some(Mutation::FuseDanglingEnds)
}

/// Joins two dangling points with a new segment as long as their distance (clamped), copying a
/// random segment's other parameters, with ½ no oscillation.
fn connect_dangling_ends(
    desc: &mut CreatureDesc,
    rng: &mut Xoshiro256PlusPlus,
) -> Option<Mutation> {
    if desc.segments.len() + 1 > MAX_SEGMENTS {
        return None;
    }
    let ends = dangling(desc);
    let mut pairs = Vec::new();
    for (n, &(i, _)) in ends.iter().enumerate() {
        for &(j, _) in &ends[n + 1..] {
            if !joined(desc, i, j) {
                pairs.push((i, j));
            }
        }
    }
    if pairs.is_empty() {
        return None;
    }
    let (i, j) = pairs[rng.random_range(0..pairs.len())];
    let template = desc.segments[rng.random_range(0..desc.segments.len())].clone();
    let still = rng.random::<f64>() < 0.5;
    let forward = rng.random::<f64>() < 0.5;
    let (a, b) = if forward { (i, j) } else { (j, i) };
    let length =
        distance(position(desc, i), position(desc, j)).clamp(CLAMPED_LENGTH.0, CLAMPED_LENGTH.1);
    let amplitude = if still { 0.0 } else { template.amplitude };
    desc.segments.push(SegmentDesc {
        a,
        b,
        length,
        amplitude,
        ..template
    });
    Some(Mutation::ConnectDanglingEnds)
}

/// Builds a triangle on a segment with a free end: a new apex joined to both of its ends.
fn add_triangle(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    let n = desc.segments.len();
    if n == 0 || n + 2 > MAX_SEGMENTS {
        return None;
    }
    let valence = valences(desc);
    let k = (0..TRIANGLE_TRIES)
        .map(|_| rng.random_range(0..n))
        .find(|&k| {
            let s = &desc.segments[k];
            valence[s.a as usize] < 3 || valence[s.b as usize] < 3
        })?;
    let (ia, ib) = (desc.segments[k].a, desc.segments[k].b);
    let (pa, pb) = (position(desc, ia), position(desc, ib));
    let length = distance(pa, pb);
    let base = length.clamp(CLAMPED_LENGTH.0, CLAMPED_LENGTH.1);
    let mut side = if rng.random::<f64>() < 0.5 {
        rng.random_range(LENGTH_RANGE)
    } else {
        base
    };
    if side < base / 2.0 {
        side = base;
    }
    let height = (side * side - base * base / 4.0).max(0.0).sqrt();
    let (ux, uy) = if length > 0.0 {
        ((pb.0 - pa.0) / length, (pb.1 - pa.1) / length)
    } else {
        (1.0, 0.0)
    };
    let mid = ((pa.0 + pb.0) / 2.0, (pa.1 + pb.1) / 2.0);
    let plus = (mid.0 - height * uy, mid.1 + height * ux);
    let minus = (mid.0 + height * uy, mid.1 - height * ux);
    let others: Vec<(f64, f64)> = (0..desc.points.len())
        .map(index)
        .filter(|&i| i != ia && i != ib)
        .map(|i| position(desc, i))
        .collect();
    let apex = if others.is_empty() {
        plus
    } else {
        let count = others.len() as f64;
        let centroid = (
            others.iter().map(|p| p.0).sum::<f64>() / count,
            others.iter().map(|p| p.1).sum::<f64>() / count,
        );
        if distance(minus, centroid) > distance(plus, centroid) {
            minus
        } else {
            plus
        }
    };
    let inward = rng.random::<f64>() < 0.5;
    let template = desc.segments[rng.random_range(0..n)].clone();
    let mirror = (rng.random::<f64>() < 0.5).then(|| rng.random_range(0..2usize));
    let zero_friction = rng.random::<f64>() < TRIANGLE_ZERO_FRICTION;

    let s = desc.segments[k].clone();
    let q = index(desc.points.len());
    desc.points.push(PointDesc {
        mark: None,
        x: apex.0,
        y: apex.1,
        mass: desc.points[ia as usize].mass,
    });
    for (m, end) in [ia, ib].into_iter().enumerate() {
        let (a, b) = if inward { (end, q) } else { (q, end) };
        let mut sensor = template.sensor.clone();
        if mirror == Some(m)
            && let Some(sensor) = &mut sensor
        {
            sensor.angle_degrees = mirrored_angle(sensor.angle_degrees);
        }
        desc.segments.push(SegmentDesc {
            mark: None,
            a,
            b,
            length: side,
            amplitude: s.amplitude,
            frequency: s.frequency,
            phase: s.phase,
            friction: s.friction,
            stiffness: template.stiffness,
            damping: template.damping,
            sensor,
        });
    }
    if zero_friction {
        desc.segments[k].friction = 0.0;
    }
    Some(Mutation::AddTriangle)
}

// ---------------------------------------------------------------------------------------------
// Torsional springs (only where the scenario's `evolution.torsion` is on)

/// A new hinge's stiffness k_t (torque per radian): a segment of the paper's stiffness 5 and
/// length 1 resists a stretch of its end about as much as a hinge of stiffness 5 a sideways
/// move of it; a new hinge starts five times softer, to be made stiffer by mutation.
pub const HINGE_STIFFNESS: f64 = 1.0;
/// A hinge's damping per unit of its stiffness, c_t / k_t, kept by every mutation: the paper's
/// segments' k_d / k_s. With arms of length ℓ a hinge vibrates at ω² ≈ 4 k_t / (m ℓ²) and
/// damps at λ ≈ 4 c_t / (m ℓ²) (plus the base damping). Modified Euler (the original's step)
/// gains energy on a vibration unless λ ≥ dt·ω²/2, which this ratio gives at dt ≤ 0.2; and its
/// explicit damping needs dt·λ < 2, which holds while dt·ω < 1.4.
pub const HINGE_DAMPING_RATIO: f64 = 0.1;
/// A new or changed hinge's amplitude, degrees: U[0, 45).
pub const HINGE_AMPLITUDE_RANGE: Range<f64> = 0.0..45.0;
/// A changed hinge's rest angle moves by U[−30, 30) degrees (kept in [−180, 180]).
pub const HINGE_ANGLE_STEP: Range<f64> = -30.0..30.0;
/// A changed hinge's stiffness is multiplied by U[0.5, 2), at most [`HINGE_MAX_STIFFNESS`], its
/// damping with it ([`HINGE_DAMPING_RATIO`]).
pub const HINGE_STIFFNESS_FACTOR: Range<f64> = 0.5..2.0;
/// The stiffest hinge mutation makes: on the shortest arms a body can have (a segment of the
/// shortest length, 0.5, at its largest swing, 0.3) its dt·ω at the original's dt = 0.1 is
/// about 0.9 and its dt·λ about 0.9, within modified Euler's limits (and the guard's bound,
/// which is larger, within 2).
pub const HINGE_MAX_STIFFNESS: f64 = 2.0;
/// A changed hinge's sensor addition, degrees: U[−30, 30).
pub const HINGE_SENSED_RANGE: Range<f64> = -30.0..30.0;

/// One of three, equally likely: add a hinge at a joint of two segments that has none, remove a
/// hinge, or change one hinge's rest angle, amplitude, phase, stiffness or sensor addition (a
/// fifth each). A new hinge's rest angle is the angle its arms make in the body as written (it
/// starts at rest), its frequency its first arm's, its phase one of [`PHASES`], its amplitude
/// U[`HINGE_AMPLITUDE_RANGE`].
fn mutate_hinge(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    match rng.random_range(0..3u32) {
        0 => add_hinge(desc, rng),
        1 => {
            if desc.hinges.is_empty() {
                return None;
            }
            let k = rng.random_range(0..desc.hinges.len());
            desc.hinges.remove(k);
            Some(Mutation::RemoveHinge)
        }
        _ => {
            if desc.hinges.is_empty() {
                return None;
            }
            let k = rng.random_range(0..desc.hinges.len());
            let h = &mut desc.hinges[k];
            Some(match rng.random_range(0..5u32) {
                0 => {
                    let moved = h.angle_degrees + rng.random_range(HINGE_ANGLE_STEP);
                    h.angle_degrees = moved.clamp(-180.0, 180.0);
                    Mutation::HingeAngle
                }
                1 => {
                    h.amplitude_degrees = rng.random_range(HINGE_AMPLITUDE_RANGE);
                    Mutation::HingeAmplitude
                }
                2 => {
                    h.phase = new_phase(h.phase, rng);
                    Mutation::HingePhase
                }
                3 => {
                    let stiffer = h.stiffness * rng.random_range(HINGE_STIFFNESS_FACTOR);
                    h.stiffness = stiffer.min(HINGE_MAX_STIFFNESS);
                    h.damping = h.stiffness * HINGE_DAMPING_RATIO;
                    Mutation::HingeStiffness
                }
                _ => {
                    h.sensed_degrees = rng.random_range(HINGE_SENSED_RANGE);
                    Mutation::HingeSensed
                }
            })
        }
    }
}

/// Adds a hinge at a random joint of two segments that has none (see [`mutate_hinge`]).
fn add_hinge(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus) -> Option<Mutation> {
    let n = desc.points.len();
    let mut neighbours: Vec<Vec<u16>> = vec![Vec::new(); n];
    for s in &desc.segments {
        for (p, q) in [(s.a, s.b), (s.b, s.a)] {
            let list = &mut neighbours[p as usize];
            if !list.contains(&q) {
                list.push(q);
            }
        }
    }
    let free: Vec<(u16, u16, u16)> = neighbours
        .iter()
        .enumerate()
        .flat_map(|(j, list)| {
            let j = index(j);
            list.iter().enumerate().flat_map(move |(x, &a)| {
                list[x + 1..].iter().map(move |&b| (j, a.min(b), a.max(b)))
            })
        })
        .filter(|&key| !desc.hinges.iter().any(|h| h.key() == key))
        .collect();
    if free.is_empty() {
        return None;
    }
    let (joint, a, b) = free[rng.random_range(0..free.len())];
    let angle_degrees = desc.angle_degrees_at(joint, a, b);
    let frequency = segment_between(&desc.segment_ends(), joint, a)
        .map_or(0.0, |k| desc.segments[k as usize].frequency);
    let amplitude = rng.random_range(HINGE_AMPLITUDE_RANGE);
    let phase = PHASES[rng.random_range(0..PHASES.len())];
    desc.hinges.push(HingeDesc {
        joint,
        a,
        b,
        angle_degrees: angle_degrees.clamp(-180.0, 180.0),
        amplitude_degrees: amplitude,
        frequency,
        phase,
        stiffness: HINGE_STIFFNESS,
        damping: HINGE_STIFFNESS * HINGE_DAMPING_RATIO,
        sensed_degrees: 0.0,
        mark: None,
    });
    Some(Mutation::AddHinge)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirrored_angles_wrap_into_a_turn() {
        assert_eq!(mirrored_angle(140.0), 220.0);
        assert_eq!(mirrored_angle(0.0), 0.0);
        assert_eq!(mirrored_angle(360.0), 0.0);
        assert_eq!(mirrored_angle(-30.0), 30.0);
        assert_eq!(mirrored_angle(725.0), 355.0);
        let tiny = mirrored_angle(360.0 + 1e-14);
        assert!((0.0..360.0).contains(&tiny), "{tiny}");
    }

    #[test]
    fn names_are_snake_case_and_distinct() {
        let mut names: Vec<&str> = Mutation::ALL
            .iter()
            .chain(&Mutation::HINGES)
            .map(|m| m.name())
            .collect();
        assert!(
            names
                .iter()
                .all(|n| n.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        );
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Mutation::ALL.len() + Mutation::HINGES.len());
        assert_eq!(Mutation::SegmentLength.to_string(), "segment_length");
    }
}
