//! Checkpoints: the whole state of a world — every point's position, previous position,
//! velocity and friction, every segment's drive and sensor reading, the clock, the random
//! generator, the creature types and counters, and the scenario itself — so that a run resumed
//! from one continues exactly, bit for bit, as if it had never stopped.
//!
//! Stored as JSON (every `f64` written in its shortest exact form and read back to the same bits).

use std::path::Path;

use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::base::text::short;
use crate::body::{PointMass, Segment, SegmentDrive, Sensor, SensorReading, Travel};
use crate::evolution::reproduction::EvolutionCounters;
use crate::evolution::species::{TypeInfo, TypeTable};
use crate::io::scenario::Scenario;

/// Format version of checkpoint files. Format 1 held every type that ever lived, as a list;
/// format 2 holds the types the world keeps ([`crate::evolution::species`]), by index, and how
/// many there ever were; format 3 adds the record of the numbers the run met
/// ([`crate::dynamics::numerics::NumericsRecord`]). All three are read (a run resumed from
/// format 1 or 2 keeps its record from the checkpoint's step on); a file of another version
/// is refused.
pub const FORMAT: u32 = 3;

/// One saved world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// Version of the program that wrote it.
    pub version: String,
    /// The scenario as run (command-line overrides applied).
    pub scenario: Scenario,
    pub scenario_file: String,
    pub stages: SavedStages,
    pub step: u64,
    pub rng: Xoshiro256PlusPlus,
    pub next_id: u64,
    pub initial_placement_failures: u64,
    pub counters: EvolutionCounters,
    /// The types the world keeps, by index (format 1: every type, as a list).
    #[serde(deserialize_with = "list_or_table")]
    pub types: TypeTable,
    /// Types ever registered (format 1: the length of its list).
    #[serde(default)]
    pub type_count: Option<u32>,
    pub creatures: Vec<SavedCreature>,
    /// What the run's numerics met up to here (format 3; none before). Boxed: it is most of a
    /// checkpoint's size outside its lists.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub numerics: Option<Box<crate::dynamics::numerics::NumericsRecord>>,
    /// The energy model's books, in a world that has the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<Box<crate::evolution::energy::EnergyCounters>>,
    /// The mating rule's books and next historical mark, in a world that has the rule (the
    /// marks themselves are in the types' bodies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mating: Option<Box<crate::evolution::mating::MatingCounters>>,
    /// Rows each of the run's tables held when this checkpoint was written, by file name
    /// (`census.csv`: 12): a resume in the run's folder refuses to go on from copies of its
    /// tables that hold fewer ([`crate::io::table`]). None from versions before it, and for a
    /// world saved outside a run (the viewer, an import).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tables: Option<std::collections::BTreeMap<String, u64>>,
}

/// Format 2's table of types by index, or format 1's list (type `i` at position `i`).
fn list_or_table<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<TypeTable, D::Error> {
    struct Types;
    impl<'de> serde::de::Visitor<'de> for Types {
        type Value = TypeTable;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table of types by index (or a list of types)")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<TypeTable, A::Error> {
            let mut table = TypeTable::new();
            while let Some(t) = seq.next_element::<TypeInfo>()? {
                table.insert(table.len() as u32, t);
            }
            Ok(table)
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> std::result::Result<TypeTable, A::Error> {
            let mut table = TypeTable::new();
            while let Some((i, t)) = map.next_entry::<u32, TypeInfo>()? {
                if table.insert(i, t).is_some() {
                    return Err(serde::de::Error::custom(format!(
                        "type {i} is listed twice"
                    )));
                }
            }
            Ok(table)
        }
    }
    d.deserialize_any(Types)
}

/// [`crate::sim::headless::Stages`] as saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SavedStages {
    pub oscillation: bool,
    pub friction: bool,
    pub sensing: bool,
    pub capture: bool,
    pub reproduction: bool,
}

/// One creature with all its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedCreature {
    pub id: u64,
    pub species: u32,
    pub travel: Travel,
    pub points: Vec<SavedPoint>,
    pub segments: Vec<SavedSegment>,
    /// Its energy, in a world under the energy model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<f64>,
    /// Its torsional springs, if it has any.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hinges: Vec<crate::body::hinge::Hinge>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedPoint {
    pub point: PointMass,
    pub heart: bool,
    pub mouth: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedSegment {
    pub segment: Segment,
    pub drive: SegmentDrive,
    pub sensor: Option<(Sensor, SensorReading)>,
}

