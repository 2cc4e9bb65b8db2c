//! The dense arrays the stages compute on.
//!
//! The components ([`PointMass`], [`Segment`], [`SegmentDrive`], [`Sensor`], …) are the state of
//! the world between steps: what a host app, a checkpoint or a picture reads and writes. Looking
//! parts up entity by entity inside the per-spring loops would cost more than the physics, so each
//! step starts by copying the state into [`DenseWorld`] — every creature's points and segments in
//! one contiguous block, in local-index order — and the stages compute on those blocks:
//!
//! - [`StickyFeetSystems::Gather`]: [`gather`] registers new creatures (a block each, appended),
//!   forgets despawned ones, compacts the arrays when more than half is dead, and copies in every
//!   part that someone other than [`publish`] wrote since the last step, in one linear pass over
//!   each query;
//! - the oscillation, friction, integration, grid, sensing and capture stages work on the arrays
//!   only;
//! - [`StickyFeetSystems::Publish`] (after capture, before reproduction): [`publish`] adds the
//!   step's motion to every creature's [`Travel`] record and writes positions, velocities,
//!   friction, drives and travel back, in one linear pass over each query, so that the host
//!   (and any later stage that asks, [`DenseWorld::request_publish`]) sees the stepped world.
//!   Reproduction needs no fresh components: it places copies by the arrays' positions.
//!
//! Inside one call of [`crate::schedule::run_steps`] both copies are skipped where no one can
//! see them ([`StepKind`], [`Publishing`]): the components are written at the call's last step
//! (and where a fault or a stage asks), and read again only at its first step and after a step in
//! which a stage added, removed or wrote parts ([`DenseWorld::mark_births_and_deaths`],
//! [`DenseWorld::mark_for_rescan`], [`DenseWorld::mark_captures`]). A rule that says exactly which
//! creatures its captures added and removed ([`DenseWorld::note_capture_outcomes`], as the
//! lone-ancestor rule does) spares that gather a look at every creature: it takes in just those,
//! if the count of creatures agrees. A part is read back if it changed since the last gather
//! and not at the last publish, so whatever a host or a rule wrote wins, and everything else
//! keeps its state in the arrays, however far the components are behind.
//!
//! Every creature's arithmetic runs over its own block in its own order (points by local index,
//! segments in file order), so the result does not depend on where a block sits, on the order of
//! the ECS tables, or on how the blocks are shared among threads ([`Parallelism`]): a resumed run
//! and a run on any number of threads give the same bits as one straight run on one.
//!
//! Each part entity carries a [`PointSlot`] or [`SegmentSlot`] and each creature a
//! [`CreatureSlot`] (required components, so every spawn path has them) naming its place in the
//! arrays; a slot is trusted only if the entity stored there is the entity that holds it.

use std::sync::Arc;

use bevy_app::{App, Plugin};
use bevy_ecs::change_detection::Tick;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemChangeTick;
use glam::DVec2;

use crate::body::{
    Creature, Heart, Mouth, PointMass, Points, Segment, SegmentDrive, Segments, SensedPart, Sensor,
    SensorReading, Travel,
};
use crate::capture::MouthMemo;
use crate::labels::{SimulationStep, StickyFeetSystems};
use crate::oscillation::{Oscillator, Swing};
use crate::sensing::{SensorMemo, SensorTurn};

/// No slot yet.
const UNASSIGNED: u32 = u32::MAX;

/// Where a point's state sits in [`DenseWorld::points`].
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointSlot(u32);

/// Where a segment's state sits in [`DenseWorld::segments`].
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SegmentSlot(u32);

/// Which [`DenseWorld::creatures`] record describes a creature.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub struct CreatureSlot(u32);

macro_rules! unassigned_default {
    ($($t:ident),*) => {$(
        impl Default for $t {
            fn default() -> Self {
                $t(UNASSIGNED)
            }
        }
    )*};
}
unassigned_default!(PointSlot, SegmentSlot, CreatureSlot);

/// A point's state in the arrays (its friction accumulation is in [`DenseWorld::frictions`]:
/// the friction stage writes that alone, not these 56 bytes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensePoint {
    pub position: DVec2,
    pub previous: DVec2,
    pub velocity: DVec2,
    pub mass: f64,
}

impl DensePoint {
    /// The state of `point`.
    #[inline]
    pub fn of(point: &PointMass) -> DensePoint {
        DensePoint {
            position: point.position,
            previous: point.previous,
            velocity: point.velocity,
            mass: point.mass,
        }
    }
}

/// What the friction and integration stages read of a segment (kept small: these arrays are
/// streamed every step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseSegment {
    /// End points (local indices).
    pub a: u16,
    pub b: u16,
    pub stiffness: f64,
    pub damping: f64,
    /// This step's rest length and friction term.
    pub drive: SegmentDrive,
}

impl DenseSegment {
    /// What the stages read of `segment`, with its current `drive`.
    #[inline]
    pub fn of(segment: &Segment, drive: SegmentDrive) -> DenseSegment {
        DenseSegment {
            a: segment.a,
            b: segment.b,
            stiffness: segment.stiffness,
            damping: segment.damping,
            drive,
        }
    }
}

/// A segment's sensor, read by the sensing stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseSensor {
    pub sensor: Option<Sensor>,
    /// sin and cos of the sensor's angle.
    pub turn: SensorTurn,
    /// The reading from the end of the last step (0 without a sensor).
    pub reading: f64,
}

impl DenseSensor {
    /// What the sensor adds to its segment's (amplitude, friction magnitude, friction term) at
    /// its reading (zeros without a sensor or while it reads 0).
    #[inline]
    pub fn modulation(&self) -> [f64; 3] {
        self.sensor.map_or([0.0; 3], |s| s.modulation(self.reading))
    }
}

/// What the sensing stage reads of one sensor on a live creature, in one small record (so that
/// reading a sensor touches its segment's two points and nothing else of the arrays).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorProbe {
    /// The sensor's creature record, its segment's slot, and the slots of the creature's first
    /// point and of the segment's two end points.
    pub record: u32,
    pub slot: u32,
    pub first: u32,
    pub a: u32,
    pub b: u32,
    pub turn: SensorTurn,
    pub distance: f64,
    /// 0 for a sensor that is not read (no radius, strength 0, bad end points, or a plant
    /// sensor): it reads 0.
    pub radius: f64,
    /// Its radius if it can fire (radius > 0, strength ≠ 0), else 0: what sizes the grids
    /// ([`DenseWorld::sensor_radii`]).
    pub reach: f64,
    pub senses: SensedPart,
    /// Its last reading, and what the sensing stage needs to know whether it still holds.
    pub memo: SensorMemo,
}

