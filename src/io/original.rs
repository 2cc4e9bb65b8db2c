//! The original program's creature files (`creatures_NNNNNNN.txt`), read and written.
//!
//! The format (`reference/turk-original.md` §9) is one keyword and its fields per line: a header
//! (`counter`, `world_width`, `num_groups`, `birth_count`, `species_count`, `num_creatures`,
//! `world_seed`, `clear_creatures`), then per creature `creature_start pnum snum`, `color`,
//! `phase`, `ids species group individual` (old files: `id`, `creature_id`), the fork's
//! `carnivore`, `pnum` `point` lines and per segment a `segment`, a `sensor` (5 or 6 fields) and
//! three `controller` lines, then `creature_end`.
//!
//! How a creature becomes a [`CreatureDesc`]:
//! - numbers are read as the binary32 values the original wrote, except the file's time, read
//!   as the decimal it is written (into f64): the original's browser version, which the parity
//!   figures were measured with, keeps its clock in doubles, and feet switch on the sign of
//!   cos θ, so a clock rounded by 10⁻³ moves some bodies' speeds by up to a few per cent;
//! - the creature phase P is added to every segment's phase (in binary32, wrapped into [0, 1));
//! - the file's `time` is kept: the original resumes its clock there, so a world built from the
//!   file moves each segment's phase on by f·time ([`OriginalCreature::body_at_time`]);
//! - a creature must have exactly one point flagged as its heart and at most one as its mouth;
//!   a mouth on the heart, which the original allows, is read as it is under `preset: Original`
//!   ([`MouthOnHeart::Keep`], what `import` does), refused otherwise (the paper: a different
//!   point), or dropped ([`MouthOnHeart::Drop`], `--drop-mouth-on-heart`);
//! - counts and identities (`counter`, `birth_count`, `species_count`, `num_creatures`, the
//!   species and individual of `ids`) are whole numbers ≥ 0, the time step is > 0, and `ids`
//!   has all three fields;
//! - a sensor keeps its geometry (`angle_degrees` = atan2(sin, cos)); its targets and strengths
//!   come from the segment's SENSOR controllers of non-zero weight, in slot order (the first is
//!   `target`, the others `also`): AMP → `Amplitude` w, FOOT_AMP → `FrictionMagnitude` w,
//!   FOOT_SHIFT → `FrictionTerm` −w (the original subtracts it from the first point, the paper
//!   adds f_k to it); no SENSOR controller → strength 0. Sensor type 0 is `Heart`, 1 `Mouth`,
//!   and the fork's 2 `Plant`;
//! - what this project cannot represent is refused with its line: a CONSTANT controller of
//!   non-zero weight, a controller reading another segment's sensor;
//! - colours, groups and the fork's `carnivore` flag are not kept.
//!
//! Writing uses binary32 values in their shortest form, as the original does, so that
//! reading a written file gives back exactly what was written: import → export → import is
//! lossless for everything the format holds.

use std::fmt::Write as _;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::body::creature::{CreatureDesc, PointDesc, SegmentDesc, SensorDesc};
use crate::body::{Modulation, MoreTargets, SensedPart, SensorTarget};

/// Controller types of the original.
const CONSTANT: i64 = 1;
const SENSOR: i64 = 2;

/// How a creature whose mouth sits on its heart (which the original allows) is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MouthOnHeart {
    /// Refused, with its line (the paper: a different point).
    Refuse,
    /// Read without a mouth ([`OriginalCreature::dropped_mouth`]).
    Drop,
    /// Read as it is, as the original does (`preset: Original`).
    Keep,
}

/// A whole creature file.
#[derive(Debug, Clone, PartialEq)]
pub struct OriginalFile {
    pub counter: u64,
    pub time: f64,
    pub dt: f64,
    pub world_width: f64,
    pub birth_count: u64,
    pub species_count: u64,
    pub world_seed: i64,
    pub creatures: Vec<OriginalCreature>,
}

