//! Crossover: a child's genome made of two parents' (sexual reproduction, one of the paper's
//! avenues of future work). Pure functions of genomes; the rule that uses them, with its choice
//! of mate, is [`crate::evolution::mating`].
//!
//! **Historical markings** (as in NEAT, Stanley & Miikkulainen 2002). Under the rule every point,
//! segment and sensor of a genome carries a mark, a number no other gene of the world was given.
//! Two genes with one mark descend from one gene, so they line up in a crossover whatever their
//! places in their lists (deletions renumber points; marks do not change). The founding genomes
//! are marked when the rule first needs them ([`mark_unmarked`]); after each mutation
//! [`renew_marks`] gives the next marks to the genes it made. A gene is new when it has no mark,
//! when an earlier gene of its kind has its mark (mutation copies a segment or a point by
//! appending the copy), or, for a sensor, when it sits on another segment than the one that
//! carried its mark before the mutation (a sensor copied from segment to segment).
//!
//! **Compatibility distance** (NEAT's), between genomes A and B:
//!
//! δ = c_s · U / N + c_p · W̄
//!
//! - U: the genes (points, segments, sensors) whose mark the other genome lacks (NEAT's excess
//!   and disjoint genes together: with c₁ = c₂ they count alike);
//! - N: 1 when both genomes have fewer than 20 genes (NEAT's choice for small genomes), else the
//!   larger one's count;
//! - W̄: over the segments and sensors both have, the mean of their numbers' differences, each
//!   divided by the width of its mutation range ([`crate::evolution::mutation`]) and capped at 1
//!   (phases and angles the short way round), so W̄ ∈ [0, 1];
//! - c_s, c_p and the threshold δ_t: [`Compatibility`] (NEAT's 1, 0.4 and 3). So with the
//!   defaults parameters alone never part two genomes; structure does, at four unmatched genes
//!   (two dangling segments, each a point and a segment, already make four).
//!
//! **Crossover** of predator P and mate M ([`cross`]):
//!
//! 1. The child is P: its genes, their order, its organs.
//! 2. Each of P's genes whose mark M also has is taken from M with probability ½ (one draw per
//!    such gene: points, then segments, then sensors, each in P's order): a point's position and
//!    mass; a segment's numbers and its ends (read through its points' marks, where both are in
//!    the child and differ); a sensor whole. Unmatched genes are P's.
//! 3. The heart, then the mouth, moves with probability ½ (one draw each) to the point that
//!    carries the mark of M's, where the child has one.
//! 4. Repair, in order, each falling back to P where the child would be invalid:
//!    - (a) ends taken from M that leave the body in pieces or join one pair twice: every
//!      segment takes P's ends;
//!    - (b) a mouth on the heart: both organs are P's;
//!    - (c) a segment of length > 0 between coincident points (a spring without direction):
//!      every point takes P's position and mass;
//!    - (d) anything else [`within_ranges`] refuses (only a P that is itself out of range):
//!      the child is P, whole.

use rand::{Rng, RngExt};

use crate::body::creature::{CreatureDesc, SensorDesc};
use crate::evolution::mutation::{
    AMPLITUDE_RANGE, AMPLITUDE_STRENGTH_RANGE, FREQUENCY_RANGE, FRICTION_RANGE,
    FRICTION_STRENGTH_RANGE, LENGTH_RANGE, SENSOR_DISTANCE_RANGE, SENSOR_RADIUS_RANGE,
    within_ranges,
};

/// NEAT's compatibility constants (the scenario's `evolution.mating.compatibility`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Compatibility {
    /// c_s: weight of the unmatched genes.
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub structure: f64,
    /// c_p: weight of the mean parameter difference W̄ ∈ [0, 1].
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub parameters: f64,
    /// δ_t: two genomes at most this far apart may mate.
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub threshold: f64,
}

impl Default for Compatibility {
    fn default() -> Self {
        Compatibility {
            structure: 1.0,
            parameters: 0.4,
            threshold: 3.0,
        }
    }
}

/// Genomes with fewer genes than this (both) count U as is: N = 1.
pub const SMALL_GENOME: usize = 20;

/// Gives `mark` the next mark (from `next`).
fn give(mark: &mut Option<u64>, next: &mut u64) {
    *mark = Some(*next);
    *next += 1;
}

