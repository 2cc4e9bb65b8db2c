//! Stage 5, sensing: which sensors see another creature's heart or mouth.
//!
//! A sensor sits at the midpoint of its segment plus `distance` along the segment's direction
//! (from point `b` to point `a`) turned anticlockwise by `angle_degrees`. It fires when a heart
//! (or mouth) of another creature lies within `radius` of that centre, distances taken on the
//! torus. The reading is 1 or 0 ([`SensorResponse::AllOrNothing`], the paper's) or the number of
//! parts inside ([`SensorResponse::Count`], the original program's); the next oscillation stage
//! adds `strength × reading` to the sensor's target. Sensors of strength 0 (the ancestor's, and
//! its descendants' until a mutation gives them one) are not read: they read 0.
//!
//! A reading is kept from one step to the next while no sensed part can have crossed the edge
//! of the sensor's circle ([`SensorMemo`]): the same bits as reading it afresh, at a fraction
//! of the cost (in an evolved world about four readings in five are kept).

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::base::parallel::Parallelism;
use crate::base::torus::Torus;
use crate::body::{
    BodyCount, Creature, PartsMoved, PointState, Points, Segments, SensedPart, Sensor,
    SensorReadings, Sensors,
};
use crate::evolution::grid::{ChangeMarks, OrganGrids, PointGrid, SensorReach, rounding_allowance};
use crate::evolution::sensing_stats::{Counter, count};

/// How a sensor's reading depends on what is inside it.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensorResponse {
    /// 1 if any sensed part is inside, else 0 (the paper).
    #[default]
    AllOrNothing,
    /// The number of sensed parts inside (the original program).
    Count,
}

/// Whether sensors see across the world's seam: yes on the paper's torus; no in the original
/// program, whose sensor centres and distances are plain (unwrapped) coordinates.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensingWraps(pub bool);

impl Default for SensingWraps {
    fn default() -> Self {
        SensingWraps(true)
    }
}

/// Where a sensor's centre is, given its segment's end points `pa` and `pb` (minimum image),
/// wrapped into the torus.
#[inline]
pub fn sensor_centre(sensor: &Sensor, pa: DVec2, pb: DVec2, torus: &Torus) -> Option<DVec2> {
    sensor_centre_unwrapped(sensor, pa, pb, torus).map(|c| torus.wrap(c))
}

/// As [`sensor_centre`], before wrapping: may lie outside the world near the seam.
#[inline]
pub fn sensor_centre_unwrapped(
    sensor: &Sensor,
    pa: DVec2,
    pb: DVec2,
    torus: &Torus,
) -> Option<DVec2> {
    sensor_centre_turned(SensorTurn::of(sensor), sensor.distance, pa, pb, torus)
}

/// sin and cos of a sensor's angle, worked out once per sensor rather than once per reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorTurn {
    pub sin: f64,
    pub cos: f64,
}

impl SensorTurn {
    /// No turn (for a segment without a sensor).
    pub const NONE: SensorTurn = SensorTurn { sin: 0.0, cos: 1.0 };

    pub fn of(sensor: &Sensor) -> SensorTurn {
        let (sin, cos) = libm::sincos(sensor.angle_degrees.to_radians());
        SensorTurn { sin, cos }
    }
}

/// As [`sensor_centre_unwrapped`], with the angle's sine and cosine given.
#[inline]
pub fn sensor_centre_turned(
    turn: SensorTurn,
    distance: f64,
    pa: DVec2,
    pb: DVec2,
    torus: &Torus,
) -> Option<DVec2> {
    sensor_frame(turn, distance, pa, pb, torus).map(|f| f.centre)
}

/// A sensor's centre (unwrapped) with the segment vector it was worked out from (minimum
/// image, `a` − `b`) and that vector's length.
#[derive(Debug, Clone, Copy)]
struct SensorFrame {
    centre: DVec2,
    span: DVec2,
    length: f64,
}