/// One creature of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct OriginalCreature {
    /// Line of its `creature_start`.
    pub line: usize,
    pub species: i64,
    pub individual: i64,
    pub body: CreatureDesc,
    /// Its mouth sat on its heart and was left out.
    pub dropped_mouth: bool,
}

impl OriginalCreature {
    /// The body with its phases moved to this project's clock, which starts at step 0: the
    /// original resumes a file at the time it records, so each segment is `f·time` further into
    /// its cycle than its phase says. Placing this body at step 0 continues the creature exactly
    /// where the file left it.
    pub fn body_at_time(&self, time: f64) -> CreatureDesc {
        let mut body = self.body.clone();
        for s in &mut body.segments {
            let q = (s.phase + s.frequency * time / std::f64::consts::TAU).rem_euclid(1.0);
            s.phase = if q >= 1.0 { 0.0 } else { q };
        }
        body
    }
}

impl OriginalFile {
    /// Every creature's body on this project's clock (see [`OriginalCreature::body_at_time`]).
    pub fn bodies(&self) -> impl Iterator<Item = (&OriginalCreature, CreatureDesc)> {
        self.creatures
            .iter()
            .map(|c| (c, c.body_at_time(self.time)))
    }

    /// The world height the original gives a world of this width (its window is 1280 × 960).
    pub fn world_height(&self) -> f64 {
        self.world_width * 960.0 / 1280.0
    }

    /// Whether `text` looks like an original creature file (its first keyword is one of the
    /// format's).
    pub fn recognise(text: &str) -> bool {
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .and_then(|l| l.split_whitespace().next());
        matches!(first, Some("counter" | "creature_start" | "world_width"))
    }

    /// Reads a file; every problem is an error naming its line.
    pub fn load(path: &Path) -> Result<OriginalFile> {
        let text = crate::base::input::read_text(path, "read the creature file")?;
        OriginalFile::parse(&text, path)
    }

    /// Parses the text of a file; `path` names it in errors. A mouth on the heart is refused.
    pub fn parse(text: &str, path: &Path) -> Result<OriginalFile> {
        OriginalFile::parse_with(text, path, false)
    }

    /// As [`OriginalFile::parse`]; with `drop_mouth_on_heart`, a creature whose mouth sits on its
    /// heart (which the original allows) is read without a mouth instead (its
    /// [`OriginalCreature::dropped_mouth`] says so).
    pub fn parse_with(text: &str, path: &Path, drop_mouth_on_heart: bool) -> Result<OriginalFile> {
        let rule = if drop_mouth_on_heart {
            MouthOnHeart::Drop
        } else {
            MouthOnHeart::Refuse
        };
        OriginalFile::parse_as(text, path, rule)
    }