/// Gives the next marks (from `next`) to every gene of `desc` without one: points, then
/// segments, then sensors, each in order. Returns how many it gave.
pub fn mark_unmarked(desc: &mut CreatureDesc, next: &mut u64) -> usize {
    let start = *next;
    for mark in desc
        .points
        .iter_mut()
        .map(|p| &mut p.mark)
        .chain(desc.segments.iter_mut().map(|s| &mut s.mark))
    {
        if mark.is_none() {
            give(mark, next);
        }
    }
    for s in &mut desc.segments {
        if let Some(sensor) = &mut s.sensor
            && sensor.mark.is_none()
        {
            give(&mut sensor.mark, next);
        }
    }
    (*next - start) as usize
}

/// Gives the next marks (from `next`) to the genes of one kind, in order, that have none or
/// repeat an earlier one's (mutation appends its copies).
fn renew_repeats<'a>(marks: impl Iterator<Item = &'a mut Option<u64>>, next: &mut u64) {
    let mut seen = Vec::new();
    for mark in marks {
        match *mark {
            Some(m) if !seen.contains(&m) => seen.push(m),
            _ => {
                give(mark, next);
                seen.extend(*mark);
            }
        }
    }
}

/// After one mutation turned `before` into `after`, gives the next marks (from `next`) to the
/// genes of `after` that the mutation made (see the module's rule). Returns how many it gave.
pub fn renew_marks(before: &CreatureDesc, after: &mut CreatureDesc, next: &mut u64) -> usize {
    let start = *next;
    renew_repeats(after.points.iter_mut().map(|p| &mut p.mark), next);
    renew_repeats(after.segments.iter_mut().map(|s| &mut s.mark), next);
    // Which segment carried each sensor before.
    let owners: Vec<(u64, Option<u64>)> = before
        .segments
        .iter()
        .filter_map(|s| Some((s.sensor.as_ref()?.mark?, s.mark)))
        .collect();
    let mut seen = Vec::new();
    for s in &mut after.segments {
        let segment = s.mark;
        let Some(sensor) = &mut s.sensor else {
            continue;
        };
        let kept = sensor.mark.is_some_and(|m| {
            !seen.contains(&m) && owners.iter().any(|&(x, owner)| x == m && owner == segment)
        });
        if !kept {
            give(&mut sensor.mark, next);
        }
        seen.extend(sensor.mark);
    }
    (*next - start) as usize
}

/// How many genes a genome has: points, segments and sensors.
pub fn genes(desc: &CreatureDesc) -> usize {
    desc.points.len()
        + desc.segments.len()
        + desc.segments.iter().filter(|s| s.sensor.is_some()).count()
}

/// Every mark a genome carries: its points', segments' and sensors'.
pub fn marks_of(desc: &CreatureDesc) -> impl Iterator<Item = u64> + '_ {
    let points = desc.points.iter().filter_map(|p| p.mark);
    let segments = desc.segments.iter().filter_map(|s| s.mark);
    let sensors = desc
        .segments
        .iter()
        .filter_map(|s| s.sensor.as_ref().and_then(|x| x.mark));
    points.chain(segments).chain(sensors)
}

/// The marks of a genome's points, segments and sensors (a gene without one matches nothing).
struct Marks {
    points: Vec<Option<u64>>,
    segments: Vec<Option<u64>>,
    /// Each sensor's mark, and the segment it is on (the same order).
    sensors: Vec<Option<u64>>,
    sensor_segments: Vec<usize>,
}

impl Marks {
    fn of(desc: &CreatureDesc) -> Marks {
        Marks {
            points: desc.points.iter().map(|p| p.mark).collect(),
            segments: desc.segments.iter().map(|s| s.mark).collect(),
            sensors: desc
                .segments
                .iter()
                .filter_map(|s| Some(s.sensor.as_ref()?.mark))
                .collect(),
            sensor_segments: desc
                .segments
                .iter()
                .enumerate()
                .filter_map(|(k, s)| s.sensor.as_ref().map(|_| k))
                .collect(),
        }
    }

    /// The segment of the sensor with `mark`, if there is one.
    fn sensor_segment(&self, mark: Option<u64>) -> Option<usize> {
        find(&self.sensors, mark).map(|i| self.sensor_segments[i])
    }
}

