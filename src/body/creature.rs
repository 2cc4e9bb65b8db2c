//! Creature files: the serde description of one body (points, segments with their parameters and
//! sensors, mouth, heart), stored as RON under `assets/creatures/`.
//!
//! ```ron
//! (
//!     name: "ancestor",
//!     points: [(x: 7.0, y: 5.5), (x: 6.0, y: 5.5)],
//!     segments: [(a: 0, b: 1, length: 1.0, amplitude: 0.2, frequency: 1.0, friction: 1.0)],
//!     heart: 0,
//!     mouth: 1,
//! )
//! ```
//!
//! Out-of-range numbers are caught while parsing, so their error names the line and column;
//! cross-references (a segment naming a missing point, a disconnected body, mouth on the heart)
//! are caught by [`CreatureDesc::validate`] and name the field.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::bounds::{finite, non_negative, non_negative_opt, positive_opt, unit_interval};
use crate::base::error::{Error, Result};
pub use crate::body::hinge::HingeDesc;
use crate::body::{Modulation, MoreTargets, SensedPart, SensorTarget};

/// Most points a body may have (local indices are `u16`).
pub const MAX_POINTS: usize = 4096;

/// A creature body as written in a creature file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreatureDesc {
    /// A name for people; the file stem if empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    pub points: Vec<PointDesc>,
    #[serde(default)]
    pub segments: Vec<SegmentDesc>,
    /// Index of the heart point.
    pub heart: u16,
    /// Index of the mouth point; food creatures have none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mouth: Option<u16>,
    /// Torsional springs at joints of two segments ([`crate::body::hinge`]); none in the
    /// paper's world.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hinges: Vec<HingeDesc>,
}

/// One point mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDesc {
    #[serde(deserialize_with = "finite")]
    pub x: f64,
    #[serde(deserialize_with = "finite")]
    pub y: f64,
    /// The point's mass; the scenario's `physics.mass` if absent.
    #[serde(
        default,
        deserialize_with = "positive_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub mass: Option<f64>,
    /// Historical marking: which gene this is, kept through mutations and crossovers (sexual
    /// reproduction, [`crate::evolution::crossover`]); absent in the paper's world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mark: Option<u64>,
}

/// One segment (an oscillating damped spring from point `a` to point `b`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentDesc {
    pub a: u16,
    pub b: u16,
    /// Base rest length L_seg, ≥ 0.
    #[serde(deserialize_with = "non_negative")]
    pub length: f64,
    /// Amplitude a ≥ 0: rest length L_seg (1 + a sin θ).
    #[serde(default, deserialize_with = "non_negative")]
    pub amplitude: f64,
    /// Angular frequency f ≥ 0 (radians per unit time).
    #[serde(default, deserialize_with = "non_negative")]
    pub frequency: f64,
    /// Phase p in cycles, in [0, 1].
    #[serde(default, deserialize_with = "unit_interval")]
    pub phase: f64,
    /// Friction magnitude m_k ≥ 0.
    #[serde(default, deserialize_with = "non_negative")]
    pub friction: f64,
    /// Stiffness k_s; the scenario's `physics.stiffness` if absent.
    #[serde(
        default,
        deserialize_with = "non_negative_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub stiffness: Option<f64>,
    /// Damping k_d; the scenario's `physics.damping` if absent.
    #[serde(
        default,
        deserialize_with = "non_negative_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub damping: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<SensorDesc>,
    /// Historical marking: which gene this is, kept through mutations and crossovers (sexual
    /// reproduction, [`crate::evolution::crossover`]); absent in the paper's world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mark: Option<u64>,
}

/// A sensor on a segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorDesc {
    /// Angle from the segment's direction (from `b` to `a`), degrees, anticlockwise.
    #[serde(deserialize_with = "finite")]
    pub angle_degrees: f64,
    /// Distance of the sensor centre from the segment's midpoint, ≥ 0.
    #[serde(deserialize_with = "non_negative")]
    pub distance: f64,
    /// Sensing radius, ≥ 0.
    #[serde(deserialize_with = "non_negative")]
    pub radius: f64,
    #[serde(default)]
    pub senses: SensedPart,
    /// Modulation strength m, added to the target while the sensor fires.
    #[serde(default, deserialize_with = "finite")]
    pub strength: f64,
    #[serde(default)]
    pub target: SensorTarget,
    /// Further targets, each with its strength: `also: [(target: FrictionTerm, strength:
    /// -0.5)]`. The original program's sensors can drive all three; the paper's drive one.
    #[serde(default, skip_serializing_if = "MoreTargets::is_empty")]
    pub also: MoreTargets,
    /// Historical marking: which gene this is, kept through mutations and crossovers (sexual
    /// reproduction, [`crate::evolution::crossover`]); absent in the paper's world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mark: Option<u64>,
}