    /// As [`OriginalFile::parse`], a mouth on the heart read by `rule`.
    pub fn parse_as(text: &str, path: &Path, rule: MouthOnHeart) -> Result<OriginalFile> {
        let mut file = OriginalFile {
            counter: 0,
            time: 0.0,
            dt: 0.1,
            world_width: 70.0,
            birth_count: 0,
            species_count: 0,
            world_seed: 0,
            creatures: Vec::new(),
        };
        let mut current: Option<Building> = None;
        let mut declared: Option<(usize, u64)> = None;
        let mut last_line = 0;
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            last_line = n;
            let line = Line::new(raw, n, path);
            let Some(keyword) = line.keyword() else {
                continue;
            };
            match (keyword, current.as_mut()) {
                ("counter", None) => {
                    line.fields(3)?;
                    file.counter = line.whole(1, "the step counter")?;
                    file.time = line.decimal(2)?;
                    file.dt = line.num(3)?;
                    if file.dt <= 0.0 {
                        return Err(line.error(&format!(
                            "the time step (field 3) is {}: it must be > 0",
                            crate::base::text::short(file.dt)
                        )));
                    }
                }
                ("world_width", None) => {
                    line.fields(1)?;
                    file.world_width = line.num(1)?;
                    if file.world_width <= 0.0 {
                        return Err(line.error("world_width must be > 0"));
                    }
                }
                ("num_groups", None) => line.fields(1).and(line.int(1)).map(drop)?,
                ("birth_count", None) => {
                    line.fields(1)?;
                    file.birth_count = line.whole(1, "birth_count")?;
                }
                ("species_count", None) => {
                    line.fields(1)?;
                    file.species_count = line.whole(1, "species_count")?;
                }
                ("num_creatures", None) => {
                    line.fields(1)?;
                    declared = Some((n, line.whole(1, "num_creatures")?));
                }
                ("world_seed", None) => {
                    line.fields(1)?;
                    file.world_seed = line.int(1)?;
                }
                ("clear_creatures", None) => line.fields(0)?,
                ("creature_start", None) => {
                    line.fields(2)?;
                    let (pnum, snum) = (line.int(1)?, line.int(2)?);
                    if !(1..=4096).contains(&pnum) || !(0..=4096).contains(&snum) {
                        return Err(line.error(
                            "creature_start needs 1 to 4096 points and 0 to 4096 segments",
                        ));
                    }
                    current = Some(Building::new(n, pnum as usize, snum as usize));
                }
                ("creature_start", Some(b)) => {
                    return Err(line.error(&format!(
                        "creature_start inside the creature that starts at line {}: its creature_end is missing",
                        b.line
                    )));
                }
                ("color", Some(_)) => line.fields(3).and(line.num(3)).map(drop)?,
                ("carnivore", Some(_)) => {
                    line.fields(1)?;
                    line.boolean(1)?;
                }
                ("phase", Some(b)) => {
                    line.fields(1)?;
                    b.phase = line.num(1)?;
                }
                ("ids" | "id" | "creature_id", Some(b)) => {
                    // The old keywords may give the species alone.
                    let count = line.count();
                    if count != 3 && (keyword == "ids" || count != 1) {
                        return Err(line.error(&format!(
                            "`{keyword}` needs species, group and individual, this line has {count} fields"
                        )));
                    }
                    b.species = line.whole(1, "the species")? as i64;
                    if count == 3 {
                        line.int(2)?;
                        b.individual = line.whole(3, "the individual")? as i64;
                    }
                }
                ("point", Some(b)) => {
                    line.fields(6)?;
                    if b.points.len() == b.pnum {
                        return Err(line.error(&format!(
                            "more point lines than the {} that creature_start declares",
                            b.pnum
                        )));
                    }
                    let (x, y, mass) = (line.num(1)?, line.num(2)?, line.num(3)?);
                    line.boolean(4)?;
                    if mass <= 0.0 {
                        return Err(line.error("a point's mass must be > 0"));
                    }
                    let index = b.points.len() as u16;
                    for (field, part, slot) in
                        [(5, "mouth", &mut b.mouth), (6, "heart", &mut b.heart)]
                    {
                        if line.boolean(field)? {
                            if let Some(first) = *slot {
                                return Err(line.error(&format!(
                                    "point {index} is flagged as the {part}, but point {first} already is: a creature has one {part}"
                                )));
                            }
                            *slot = Some(index);
                        }
                    }
                    b.points.push(PointDesc {
                        mark: None,
                        x,
                        y,
                        mass: (mass != 1.0).then_some(mass),
                    });
                }
                ("segment", Some(b)) => {
                    line.fields(9)?;
                    if b.points.len() != b.pnum {
                        return Err(line.error(&format!(
                            "segment before all {} points of the creature",
                            b.pnum
                        )));
                    }
                    if b.segments.len() == b.snum {
                        return Err(line.error(&format!(
                            "more segments than the {} that creature_start declares",
                            b.snum
                        )));
                    }
                    b.finish_segment(&line)?;
                    let (i1, i2) = (line.int(1)?, line.int(2)?);
                    for (field, index) in [("first", i1), ("second", i2)] {
                        if index < 0 || index as usize >= b.pnum {
                            return Err(line.error(&format!(
                                "the {field} point {index} is out of range: the creature has {} points",
                                b.pnum
                            )));
                        }
                    }
                    if i1 == i2 {
                        return Err(line.error("a segment joins a point to itself"));
                    }
                    let v: Vec<f64> = (3..=9).map(|k| line.num(k)).collect::<Result<_>>()?;
                    let [length, k, kd, amp, freq, phase, foot] =
                        [v[0], v[1], v[2], v[3], v[4], v[5], v[6]];
                    for (name, value) in [
                        ("length", length),
                        ("amplitude", amp),
                        ("frequency", freq),
                        ("foot amplitude", foot),
                        ("spring constant", k),
                        ("spring damping", kd),
                    ] {
                        if value < 0.0 {
                            return Err(line.error(&format!(
                                "{name} {} is negative",
                                crate::base::text::short(value)
                            )));
                        }
                    }
                    b.segments.push(SegmentDesc {
                        mark: None,
                        a: i1 as u16,
                        b: i2 as u16,
                        length,
                        amplitude: amp,
                        frequency: freq,
                        phase,
                        friction: foot,
                        stiffness: (k != 5.0).then_some(k),
                        damping: (kd != 0.5).then_some(kd),
                        sensor: None,
                    });
                    b.open = Some(OpenSegment::default());
                }
                ("sensor", Some(b)) => {
                    let count = line.count();
                    if count != 4 && count != 5 {
                        return Err(line.error(
                            "sensor needs cos, sin, distance, radius and (optionally) a type",
                        ));
                    }
                    let open = b.open_segment(&line)?;
                    if open.sensor.is_some() {
                        return Err(line.error("a second sensor line for one segment"));
                    }
                    let (cos, sin, distance, radius) =
                        (line.num(1)?, line.num(2)?, line.num(3)?, line.num(4)?);
                    let senses = if count == 5 {
                        match line.int(5)? {
                            0 => SensedPart::Heart,
                            1 => SensedPart::Mouth,
                            2 => SensedPart::Plant,
                            t => {
                                return Err(line.error(&format!(
                                    "sensor type {t}: 0 (heart), 1 (mouth) or 2 (plant)"
                                )));
                            }
                        }
                    } else {
                        SensedPart::Heart
                    };
                    if distance < 0.0 || radius < 0.0 {
                        return Err(line.error("sensor distance and radius must be ≥ 0"));
                    }
                    let angle = sin.atan2(cos).to_degrees().rem_euclid(360.0);
                    open.sensor = Some((
                        n,
                        SensorDesc {
                            mark: None,
                            angle_degrees: if angle >= 360.0 { 0.0 } else { angle },
                            distance,
                            radius,
                            senses,
                            strength: 0.0,
                            target: SensorTarget::Amplitude,
                            also: MoreTargets::NONE,
                        },
                    ));
                }
                ("controller", Some(b)) => {
                    line.fields(4)?;
                    let open = b.open_segment(&line)?;
                    let (slot, kind, weight, source) =
                        (line.int(1)?, line.int(2)?, line.num(3)?, line.int(4)?);
                    if !(0..=2).contains(&slot) {
                        return Err(line.error(&format!(
                            "controller {slot}: 0 (amplitude), 1 (foot amplitude) or 2 (foot shift)"
                        )));
                    }
                    if open.controllers[slot as usize] {
                        return Err(
                            line.error(&format!("a second controller {slot} for one segment"))
                        );
                    }
                    open.controllers[slot as usize] = true;
                    match kind {
                        CONSTANT if weight == 0.0 => {}
                        CONSTANT => return Err(line.error(&format!(
                            "a CONSTANT controller of weight {}: this project's segments have no constant modulation",
                            crate::base::text::short(weight)
                        ))),
                        SENSOR if weight == 0.0 => {}
                        SENSOR => {
                            if source != -1 {
                                return Err(line.error(&format!(
                                    "the controller reads the sensor of segment {source}: this project's sensors act on their own segment only"
                                )));
                            }
                            // FOOT_SHIFT is subtracted from the first point: f_k −w.
                            open.live[slot as usize] =
                                Some(if slot == 2 { -weight } else { weight });
                        }
                        k => return Err(line.error(&format!("controller type {k}: 1 (constant) or 2 (sensor)"))),
                    }
                }
                ("creature_end", Some(b)) => {
                    line.fields(0)?;
                    b.finish_segment(&line)?;
                    if b.points.len() != b.pnum || b.segments.len() != b.snum {
                        return Err(line.error(&format!(
                            "the creature that starts at line {} declares {} points and {} segments but has {} and {}",
                            b.line, b.pnum, b.snum, b.points.len(), b.segments.len()
                        )));
                    }
                    let built = current.take().map(|b| b.build(&line, rule)).transpose()?;
                    file.creatures.extend(built);
                }
                (k, None) if CREATURE_KEYWORDS.contains(&k) => {
                    return Err(line.error(&format!(
                        "`{k}` outside a creature (no creature_start before it)"
                    )));
                }
                (k, Some(_)) if HEADER_KEYWORDS.contains(&k) => {
                    return Err(line.error(&format!(
                        "`{k}` inside a creature: the creature_end before it is missing"
                    )));
                }
                (k, _) => {
                    return Err(line.error(&format!("unknown keyword `{k}`")));
                }
            }
        }
        if let Some(b) = current {
            return Err(Error::input(
                path,
                Some((last_line, 1)),
                format!(
                    "the file ends inside the creature that starts at line {}: truncated",
                    b.line
                ),
            ));
        }
        if let Some((n, count)) = declared
            && count != file.creatures.len() as u64
        {
            return Err(Error::input(
                path,
                Some((n, 1)),
                format!(
                    "num_creatures says {count} but the file holds {}",
                    file.creatures.len()
                ),
            ));
        }
        Ok(file)
    }

    /// The file's text, as the original writes it.
    pub fn write(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "counter {} {} {}",
            self.counter,
            f(self.time),
            f(self.dt)
        );
        let _ = writeln!(out, "world_width {}", f(self.world_width));
        let _ = writeln!(out, "num_groups 1");
        let _ = writeln!(out, "birth_count {}", self.birth_count);
        let _ = writeln!(out, "species_count {}", self.species_count);
        let _ = writeln!(out, "num_creatures {}", self.creatures.len());
        let _ = writeln!(out, "world_seed {}", self.world_seed);
        let _ = writeln!(out, "clear_creatures");
        for c in &self.creatures {
            write_creature(&mut out, c);
        }
        out
    }
}