/// One body's part of the arrays, as the per-creature stages see it.
pub struct BodyMut<'a> {
    pub creature: &'a mut DenseCreature,
    pub points: &'a mut [DensePoint],
    pub frictions: &'a mut [f64],
    pub segments: &'a mut [DenseSegment],
    /// What the oscillation stage reads of each segment (its stage writes none of it).
    pub swings: &'a [Swing],
    /// Each segment's sin and cos, advanced step by step by the oscillation stage.
    pub oscillators: &'a mut [Oscillator],
}

/// One creature's record: its entity, identity, and blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseCreature {
    pub entity: Entity,
    pub id: u64,
    pub species: u32,
    /// First slot of its points in [`DenseWorld::points`], and how many.
    pub points: (u32, u32),
    /// First slot of its segments in [`DenseWorld::segments`], and how many.
    pub segments: (u32, u32),
    /// Local index of its heart and mouth.
    pub heart: Option<u16>,
    pub mouth: Option<u16>,
    /// False once the creature is gone (its blocks are then dead space until compaction).
    pub alive: bool,
    /// A point that went non-finite or ran away in the last integration (see
    /// [`crate::stability`]), and the substeps that integration used.
    pub fault: Option<crate::stability::Fault>,
    pub substeps: u32,
    /// Its [`Travel`], kept here step by step (by the integration stage's pass, which adds the
    /// displacement of its centre of mass and counts the step) and written to the component by
    /// [`publish`].
    pub travel: Travel,
    /// Where its heart and mouth are, and were before, after the integration stage's pass
    /// (while [`DenseWorld::organs_fresh`]).
    pub organs: OrganPoints,
}

/// A creature's heart and mouth after the integration stage's pass, as it left them in the
/// arrays: each `[position, previous]` (zeros for an organ it lacks). The grid rebuild and the
/// capture stage read these instead of the points: in a large world the points have left the
/// cache by then, and each organ cost a miss.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OrganPoints {
    pub heart: [DVec2; 2],
    pub mouth: [DVec2; 2],
}

impl OrganPoints {
    /// The organs of a creature with heart and mouth at local indices `heart` and `mouth` of
    /// `points`.
    #[inline]
    pub fn of(heart: Option<u16>, mouth: Option<u16>, points: &[DensePoint]) -> OrganPoints {
        let at = |i: Option<u16>| {
            i.and_then(|i| points.get(i as usize))
                .map_or([DVec2::ZERO; 2], |p| [p.position, p.previous])
        };
        OrganPoints {
            heart: at(heart),
            mouth: at(mouth),
        }
    }
}

impl DenseCreature {
    /// Its heart's `[position, previous]`, from `organs` while `fresh`
    /// ([`DenseWorld::organs_fresh`]), else from `points`.
    #[inline]
    pub fn heart_at(&self, fresh: bool, points: &[DensePoint]) -> Option<[DVec2; 2]> {
        Self::organ_at(self.heart_slot(), self.organs.heart, fresh, points)
    }

    /// Its mouth's `[position, previous]`, as [`DenseCreature::heart_at`].
    #[inline]
    pub fn mouth_at(&self, fresh: bool, points: &[DensePoint]) -> Option<[DVec2; 2]> {
        Self::organ_at(self.mouth_slot(), self.organs.mouth, fresh, points)
    }

    /// The organ at world slot `slot`: its `copy` while `fresh`, else its point's.
    #[inline]
    fn organ_at(
        slot: Option<usize>,
        copy: [DVec2; 2],
        fresh: bool,
        points: &[DensePoint],
    ) -> Option<[DVec2; 2]> {
        let slot = slot?;
        if fresh {
            return Some(copy);
        }
        let p = points.get(slot)?;
        Some([p.position, p.previous])
    }

    /// Range of its points.
    #[inline]
    pub fn point_range(&self) -> std::ops::Range<usize> {
        self.points.0 as usize..(self.points.0 + self.points.1) as usize
    }

    /// Range of its segments.
    #[inline]
    pub fn segment_range(&self) -> std::ops::Range<usize> {
        self.segments.0 as usize..(self.segments.0 + self.segments.1) as usize
    }

    /// Slot of its heart, if it has one.
    #[inline]
    pub fn heart_slot(&self) -> Option<usize> {
        self.heart.map(|h| self.points.0 as usize + h as usize)
    }

    /// Slot of its mouth, if it has one.
    #[inline]
    pub fn mouth_slot(&self) -> Option<usize> {
        self.mouth.map(|m| self.points.0 as usize + m as usize)
    }
}

/// What a step may skip of the copy in and out of the components, as the step runner knows it.
///
/// Inside one call of [`crate::schedule::run_steps`] no code outside the step's own stages runs
/// between steps, so the components need not be read again at the start of a step unless a
/// stage wrote them (reproduction does, on a capture), nor written at its end unless someone
/// will look (the last step of the batch, a capture, a fault). The results are the same bits
/// either way; only the work differs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepKind {
    /// Nothing outside the stages has run since the last step.
    pub continues: bool,
    /// Nothing outside the stages will run before the next step.
    pub interior: bool,
}

/// Whether the stepped state is written back to the components at every step, or only when
/// someone can see it (the default).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Publishing {
    /// Only where it can be seen: at the end of every batch of steps the runner is asked for
    /// (every run of a host's schedule, every `Simulation::step`), at every
    /// [`crate::schedule::TICK_CHECK_STEPS`]-th step, in a step with a fault, and where a stage
    /// asks ([`DenseWorld::request_publish`]). Systems of a host inside [`SimulationStep`] then see the parts as
    /// they were at the start of the batch, and what they write there is not read back.
    #[default]
    WhenSeen,
    /// At every step, with every part gathered afresh at the next: for hosts whose own systems
    /// inside [`SimulationStep`] read or write parts.
    EveryStep,
}