impl SensorDesc {
    /// Whether two sensors are the same but for their historical marks.
    pub fn same_as(&self, other: &SensorDesc) -> bool {
        SensorDesc {
            mark: other.mark,
            ..self.clone()
        } == *other
    }

    /// Whether a reading changes anything: some target's strength is not 0.
    pub fn acts(&self) -> bool {
        self.drives().any(|m| m.strength != 0.0)
    }

    /// Whether it can ever fire: a radius above 0 and a strength that is not 0.
    pub fn can_fire(&self) -> bool {
        self.radius > 0.0 && self.acts()
    }

    /// Every target it drives with its strength, the first first.
    pub fn drives(&self) -> impl Iterator<Item = Modulation> + '_ {
        crate::body::drives(self.target, self.strength, &self.also)
    }
}

/// The RON options of every file this crate reads and writes (`Some(..)` may be left out).
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

impl CreatureDesc {
    /// Parses and validates a creature file's text. `file` names it in errors.
    pub fn from_ron(text: &str, file: &Path) -> Result<Self> {
        Self::from_ron_with(text, file, false)
    }

    /// As [`CreatureDesc::from_ron`]; with `mouth_on_heart`, a mouth on the heart is let be (as
    /// the original program lets it: `preset: Original`).
    pub fn from_ron_with(text: &str, file: &Path, mouth_on_heart: bool) -> Result<Self> {
        let mut desc: CreatureDesc = ron_options()
            .from_str(text)
            .map_err(|e| Error::ron(file, &e))?;
        desc.check(mouth_on_heart)
            .map_err(|message| Error::input(file, None, message))?;
        if desc.name.is_empty() {
            desc.name = file
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        }
        Ok(desc)
    }