const HEADER_KEYWORDS: [&str; 8] = [
    "counter",
    "world_width",
    "num_groups",
    "birth_count",
    "species_count",
    "num_creatures",
    "world_seed",
    "clear_creatures",
];
const CREATURE_KEYWORDS: [&str; 10] = [
    "color",
    "carnivore",
    "phase",
    "ids",
    "id",
    "creature_id",
    "point",
    "segment",
    "sensor",
    "controller",
];

/// A binary32 value in its shortest form (`1.0`, `0.97703457`, `7.586479e-4`).
fn f(x: f64) -> String {
    format!("{:?}", x as f32)
}

fn write_creature(out: &mut String, c: &OriginalCreature) {
    let d = &c.body;
    let _ = writeln!(
        out,
        "creature_start {} {}",
        d.points.len(),
        d.segments.len()
    );
    let _ = writeln!(out, "color 128.0 128.0 128.0");
    let _ = writeln!(out, "phase 0.0");
    let _ = writeln!(out, "ids {} 0 {}", c.species, c.individual);
    for (i, p) in d.points.iter().enumerate() {
        let i = i as u16;
        let _ = writeln!(
            out,
            "point {} {} {} false {} {}",
            f(p.x),
            f(p.y),
            f(p.mass.unwrap_or(1.0)),
            d.mouth == Some(i),
            d.heart == i
        );
    }
    for s in &d.segments {
        let _ = writeln!(
            out,
            "segment {} {} {} {} {} {} {} {} {}",
            s.a,
            s.b,
            f(s.length),
            f(s.stiffness.unwrap_or(5.0)),
            f(s.damping.unwrap_or(0.5)),
            f(s.amplitude),
            f(s.frequency),
            f(s.phase),
            f(s.friction)
        );
        let sensor = s.sensor.clone().unwrap_or(SensorDesc {
            mark: None,
            angle_degrees: 0.0,
            distance: 0.0,
            radius: 0.0,
            senses: SensedPart::Heart,
            strength: 0.0,
            target: SensorTarget::Amplitude,
            also: MoreTargets::NONE,
        });
        let (sin, cos) = libm::sincos(sensor.angle_degrees.to_radians());
        let kind = match sensor.senses {
            SensedPart::Heart => 0,
            SensedPart::Mouth => 1,
            SensedPart::Plant => 2,
        };
        let _ = writeln!(
            out,
            "sensor {} {} {} {} {kind}",
            f(cos),
            f(sin),
            f(sensor.distance),
            f(sensor.radius)
        );
        // One controller per target, in slot order: SENSOR with the target's weight (FOOT_SHIFT
        // negated back) where the sensor drives it, CONSTANT 0 elsewhere.
        let mut weights = [0.0; 3];
        for m in sensor.drives() {
            weights[m.target.slot()] = match m.target {
                SensorTarget::FrictionTerm => -m.strength,
                _ => m.strength,
            };
        }
        for (slot, w) in weights.into_iter().enumerate() {
            if w != 0.0 {
                let _ = writeln!(out, "controller {slot} {SENSOR} {} -1", f(w));
            } else {
                let _ = writeln!(out, "controller {slot} {CONSTANT} 0.0 -1");
            }
        }
    }
    let _ = writeln!(out, "creature_end");
}