/// The world's points, segments and creatures as contiguous per-creature blocks. Buffers keep
/// their capacity: in steady state a step allocates nothing.
#[derive(Resource, Debug, Default)]
pub struct DenseWorld {
    pub points: Vec<DensePoint>,
    /// Each point's friction accumulation f_i (clamped to [0, 1]), slot by slot as `points`.
    pub frictions: Vec<f64>,
    pub point_entities: Vec<Entity>,
    pub segments: Vec<DenseSegment>,
    /// Each segment slot's oscillation, with its sensor's modulation at its last reading: read
    /// at every step, written when a reading changes. Apart from `oscillators` (written at
    /// every step), so that a large world's step writes back to memory only the 40 bytes of a
    /// segment's oscillator, not its 48 bytes of swing as well.
    pub swings: Vec<Swing>,
    pub oscillators: Vec<Oscillator>,
    pub sensors_of: Vec<DenseSensor>,
    /// Each segment slot's parameters as its component holds them (cold: read when a sensor's
    /// reading changes what it adds to its segment's [`Swing`]).
    pub segment_params: Vec<Segment>,
    pub segment_entities: Vec<Entity>,
    pub creatures: Vec<DenseCreature>,
    /// The entity of each record while it lives (`Entity::PLACEHOLDER` once it is gone), and
    /// the epoch of the gather that last saw it: what finding a creature's record reads, 12
    /// bytes rather than the whole record (in a large world the records are met out of order).
    record_entities: Vec<Entity>,
    record_seen: Vec<u32>,
    /// Records of creatures with a heart, with a mouth, and the probe of every sensor of a
    /// creature, in record order; kept up to date as creatures come and go. A creature that
    /// dies stays listed (its record no longer `alive`, its probes unread) until the dead are
    /// an eighth of the live ([`DenseWorld::listed_dead`]): the users of the lists pass over
    /// dead records.
    pub hearts: Vec<u32>,
    pub mouths: Vec<u32>,
    pub probes: Vec<SensorProbe>,
    /// The memo of each mouth of `mouths` (same order): what lets the capture stage pass over
    /// a mouth far from every heart ([`crate::capture::MouthMemo`]).
    pub mouth_memos: Vec<MouthMemo>,
    /// Hearts and mouths of the creatures that came (born or added) and went (died or
    /// removed) at this step's [`gather`], where they were then: sensing and capture check
    /// what they keep from step to step against them ([`crate::sensing::SensorMemo`]).
    pub arrivals: Vec<(SensedPart, DVec2)>,
    pub departures: Vec<(SensedPart, DVec2)>,
    /// This step's [`gather`] read parts that someone other than the stages moved: nothing
    /// kept from the last step holds.
    pub parts_moved: bool,
    /// Every live record's [`DenseCreature::organs`] is where its points are: set by the
    /// integration stage's pass when a stage builds the grids, cleared by [`gather`]. (A system
    /// that moves points in the arrays between the integration and the capture stage must clear
    /// it.)
    pub organs_fresh: bool,
    /// The integration stage's pass counted this step in every live record's
    /// [`DenseCreature::travel`]: set by it, cleared by [`gather`] and [`publish`] (which
    /// counts the step itself when no pass did, in a world without the integration stage).
    pub travel_counted: bool,
    /// The largest radius of a live sensor (strength ≠ 0) of hearts, and of mouths.
    sensor_radii: (f64, f64),
    /// The change tick at which [`publish`] last wrote the points.
    published: Option<Tick>,
    /// What the step runner promised about this step ([`DenseWorld::begin_step`]).
    step_kind: StepKind,
    /// A stage of this step after [`StickyFeetSystems::Publish`] reads the components
    /// ([`DenseWorld::request_publish`]).
    publish_requested: bool,
    /// A stage of the last step added or removed creatures after the gather
    /// ([`DenseWorld::mark_births_and_deaths`]): the next [`gather`] looks at every creature.
    rescan: bool,
    /// A stage of the last step wrote parts after the gather ([`DenseWorld::mark_for_rescan`]):
    /// the next [`gather`] looks at every part too.
    rescan_parts: bool,
    /// The capture stage wrote captures ([`DenseWorld::mark_captures`]): the next [`gather`]
    /// looks at every creature, unless the rule that applied them said what it added and
    /// removed ([`DenseWorld::note_capture_outcomes`]).
    rescan_for_captures: bool,
    /// How many dead records the lists still hold. Taking each one out at once meant moving
    /// every later entry of every list (at 100,000 creatures, with a dozen deaths at every
    /// step, 60 MB of probes a step).
    listed_dead: usize,
    /// What that rule said: creatures added since the last gather, and the records of
    /// creatures removed (with their entities).
    noted_births: Vec<Entity>,
    noted_deaths: Vec<(Entity, u32)>,
    /// The components are behind the arrays (a step skipped its publish).
    stale: bool,
    live_points: usize,
    dead_points: usize,
    /// Number of live records.
    live_records: usize,
    epoch: u32,
    pending: Vec<Entity>,
}

impl DenseWorld {
    /// Records of live creatures.
    pub fn live(&self) -> impl Iterator<Item = &DenseCreature> {
        self.creatures.iter().filter(|c| c.alive)
    }

    /// Number of live records.
    pub fn live_records(&self) -> usize {
        self.live_records
    }

    /// The largest radius of a sensor that can fire (radius > 0, strength ≠ 0) sensing hearts,
    /// and sensing mouths; 0 for none.
    pub fn sensor_radii(&self) -> (f64, f64) {
        self.sensor_radii
    }

    /// The points of `entity`, whose [`CreatureSlot`] is `slot`, if the arrays hold it (it has
    /// been gathered and not forgotten). Inside a step they are at least as new as its
    /// [`PointMass`] components.
    pub fn points_of(&self, entity: Entity, slot: &CreatureSlot) -> Option<&[DensePoint]> {
        let k = self.record_of(entity, slot)?;
        Some(&self.points[self.creatures[k].point_range()])
    }

    /// The record of `entity`, whose [`CreatureSlot`] is `slot`, if the arrays hold it.
    pub fn record_of(&self, entity: Entity, slot: &CreatureSlot) -> Option<usize> {
        let k = slot.0 as usize;
        (self.record_entities.get(k) == Some(&entity)).then_some(k)
    }

    /// Declares what the coming step may skip (see [`StepKind`]). The step runner
    /// ([`crate::schedule::run_steps`]) calls it before every step it runs; a step run any
    /// other way gathers and publishes everything.
    pub fn begin_step(&mut self, kind: StepKind) {
        self.step_kind = kind;
    }

    /// Asks for this step's [`publish`] to write the components even if the step is interior:
    /// a stage after [`StickyFeetSystems::Publish`] will read them.
    pub fn request_publish(&mut self) {
        self.publish_requested = true;
    }

    /// Tells the next [`gather`] to look at every creature and part, even inside a batch: a
    /// stage of this step will add or remove creatures or write parts (reproduction, on a
    /// capture). Parts written since the last gather by anyone but [`publish`] are read back;
    /// the others keep their state in the arrays, however far the components are behind.
    pub fn mark_for_rescan(&mut self) {
        self.rescan = true;
        self.rescan_parts = true;
    }