#[inline]
fn sensor_frame(
    turn: SensorTurn,
    distance: f64,
    pa: DVec2,
    pb: DVec2,
    torus: &Torus,
) -> Option<SensorFrame> {
    let d = torus.minimum_image(pa - pb);
    let length = d.length();
    if length == 0.0 {
        return None;
    }
    let u = d / length;
    let SensorTurn { sin, cos } = turn;
    let dir = DVec2::new(u.x * cos - u.y * sin, u.x * sin + u.y * cos);
    Some(SensorFrame {
        centre: pb + d * 0.5 + dir * distance,
        span: d,
        length,
    })
}

/// A sensor's last reading, and what it takes to know that it still holds.
///
/// A reading (1 or 0, or the count) changes only when a sensed part crosses the edge of the
/// sensor's circle, or comes or goes. When a sensor is read in full, `margin` is the least
/// distance from the circle's edge to a sensed part of another creature, capped at how far the
/// query looked past the edge; for an all-or-nothing reading of 1, it is how far inside the
/// edge the nearest part is (the reading stays 1 while that part stays inside, whatever the
/// others do, and whatever comes). At a later step no part can have crossed the edge if the centre
/// has moved by less than the margin less how far the fastest sensed part can have moved since
/// ([`OrganGrids::heart_travel`]; distances on the torus obey the triangle inequality): then
/// the reading is kept, the same bits as a full reading, without the square root, the
/// divisions and the grid query of one.
///
/// The centre's motion is bounded from the segment's end points alone
/// ([`SensorMemo::holds_at`]): the centre is the midpoint plus `distance` along the segment's
/// direction u = span / |span| turned by a fixed angle, so it moves by at most the midpoint's
/// motion plus |distance| · |u − u₀|. While the span changes by e with |e| < |span₀| / 4, the
/// angle θ between span and span₀ has sin θ = |span₀ × e| / (|span₀| |span|) ≤ 1/3, and
/// |u − u₀| = 2 sin(θ/2) ≤ sin θ / cos(θ/2) ≤ 1.0146 · (4/3) |span₀ × e| / |span₀|², under
/// `swing` = 1.36 |distance| / |span₀|² times |span₀ × e|. Parts that came or went are checked
/// against `centre` ([`OrganGrids::arrivals`]); anything else that moved parts voids every
/// kept reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorMemo {
    /// The reading.
    pub value: f64,
    /// The centre (wrapped), the segment's midpoint and vector (minimum image) at the full
    /// reading.
    centre: DVec2,
    middle: DVec2,
    span: DVec2,
    /// 1.36 |distance| / |span|².
    swing: f64,
    /// A quarter of the span's length: how much (x and y summed) the span may change.
    slack: f64,
    /// The distance from the edge to the nearest part; −∞ when the reading is not kept.
    margin: f64,
    /// [`OrganGrids::heart_travel`] (or `mouth_travel`) at the full reading.
    travel: f64,
}

impl SensorMemo {
    /// A reading of 0 that does not hold.
    pub const NONE: SensorMemo = SensorMemo {
        value: 0.0,
        centre: DVec2::ZERO,
        middle: DVec2::ZERO,
        span: DVec2::ZERO,
        swing: 0.0,
        slack: 0.0,
        margin: f64::NEG_INFINITY,
        travel: 0.0,
    };

    /// The memo of a full reading `value` of a sensor `distance` from its segment's midpoint,
    /// at `frame` (from end point `pb`; its centre wrapped, `centre`), whose nearest sensed
    /// part is `margin` from the edge, when the sensed parts' travel was `travel`.
    fn of(
        value: f64,
        frame: &SensorFrame,
        centre: DVec2,
        pb: DVec2,
        distance: f64,
        margin: f64,
        travel: f64,
    ) -> Self {
        SensorMemo {
            value,
            centre,
            middle: pb + frame.span * 0.5,
            span: frame.span,
            swing: 1.36 * distance.abs() / (frame.length * frame.length),
            slack: 0.25 * frame.length,
            margin,
            travel,
        }
    }