/// One line and where it is, for parsing and errors.
struct Line<'a> {
    fields: Vec<&'a str>,
    number: usize,
    path: &'a Path,
}

impl<'a> Line<'a> {
    fn new(raw: &'a str, number: usize, path: &'a Path) -> Self {
        Line {
            fields: raw.split_whitespace().collect(),
            number,
            path,
        }
    }

    fn keyword(&self) -> Option<&'a str> {
        self.fields.first().copied()
    }

    /// Fields after the keyword.
    fn count(&self) -> usize {
        self.fields.len().saturating_sub(1)
    }

    fn error(&self, message: &str) -> Error {
        Error::input(self.path, Some((self.number, 1)), message)
    }

    fn fields(&self, n: usize) -> Result<()> {
        if self.count() == n {
            Ok(())
        } else {
            Err(self.error(&format!(
                "`{}` takes {n} fields, this line has {}",
                self.keyword().unwrap_or(""),
                self.count()
            )))
        }
    }

    fn raw(&self, k: usize) -> Result<&'a str> {
        self.fields
            .get(k)
            .copied()
            .ok_or_else(|| self.error(&format!("field {k} is missing")))
    }

    /// A number, read as the binary32 value the original wrote (then widened).
    fn num(&self, k: usize) -> Result<f64> {
        let s = self.raw(k)?;
        match s.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v as f64),
            _ => Err(self.error(&format!("field {k} `{s}` is not a finite number"))),
        }
    }

    /// A finite number read as the decimal it is written, into f64 (not rounded to binary32).
    fn decimal(&self, k: usize) -> Result<f64> {
        let s = self.raw(k)?;
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(&format!("field {k} `{s}` is not a finite number"))),
        }
    }

    fn int(&self, k: usize) -> Result<i64> {
        let s = self.raw(k)?;
        s.parse::<i64>()
            .map_err(|_| self.error(&format!("field {k} `{s}` is not a whole number")))
    }

    /// A whole number ≥ 0; `what` names it in the error.
    fn whole(&self, k: usize, what: &str) -> Result<u64> {
        let v = self.int(k)?;
        u64::try_from(v)
            .map_err(|_| self.error(&format!("field {k} is {v}: {what} is a whole number ≥ 0")))
    }

    fn boolean(&self, k: usize) -> Result<bool> {
        match self.raw(k)? {
            "true" => Ok(true),
            "false" => Ok(false),
            s => Err(self.error(&format!("field {k} `{s}` is not true or false"))),
        }
    }
}