fn find(marks: &[Option<u64>], mark: Option<u64>) -> Option<usize> {
    let m = mark?;
    marks.iter().position(|&x| x == Some(m))
}

/// How many of `marks` are not among `others` (a gene without a mark matches nothing).
fn unmatched(marks: &[Option<u64>], others: &[Option<u64>]) -> usize {
    marks.iter().filter(|&&m| find(others, m).is_none()).count()
}

/// |a − b| over the width of `range`, at most 1.
fn scaled(a: f64, b: f64, range: std::ops::Range<f64>) -> f64 {
    ((a - b).abs() / (range.end - range.start)).min(1.0)
}

/// The short way round between `a` and `b` on a circle of `period`, over half the period.
fn around(a: f64, b: f64, period: f64) -> f64 {
    let d = (a - b).rem_euclid(period);
    (d.min(period - d) / (period / 2.0)).min(1.0)
}

fn sensor_difference(a: &SensorDesc, b: &SensorDesc) -> f64 {
    let strength = if a.target == b.target {
        let range = match a.target {
            crate::body::SensorTarget::Amplitude => AMPLITUDE_STRENGTH_RANGE,
            _ => FRICTION_STRENGTH_RANGE,
        };
        scaled(a.strength, b.strength, range)
    } else {
        1.0
    };
    let parts = [
        around(a.angle_degrees, b.angle_degrees, 360.0),
        scaled(a.distance, b.distance, SENSOR_DISTANCE_RANGE),
        scaled(a.radius, b.radius, SENSOR_RADIUS_RANGE),
        if a.senses == b.senses { 0.0 } else { 1.0 },
        strength,
    ];
    parts.iter().sum::<f64>() / parts.len() as f64
}

/// δ between genomes `a` and `b` under `c` (see the module's formula). Symmetric, 0 between a
/// genome and itself, and c_s · (genes of both) / N between genomes that share no mark.
pub fn distance(a: &CreatureDesc, b: &CreatureDesc, c: &Compatibility) -> f64 {
    let (ma, mb) = (Marks::of(a), Marks::of(b));
    let mut differences = 0.0;
    let mut matched = 0usize;
    for (i, &m) in ma.segments.iter().enumerate() {
        if let Some(j) = find(&mb.segments, m) {
            let (x, y) = (&a.segments[i], &b.segments[j]);
            let parts = [
                scaled(x.length, y.length, LENGTH_RANGE),
                scaled(x.amplitude, y.amplitude, AMPLITUDE_RANGE),
                scaled(x.frequency, y.frequency, FREQUENCY_RANGE),
                around(x.phase, y.phase, 1.0),
                scaled(x.friction, y.friction, FRICTION_RANGE),
            ];
            differences += parts.iter().sum::<f64>() / parts.len() as f64;
            matched += 1;
        }
    }
    for (&m, &k) in ma.sensors.iter().zip(&ma.sensor_segments) {
        if let Some(j) = mb.sensor_segment(m)
            && let (Some(x), Some(y)) = (&a.segments[k].sensor, &b.segments[j].sensor)
        {
            differences += sensor_difference(x, y);
            matched += 1;
        }
    }
    let unshared = [
        (&ma.points, &mb.points),
        (&ma.segments, &mb.segments),
        (&ma.sensors, &mb.sensors),
    ]
    .into_iter()
    .map(|(x, y)| unmatched(x, y) + unmatched(y, x))
    .sum::<usize>();
    let (ga, gb) = (genes(a), genes(b));
    let n = if ga < SMALL_GENOME && gb < SMALL_GENOME {
        1
    } else {
        ga.max(gb)
    };
    let w = if matched > 0 {
        differences / matched as f64
    } else {
        0.0
    };
    c.structure * unshared as f64 / n as f64 + c.parameters * w
}

/// Which repairs a crossover needed (the module's rule 4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Repairs {
    /// a: the mate's segment ends broke the body (every segment took the predator's).
    pub ends: bool,
    /// b: the mouth fell on the heart (both organs are the predator's).
    pub organs: bool,
    /// c: a spring between coincident points (every point took the predator's position).
    pub positions: bool,
    /// d: still invalid (the child is the predator's genome).
    pub whole: bool,
}