    /// A reading `value` that does not hold (to be read afresh).
    pub const fn unread(value: f64) -> SensorMemo {
        SensorMemo {
            value,
            ..SensorMemo::NONE
        }
    }

    /// Whether the reading is kept (until a part comes or goes).
    pub fn holds(&self) -> bool {
        self.margin > 0.0
    }

    /// Whether the reading still holds with the segment's end points at `pa` and `pb` and
    /// the sensed parts' travel at `travel`, allowing `tolerance` for rounding.
    #[inline]
    pub fn holds_at(
        &self,
        pa: DVec2,
        pb: DVec2,
        travel: f64,
        tolerance: f64,
        torus: &Torus,
    ) -> bool {
        let span = torus.minimum_image(pa - pb);
        let middle = torus.minimum_image(pb + span * 0.5 - self.middle);
        let change = span - self.span;
        // What is left of the margin once the turn of the sensor about the midpoint and the
        // sensed parts' motion are taken off, against the midpoint's motion.
        let left = self.margin
            - self.swing * self.span.perp_dot(change).abs()
            - (travel - self.travel)
            - tolerance;
        left > 0.0
            && middle.length_squared() < left * left
            && change.x.abs() + change.y.abs() < self.slack
    }

    fn forget(&mut self) {
        self.margin = f64::NEG_INFINITY;
    }
}

/// What the sensing stage reads of one sensor, in one small record: the sensor's segment and
/// end points (local indices), its geometry, and its memo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorProbe {
    /// The segment that carries it, and the segment's two end points.
    pub segment: u16,
    pub a: u16,
    pub b: u16,
    pub turn: SensorTurn,
    pub distance: f64,
    /// 0 for a sensor that is not read (no radius, strength 0, bad end points, or a plant
    /// sensor): it reads 0.
    pub radius: f64,
    /// Its radius if it can fire (radius > 0, strength ≠ 0), else 0: what sizes the grids
    /// ([`SensorReach`]).
    pub reach: f64,
    pub senses: SensedPart,
    /// Its last reading, and what the sensing stage needs to know whether it still holds.
    pub memo: SensorMemo,
}

/// The probe of every sensor of a creature, in segment order: the sensing stage's own view of
/// the creature's [`Sensors`], rebuilt when its sensors or segments change.
#[derive(Component, Debug, Clone, Default, PartialEq)]
pub struct SensorProbes(pub smallvec::SmallVec<[SensorProbe; INLINE_PROBES]>);

/// Sensors whose probes a creature holds without a heap block of their own (an evolved
/// ladder has four).
pub const INLINE_PROBES: usize = 4;

impl SensorProbes {
    /// The probes of `sensors` on `segments` of a body of `points` points, with their last
    /// `readings` (none of them kept: each is read afresh at the next step).
    pub fn of(
        sensors: &Sensors,
        segments: &Segments,
        readings: &SensorReadings,
        points: usize,
    ) -> SensorProbes {
        let mut probes = smallvec::SmallVec::new();
        for (k, (sensor, segment)) in sensors.0.iter().zip(&segments.0).enumerate() {
            let Some(sensor) = sensor else {
                continue;
            };
            let reach = reach_of(sensor);
            let read = reach > 0.0
                && (segment.a as usize) < points
                && (segment.b as usize) < points
                && sensor.senses != SensedPart::Plant;
            probes.push(SensorProbe {
                segment: k as u16,
                a: segment.a,
                b: segment.b,
                turn: SensorTurn::of(sensor),
                distance: sensor.distance,
                radius: if read { sensor.radius } else { 0.0 },
                reach,
                senses: sensor.senses,
                memo: SensorMemo::unread(readings.0.get(k).copied().unwrap_or(0.0)),
            });
        }
        SensorProbes(probes)
    }