impl Checkpoint {
    /// Writes the checkpoint to `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec(self)
            .map_err(|e| Error::Usage(format!("cannot encode a checkpoint: {e}")))?;
        crate::io::output::write_atomic(path, &json)
    }

    /// Reads a checkpoint, refusing one of another format version.
    pub fn load(path: &Path) -> Result<Checkpoint> {
        let text = crate::base::input::read_text(path, "read the checkpoint")?;
        Checkpoint::from_json(&text, path)
    }

    /// As [`Checkpoint::load`], from the file's text; `path` names it in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Checkpoint> {
        #[derive(Deserialize)]
        struct Header {
            format: Option<u32>,
        }
        let header: Header = serde_json::from_str(text).map_err(|e| {
            Error::input(
                path,
                Some((e.line(), e.column())),
                format!("not a checkpoint: {e}"),
            )
        })?;
        if !matches!(header.format, Some(1..=FORMAT)) {
            return Err(Error::input(
                path,
                None,
                format!(
                    "checkpoint format {:?}, but this program reads formats 1 to {FORMAT}: resume it with the version that wrote it",
                    header.format
                ),
            ));
        }
        let checkpoint: Checkpoint = serde_json::from_str(text).map_err(|e| {
            Error::input(
                path,
                Some((e.line(), e.column())),
                format!("damaged checkpoint: {e}"),
            )
        })?;
        checkpoint.validate().map_err(|m| {
            Error::input(
                path,
                None,
                format!("{m}; the checkpoint is damaged: resume from another one"),
            )
        })?;
        Ok(checkpoint)
    }

    /// Checks what parsing cannot, as strictly as a scenario is checked: every reference in
    /// range (segments to points, creatures to types, types to parents), ids unique and below
    /// `next_id`, one heart and at most one mouth per creature on different points, every
    /// number finite (and in range where the component has one), positions inside the world, a
    /// generator that is not stuck at zero, and a world within the limits of
    /// [`crate::io::scenario::WorldSize`]. Returns the problem in one line, naming the field.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let s = &self.scenario;
        // The original lets a creature's mouth sit on its heart; the paper does not.
        let shared_organs = s.preset == crate::io::scenario::Preset::Original;
        if s.population.is_empty() {
            return Err("scenario.population is empty".into());
        }
        if let Some(problem) = crate::base::bounds::name_problem(&s.name) {
            return Err(format!("scenario.name {:?} {problem}", s.name));
        }
        if rng_is_zero(&self.rng) {
            return Err(
                "rng: the random generator's state is all zeros, which draws nothing but zeros"
                    .into(),
            );
        }
        if self.types.is_empty() {
            return Err("types is empty: a world has at least one creature type".into());
        }
        if self.stages.capture != self.stages.reproduction {
            return Err(format!(
                "stages: capture is {} but reproduction is {}: a capture is what a child is copied for, so both run or neither does",
                self.stages.capture, self.stages.reproduction
            ));
        }
        // Counters far from wrapping: a run adds at most a few per step, and a wrapped one
        // would repeat ids or report nonsense.
        const COUNTER_LIMIT: u64 = 1 << 62;
        let c = &self.counters;
        for (field, value) in [
            ("next_id", self.next_id),
            ("step", self.step),
            ("counters.captures", c.captures),
            ("counters.births", c.births),
            ("counters.placement_failures", c.placement_failures),
            (
                "initial_placement_failures",
                self.initial_placement_failures,
            ),
        ] {
            if value >= COUNTER_LIMIT {
                return Err(format!(
                    "{field} {value} is not below 2^62: counting on from it would overflow"
                ));
            }
        }
        if self.type_count.is_some_and(|t| t >= u32::MAX / 2) {
            return Err("type_count is not below 2^31: counting on from it would overflow".into());
        }
        let highest = self.types.keys().next_back().copied().unwrap_or(0);
        if let Some(count) = self.type_count
            && count <= highest
        {
            return Err(format!(
                "type_count {count} is not above the highest type, {highest}: the next type would repeat an index"
            ));
        }
        for (&i, t) in &self.types {
            if let Some(parent) = t.parent
                && (parent >= i || !self.types.contains_key(&parent))
            {
                return Err(format!(
                    "types[{i}].parent: type {parent} is not an earlier type in the checkpoint (a type's parent comes before it, and is kept with it)"
                ));
            }
            let Some(body) = &t.description else {
                // An extinct ancestor lets its body go; a founder or a living type may not.
                if t.parent.is_none() || t.alive > 0 {
                    return Err(format!("types[{i}].description is missing"));
                }
                continue;
            };
            if shared_organs {
                body.validate_allowing_mouth_on_heart()
            } else {
                body.validate()
            }
            .map_err(|m| format!("types[{i}].description: {m}"))?;
            crate::io::scenario::check_fits(body, &self.scenario.world)
                .map_err(|m| format!("types[{i}].description: {m}"))?;
        }
        let torus = &s.world;
        let mut size = crate::io::scenario::WorldSize::default();
        let mut ids = std::collections::HashMap::with_capacity(self.creatures.len());
        for (i, c) in self.creatures.iter().enumerate() {
            let at = |field: &str| format!("creatures[{i}].{field}");
            if let Some(j) = ids.insert(c.id, i) {
                return Err(format!(
                    "{}: id {} is also the id of creatures[{j}]: ids are unique",
                    at("id"),
                    c.id
                ));
            }
            if let Some(e) = c.energy
                && !e.is_finite()
            {
                return Err(format!(
                    "{} is {e}: it must be a finite number",
                    at("energy")
                ));
            }
            if c.id >= self.next_id {
                return Err(format!(
                    "next_id {} is not above {} = {}: the next creature born would repeat an id",
                    self.next_id,
                    at("id"),
                    c.id
                ));
            }
            if !self.types.contains_key(&c.species) {
                return Err(format!(
                    "{}: type {} is not among the checkpoint's {} types",
                    at("species"),
                    c.species,
                    self.types.len()
                ));
            }
            size.add_parts(1, c.points.len() as u64, c.segments.len() as u64)
                .map_err(|m| format!("creatures: {m}"))?;
            let n = c.points.len();
            if n == 0 {
                return Err(format!(
                    "{} is empty: a creature has at least one point (its heart)",
                    at("points")
                ));
            }
            if n > crate::body::creature::MAX_POINTS {
                return Err(format!(
                    "{}: {n} points is too many: at most {}",
                    at("points"),
                    crate::body::creature::MAX_POINTS
                ));
            }
            finite(
                &at("travel.displacement"),
                &[c.travel.displacement.x, c.travel.displacement.y],
            )?;
            let (mut heart, mut mouth) = (None, None);
            for (j, p) in c.points.iter().enumerate() {
                let at = |field: &str| format!("creatures[{i}].points[{j}].{field}");
                let m = &p.point;
                if m.index as usize != j {
                    return Err(format!(
                        "{}: {} where {j} belongs (points are saved in index order)",
                        at("point.index"),
                        m.index
                    ));
                }
                for (field, v) in [("position", m.position), ("previous", m.previous)] {
                    finite(&at(&format!("point.{field}")), &[v.x, v.y])?;
                    if !((0.0..torus.width).contains(&v.x) && (0.0..torus.height).contains(&v.y)) {
                        return Err(format!(
                            "{}: ({}, {}) is outside the world (0 to {} by 0 to {})",
                            at(&format!("point.{field}")),
                            short(v.x),
                            short(v.y),
                            short(torus.width),
                            short(torus.height)
                        ));
                    }
                }
                finite(&at("point.velocity"), &[m.velocity.x, m.velocity.y])?;
                positive(&at("point.mass"), m.mass)?;
                finite(&at("point.friction"), &[m.friction])?;
                for (part, flagged, slot) in [
                    ("heart", p.heart, &mut heart),
                    ("mouth", p.mouth, &mut mouth),
                ] {
                    if flagged {
                        if let Some(first) = *slot {
                            return Err(format!(
                                "{}: points {first} and {j} are both the {part}: a creature has one",
                                at(part)
                            ));
                        }
                        *slot = Some(j);
                    }
                }
                if p.heart && p.mouth && !shared_organs {
                    return Err(format!(
                        "creatures[{i}].points[{j}] is both heart and mouth: they must be different points (unless the scenario's preset is Original)"
                    ));
                }
            }
            if heart.is_none() {
                return Err(format!(
                    "{}: no point is the heart: a creature has exactly one",
                    at("points")
                ));
            }
            for (k, seg) in c.segments.iter().enumerate() {
                let at = |field: &str| format!("creatures[{i}].segments[{k}].{field}");
                let g = &seg.segment;
                for (field, point) in [("a", g.a), ("b", g.b)] {
                    if point as usize >= n {
                        return Err(format!(
                            "{}: point {point} does not exist (the creature has {n} points)",
                            at(&format!("segment.{field}"))
                        ));
                    }
                }
                if g.a == g.b {
                    return Err(format!(
                        "{}: the segment joins point {} to itself",
                        at("segment"),
                        g.a
                    ));
                }
                for (field, v) in [
                    ("length", g.length),
                    ("amplitude", g.amplitude),
                    ("frequency", g.frequency),
                    ("friction", g.friction),
                    ("stiffness", g.stiffness),
                    ("damping", g.damping),
                ] {
                    non_negative(&at(&format!("segment.{field}")), v)?;
                }
                finite(&at("segment.phase"), &[g.phase])?;
                finite(
                    &at("drive"),
                    &[seg.drive.rest_length, seg.drive.friction_term],
                )?;
                if let Some((sensor, reading)) = &seg.sensor {
                    finite(
                        &at("sensor"),
                        &[sensor.angle_degrees, sensor.strength, reading.value],
                    )?;
                    non_negative(&at("sensor.distance"), sensor.distance)?;
                    non_negative(&at("sensor.radius"), sensor.radius)?;
                    let more: Vec<f64> =
                        sensor.also.as_slice().iter().map(|m| m.strength).collect();
                    finite(&at("sensor.also"), &more)?;
                    if let Some(t) = sensor.also.repeats(sensor.target) {
                        return Err(format!(
                            "{}: the sensor drives {t:?} twice",
                            at("sensor.also")
                        ));
                    }
                }
            }
            for (k, h) in c.hinges.iter().enumerate() {
                let at = |field: &str| format!("creatures[{i}].hinges[{k}].{field}");
                for (field, point) in [("joint", h.joint), ("a", h.a), ("b", h.b)] {
                    if point as usize >= n {
                        return Err(format!(
                            "{}: point {point} does not exist (the creature has {n} points)",
                            at(field)
                        ));
                    }
                }
                for (field, arm) in [("arm_a", h.arm_a), ("arm_b", h.arm_b)] {
                    if arm as usize >= c.segments.len() {
                        return Err(format!(
                            "{}: segment {arm} does not exist (the creature has {} segments)",
                            at(field),
                            c.segments.len()
                        ));
                    }
                }
                non_negative(&at("stiffness"), h.stiffness)?;
                non_negative(&at("damping"), h.damping)?;
                non_negative(&at("frequency"), h.frequency)?;
                finite(
                    &at("angle"),
                    &[h.angle, h.base_amplitude, h.amplitude, h.phase, h.sensed],
                )?;
                finite(&at("degrees"), &h.degrees)?;
            }
        }
        Ok(())
    }
}