    /// Tells the next [`gather`] to look at every creature (not at every part), even inside a
    /// batch: a stage of this step will add or remove creatures without writing the parts of
    /// the others (the lone-ancestor rule, on a capture).
    pub fn mark_births_and_deaths(&mut self) {
        self.rescan = true;
    }

    /// Tells the next [`gather`] to look at every creature, even inside a batch, because this
    /// step wrote captures (what the capture stage calls): unless the rule that applies them
    /// says exactly what it added and removed ([`DenseWorld::note_capture_outcomes`]), a rule
    /// may add and remove creatures for them.
    pub fn mark_captures(&mut self) {
        self.rescan_for_captures = true;
    }

    /// What the rule that applied this step's captures added (`births`) and removed
    /// (`deaths`, each creature with its [`CreatureSlot`] as it was), and all it did to the
    /// creatures: the next [`gather`] takes in just these, not every creature (which at
    /// 100,000 creatures, with a dozen captures at every step, cost a pass over them all at
    /// every step). Clears [`DenseWorld::mark_captures`].
    pub fn note_capture_outcomes(
        &mut self,
        births: impl IntoIterator<Item = Entity>,
        deaths: impl IntoIterator<Item = (Entity, CreatureSlot)>,
    ) {
        self.rescan_for_captures = false;
        self.noted_births.extend(births);
        for (entity, slot) in deaths {
            if let Some(k) = self.record_of(entity, &slot) {
                self.noted_deaths.push((entity, k as u32));
            }
        }
    }

    /// Whether the components are behind the arrays (inside a batch of steps, between
    /// publishes). Always false between the step runner's batches.
    pub fn components_stale(&self) -> bool {
        self.stale
    }

    /// Number of live creatures' points.
    pub fn live_points(&self) -> usize {
        self.live_points
    }

    /// Forgets everything (the next [`gather`] registers every creature afresh).
    fn clear(&mut self) {
        self.points.clear();
        self.frictions.clear();
        self.point_entities.clear();
        self.segments.clear();
        self.swings.clear();
        self.oscillators.clear();
        self.sensors_of.clear();
        self.segment_params.clear();
        self.segment_entities.clear();
        self.creatures.clear();
        self.record_entities.clear();
        self.record_seen.clear();
        self.live_points = 0;
        self.dead_points = 0;
        self.live_records = 0;
    }

    /// Lists every live creature's heart, mouth and sensors afresh.
    fn rebuild_lists(&mut self) {
        self.hearts.clear();
        self.mouths.clear();
        self.mouth_memos.clear();
        self.probes.clear();
        self.sensor_radii = (0.0, 0.0);
        self.listed_dead = 0;
        self.extend_lists(0);
    }

    /// Adds the hearts, mouths and sensors of the live records from `from` on (the lists stay
    /// in record order when these are the newest).
    fn extend_lists(&mut self, from: usize) {
        let first_probe = self.probes.len();
        for (k, c) in self.creatures.iter().enumerate().skip(from) {
            if !c.alive {
                continue;
            }
            if c.heart.is_some() {
                self.hearts.push(k as u32);
            }
            if c.mouth.is_some() {
                self.mouths.push(k as u32);
                self.mouth_memos.push(MouthMemo::NONE);
            }
            for s in c.segment_range() {
                if let Some(sensor) = self.sensors_of[s].sensor {
                    let segment = &self.segments[s];
                    let n = c.points.1 as usize;
                    let live = sensor.radius > 0.0 && sensor.strength != 0.0;
                    let read = live
                        && (segment.a as usize) < n
                        && (segment.b as usize) < n
                        && sensor.senses != SensedPart::Plant;
                    let reach = if live { sensor.radius } else { 0.0 };
                    self.probes.push(SensorProbe {
                        record: k as u32,
                        slot: s as u32,
                        first: c.points.0,
                        a: c.points.0 + u32::from(segment.a),
                        b: c.points.0 + u32::from(segment.b),
                        turn: self.sensors_of[s].turn,
                        distance: sensor.distance,
                        radius: if read { sensor.radius } else { 0.0 },
                        reach,
                        senses: sensor.senses,
                        memo: SensorMemo::unread(self.sensors_of[s].reading),
                    });
                }
            }
        }
        self.sensor_radii = widest_reach(&self.probes[first_probe..], self.sensor_radii);
    }

    /// Takes the records that died out of the lists (keeping their order) once they are an
    /// eighth of the live, and works the largest sensor radii out again from the sensors left.
    /// Until then the radii may be those of sensors that died: wider than need be, which
    /// changes how coarse the grids are, never what a step computes.
    fn drop_dead_from_lists(&mut self) {
        if self.listed_dead * 8 <= self.live_records.max(64) {
            return;
        }
        self.listed_dead = 0;
        let creatures = &self.creatures;
        let alive = |k: u32| creatures[k as usize].alive;
        self.hearts.retain(|&k| alive(k));
        let mut mouths = self.mouths.iter();
        self.mouth_memos
            .retain(|_| mouths.next().is_some_and(|&k| alive(k)));
        self.mouths.retain(|&k| alive(k));
        self.probes.retain(|p| alive(p.record));
        self.sensor_radii = widest_reach(&self.probes, (0.0, 0.0));
    }
}

/// The larger of `radii` (hearts, mouths) and the widest reach among `probes` of sensors of
/// hearts, and of mouths.
fn widest_reach(probes: &[SensorProbe], radii: (f64, f64)) -> (f64, f64) {
    probes
        .iter()
        .fold(radii, |(hearts, mouths), p| match p.senses {
            SensedPart::Heart => (hearts.max(p.reach), mouths),
            SensedPart::Mouth => (hearts, mouths.max(p.reach)),
            SensedPart::Plant => (hearts, mouths),
        })
}

/// Runs of items per thread in a parallel stage: enough that the runs' uneven costs even out
/// (the thread that finishes first takes the next), few enough that handing them out costs
/// little. With 4, the other thread of two waited at the end of each stage for the last run;
/// 16 made the full step at 10,000 ladders on 2 threads some 3 % faster (BENCHMARKS.md).
const RUNS_PER_THREAD: usize = 16;