impl Repairs {
    /// Whether any repair was made.
    pub fn any(&self) -> bool {
        self.ends || self.organs || self.positions || self.whole
    }
}

/// A crossover's child and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossed {
    pub child: CreatureDesc,
    /// Genes (and organs) taken from the mate, before repairs.
    pub from_mate: usize,
    pub repairs: Repairs,
}

/// The crossover of `predator` and `mate` (the module's rules 1–4), drawing from `rng`. The
/// child has the predator's genes in its order, so its size and its list of marks are the
/// predator's; it is valid wherever the predator is ([`within_ranges`]).
pub fn cross(predator: &CreatureDesc, mate: &CreatureDesc, rng: &mut impl Rng) -> Crossed {
    let mut coin = || rng.random::<f64>() < 0.5;
    let (mp, mm) = (Marks::of(predator), Marks::of(mate));
    let mut child = predator.clone();
    let mut from_mate = 0;
    // 2. Matched points.
    for (i, p) in child.points.iter_mut().enumerate() {
        if let Some(j) = find(&mm.points, mp.points[i])
            && coin()
        {
            let q = &mate.points[j];
            (p.x, p.y, p.mass) = (q.x, q.y, q.mass);
            from_mate += 1;
        }
    }
    // Matched segments: numbers, and ends through their points' marks.
    let index_of = |mark: Option<u64>| find(&mp.points, mark).map(|i| i as u16);
    let mut ends_moved = false;
    for (k, s) in child.segments.iter_mut().enumerate() {
        if let Some(j) = find(&mm.segments, mp.segments[k])
            && coin()
        {
            let t = &mate.segments[j];
            s.length = t.length;
            s.amplitude = t.amplitude;
            s.frequency = t.frequency;
            s.phase = t.phase;
            s.friction = t.friction;
            s.stiffness = t.stiffness;
            s.damping = t.damping;
            let ends = (
                index_of(mate.points[t.a as usize].mark),
                index_of(mate.points[t.b as usize].mark),
            );
            if let (Some(a), Some(b)) = ends
                && a != b
                && (a, b) != (s.a, s.b)
            {
                (s.a, s.b) = (a, b);
                ends_moved = true;
            }
            from_mate += 1;
        }
    }
    // Matched sensors, whole.
    for s in child.segments.iter_mut() {
        let Some(sensor) = &mut s.sensor else {
            continue;
        };
        if let Some(j) = mm.sensor_segment(sensor.mark)
            && coin()
            && let Some(theirs) = &mate.segments[j].sensor
        {
            *sensor = theirs.clone();
            from_mate += 1;
        }
    }
    // 3. Organs.
    if coin()
        && let Some(h) = index_of(mate.points[mate.heart as usize].mark)
    {
        child.heart = h;
        from_mate += 1;
    }
    if coin()
        && let (Some(_), Some(m)) = (child.mouth, mate.mouth)
        && let Some(m) = index_of(mate.points.get(m as usize).and_then(|p| p.mark))
    {
        child.mouth = Some(m);
        from_mate += 1;
    }
    // 4. Repairs.
    let mut repairs = Repairs::default();
    if ends_moved && (child.first_unconnected_point().is_some() || joins_a_pair_twice(&child)) {
        for (s, p) in child.segments.iter_mut().zip(&predator.segments) {
            (s.a, s.b) = (p.a, p.b);
        }
        repairs.ends = true;
    }
    if child.mouth == Some(child.heart) {
        (child.heart, child.mouth) = (predator.heart, predator.mouth);
        repairs.organs = true;
    }
    if child.coincident_segment().is_some() {
        for (p, q) in child.points.iter_mut().zip(&predator.points) {
            (p.x, p.y, p.mass) = (q.x, q.y, q.mass);
        }
        repairs.positions = true;
    }
    if within_ranges(&child).is_err() {
        child = predator.clone();
        repairs.whole = true;
    }
    Crossed {
        child,
        from_mate,
        repairs,
    }
}

/// Whether two segments join the same two points.
fn joins_a_pair_twice(desc: &CreatureDesc) -> bool {
    let mut pairs: Vec<(u16, u16)> = desc
        .segments
        .iter()
        .map(|s| (s.a.min(s.b), s.a.max(s.b)))
        .collect();
    pairs.sort_unstable();
    pairs.windows(2).any(|w| w[0] == w[1])
}