/// Whether the generator's state is all zeros (from which xoshiro draws only zeros).
fn rng_is_zero(rng: &Xoshiro256PlusPlus) -> bool {
    fn zero(v: &serde_json::Value) -> bool {
        match v {
            serde_json::Value::Number(n) => n.as_u64() == Some(0),
            serde_json::Value::Array(a) => a.iter().all(zero),
            serde_json::Value::Object(o) => o.values().all(zero),
            _ => false,
        }
    }
    serde_json::to_value(rng).is_ok_and(|v| zero(&v))
}

fn finite(field: &str, values: &[f64]) -> std::result::Result<(), String> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{field}: {v} is not a finite number")),
        None => Ok(()),
    }
}

fn non_negative(field: &str, v: f64) -> std::result::Result<(), String> {
    crate::base::bounds::not_non_negative(v).map_or(Ok(()), |p| Err(format!("{field}: {p}")))
}

fn positive(field: &str, v: f64) -> std::result::Result<(), String> {
    crate::base::bounds::not_positive(v).map_or(Ok(()), |p| Err(format!("{field}: {p}")))
}

impl SavedCreature {
    /// Its body as a description: current positions (unwrapped next to point 0), segments and
    /// sensors, mouth and heart.
    pub fn describe(
        &self,
        physics: &crate::base::physics::Physics,
        torus: &crate::base::torus::Torus,
    ) -> crate::body::creature::CreatureDesc {
        use crate::body::creature::{CreatureDesc, PointDesc, SegmentDesc};
        let origin = self
            .points
            .first()
            .map_or(glam::DVec2::ZERO, |p| p.point.position);
        CreatureDesc {
            hinges: self
                .hinges
                .iter()
                .map(crate::body::hinge::HingeDesc::from_hinge)
                .collect(),
            name: String::new(),
            points: self
                .points
                .iter()
                .map(|p| {
                    let q = origin + torus.minimum_image(p.point.position - origin);
                    PointDesc {
                        mark: None,
                        x: q.x,
                        y: q.y,
                        mass: (p.point.mass != physics.mass).then_some(p.point.mass),
                    }
                })
                .collect(),
            segments: self
                .segments
                .iter()
                .map(|s| {
                    SegmentDesc::from_segment(&s.segment, s.sensor.as_ref().map(|x| &x.0), physics)
                })
                .collect(),
            heart: self.points.iter().position(|p| p.heart).unwrap_or(0) as u16,
            mouth: self.points.iter().position(|p| p.mouth).map(|i| i as u16),
        }
    }
}
