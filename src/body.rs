//! The parts of a creature as ECS components.
//!
//! A creature is one entity carrying [`Creature`], [`Travel`] and the two relationship targets
//! [`Points`] and [`Segments`]. Each of its point masses is an entity of its own with a [`PointMass`]
//! (and [`Mouth`] or [`Heart`] where the paper puts them) and a [`PointOf`] pointing back at the
//! creature; each segment is an entity with a [`Segment`], the [`SegmentDrive`] the oscillation stage
//! writes, an optional [`Sensor`], and a [`SegmentOf`]. Both relationships are `linked_spawn`, so
//! despawning a creature despawns all of its parts.
//!
//! Points and segments refer to each other by *local index* (the point's position in the creature
//! file), not by entity, so a body can be gathered into dense arrays without a lookup per spring.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A creature: the root entity that owns its points and segments.
#[derive(Component, Debug, Clone, PartialEq, Eq)]
#[require(crate::dense::CreatureSlot, Travel)]
pub struct Creature {
    /// Stable identity, unique in a world and increasing in birth order: the tie-breaker wherever
    /// order matters (capture order, output order, state hash).
    pub id: u64,
    /// The creature's type (species), an index into [`crate::species::TypeRegistry`].
    pub species: u32,
}

/// Distance travelled by a creature's centre of mass since it was spawned, unwrapped (the torus
/// wrap does not reset it). Updated by the integration stage.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Travel {
    /// Sum over steps of the mass-weighted mean point displacement.
    pub displacement: DVec2,
    /// Steps this creature has been integrated.
    pub steps: u64,
}

/// Marks a point entity as belonging to a creature.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = Points)]
pub struct PointOf(pub Entity);

/// The point entities of a creature (relationship target of [`PointOf`]).
#[derive(Component, Debug, Default)]
#[relationship_target(relationship = PointOf, linked_spawn)]
pub struct Points(Vec<Entity>);

impl Points {
    /// The point entities, in spawn order.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// Marks a segment entity as belonging to a creature.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = Segments)]
pub struct SegmentOf(pub Entity);

/// The segment entities of a creature (relationship target of [`SegmentOf`]).
#[derive(Component, Debug, Default)]
#[relationship_target(relationship = SegmentOf, linked_spawn)]
pub struct Segments(Vec<Entity>);

impl Segments {
    /// The segment entities, in spawn order (the order of the creature file).
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// A point mass. Positions are always wrapped into the torus `[0, width) × [0, height)`.
#[derive(Component, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[require(crate::dense::PointSlot)]
pub struct PointMass {
    /// Index of this point in its creature (the order of the creature file).
    pub index: u16,
    pub position: DVec2,
    /// Position at the start of the current step (wrapped): with `position`, the path the point
    /// followed during the step, for the swept capture test.
    pub previous: DVec2,
    pub velocity: DVec2,
    pub mass: f64,
    /// The clamped friction accumulation f_i ∈ [0, 1] written by the friction stage: 0 slides
    /// freely, 1 is fully sticky.
    pub friction: f64,
}

/// The creature's mouth (one point at most; food creatures have none).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Mouth;

/// The creature's heart (exactly one point).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Heart;

/// A segment: a damped spring from point `a` to point `b` whose rest length oscillates and which
/// makes one end sticky and the other slippery in time with the oscillation.
#[derive(Component, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[require(crate::dense::SegmentSlot)]
pub struct Segment {
    /// First point (local index). It gains the friction term f_k.
    pub a: u16,
    /// Second point (local index). It loses the friction term f_k.
    pub b: u16,
    /// Base rest length L_seg.
    pub length: f64,
    /// Oscillation amplitude a: the rest length is L_seg (1 + a sin θ).
    pub amplitude: f64,
    /// Angular frequency f, in radians per unit of simulated time: θ = f t + 2π p.
    pub frequency: f64,
    /// Phase p, in cycles.
    pub phase: f64,
    /// Friction magnitude m_k: f_k = +m_k while cos θ > 0, else −m_k.
    pub friction: f64,
    /// Spring stiffness k_s.
    pub stiffness: f64,
    /// Spring damping k_d.
    pub damping: f64,
}

/// What the oscillation stage computed for a segment this step, read by the friction and
/// integration stages.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SegmentDrive {
    /// Rest length L_rest this step.
    pub rest_length: f64,
    /// Friction term f_k this step (added to point `a`, subtracted from point `b`).
    pub friction_term: f64,
}

/// Which part of other creatures a sensor responds to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum SensedPart {
    #[default]
    Heart,
    Mouth,
    /// The plant sensor of a student fork of the original program (its sensor type 2). This world
    /// has no plants, so it never fires; it exists so that such creatures import and export
    /// unchanged.
    Plant,
}

/// What a firing sensor adds its strength m to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum SensorTarget {
    /// The segment's amplitude a.
    #[default]
    Amplitude,
    /// The segment's friction term f_k (after the sign flip).
    FrictionTerm,
    /// The segment's friction magnitude m_k (before the sign flip).
    FrictionMagnitude,
}

/// A proximity sensor carried by a segment. Its segment also carries a [`SensorReading`].
#[derive(Component, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[require(SensorReading)]
pub struct Sensor {
    /// Angle from the segment's direction (from point `b` to point `a`), degrees, anticlockwise.
    pub angle_degrees: f64,
    /// Distance of the sensor centre from the segment's midpoint.
    pub distance: f64,
    /// Sensing radius.
    pub radius: f64,
    pub senses: SensedPart,
    /// Modulation strength m, added to the target while the sensor fires.
    pub strength: f64,
    pub target: SensorTarget,
}

/// What a segment's [`Sensor`] sensed at the end of the last step (from the positions the next
/// step starts from): 1 or 0 in the all-or-nothing response, the number of sensed parts in the
/// count response. The oscillation stage adds `strength × value` to the sensor's target.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorReading {
    pub value: f64,
}

impl Sensor {
    /// What this sensor adds to (amplitude, friction magnitude m_k, friction term f_k) when it
    /// reads `value`.
    #[inline]
    pub fn modulation(&self, value: f64) -> [f64; 3] {
        let m = self.strength * value;
        match self.target {
            SensorTarget::Amplitude => [m, 0.0, 0.0],
            SensorTarget::FrictionMagnitude => [0.0, m, 0.0],
            SensorTarget::FrictionTerm => [0.0, 0.0, m],
        }
    }
}