    /// The widest reach among these probes of sensors of hearts, and of mouths, with `reach`.
    fn widest(&self, reach: SensorReach) -> SensorReach {
        self.0.iter().fold(reach, |r, p| r.widen(p.senses, p.reach))
    }
}

/// How far `sensor` reaches: its radius if it can fire (radius > 0, strength ≠ 0), else 0.
#[inline]
fn reach_of(sensor: &Sensor) -> f64 {
    if sensor.can_fire() {
        sensor.radius
    } else {
        0.0
    }
}

/// Widens [`SensorReach`] for a creature that arrives with wider sensors, so that the grids are
/// sized for them from its first step.
pub(crate) fn widen_reach(
    added: On<Add<Creature>>,
    bodies: Query<&Sensors>,
    mut reach: ResMut<SensorReach>,
) {
    if let Ok(sensors) = bodies.get(added.entity) {
        *reach = sensors
            .0
            .iter()
            .flatten()
            .fold(*reach, |r, s| r.widen(s.senses, reach_of(s)));
    }
}

/// What one run of creatures of the sensing stage gathers: the widest reach of their sensors.
#[derive(Debug, Default)]
pub struct SensingScratch {
    reach: SensorReach,
}

/// Reads every live sensor from the positions after this step's integration into its
/// creature's [`SensorProbes`], and into [`SensorReadings`] where it changed (read by the next
/// oscillation stage).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn sense(
    torus: Res<Torus>,
    response: Res<SensorResponse>,
    wraps: Res<SensingWraps>,
    grids: Res<OrganGrids>,
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    parts_moved: Res<PartsMoved>,
    mut reach: ResMut<SensorReach>,
    mut bodies: Query<(
        Entity,
        &Points,
        Ref<Segments>,
        Ref<Sensors>,
        &mut SensorProbes,
        &mut SensorReadings,
    )>,
    mut scratch: Local<Vec<SensingScratch>>,
    mut near: Local<[ChangeMarks; 2]>,
) {
    let mut moved =
        parts_moved.0 || torus.is_changed() || response.is_changed() || wraps.is_changed();
    // Where hearts and mouths came and went, so that a kept reading checks them only if one is
    // near it.
    let [near_hearts, near_mouths] = &mut *near;
    for (marks, grid, r, part) in [
        (near_hearts, &grids.hearts, reach.hearts, SensedPart::Heart),
        (near_mouths, &grids.mouths, reach.mouths, SensedPart::Mouth),
    ] {
        let reach = if r > 0.0 {
            r + grid.one_ring_beyond(r)
        } else {
            0.0
        };
        let changed = grids.arrivals.iter().chain(&grids.departures);
        let changed = changed.filter(|c| c.0 == part).map(|c| c.1);
        moved |= marks.follow(&torus, reach, moved, changed);
    }
    let reader = Reader {
        torus: *torus,
        response: *response,
        wraps: wraps.0,
        grids: &grids,
        tolerance: rounding_allowance(&torus, grids.heart_travel.max(grids.mouth_travel)),
    };
    let near = &*near;
    let (arrivals, departures) = (&grids.arrivals[..], &grids.departures[..]);
    // The widest reach is worked out afresh from every probe when creatures went (it may
    // shrink); otherwise it only grows, with the probes rebuilt here (creatures arriving widen
    // it as they come: `widen_reach`).
    let afresh = !departures.is_empty();
    let used = parallelism.for_each_item(
        count.points,
        bodies.iter_mut(),
        &mut scratch,
        |(own, points, segments, sensors, mut probes, mut readings), out: &mut SensingScratch| {
            if sensors.is_changed() || segments.is_changed() {
                rebuild_probes(&mut probes, &sensors, &segments, &readings, points, out);
            } else if afresh {
                out.reach = probes.widest(out.reach);
            }
            let probes = &mut probes.bypass_change_detection().0[..];
            if probes.is_empty() {
                return;
            }
            reader.sense_creature(
                probes,
                &points.0,
                own,
                &mut readings,
                moved,
                near,
                arrivals,
                departures,
            );
        },
    );
    let mut widest = if afresh {
        SensorReach::default()
    } else {
        *reach
    };
    for s in scratch[..used].iter_mut() {
        widest = SensorReach {
            hearts: widest.hearts.max(s.reach.hearts),
            mouths: widest.mouths.max(s.reach.mouths),
        };
        s.reach = SensorReach::default();
    }
    *reach = widest;
}