/// How many threads the stages may use, and from what size of world. Results are the same
/// whatever the number (see the module docs).
#[derive(Resource, Clone)]
pub struct Parallelism {
    threads: usize,
    /// Worlds with fewer live points than this run on one thread (handing work to other threads
    /// costs more than a small world's whole step).
    pub min_points: usize,
    pool: Option<Arc<rayon::ThreadPool>>,
    /// Whether the machine has a core for every thread (see [`Parallelism::install_warm`]).
    cores_enough: bool,
}

impl std::fmt::Debug for Parallelism {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Parallelism")
            .field("threads", &self.threads)
            .field("min_points", &self.min_points)
            .finish()
    }
}

impl Default for Parallelism {
    /// One thread.
    fn default() -> Self {
        Parallelism {
            threads: 1,
            min_points: 4096,
            pool: None,
            cores_enough: true,
        }
    }
}

impl Parallelism {
    /// Up to `threads` threads (0: one per core), in a pool of this world's own. Falls back to
    /// one thread if the pool cannot be made.
    pub fn with_threads(threads: usize) -> Parallelism {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = if threads == 0 { cores } else { threads };
        let pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("sticky-feet-{i}"))
                    .build()
                    .ok()
            })
            .flatten()
            .map(Arc::new);
        Parallelism {
            threads: if pool.is_some() { threads } else { 1 },
            pool,
            cores_enough: threads <= cores,
            ..Parallelism::default()
        }
    }

    /// Runs `f` on one of the pool's threads (or here, without a pool). Stepping a world inside
    /// it lets the thread that runs the sequential stages take part in the parallel ones, so a
    /// pool of N threads keeps N cores busy, not N + 1 threads on N cores.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) => pool.install(f),
            None => f(),
        }
    }

    /// As [`Parallelism::install`], and while `f` runs on a world of `points` live points that
    /// is large enough to use the other threads, they poll for work instead of going to sleep
    /// between the parallel stages.
    ///
    /// A pool thread that finds no work sleeps within some 10 µs, and waking it took about
    /// 90 µs on the machine of BENCHMARKS.md (a virtual one): a step has several parallel
    /// stages with sequential ones between, so each paid for a wake-up. Polling costs the
    /// other cores their idle time during `f`, nothing else; it is not done when the pool has
    /// more threads than the machine has cores (polling threads would take the cores from the
    /// one doing the work).
    pub fn install_warm<R: Send>(&self, points: usize, f: impl FnOnce() -> R + Send) -> R {
        match self.pool_for(points) {
            Some(pool) if self.cores_enough => pool.install(|| warm_helpers(self.threads, f)),
            _ => self.install(f),
        }
    }

    /// Threads the stages may use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The pool to use for a world of `points` live points, if more than one thread pays.
    fn pool_for(&self, points: usize) -> Option<&rayon::ThreadPool> {
        self.pool.as_deref().filter(|_| points >= self.min_points)
    }

    /// `out[i] = f(i)` for `i < n`, in parallel when the world (`points`) is large enough.
    pub fn map_into<T: Send + Default + Clone>(
        &self,
        points: usize,
        n: usize,
        out: &mut Vec<T>,
        f: impl Fn(usize) -> T + Sync,
    ) {
        out.clear();
        out.resize(n, T::default());
        match self.pool_for(points) {
            None => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = f(i);
                }
            }
            Some(pool) => {
                use rayon::prelude::*;
                let chunk = n.div_ceil(self.threads * RUNS_PER_THREAD).max(64);
                pool.install(|| {
                    out.par_chunks_mut(chunk)
                        .enumerate()
                        .for_each(|(c, slice)| {
                            for (j, o) in slice.iter_mut().enumerate() {
                                *o = f(c * chunk + j);
                            }
                        })
                });
            }
        }
    }
}

/// Runs `f` on this pool thread while the pool's `threads − 1` others poll for work
/// ([`Parallelism::install_warm`]).
fn warm_helpers<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    /// Stops the helpers however `f` ends (a panic too), so the scope can end.
    struct Stop<'a>(&'a AtomicBool);
    impl Drop for Stop<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    let stop = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    rayon::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|_| {
                started.fetch_add(1, Ordering::AcqRel);
                while !stop.load(Ordering::Acquire) {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        for _ in 0..64 {
                            std::hint::spin_loop();
                        }
                        std::thread::yield_now();
                    }
                }
            });
        }
        // Until every helper has been taken by another thread, this thread does nothing of the
        // pool's: a helper still in its own queue could be popped by `f`'s first join and poll
        // here for ever.
        while started.load(Ordering::Acquire) + 1 < threads {
            std::hint::spin_loop();
            std::thread::yield_now();
        }
        let _stop = Stop(&stop);
        f()
    })
}

impl Parallelism {
    /// Runs `a` and `b`, side by side when the world (`points`) is large enough.
    pub fn join<A: Send, B: Send>(
        &self,
        points: usize,
        a: impl FnOnce() -> A + Send,
        b: impl FnOnce() -> B + Send,
    ) -> (A, B) {
        match self.pool_for(points) {
            None => (a(), b()),
            Some(pool) => pool.install(|| rayon::join(a, b)),
        }
    }

    /// Calls `f(i, &mut items[i], out)` for every item, in parallel when the world (`points`)
    /// is large enough, each consecutive run of items with its own buffer of `outs` (cleared
    /// first, keeping its capacity); returns how many buffers hold results, in item order.
    pub fn for_each_mut_collect<T: Send, U: Send>(
        &self,
        points: usize,
        items: &mut [T],
        outs: &mut Vec<Vec<U>>,
        f: impl Fn(usize, &mut T, &mut Vec<U>) + Sync,
    ) -> usize {
        let n = items.len();
        let (pool, parts) = match self.pool_for(points) {
            Some(pool) if n > 1 => (Some(pool), (self.threads * RUNS_PER_THREAD).min(n)),
            _ => (None, 1),
        };
        if outs.len() < parts {
            outs.resize_with(parts, Vec::new);
        }
        let chunk = n.div_ceil(parts).max(1);
        match pool {
            None => {
                let out = &mut outs[0];
                out.clear();
                for (i, item) in items.iter_mut().enumerate() {
                    f(i, item, out);
                }
                1
            }
            Some(pool) => {
                use rayon::prelude::*;
                pool.install(|| {
                    items
                        .par_chunks_mut(chunk)
                        .zip(outs.par_iter_mut())
                        .enumerate()
                        .for_each(|(c, (slice, out))| {
                            out.clear();
                            for (j, item) in slice.iter_mut().enumerate() {
                                f(c * chunk + j, item, out);
                            }
                        })
                });
                n.div_ceil(chunk)
            }
        }
    }
}