    /// Reads and validates a creature file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::base::input::read_text(path, "read the creature file")?;
        Self::from_ron(&text, path)
    }

    /// The description as RON text, as the creature files are written.
    pub fn to_ron(&self) -> String {
        let pretty = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .compact_structs(true)
            .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
        // Serialising plain data to a string cannot fail.
        ron::Options::default()
            .to_string_pretty(self, pretty)
            .unwrap_or_else(|e| format!("// cannot serialise: {e}"))
    }

    /// Checks what parsing cannot: indices in range, mouth and heart on different points, one
    /// connected body. Returns the problem in one line, naming the field.
    pub fn validate(&self) -> std::result::Result<(), String> {
        self.check(false)
    }

    /// As [`CreatureDesc::validate`], but a mouth may sit on the heart, as the original program
    /// lets it (`preset: Original`).
    pub fn validate_allowing_mouth_on_heart(&self) -> std::result::Result<(), String> {
        self.check(true)
    }

    /// Whether two bodies are the same but for their genes' historical marks (which only the
    /// mating rule gives: [`crate::evolution::crossover`]).
    pub fn same_body(&self, other: &CreatureDesc) -> bool {
        if !self.has_marks() && !other.has_marks() {
            return self == other;
        }
        self.unmarked() == other.unmarked()
    }

    /// Whether any gene carries a historical mark.
    pub fn has_marks(&self) -> bool {
        self.points.iter().any(|p| p.mark.is_some())
            || self
                .segments
                .iter()
                .any(|s| s.mark.is_some() || s.sensor.as_ref().is_some_and(|x| x.mark.is_some()))
            || self.hinges.iter().any(|h| h.mark.is_some())
    }

    /// This body without its genes' historical marks.
    pub fn unmarked(&self) -> CreatureDesc {
        let mut d = self.clone();
        for p in &mut d.points {
            p.mark = None;
        }
        for s in &mut d.segments {
            s.mark = None;
            if let Some(x) = &mut s.sensor {
                x.mark = None;
            }
        }
        for h in &mut d.hinges {
            h.mark = None;
        }
        d
    }

    /// Whether the mouth sits on the heart.
    pub fn mouth_on_heart(&self) -> bool {
        self.mouth == Some(self.heart)
    }

    fn check(&self, mouth_on_heart: bool) -> std::result::Result<(), String> {
        // A name goes into tables, pictures and pages: a line break would split a CSV row, a
        // NUL or an escape make an SVG that is not XML.
        if self.name.chars().any(char::is_control) {
            return Err(format!(
                "name {:?} holds a control character (a line break, a tab, NUL or an escape): give a name on one line of printable characters",
                self.name
            ));
        }
        let n = self.points.len();
        if n == 0 {
            return Err(
                "`points` is empty: a creature needs at least one point (its heart)".into(),
            );
        }
        if n > MAX_POINTS {
            return Err(format!("{n} points is too many: at most {MAX_POINTS}"));
        }
        let missing = |i: u16| i as usize >= n;
        for (k, s) in self.segments.iter().enumerate() {
            for (field, i) in [("a", s.a), ("b", s.b)] {
                if missing(i) {
                    return Err(format!(
                        "segments[{k}].{field} = {i} names a missing point: the body has {n} points, numbered 0 to {}",
                        n - 1
                    ));
                }
            }
            if s.a == s.b {
                return Err(format!(
                    "segments[{k}] joins point {} to itself: a segment needs two different points",
                    s.a
                ));
            }
            if let Some(t) = s.sensor.as_ref().and_then(|x| x.also.repeats(x.target)) {
                return Err(format!(
                    "segments[{k}].sensor drives {t:?} twice: name each target once (`target` and the entries of `also`)"
                ));
            }
        }
        if missing(self.heart) {
            return Err(format!(
                "heart = {} names a missing point: the body has {n} points, numbered 0 to {}",
                self.heart,
                n - 1
            ));
        }
        if let Some(mouth) = self.mouth {
            if missing(mouth) {
                return Err(format!(
                    "mouth = {mouth} names a missing point: the body has {n} points, numbered 0 to {}",
                    n - 1
                ));
            }
            if mouth == self.heart && !mouth_on_heart {
                return Err(format!(
                    "mouth and heart are both point {mouth}: they must be different points (the original program lets them coincide: a scenario with `preset: Original` takes such a body)"
                ));
            }
        }
        if let Some(k) = self.coincident_segment() {
            let s = &self.segments[k];
            let p = &self.points[s.a as usize];
            return Err(format!(
                "{}segments[{k}] joins points {} and {}, which are both at ({}, {}), with length {}: a spring between coincident points has no direction, so it would never push them apart; move one of the points, or give the segment length 0",
                if self.name.is_empty() {
                    String::new()
                } else {
                    format!("creature `{}`: ", self.name)
                },
                s.a,
                s.b,
                crate::base::text::short(p.x),
                crate::base::text::short(p.y),
                crate::base::text::short(s.length),
            ));
        }
        if let Some(lost) = self.first_unconnected_point() {
            return Err(format!(
                "the body is disconnected: point {lost} is not joined to point 0 by any chain of segments"
            ));
        }
        let ends = self.segment_ends();
        for (k, h) in self.hinges.iter().enumerate() {
            h.check(k, n, &ends)?;
            if let Some(i) = self.hinges[..k].iter().position(|o| o.key() == h.key()) {
                return Err(format!(
                    "hinges[{k}] joins the same joint and arms as hinges[{i}] (joint {}, points {} and {}): give each joint's pair of arms one hinge",
                    h.joint, h.a, h.b
                ));
            }
        }
        Ok(())
    }

    /// The angle from the arm `joint`→`a` to the arm `joint`→`b` as the points are written,
    /// degrees anticlockwise in (−180, 180] (a hinge there is at rest).
    pub fn angle_degrees_at(&self, joint: u16, a: u16, b: u16) -> f64 {
        let at = |i: u16| {
            let p = &self.points[i as usize];
            glam::DVec2::new(p.x, p.y)
        };
        crate::body::hinge::angle_between(at(a) - at(joint), at(b) - at(joint)).to_degrees()
    }

    /// Each segment's end points, in file order.
    pub fn segment_ends(&self) -> Vec<(u16, u16)> {
        self.segments.iter().map(|s| (s.a, s.b)).collect()
    }

    /// The first segment of length > 0 whose two points are at the same place, if any (its
    /// spring would have no direction: such a body is refused, and mutation never makes one).
    pub fn coincident_segment(&self) -> Option<usize> {
        self.segments.iter().position(|s| {
            let (a, b) = (self.points.get(s.a as usize), self.points.get(s.b as usize));
            s.length > 0.0 && matches!((a, b), (Some(a), Some(b)) if a.x == b.x && a.y == b.y)
        })
    }

    /// The lowest-numbered point not reachable from point 0 along segments, if any.
    pub fn first_unconnected_point(&self) -> Option<usize> {
        let n = self.points.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for s in &self.segments {
            let (ra, rb) = (
                root(&mut parent, s.a as usize),
                root(&mut parent, s.b as usize),
            );
            parent[ra.max(rb)] = ra.min(rb);
        }
        (1..n).find(|&i| root(&mut parent, i) != root(&mut parent, 0))
    }

    /// Corners (lowest, highest) of the axis-aligned bounding box of the points as written.
    pub fn bounds(&self) -> (glam::DVec2, glam::DVec2) {
        self.points.iter().fold(
            (
                glam::DVec2::splat(f64::INFINITY),
                glam::DVec2::splat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| {
                let q = glam::DVec2::new(p.x, p.y);
                (lo.min(q), hi.max(q))
            },
        )
    }

    /// Centre of the axis-aligned bounding box of the points.
    pub fn box_centre(&self) -> glam::DVec2 {
        let (lo, hi) = self.bounds();
        (lo + hi) * 0.5
    }
}
