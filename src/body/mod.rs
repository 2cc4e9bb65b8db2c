//! A creature's body as components on one entity: the one place where its state lives.
//!
//! A creature is one entity. What it is and how it moves sits in components on that entity,
//! each a list laid out for the per-body loops and each written by one stage:
//!
//! | component | holds | written by |
//! |---|---|---|
//! | [`Creature`] | id and type | spawn |
//! | [`Points`] | every point mass's position, previous position, velocity and mass | the integration stage (and whoever moves a creature) |
//! | [`Frictions`] | every point's friction accumulation f_i | the friction stage |
//! | [`Segments`] | every segment's parameters (its genome) | spawn |
//! | [`Springs`] | every segment's ends, k_s, k_d (a copy of its [`Segment`], laid out for the loops) and this step's [`SegmentDrive`] | the oscillation stage (the drive); the body pass refreshes the rest when [`Segments`] changes |
//! | [`Sensors`] | the sensor of every segment that has one | spawn |
//! | [`SensorReadings`] | what each segment's sensor read at the end of the last step | the sensing stage |
//! | [`Organs`] | which points are the heart and the mouth | spawn |
//! | [`OrganPaths`] | where the heart and mouth are, and were at the step's start | the body pass, after integration |
//! | [`Travel`] | the distance its centre of mass has travelled | the integration stage |
//!
//! Stages keep what they derive from these in components of their own, on the same entity,
//! registered by their plugins (the oscillation stage's `Oscillation`, sensing's
//! `SensorProbes`, capture's `MouthMemo`). Points and segments are referred to by *local index*:
//! their place in these lists, the order of the creature file.

pub mod creature;
pub mod hinge;

use bevy_ecs::lifecycle::HookContext;
use bevy_ecs::prelude::*;
use bevy_ecs::world::DeferredWorld;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;

/// Points held in a body's own component, without a heap block of their own. A pass over the
/// creatures then streams through the ECS tables' columns instead of jumping to a heap block
/// per list per creature (which made the physics of 10,000 creatures twice as slow), but each
/// component is as large as its inline room whatever the body uses, and in a pass too large
/// for the caches the room a body leaves unused costs memory traffic as much as the room it
/// uses. So the room is the size of the project's evolved reference body
/// (`assets/creatures/evolved.ron`, 10 points and 13 segments: the benchmarks' ladder), which
/// holds every body of the original program's runs in `tests/data/turk-files/` (2 to 7
/// points); a larger body keeps that list on the heap (the same results, more slowly).
pub const INLINE_POINTS: usize = 10;
/// Segments held in a body's own component (see [`INLINE_POINTS`]).
pub const INLINE_SEGMENTS: usize = 13;

/// A list of one entry per point, inline up to [`INLINE_POINTS`].
pub type PerPoint<T> = SmallVec<[T; INLINE_POINTS]>;
/// A list of one entry per segment, inline up to [`INLINE_SEGMENTS`].
pub type PerSegment<T> = SmallVec<[T; INLINE_SEGMENTS]>;

/// A creature: the entity that holds its body.
#[derive(Component, Debug, Clone, PartialEq, Eq)]
#[require(
    Travel,
    Points,
    Frictions,
    Segments,
    Springs,
    Sensors,
    SensorReadings,
    Organs,
    OrganPaths
)]
#[component(on_add = count_arrival, on_remove = count_departure)]
pub struct Creature {
    /// Stable identity, unique in a world and increasing in birth order: the tie-breaker wherever
    /// order matters (capture order, output order, state hash).
    pub id: u64,
    /// The creature's type (species), an index into [`crate::evolution::species::TypeRegistry`].
    pub species: u32,
}

/// How many creatures and points the world holds (kept by [`Creature`]'s hooks): what decides
/// whether a stage is worth spreading over threads.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BodyCount {
    pub creatures: usize,
    pub points: usize,
}

fn count_arrival(mut world: DeferredWorld, context: HookContext) {
    let n = world.get::<Points>(context.entity).map_or(0, |p| p.0.len());
    if let Some(mut census) = world.get_resource_mut::<BodyCount>() {
        census.creatures += 1;
        census.points += n;
    }
}