/// Fills [`StickyFeetSystems::Gather`] with [`gather`] and [`StickyFeetSystems::Publish`] with
/// [`publish`]. Part of [`crate::schedule::SimulationCorePlugin`].
pub struct DenseWorldPlugin;

impl Plugin for DenseWorldPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<DenseWorld>()
            .init_resource::<Parallelism>()
            .init_resource::<Publishing>()
            .add_systems(
                SimulationStep,
                (
                    gather.in_set(StickyFeetSystems::Gather),
                    publish.in_set(StickyFeetSystems::Publish),
                ),
            );
    }
}

/// The creature query of [`gather`].
pub type GatherCreatures = (
    Entity,
    Ref<'static, Creature>,
    Ref<'static, Travel>,
    &'static Points,
    &'static Segments,
    &'static mut CreatureSlot,
);

/// The point query of [`gather`].
pub type GatherPoints = (
    Entity,
    Ref<'static, PointMass>,
    &'static mut PointSlot,
    Has<Heart>,
    Has<Mouth>,
);

/// The segment query of [`gather`].
pub type GatherSegments = (
    Entity,
    Ref<'static, Segment>,
    &'static SegmentDrive,
    Option<(Ref<'static, Sensor>, &'static SensorReading)>,
    &'static mut SegmentSlot,
);

/// Brings [`DenseWorld`] up to date with the components: new and removed creatures, then every
/// point's state and every changed segment.
pub fn gather(
    publishing: Res<Publishing>,
    mut dense: ResMut<DenseWorld>,
    mut creatures: Query<GatherCreatures>,
    mut points: Query<GatherPoints>,
    mut segments: Query<GatherSegments>,
) {
    let dense = &mut *dense;
    dense.arrivals.clear();
    dense.departures.clear();
    dense.parts_moved = false;
    dense.organs_fresh = false;
    dense.travel_counted = false;
    // Inside a batch, after a step that wrote no component, the arrays are the state: there is
    // nothing to gather.
    let whole = !dense.step_kind.continues || *publishing == Publishing::EveryStep;
    let rescan_creatures = std::mem::take(&mut dense.rescan)
        || std::mem::take(&mut dense.rescan_for_captures)
        || whole;
    let rescan_parts = std::mem::take(&mut dense.rescan_parts) || whole;
    let noted = !(dense.noted_births.is_empty() && dense.noted_deaths.is_empty());
    if !rescan_creatures && !noted {
        return;
    }
    let mut births = std::mem::take(&mut dense.noted_births);
    let mut noted_deaths = std::mem::take(&mut dense.noted_deaths);
    let published = dense.published;
    dense.pending.clear();
    let mut deaths = false;
    // Only the creatures a rule said it added and removed, if that is all that changed: the
    // count of creatures says whether something else added or removed some too.
    let only_noted = !rescan_creatures && {
        let dying = noted_deaths
            .iter()
            .filter(|&&(entity, k)| dense.record_entities[k as usize] == entity)
            .count();
        dense.live_records - dying + births.len() == creatures.iter().len()
    };
    if only_noted {
        for &(entity, k) in &noted_deaths {
            let k = k as usize;
            if dense.record_entities[k] == entity {
                deaths = true;
                dense.kill_record(k);
            }
        }
        dense.pending.append(&mut births);
    } else {
        dense.epoch = dense.epoch.wrapping_add(1);
        let epoch = dense.epoch;
        let mut seen = 0usize;
        for (entity, creature, travel, _, _, slot) in &creatures {
            let k = slot.0 as usize;
            if dense.record_entities.get(k) != Some(&entity) {
                dense.pending.push(entity);
                continue;
            }
            dense.record_seen[k] = epoch;
            seen += 1;
            let record = &mut dense.creatures[k];
            if creature.is_changed() {
                record.id = creature.id;
                record.species = creature.species;
            }
            if travel.is_changed() && published != Some(travel.last_changed()) {
                record.travel = *travel;
            }
        }
        deaths = seen != dense.live_records;
        if deaths {
            for k in 0..dense.creatures.len() {
                if dense.record_entities[k] != Entity::PLACEHOLDER && dense.record_seen[k] != epoch
                {
                    dense.kill_record(k);
                }
            }
        }
    }
    births.clear();
    noted_deaths.clear();
    dense.noted_births = births;
    dense.noted_deaths = noted_deaths;
    let epoch = dense.epoch;
    let mut packed = false;
    // More dead space than live: pack every creature afresh.
    let crowded = dense.dead_points > dense.live_points.max(256);
    if crowded && dense.stale {
        // Packing afresh reads every creature from its components: have them written at this
        // step's publish, and pack at the next step.
        dense.publish_requested = true;
        dense.rescan = true;
    } else if crowded {
        dense.clear();
        packed = true;
        dense.pending.clear();
        dense.pending.extend(creatures.iter().map(|(e, ..)| e));
    }

    let pending = std::mem::take(&mut dense.pending);
    let first_new = dense.creatures.len();
    // Parts in slots from here on are copied from their components just now: the passes
    // below pass over them.
    let (new_points, new_segments) = (dense.points.len(), dense.segments.len());
    for &entity in &pending {
        let Ok((_, creature, travel, body_points, body_segments, mut slot)) =
            creatures.get_mut(entity)
        else {
            continue;
        };
        let record_index = dense.creatures.len() as u32;
        let first_point = dense.points.len() as u32;
        let n_points = body_points.entities().len();
        let mut heart = None;
        let mut mouth = None;
        dense.points.resize(
            first_point as usize + n_points,
            DensePoint {
                position: DVec2::ZERO,
                previous: DVec2::ZERO,
                velocity: DVec2::ZERO,
                mass: 1.0,
            },
        );
        dense.frictions.resize(first_point as usize + n_points, 0.0);
        dense
            .point_entities
            .resize(first_point as usize + n_points, Entity::PLACEHOLDER);
        for &e in body_points.entities() {
            let Ok((_, point, mut point_slot, is_heart, is_mouth)) = points.get_mut(e) else {
                continue;
            };
            let local = point.index as usize;
            if local >= n_points {
                continue;
            }
            let s = first_point as usize + local;
            dense.point_entities[s] = e;
            dense.points[s] = DensePoint::of(&point);
            dense.frictions[s] = point.friction;
            point_slot.0 = s as u32;
            if is_heart {
                heart = Some(point.index);
            }
            if is_mouth {
                mouth = Some(point.index);
            }
        }
        let first_segment = dense.segments.len() as u32;
        let mut n_segments = 0u32;
        for &e in body_segments.entities() {
            let Ok((_, segment, drive, sensor, mut segment_slot)) = segments.get_mut(e) else {
                continue;
            };
            segment_slot.0 = dense.segments.len() as u32;
            dense.segments.push(DenseSegment::of(&segment, *drive));
            let sensor_copy = sensor.as_ref().map(|(s, _)| **s);
            let d = DenseSensor {
                sensor: sensor_copy,
                turn: SensorTurn::of_optional(sensor_copy.as_ref()),
                reading: sensor.map_or(0.0, |(_, r)| r.value),
            };
            dense.swings.push(Swing::of(&segment, d.modulation()));
            dense.oscillators.push(Oscillator::UNSET);
            dense.sensors_of.push(d);
            dense.segment_params.push(*segment);
            dense.segment_entities.push(e);
            n_segments += 1;
        }
        slot.0 = record_index;
        dense.creatures.push(DenseCreature {
            entity,
            id: creature.id,
            species: creature.species,
            points: (first_point, n_points as u32),
            segments: (first_segment, n_segments),
            heart,
            mouth,
            alive: true,
            fault: None,
            substeps: 1,
            travel: *travel,
            organs: OrganPoints::default(),
        });
        dense.record_entities.push(entity);
        dense.record_seen.push(epoch);
        dense.live_records += 1;
        dense.live_points += n_points;
    }
    dense.pending = pending;
    if !packed {
        for c in &dense.creatures[first_new..] {
            push_organs(c, &dense.points, &mut dense.arrivals);
        }
    }
    // The lists follow: packed afresh, rebuilt; otherwise the dead taken out and the new
    // (the newest records) added at the end, in the same record order a rebuild gives.
    if packed {
        dense.rebuild_lists();
    } else {
        if deaths {
            dense.drop_dead_from_lists();
        }
        if dense.creatures.len() > first_new {
            dense.extend_lists(first_new);
        }
    }

    if !rescan_parts {
        return;
    }
    // Every point's state that something other than the last publish wrote (a host or a rule
    // may have moved any of them), in one linear pass.
    for (entity, point, slot, _, _) in &points {
        if !point.is_changed() || published == Some(point.last_changed()) {
            continue;
        }
        let s = slot.0 as usize;
        if s < new_points && dense.point_entities.get(s) == Some(&entity) {
            dense.points[s] = DensePoint::of(&point);
            dense.frictions[s] = point.friction;
            dense.parts_moved = true;
        }
    }
    // Segment parameters and sensors that something changed since they were copied.
    let mut changed_sensors = false;
    for (entity, segment, _, sensor, slot) in &segments {
        let changed_segment = segment.is_changed();
        let changed_sensor = sensor.as_ref().is_some_and(|(s, _)| s.is_changed());
        if !(changed_segment || changed_sensor) {
            continue;
        }
        let s = slot.0 as usize;
        if s < new_segments && dense.segment_entities.get(s) == Some(&entity) {
            let hot = &mut dense.segments[s];
            (hot.a, hot.b) = (segment.a, segment.b);
            (hot.stiffness, hot.damping) = (segment.stiffness, segment.damping);
            let sensor_copy = sensor.as_ref().map(|(s, _)| **s);
            dense.segment_params[s] = *segment;
            let d = &mut dense.sensors_of[s];
            d.sensor = sensor_copy;
            d.turn = SensorTurn::of_optional(sensor_copy.as_ref());
            dense.swings[s] = Swing::of(&segment, d.modulation());
            dense.oscillators[s] = Oscillator::UNSET;
            changed_sensors = true;
        }
    }
    if changed_sensors {
        dense.rebuild_lists();
    }
}