/// Rebuilds the probes of a creature whose sensors or segments changed (its last readings kept,
/// none of them held), and widens `out`'s reach with them. Out of line: rare, and the loop over
/// the creatures should not carry its frame.
#[cold]
#[inline(never)]
fn rebuild_probes(
    probes: &mut Mut<SensorProbes>,
    sensors: &Sensors,
    segments: &Segments,
    readings: &SensorReadings,
    points: &Points,
    out: &mut SensingScratch,
) {
    **probes = SensorProbes::of(sensors, segments, readings, points.0.len());
    out.reach = probes.widest(out.reach);
}

/// Whether a heart or mouth of the kind `probe` senses came or went near its kept reading's
/// centre this step (`near`: the marks of hearts, then of mouths).
#[inline]
fn changes_near(near: &[ChangeMarks; 2], probe: &SensorProbe) -> bool {
    near[usize::from(probe.senses == SensedPart::Mouth)].near(probe.memo.centre)
}

/// What reading a sensor needs, shared by every sensor of a step.
struct Reader<'a> {
    torus: Torus,
    response: SensorResponse,
    wraps: bool,
    grids: &'a OrganGrids,
    tolerance: f64,
}

impl Reader<'_> {
    /// Reads the sensors of creature `own` (its `probes`, on its `points`) for this step, and
    /// writes each reading that changed into `readings`. The common case (a kept reading that
    /// still holds, no part come or gone near it) inlined into the loop over the probes,
    /// everything else out of line; the loop itself out of line, so that the closure over the
    /// creatures is small enough to be inlined into the ECS's own loop (callgrind, seed 3 from
    /// step 1,000,000: the sensing stage 8 % fewer instructions than with the loop inlined and
    /// `still_holds` out of line).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn sense_creature(
        &self,
        probes: &mut [SensorProbe],
        points: &[PointState],
        own: Entity,
        readings: &mut Mut<SensorReadings>,
        moved: bool,
        near: &[ChangeMarks; 2],
        arrivals: &[(SensedPart, DVec2)],
        departures: &[(SensedPart, DVec2)],
    ) {
        for probe in probes.iter_mut() {
            count(Counter::Probes, 1);
            let before = probe.memo.value;
            if !moved && probe.memo.holds() && !changes_near(near, probe) {
                if self.still_holds(probe, points) {
                    count(Counter::Kept, 1);
                } else {
                    if cfg!(feature = "sensing-stats") {
                        self.count_lost(probe, points);
                    }
                    self.read(probe, points, own);
                }
            } else {
                self.update(probe, points, own, moved, near, arrivals, departures);
            }
            if probe.memo.value != before
                && let Some(r) = readings.0.get_mut(probe.segment as usize)
            {
                *r = probe.memo.value;
            }
        }
    }

    /// What the loop over the probes does for one that did not take the short path: forgets
    /// its reading if parts moved, checks it against the parts that came and went near it,
    /// keeps it if it still holds, or reads it in full. Out of line, so that the short path's
    /// loop does not carry its frame.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn update(
        &self,
        probe: &mut SensorProbe,
        points: &[PointState],
        own: Entity,
        moved: bool,
        near: &[ChangeMarks; 2],
        arrivals: &[(SensedPart, DVec2)],
        departures: &[(SensedPart, DVec2)],
    ) {
        let held = probe.memo.holds();
        if moved {
            probe.memo.forget();
        } else if probe.memo.holds() && changes_near(near, probe) {
            self.amend(probe, arrivals, departures);
        }
        if probe.memo.holds() && self.still_holds(probe, points) {
            count(Counter::KeptAfterChanges, 1);
            return;
        }
        if cfg!(feature = "sensing-stats") {
            let counter = match (held, moved, probe.memo.holds()) {
                (false, ..) => Counter::Unheld,
                (true, true, _) => Counter::LostToMoved,
                (true, false, false) => Counter::LostToChanges,
                (true, false, true) => {
                    self.count_lost(probe, points);
                    Counter::LostBound
                }
            };
            if counter != Counter::LostBound {
                count(counter, 1);
            }
        }
        self.read(probe, points, own);
    }

    /// Counts a kept reading of `probe` whose bound no longer holds, and whether it would
    /// have held but for the sensed parts' travel (for [`crate::evolution::sensing_stats`]).
    #[cold]
    fn count_lost(&self, probe: &SensorProbe, points: &[PointState]) {
        count(Counter::LostBound, 1);
        let (Some(pa), Some(pb)) = (points.get(probe.a as usize), points.get(probe.b as usize))
        else {
            return;
        };
        let still = probe.memo.holds_at(
            pa.position,
            pb.position,
            probe.memo.travel,
            self.tolerance,
            &self.torus,
        );
        count(Counter::LostToTravel, u64::from(still));
    }

    /// Whether the kept reading of `probe` (one that [`SensorMemo::holds`]) still holds at
    /// this step's positions of its creature's `points`.
    #[inline(always)]
    fn still_holds(&self, probe: &SensorProbe, points: &[PointState]) -> bool {
        let Some((_, travel)) = self.sensed(probe) else {
            return false;
        };
        let (Some(pa), Some(pb)) = (points.get(probe.a as usize), points.get(probe.b as usize))
        else {
            return false;
        };
        probe.memo.holds_at(
            pa.position,
            pb.position,
            travel,
            self.tolerance,
            &self.torus,
        )
    }

    /// The grid of the parts `probe` senses and how far they can have moved in all, if it
    /// senses any.
    #[inline]
    fn sensed(&self, probe: &SensorProbe) -> Option<(&PointGrid, f64)> {
        match probe.senses {
            SensedPart::Heart => Some((&self.grids.hearts, self.grids.heart_travel)),
            SensedPart::Mouth => Some((&self.grids.mouths, self.grids.mouth_travel)),
            SensedPart::Plant => None,
        }
    }

    /// Checks the kept reading of `probe` against the hearts or mouths that came and went: one
    /// that comes narrows the margin to its distance from the edge (or voids the reading if it
    /// is inside); one that goes voids it if it may have been inside.
    fn amend(
        &self,
        probe: &mut SensorProbe,
        arrivals: &[(SensedPart, DVec2)],
        departures: &[(SensedPart, DVec2)],
    ) {
        let memo = &mut probe.memo;
        let r = probe.radius;
        for &(part, q) in departures {
            let near = r + memo.margin;
            if part == probe.senses
                && self.torus.minimum_image(q - memo.centre).length_squared() < near * near
            {
                memo.forget();
                return;
            }
        }
        if self.response == SensorResponse::AllOrNothing && memo.value > 0.0 {
            // A reading of 1 stays 1 whatever comes: only its nearest part leaving ends it.
            return;
        }
        for &(part, q) in arrivals {
            if part == probe.senses {
                let gap = self.torus.minimum_image(q - memo.centre).length() - r;
                memo.margin = memo.margin.min(gap);
            }
        }
    }

    /// Updates `probe.memo` to what the sensor of creature `own` (whose points are `points`)
    /// reads now, in full: 1 or 0, or the count, of other creatures' hearts (or mouths) within
    /// its radius of its centre. Out of line (the common case keeps its reading), with the
    /// grid's query inlined into it.
    #[inline(never)]
    fn read(&self, probe: &mut SensorProbe, points: &[PointState], own: Entity) {
        self.read_inline(probe, points, own);
    }

    /// [`Reader::read`]'s body.
    #[inline(always)]
    fn read_inline(&self, probe: &mut SensorProbe, points: &[PointState], own: Entity) {
        // A sensor of strength 0 changes nothing, whatever it reads: it is not read (its
        // probe's radius is 0; a read one's is positive).
        if probe.radius == 0.0 {
            probe.memo = SensorMemo::NONE;
            return;
        }
        let Some((grid, travel)) = self.sensed(probe) else {
            probe.memo = SensorMemo::NONE;
            return;
        };
        let (Some(pa), Some(pb)) = (points.get(probe.a as usize), points.get(probe.b as usize))
        else {
            probe.memo = SensorMemo::NONE;
            return;
        };
        let (mut pa, mut pb) = (pa.position, pb.position);
        let torus = &self.torus;
        if !self.wraps {
            // Without wrapping, a body has one set of plain coordinates, as in the original:
            // every point unwrapped next to the first. (Such readings are not kept.)
            let origin = points[0].position;
            pa = origin + torus.minimum_image(pa - origin);
            pb = origin + torus.minimum_image(pb - origin);
        }
        let Some(frame) = sensor_frame(probe.turn, probe.distance, pa, pb, torus) else {
            probe.memo = SensorMemo::NONE;
            return;
        };
        let centre = if self.wraps {
            torus.wrap(frame.centre)
        } else {
            frame.centre
        };
        let r = probe.radius;
        let r2 = r * r;
        let distance_squared = |q: DVec2| {
            if self.wraps {
                torus.minimum_image(q - centre)
            } else {
                q - centre
            }
            .length_squared()
        };
        if !self.wraps {
            let mut count = 0.0;
            grid.any_position_near(centre, r, |q, owner| {
                if owner != own && distance_squared(q) < r2 {
                    count += 1.0;
                    return self.response == SensorResponse::AllOrNothing;
                }
                false
            });
            probe.memo = SensorMemo::unread(count);
            return;
        }
        // Look past the edge as far as the 3 × 3 cells around the centre reach (at least a
        // quarter of the radius), for the margin.
        let beyond = grid.one_ring_beyond(r);
        count(Counter::Reads, 1);
        if cfg!(feature = "sensing-stats") {
            count(Counter::Cells, grid.window_cells(r + beyond) as u64);
        }
        let (mut inside, mut nearest_inside, mut farthest_inside, mut nearest_outside) =
            (0u32, f64::INFINITY, 0.0f64, f64::INFINITY);
        grid.any_position_near(centre, r + beyond, |q, owner| {
            count(Counter::Candidates, 1);
            count(Counter::Own, u64::from(owner == own));
            if owner != own {
                let d2 = distance_squared(q);
                if d2 < r2 {
                    inside += 1;
                    nearest_inside = least(nearest_inside, d2);
                    farthest_inside = most(farthest_inside, d2);
                } else {
                    nearest_outside = least(nearest_outside, d2);
                }
            }
            false
        });
        count(Counter::Inside, u64::from(inside));
        count(Counter::Firing, u64::from(inside > 0));
        let value = match self.response {
            SensorResponse::AllOrNothing => f64::from(inside > 0),
            SensorResponse::Count => f64::from(inside),
        };
        let margin = match (inside, self.response) {
            // Nothing inside: 0 until a part comes within the radius.
            (0, _) => least(beyond, nearest_outside.sqrt() - r),
            // All or nothing, something inside: 1 while the nearest part stays inside, whatever
            // the others do.
            (_, SensorResponse::AllOrNothing) => r - nearest_inside.sqrt(),
            // A count: the same while no part crosses the edge either way.
            (_, SensorResponse::Count) => least(
                least(beyond, nearest_outside.sqrt() - r),
                r - farthest_inside.sqrt(),
            ),
        };
        probe.memo = SensorMemo::of(value, &frame, centre, pb, probe.distance, margin, travel);
    }
}