fn count_departure(mut world: DeferredWorld, context: HookContext) {
    let n = world.get::<Points>(context.entity).map_or(0, |p| p.0.len());
    if let Some(mut census) = world.get_resource_mut::<BodyCount>() {
        census.creatures = census.creatures.saturating_sub(1);
        census.points = census.points.saturating_sub(n);
    }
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

/// One point mass's state. Positions are always wrapped into the torus `[0, width) × [0, height)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    pub position: DVec2,
    /// Position at the start of the current step (wrapped): with `position`, the path the point
    /// followed during the step, for the swept capture test.
    pub previous: DVec2,
    pub velocity: DVec2,
    pub mass: f64,
}

/// A creature's point masses, by local index.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Points(pub PerPoint<PointState>);

/// Each point's clamped friction accumulation f_i ∈ [0, 1] (by local index), written by the
/// friction stage: 0 slides freely, 1 is fully sticky.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Frictions(pub PerPoint<f64>);

/// A point as a checkpoint and [`crate::sim::headless::Simulation::points_of`] show it: its state,
/// its index and its friction accumulation together.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointMass {
    /// Index of this point in its creature (the order of the creature file).
    pub index: u16,
    pub position: DVec2,
    pub previous: DVec2,
    pub velocity: DVec2,
    pub mass: f64,
    /// The clamped friction accumulation f_i ∈ [0, 1].
    pub friction: f64,
}

impl PointMass {
    /// Point `index` of a body, with its friction accumulation `friction`.
    pub fn of(index: usize, state: &PointState, friction: f64) -> PointMass {
        PointMass {
            index: index as u16,
            position: state.position,
            previous: state.previous,
            velocity: state.velocity,
            mass: state.mass,
            friction,
        }
    }

    /// Its state.
    pub fn state(&self) -> PointState {
        PointState {
            position: self.position,
            previous: self.previous,
            velocity: self.velocity,
            mass: self.mass,
        }
    }
}

/// Which points are the creature's heart (exactly one) and mouth (at most one; food creatures
/// have none), by local index.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Organs {
    pub heart: Option<u16>,
    pub mouth: Option<u16>,
}

/// Where a creature's heart and mouth are after this step's integration, and were at its
/// start: each `[position, previous]` (zeros for an organ it lacks). Written by the body pass
/// while the body is in cache, so that the grid and capture stages need not visit the points.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq)]
pub struct OrganPaths {
    pub heart: [DVec2; 2],
    pub mouth: [DVec2; 2],
}

impl OrganPaths {
    /// The paths of the organs `organs` of `points`.
    #[inline]
    pub fn of(organs: &Organs, points: &[PointState]) -> OrganPaths {
        let at = |i: Option<u16>| {
            i.and_then(|i| points.get(i as usize))
                .map_or([DVec2::ZERO; 2], |p| [p.position, p.previous])
        };
        OrganPaths {
            heart: at(organs.heart),
            mouth: at(organs.mouth),
        }
    }
}

/// A segment: a damped spring from point `a` to point `b` whose rest length oscillates and which
/// makes one end sticky and the other slippery in time with the oscillation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// A creature's segments, in file order.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Segments(pub Vec<Segment>);

/// What the oscillation stage computed for a segment this step, read by the friction and
/// integration stages.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SegmentDrive {
    /// Rest length L_rest this step.
    pub rest_length: f64,
    /// Friction term f_k this step (added to point `a`, subtracted from point `b`).
    pub friction_term: f64,
}

/// What the friction and integration stages read of a segment: its ends and spring constants
/// (as its [`Segment`] has them) and this step's drive. Kept small: these lists are streamed at
/// every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// End points (local indices).
    pub a: u16,
    pub b: u16,
    pub stiffness: f64,
    pub damping: f64,
    /// This step's rest length and friction term.
    pub drive: SegmentDrive,
}

impl Spring {
    /// The spring of `segment`, with its current `drive`.
    #[inline]
    pub fn of(segment: &Segment, drive: SegmentDrive) -> Spring {
        Spring {
            a: segment.a,
            b: segment.b,
            stiffness: segment.stiffness,
            damping: segment.damping,
            drive,
        }
    }
}