impl DenseWorld {
    /// Takes record `k` (live) out: its creature is gone.
    fn kill_record(&mut self, k: usize) {
        let c = &mut self.creatures[k];
        self.record_entities[k] = Entity::PLACEHOLDER;
        self.live_records -= 1;
        c.alive = false;
        self.live_points -= c.points.1 as usize;
        self.dead_points += c.points.1 as usize;
        push_organs(c, &self.points, &mut self.departures);
        // Its probes (the lists are in record order) read nothing from now on.
        let first = self.probes.partition_point(|p| (p.record as usize) < k);
        for probe in self.probes[first..].iter_mut() {
            if probe.record as usize != k {
                break;
            }
            (probe.radius, probe.reach, probe.memo) = (0.0, 0.0, SensorMemo::NONE);
        }
        self.listed_dead += 1;
    }
}

/// Adds where `c`'s heart and mouth are to `into`.
fn push_organs(c: &DenseCreature, points: &[DensePoint], into: &mut Vec<(SensedPart, DVec2)>) {
    if let Some(slot) = c.heart_slot() {
        into.push((SensedPart::Heart, points[slot].position));
    }
    if let Some(slot) = c.mouth_slot() {
        into.push((SensedPart::Mouth, points[slot].position));
    }
}

/// Whether the oscillation stage runs (and so whether [`publish`] writes [`SegmentDrive`]s).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DrivesComputed(pub bool);

/// Adds the step's motion to every creature's [`Travel`] record, then writes the stepped state
/// back to the components, unless no one can see them before the next step (see
/// [`Publishing`] and [`StepKind`]).
#[allow(clippy::too_many_arguments)]
pub fn publish(
    ticks: SystemChangeTick,
    publishing: Res<Publishing>,
    instability: Option<Res<crate::stability::Instability>>,
    mut dense: ResMut<DenseWorld>,
    drives: Option<Res<DrivesComputed>>,
    mut points: Query<(Entity, &mut PointMass, &PointSlot)>,
    mut segments: Query<(Entity, &mut SegmentDrive, &SegmentSlot)>,
    mut creatures: Query<(Entity, &CreatureSlot, &mut Travel)>,
) {
    let dense = &mut *dense;
    if !std::mem::take(&mut dense.travel_counted) {
        for record in dense.creatures.iter_mut().filter(|c| c.alive) {
            record.travel.steps += 1;
        }
    }
    let kind = std::mem::take(&mut dense.step_kind);
    let requested = std::mem::take(&mut dense.publish_requested);
    let faulted = instability.is_some_and(|i| i.0.is_some());
    if kind.interior && !requested && !faulted && *publishing == Publishing::WhenSeen {
        dense.stale = true;
        return;
    }
    dense.stale = false;
    // Points last written at this tick need not be gathered again.
    dense.published = Some(ticks.this_run());
    for (entity, mut point, slot) in &mut points {
        let s = slot.0 as usize;
        if dense.point_entities.get(s) == Some(&entity) {
            let p = &dense.points[s];
            point.position = p.position;
            point.previous = p.previous;
            point.velocity = p.velocity;
            point.friction = dense.frictions[s];
        }
    }
    if drives.is_some_and(|d| d.0) {
        for (entity, mut drive, slot) in &mut segments {
            let s = slot.0 as usize;
            if dense.segment_entities.get(s) == Some(&entity) {
                *drive = dense.segments[s].drive;
            }
        }
    }
    for (entity, slot, mut travel) in &mut creatures {
        if let Some(record) = dense.creatures.get(slot.0 as usize)
            && record.alive
            && record.entity == entity
        {
            *travel = record.travel;
        }
    }
}