/// The lesser of `a` and `b`: `a.min(b)` for an `a` that is not NaN (`b` NaN gives `a`, as
/// `min` does), in one instruction where `f64::min`'s rule for NaN takes a compare and three
/// masks. What a full reading keeps of the distances it meets.
#[inline(always)]
fn least(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The greater of `a` and `b`: `a.max(b)` for an `a` that is not NaN, as [`least`].
#[inline(always)]
fn most(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// [`least`] and [`most`] give what `f64::min` and `f64::max` give, bit for bit, for a
    /// first argument that is not NaN: the distances a full reading meets, infinite, zero of
    /// either sign, equal, and NaN as the second.
    #[test]
    fn least_and_most_are_min_and_max() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let special = [0.0, -0.0, 1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let pick = |rng: &mut Xoshiro256PlusPlus| {
            if rng.random_bool(0.3) {
                special[rng.random_range(0..special.len())]
            } else {
                rng.random_range(-4.0..4.0)
            }
        };
        for _ in 0..100_000 {
            let (a, b) = (pick(&mut rng), pick(&mut rng));
            if a.is_nan() || (a == 0.0 && b == 0.0) {
                // min and max of +0 and -0 may give either; a reading's distances are never
                // -0 (sums of squares) nor NaN in the first place.
                continue;
            }
            assert_eq!(least(a, b).to_bits(), a.min(b).to_bits(), "least({a}, {b})");
            assert_eq!(most(a, b).to_bits(), a.max(b).to_bits(), "most({a}, {b})");
        }
    }

    /// Wherever [`SensorMemo::holds_at`] says a reading holds, the sensor's centre has moved by
    /// less than the margin less the parts' travel: the bound of the module docs, tried on
    /// random segments (across the seam too) moved by random amounts around the margin.
    #[test]
    fn a_kept_reading_means_the_centre_moved_less_than_its_margin() {
        let torus = Torus::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let (mut held, mut refused) = (0, 0);
        let mut closest: f64 = 0.0;
        for _ in 0..200_000 {
            let pb = DVec2::new(rng.random_range(0.0..70.0), rng.random_range(0.0..52.5));
            let length = rng.random_range(0.05..3.0);
            let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let pa = torus.wrap(pb + DVec2::from_angle(angle) * length);
            let turn = SensorTurn {
                sin: rng.random_range(-1.0..1.0),
                cos: 0.0,
            };
            let turn = SensorTurn {
                cos: (1.0 - turn.sin * turn.sin).sqrt()
                    * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
                ..turn
            };
            let distance = rng.random_range(-4.0..4.0);
            let margin = rng.random_range(0.01..1.5);
            let travel = rng.random_range(0.0..0.5 * margin);
            let Some(frame) = sensor_frame(turn, distance, pa, pb, &torus) else {
                continue;
            };
            let centre = torus.wrap(frame.centre);
            let memo = SensorMemo::of(0.0, &frame, centre, pb, distance, margin, 0.0);
            // Move the ends by up to the margin each, sometimes mostly along the segment.
            let scale = margin * rng.random_range(0.0..1.2);
            let mut nudge =
                || DVec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * scale;
            let (qa, qb) = (torus.wrap(pa + nudge()), torus.wrap(pb + nudge()));
            if memo.holds_at(qa, qb, travel, 1e-9, &torus) {
                held += 1;
                let moved_to = sensor_frame(turn, distance, qa, qb, &torus).expect("a segment");
                let moved = torus.minimum_image(moved_to.centre - memo.centre).length();
                assert!(
                    moved + travel < margin,
                    "centre moved {moved} + travel {travel} ≥ margin {margin}: {pa} {pb} → {qa} {qb}, distance {distance}"
                );
                closest = closest.max((moved + travel) / margin);
            } else {
                refused += 1;
            }
        }
        assert!(
            held > 20_000 && refused > 20_000,
            "held {held}, refused {refused}"
        );
        // The bound is not so loose that it keeps only readings far inside their margin.
        assert!(closest > 0.9, "at most {closest} of the margin used");
    }
}