#[derive(Default)]
struct OpenSegment {
    sensor: Option<(usize, SensorDesc)>,
    controllers: [bool; 3],
    /// The strength of each live SENSOR controller, by slot (its target's
    /// [`SensorTarget::slot`]).
    live: [Option<f64>; 3],
}

/// A creature being read.
struct Building {
    line: usize,
    pnum: usize,
    snum: usize,
    phase: f64,
    species: i64,
    individual: i64,
    points: Vec<PointDesc>,
    segments: Vec<SegmentDesc>,
    mouth: Option<u16>,
    heart: Option<u16>,
    open: Option<OpenSegment>,
}

impl Building {
    fn new(line: usize, pnum: usize, snum: usize) -> Self {
        Building {
            line,
            pnum,
            snum,
            phase: 0.0,
            species: 0,
            individual: 0,
            points: Vec::with_capacity(pnum),
            segments: Vec::with_capacity(snum),
            mouth: None,
            heart: None,
            open: None,
        }
    }

    fn open_segment(&mut self, line: &Line) -> Result<&mut OpenSegment> {
        self.open
            .as_mut()
            .ok_or_else(|| line.error("a sensor or controller line before any segment line"))
    }

    /// Closes the open segment: a sensor line and three controllers are required.
    fn finish_segment(&mut self, line: &Line) -> Result<()> {
        let Some(open) = self.open.take() else {
            return Ok(());
        };
        let Some((_, mut sensor)) = open.sensor else {
            return Err(line.error("the segment before this line has no sensor line"));
        };
        if open.controllers != [true; 3] {
            return Err(
                line.error("the segment before this line lacks one of its three controller lines")
            );
        }
        // The live controllers in slot order: the first is the sensor's target, the others
        // its further targets (the original's sensors can drive all three).
        let mut live = SensorTarget::ALL
            .into_iter()
            .zip(open.live)
            .filter_map(|(target, w)| w.map(|strength| Modulation { target, strength }));
        if let Some(first) = live.next() {
            sensor.target = first.target;
            sensor.strength = first.strength;
            for m in live {
                // Three slots: at most two after the first.
                sensor.also.push(m);
            }
        }
        if let Some(s) = self.segments.last_mut() {
            s.sensor = Some(sensor);
        }
        Ok(())
    }