/// Runs `f` on every live creature's record with its points and segments, on the threads
/// [`Parallelism`] allows (one when the world is small). Blocks are disjoint and each is
/// computed the same way wherever it runs, so the result is the same on any number of threads.
///
/// `scratch` holds one `S` per run of bodies, kept by the caller so that buffers in it keep
/// their capacity from step to step.
pub fn for_each_body<S: Default + Send>(
    dense: &mut DenseWorld,
    parallelism: &Parallelism,
    scratch: &mut Vec<S>,
    f: impl Fn(BodyMut<'_>, &mut S) + Sync,
) {
    let DenseWorld {
        points,
        frictions,
        segments,
        swings,
        oscillators,
        creatures,
        live_points,
        ..
    } = dense;
    let Some(pool) = parallelism.pool_for(*live_points) else {
        if scratch.is_empty() {
            scratch.push(S::default());
        }
        run_bodies(
            creatures,
            (points, frictions),
            0,
            segments,
            (swings, oscillators),
            0,
            &f,
            &mut scratch[0],
        );
        return;
    };
    // Split the records (in block order) into runs of about equal point counts, several per
    // thread so that uneven runs even out.
    let parts = (parallelism.threads * RUNS_PER_THREAD).min(1000);
    let total = points.len().max(1);
    if scratch.len() < parts {
        scratch.resize_with(parts, S::default);
    }
    let mut scratches = scratch.iter_mut();
    pool.scope(|scope| {
        let mut rest_c: &mut [DenseCreature] = creatures;
        let mut rest_p: &mut [DensePoint] = points;
        let mut rest_f: &mut [f64] = frictions;
        let mut rest_s: &mut [DenseSegment] = segments;
        let mut rest_w: &[Swing] = swings;
        let mut rest_o: &mut [Oscillator] = oscillators;
        let (mut p0, mut s0) = (0usize, 0usize);
        for next in 1..=parts {
            // Records are in block order (their first points rise), so each cut is a binary
            // search among the records left, not a pass over every record on one thread.
            let records = if next == parts {
                rest_c.len()
            } else {
                let point = total * next / parts;
                rest_c.partition_point(|c| (c.points.0 as usize) < point)
            };
            let (chunk_c, tail_c) = rest_c.split_at_mut(records);
            rest_c = tail_c;
            let p1 = rest_c
                .first()
                .map_or(p0 + rest_p.len(), |c| c.points.0 as usize);
            let s1 = rest_c
                .first()
                .map_or(s0 + rest_s.len(), |c| c.segments.0 as usize);
            let (chunk_p, tail_p) = rest_p.split_at_mut(p1 - p0);
            let (chunk_f, tail_f) = rest_f.split_at_mut(p1 - p0);
            let (chunk_s, tail_s) = rest_s.split_at_mut(s1 - s0);
            let (chunk_w, tail_w) = rest_w.split_at(s1 - s0);
            let (chunk_o, tail_o) = rest_o.split_at_mut(s1 - s0);
            rest_p = tail_p;
            rest_f = tail_f;
            rest_s = tail_s;
            rest_w = tail_w;
            rest_o = tail_o;
            let f = &f;
            let (base_p, base_s) = (p0, s0);
            let Some(scratch) = scratches.next() else {
                return;
            };
            scope.spawn(move |_| {
                run_bodies(
                    chunk_c,
                    (chunk_p, chunk_f),
                    base_p,
                    chunk_s,
                    (chunk_w, chunk_o),
                    base_s,
                    f,
                    scratch,
                );
            });
            p0 = p1;
            s0 = s1;
        }
    });
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn run_bodies<S>(
    creatures: &mut [DenseCreature],
    (points, frictions): (&mut [DensePoint], &mut [f64]),
    base_p: usize,
    segments: &mut [DenseSegment],
    (swings, oscillators): (&[Swing], &mut [Oscillator]),
    base_s: usize,
    f: &impl Fn(BodyMut<'_>, &mut S),
    scratch: &mut S,
) {
    for c in creatures.iter_mut() {
        if !c.alive {
            continue;
        }
        let p = c.point_range();
        let p = p.start - base_p..p.end - base_p;
        let s = c.segment_range();
        let s = s.start - base_s..s.end - base_s;
        f(
            BodyMut {
                creature: c,
                points: &mut points[p.clone()],
                frictions: &mut frictions[p],
                segments: &mut segments[s.clone()],
                swings: &swings[s.clone()],
                oscillators: &mut oscillators[s],
            },
            scratch,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two threads that poll for work while a closure runs: its joins are run, their halves on
    /// both threads, and the closure's panic comes out of `install_warm` (which would hang if
    /// the helpers were not told to stop).
    #[test]
    fn warm_helpers_take_work_and_stop_on_a_panic() {
        let mut p = Parallelism::with_threads(2);
        p.min_points = 0;
        p.cores_enough = true;
        let (sum, threads) = p.install_warm(1, || {
            let mut seen = std::collections::BTreeSet::new();
            let mut sum = 0u64;
            for i in 0..200u64 {
                let ((a, ta), (b, tb)) = rayon::join(
                    || {
                        std::thread::sleep(std::time::Duration::from_micros(50));
                        (i, rayon::current_thread_index())
                    },
                    || (2 * i, rayon::current_thread_index()),
                );
                sum += a + b;
                seen.extend([ta, tb]);
            }
            (sum, seen.len())
        });
        assert_eq!(sum, 3 * (0..200).sum::<u64>());
        assert_eq!(
            threads, 2,
            "both threads should have run halves of the joins"
        );
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            p.install_warm(1, || panic!("a stage failed"))
        }));
        assert!(outcome.is_err());
        // The pool is usable afterwards.
        assert_eq!(p.install_warm(1, || rayon::join(|| 1, || 2)), (1, 2));
    }
}