/// Every segment's spring, in file order (see [`Spring`]).
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Springs(pub PerSegment<Spring>);

impl Springs {
    /// The springs of `segments` with their `drives`.
    pub fn of(segments: &[Segment], drives: impl IntoIterator<Item = SegmentDrive>) -> Springs {
        Springs(
            segments
                .iter()
                .zip(drives)
                .map(|(s, d)| Spring::of(s, d))
                .collect(),
        )
    }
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

impl SensorTarget {
    /// The three targets in the original program's controller order (amplitude, foot
    /// magnitude, foot shift), the order of [`Sensor::modulation`]'s array.
    pub const ALL: [SensorTarget; 3] = [
        SensorTarget::Amplitude,
        SensorTarget::FrictionMagnitude,
        SensorTarget::FrictionTerm,
    ];

    /// Its place in [`SensorTarget::ALL`] and in [`Sensor::modulation`]'s array.
    #[inline]
    pub fn slot(self) -> usize {
        match self {
            SensorTarget::Amplitude => 0,
            SensorTarget::FrictionMagnitude => 1,
            SensorTarget::FrictionTerm => 2,
        }
    }
}

/// One more target a sensor drives, and how strongly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Modulation {
    pub target: SensorTarget,
    /// Added to the target, times the reading, while the sensor fires.
    #[serde(deserialize_with = "crate::base::bounds::finite")]
    pub strength: f64,
}

/// The targets a sensor drives besides its first (`Sensor::target`): none for the paper's
/// sensor, which has one target; up to two for the original program's, whose three
/// controllers (one per target) can each read the sensor (its "switch what the sensor
/// modifies" mutations turn one more on and leave the others be). Written as a list, left out
/// when empty; each target appears at most once in a sensor ([`MoreTargets::repeats`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoreTargets {
    len: u8,
    items: [Modulation; 2],
}

impl MoreTargets {
    /// Most entries: the targets other than the first.
    pub const CAPACITY: usize = 2;
    const EMPTY: Modulation = Modulation {
        target: SensorTarget::Amplitude,
        strength: 0.0,
    };

    /// No more targets (the paper's sensor).
    pub const NONE: MoreTargets = MoreTargets {
        len: 0,
        items: [Self::EMPTY; 2],
    };

    /// These entries; `None` when there are more than [`MoreTargets::CAPACITY`].
    pub fn from_slice(items: &[Modulation]) -> Option<MoreTargets> {
        let mut more = MoreTargets::NONE;
        for &m in items {
            if !more.push(m) {
                return None;
            }
        }
        Some(more)
    }

    /// Appends `m`; false when full.
    pub fn push(&mut self, m: Modulation) -> bool {
        let Some(slot) = self.items.get_mut(self.len as usize) else {
            return false;
        };
        *slot = m;
        self.len += 1;
        true
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn as_slice(&self) -> &[Modulation] {
        &self.items[..self.len as usize]
    }

    pub fn as_mut_slice(&mut self) -> &mut [Modulation] {
        &mut self.items[..self.len as usize]
    }

    /// A target that appears twice among `first` and these, if any.
    pub fn repeats(&self, first: SensorTarget) -> Option<SensorTarget> {
        let mut seen = [false; 3];
        seen[first.slot()] = true;
        for m in self.as_slice() {
            if std::mem::replace(&mut seen[m.target.slot()], true) {
                return Some(m.target);
            }
        }
        None
    }
}

impl Default for MoreTargets {
    fn default() -> Self {
        MoreTargets::NONE
    }
}

impl Serialize for MoreTargets {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

impl<'de> Deserialize<'de> for MoreTargets {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let items = Vec::<Modulation>::deserialize(d)?;
        MoreTargets::from_slice(&items).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "{} more targets: a sensor drives at most three targets (its first and two more)",
                items.len()
            ))
        })
    }
}

/// A proximity sensor carried by a segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// Further targets it drives (the original program's sensors; none in the paper's).
    #[serde(default, skip_serializing_if = "MoreTargets::is_empty")]
    pub also: MoreTargets,
}