    fn build(mut self, end: &Line, rule: MouthOnHeart) -> Result<OriginalCreature> {
        let Some(heart) = self.heart else {
            return Err(Error::input(
                end.path,
                Some((self.line, 1)),
                "the creature has no heart point",
            ));
        };
        let dropped_mouth = self.mouth == Some(heart) && rule == MouthOnHeart::Drop;
        if dropped_mouth {
            self.mouth = None;
        }
        if self.mouth == Some(heart) && rule == MouthOnHeart::Refuse {
            return Err(Error::input(
                end.path,
                Some((self.line, 1)),
                format!(
                    "the creature's mouth and heart are both point {heart}: the paper keeps them on different points (a scenario with `preset: Original` reads it as the original does; import with --drop-mouth-on-heart to read it without a mouth)"
                ),
            ));
        }
        // p + P in binary32, as the original adds them, wrapped into [0, 1).
        let fold = |p: f64| {
            let q = (p as f32 + self.phase as f32).rem_euclid(1.0);
            if q >= 1.0 { 0.0 } else { q as f64 }
        };
        let segments = self
            .segments
            .into_iter()
            .map(|mut s| {
                s.phase = fold(s.phase);
                s
            })
            .collect();
        let body = CreatureDesc {
            name: format!("s{}-i{}", self.species, self.individual),
            points: self.points,
            segments,
            heart,
            mouth: self.mouth,
            hinges: Vec::new(),
        };
        (if rule == MouthOnHeart::Keep {
            body.validate_allowing_mouth_on_heart()
        } else {
            body.validate()
        })
        .map_err(|m| Error::input(end.path, Some((self.line, 1)), m))?;
        Ok(OriginalCreature {
            line: self.line,
            species: self.species,
            individual: self.individual,
            body,
            dropped_mouth,
        })
    }
}