impl Sensor {
    /// What this sensor adds to (amplitude, friction magnitude m_k, friction term f_k) when it
    /// reads `value`: each target it drives gets its own strength × `value`, the others 0.
    #[inline]
    pub fn modulation(&self, value: f64) -> [f64; 3] {
        let mut out = [0.0; 3];
        out[self.target.slot()] = self.strength * value;
        for m in self.also.as_slice() {
            out[m.target.slot()] = m.strength * value;
        }
        out
    }

    /// Whether a reading changes anything: some target's strength is not 0.
    #[inline]
    pub fn acts(&self) -> bool {
        self.drives().any(|m| m.strength != 0.0)
    }

    /// Whether it can ever fire: a radius above 0 and a strength that is not 0.
    #[inline]
    pub fn can_fire(&self) -> bool {
        self.radius > 0.0 && self.acts()
    }

    /// Every target it drives with its strength, the first first.
    pub fn drives(&self) -> impl Iterator<Item = Modulation> + '_ {
        drives(self.target, self.strength, &self.also)
    }
}

/// A sensor's first target and strength, then its further ones: what [`Sensor::drives`] and
/// [`creature::SensorDesc::drives`] list.
pub(crate) fn drives(
    target: SensorTarget,
    strength: f64,
    also: &MoreTargets,
) -> impl Iterator<Item = Modulation> + '_ {
    std::iter::once(Modulation { target, strength }).chain(also.as_slice().iter().copied())
}

/// The sensor of every segment (by segment index; `None` for a segment without one).
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct Sensors(pub Vec<Option<Sensor>>);

/// What each segment's sensor sensed at the end of the last step (from the positions the next
/// step starts from), by segment index: 1 or 0 in the all-or-nothing response, the number of
/// sensed parts in the count response; 0 for a segment without a sensor. The oscillation stage
/// adds `strength × value` to the sensor's target.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct SensorReadings(pub PerSegment<f64>);

/// A sensor's reading, as a checkpoint holds it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorReading {
    pub value: f64,
}

/// What the sensor of segment `k` adds to its segment at its current reading (zeros without a
/// sensor).
#[inline]
pub fn modulation_of(sensors: &Sensors, readings: &SensorReadings, k: usize) -> [f64; 3] {
    match sensors.0.get(k).copied().flatten() {
        Some(sensor) => sensor.modulation(readings.0.get(k).copied().unwrap_or(0.0)),
        None => [0.0; 3],
    }
}

/// Everything a creature's entity is spawned with.
#[derive(Bundle, Debug, Clone)]
pub struct BodyBundle {
    pub creature: Creature,
    pub travel: Travel,
    pub points: Points,
    pub frictions: Frictions,
    pub segments: Segments,
    pub springs: Springs,
    pub sensors: Sensors,
    pub readings: SensorReadings,
    pub organs: Organs,
    pub paths: OrganPaths,
}

impl BodyBundle {
    /// A body from its parts (the lists by local index), with its organs' paths worked out.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        creature: Creature,
        travel: Travel,
        points: Vec<PointState>,
        frictions: Vec<f64>,
        segments: Vec<Segment>,
        drives: impl IntoIterator<Item = SegmentDrive>,
        sensors: Vec<Option<Sensor>>,
        readings: Vec<f64>,
        organs: Organs,
    ) -> BodyBundle {
        let springs = Springs::of(&segments, drives);
        let paths = OrganPaths::of(&organs, &points);
        BodyBundle {
            creature,
            travel,
            points: Points(SmallVec::from_vec(points)),
            frictions: Frictions(SmallVec::from_vec(frictions)),
            segments: Segments(segments),
            springs,
            sensors: Sensors(sensors),
            readings: SensorReadings(SmallVec::from_vec(readings)),
            organs,
            paths,
        }
    }
}

/// Whether, since the last step's body pass, something other than the stages moved points
/// (a host, a contest putting its captured back): set by the body pass. What sensing and
/// capture keep from step to step is then void.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PartsMoved(pub bool);
