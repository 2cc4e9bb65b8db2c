//! Scenario files: one world, its physics, its initial population, how long to run it and what
//! to write. RON, under `scenarios/`.
//!
//! A scenario holds only what its scene needs, and what it leaves out is not run: every section
//! but `steps` and `population` has a default (the original program's values), and the stages a
//! population cannot use are left out of the schedule (see [`crate::sim::headless::Stages`]).
//!
//! ```ron
//! (
//!     name: "lone_ancestor",
//!     seed: 1,
//!     steps: 100000,
//!     world: (width: 70.0, height: 52.5),
//!     physics: (dt: 0.1, integrator: ModifiedEuler),
//!     population: [
//!         (creature: "../assets/creatures/ancestor.ron", placement: At(x: 35.0, y: 26.25, angle_degrees: 17.188733853924695)),
//!         (creature: "../assets/creatures/food.ron", count: 99),
//!     ],
//!     output: (record_every: 1000),
//! )
//! ```
//!
//! Creature paths are relative to the scenario file's folder.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::creature::{CreatureDesc, ron_options};
use crate::evolution::energy::EnergyModel;
use crate::evolution::mating::MatingRule;
use crate::evolution::mutation::{MutationRules, TargetMutation};
use crate::evolution::placement::Placement;
use crate::evolution::reproduction::ReproductionSettings;
use crate::evolution::sensing::SensorResponse;

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A name for people and for the default output folder (`runs/<name>`); the file stem if
    /// left out. A plain name: not empty, `.` or `..`, no `/`, `\\` or control characters.
    #[serde(default, deserialize_with = "crate::base::bounds::plain_name")]
    pub name: String,
    /// Seed of the world's random generator.
    #[serde(default)]
    pub seed: u64,
    /// Steps to run.
    pub steps: u64,
    #[serde(default)]
    pub world: Torus,
    #[serde(default)]
    pub physics: Physics,
    /// The initial population, placed in this order.
    pub population: Vec<PopulationEntry>,
    /// Whose rules fill what is left open where the paper and the original differ.
    #[serde(default)]
    pub preset: Preset,
    /// Capture, sensing and reproduction. Without it creatures only move.
    #[serde(default)]
    pub evolution: Option<Evolution>,
    #[serde(default)]
    pub output: OutputOptions,
}

/// The rules of an evolving world (defaults: the paper's, with the original's heart radius).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Evolution {
    /// A mouth within this distance of another creature's heart captures it. Original: 0.5.
    #[serde(deserialize_with = "crate::base::bounds::positive")]
    pub heart_radius: f64,
    /// `AllOrNothing` (the paper) or `Count` (the original program); default: the preset's.
    pub sensor_response: Option<SensorResponse>,
    /// Whether sensors see across the world's seam (the paper's torus) or not (the original
    /// program); default: the preset's.
    pub sensing_wraps: Option<bool>,
    /// What a mutation that gives a sensor a target does to the targets it drives: `Switch`
    /// (the paper: the new one replaces them) or `Add` (the original program: the others are
    /// kept); default: the preset's.
    pub target_mutation: Option<TargetMutation>,
    /// What a capture does: `LoneAncestor` (the prey dies, the predator is copied, maybe
    /// mutated), `Contest` (the prey moves to a free place and the capture is counted for the
    /// predator's type) or `Tournament` (the prey dies, the predator is copied unmutated).
    pub rule: Rule,
    pub reproduction: ReproductionSettings,
    /// The energy model ([`crate::evolution::energy`]): off if absent (the paper's world).
    /// Only under the lone-ancestor rule.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyModel>,
    /// Sexual reproduction ([`crate::evolution::mating`]): off if absent (the paper's world).
    /// Only under the lone-ancestor rule.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mating: Option<MatingRule>,
    /// Torsional springs by mutation ([`crate::evolution::mutation::MutationRules::hinges`]):
    /// mutations may add, remove and change hinges. Off if absent or false (the paper's world).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub torsion: bool,
}

/// What a capture does (see [`Evolution::rule`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Rule {
    #[default]
    LoneAncestor,
    Contest,
    Tournament,
}

impl Evolution {
    /// The sensor response in force (all-or-nothing unless set).
    pub fn response(&self) -> SensorResponse {
        self.sensor_response.unwrap_or_default()
    }

    /// The mutation rules in force (the paper's unless set).
    pub fn mutation_rules(&self) -> MutationRules {
        // Hinge mutations are switched on by the torsion plugin
        // (`crate::evolution::plugin::TorsionPlugin`), added for `torsion`.
        MutationRules {
            sensor_targets: self.target_mutation.unwrap_or_default(),
            hinges: false,
        }
    }

    /// Whether sensing wraps round the torus (it does unless set).
    pub fn wraps(&self) -> bool {
        self.sensing_wraps.unwrap_or(true)
    }

    /// Fills what the scenario left open with the preset's choices.
    pub fn resolve(&mut self, preset: Preset) {
        let original = preset == Preset::Original;
        self.sensor_response.get_or_insert(if original {
            SensorResponse::Count
        } else {
            SensorResponse::AllOrNothing
        });
        self.sensing_wraps.get_or_insert(!original);
        self.target_mutation.get_or_insert(if original {
            TargetMutation::Add
        } else {
            TargetMutation::Switch
        });
    }
}

/// Whose choices fill what a scenario leaves open where the paper and the original program
/// differ (see docs/contract.md's table). Physics constants and the integrator are the original's in
/// both.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preset {
    /// The paper's rules: all-or-nothing sensors that see across the seam.
    #[default]
    Paper,
    /// The original program's: sensors count what they see, and do not see across the seam.
    Original,
}

impl Default for Evolution {
    fn default() -> Self {
        Self {
            heart_radius: 0.5,
            sensor_response: None,
            sensing_wraps: None,
            target_mutation: None,
            rule: Rule::LoneAncestor,
            reproduction: ReproductionSettings::default(),
            energy: None,
            mating: None,
            torsion: false,
        }
    }
}

/// Copies of one creature file, or every creature of an original-format file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationEntry {
    /// Path of the creature file, relative to the scenario file. `…/types.csv#N` is type N of a
    /// run, `…/step_NNNNNNNNNN.json#N` type N of a checkpoint. An original program's creature file (`creatures_NNNNNNN.txt`) puts all its creatures
    /// where they were, each of its species one type (leave `count` and `placement` out).
    pub creature: String,
    /// Entries with the same `species` share one creature type (the first one's body);
    /// by default each entry founds its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub species: Option<String>,
    /// Copies; default 1, or 50 under the contest rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u32>,
    #[serde(default)]
    pub placement: Placement,
}

/// What a run writes besides `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputOptions {
    /// Write every point's position to `positions.csv` every this many steps (and at step 0).
    #[serde(deserialize_with = "crate::base::bounds::positive_count_opt")]
    pub record_every: Option<u64>,
    /// Write a row of `census.csv` every this many steps (and at step 0); default 10,000.
    #[serde(deserialize_with = "crate::base::bounds::positive_count_opt")]
    pub census_every: Option<u64>,
    /// Write a checkpoint every this many steps (and at the end).
    #[serde(deserialize_with = "crate::base::bounds::positive_count_opt")]
    pub checkpoint_every: Option<u64>,
    /// Output folder if the command line names none; `runs/<name>` if absent.
    pub dir: Option<String>,
    /// Keep the body (in `bodies.jsonl.gz`) of every type that reached this many creatures at
    /// once, besides founders and the types alive at the end and their ancestors; 0 keeps
    /// every type's body. Default [`crate::io::history::BODIES_FROM_PEAK`].
    pub bodies_from_peak: Option<u64>,
    /// Every this many steps, a step-doubling estimate of the error of one step
    /// ([`crate::dynamics::numerics::step_doubling`]: the live creature with a mouth of lowest
    /// id, one step of h against two of h/2, on copies; it changes no result) into `census.csv`
    /// and `summary.json`; none if absent.
    #[serde(
        deserialize_with = "crate::base::bounds::positive_count_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub error_estimate_every: Option<u64>,
}

impl Scenario {
    /// The scenario in `text` (a scenario file's, named `path` in errors), its name filled in
    /// from the file's when it has none, its preset applied to its evolution. Its creature
    /// files are not read ([`crate::io::population::LoadedScenario`] reads them).
    pub fn parse(text: &str, path: &Path) -> Result<Scenario> {
        let mut scenario: Scenario = ron_options()
            .from_str(text)
            .map_err(|e| Error::ron(path, &e))?;
        if scenario.name.is_empty() {
            scenario.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .filter(|s| crate::base::bounds::name_problem(s).is_none())
                .unwrap_or_else(|| "scenario".into());
        }
        let preset = scenario.preset;
        if let Some(e) = scenario.evolution.as_mut() {
            e.resolve(preset);
        }
        if let Some(e) = &scenario.evolution
            && let Some(energy) = &e.energy
        {
            if e.rule != Rule::LoneAncestor {
                return Err(Error::input(
                    path,
                    None,
                    "`evolution.energy` works under the lone-ancestor rule only (a contest or tournament keeps its teams' sizes): leave out `energy` or `rule`",
                ));
            }
            if energy.capacity > MAX_CREATURES {
                return Err(Error::input(
                    path,
                    None,
                    format!(
                        "`evolution.energy.capacity` is {}, more than the {MAX_CREATURES} creatures a world may hold: lower it",
                        energy.capacity
                    ),
                ));
            }
        }
        if let Some(e) = &scenario.evolution
            && e.mating.is_some()
            && e.rule != Rule::LoneAncestor
        {
            return Err(Error::input(
                path,
                None,
                "`evolution.mating` works under the lone-ancestor rule only (a contest or tournament copies its winners unmutated): leave out `mating` or `rule`",
            ));
        }
        if let Some(e) = &scenario.evolution
            && e.torsion
            && e.rule != Rule::LoneAncestor
        {
            return Err(Error::input(
                path,
                None,
                "`evolution.torsion` works under the lone-ancestor rule only (a contest or tournament copies its winners unmutated, so no hinge is ever added): leave out `torsion` or `rule` (creatures with hinges in their files need no setting)",
            ));
        }
        if scenario.population.is_empty() {
            return Err(Error::input(
                path,
                None,
                "`population` is empty: name at least one creature file",
            ));
        }
        Ok(scenario)
    }
}

/// Most creatures a world may hold (ten times the largest benchmark's).
pub const MAX_CREATURES: u64 = 1_000_000;
/// Most points all the creatures of a world may have together.
pub const MAX_WORLD_POINTS: u64 = 10_000_000;
/// Most segments all the creatures of a world may have together.
pub const MAX_WORLD_SEGMENTS: u64 = 20_000_000;

/// What a world holds so far, against [`MAX_CREATURES`], [`MAX_WORLD_POINTS`] and
/// [`MAX_WORLD_SEGMENTS`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WorldSize {
    pub creatures: u64,
    pub points: u64,
    pub segments: u64,
}

impl WorldSize {
    /// Adds `count` creatures of body `desc`; the limit passed, in one line, if that is too many.
    pub fn add(&mut self, count: u64, desc: &CreatureDesc) -> std::result::Result<(), String> {
        self.add_parts(count, desc.points.len() as u64, desc.segments.len() as u64)
    }

    /// Adds `count` creatures of `points` points and `segments` segments each.
    pub fn add_parts(
        &mut self,
        count: u64,
        points: u64,
        segments: u64,
    ) -> std::result::Result<(), String> {
        self.creatures = self.creatures.saturating_add(count);
        self.points = self.points.saturating_add(count.saturating_mul(points));
        self.segments = self.segments.saturating_add(count.saturating_mul(segments));
        for (what, n, limit) in [
            ("creatures", self.creatures, MAX_CREATURES),
            ("points", self.points, MAX_WORLD_POINTS),
            ("segments", self.segments, MAX_WORLD_SEGMENTS),
        ] {
            if n > limit {
                return Err(format!(
                    "the world would hold {n} {what}, more than the {limit} a world may hold: lower the counts"
                ));
            }
        }
        Ok(())
    }
}

/// A body must stay well under half the world in each direction, or the minimum-image rule would
/// join the wrong copies of its points.
/// Refuses a body that spans more than a quarter of the world's smaller side (minimum-image
/// distances stop meaning anything past half of it).
pub fn check_fits(desc: &CreatureDesc, torus: &Torus) -> std::result::Result<(), String> {
    let (lo, hi) = desc.bounds();
    let longest = desc
        .segments
        .iter()
        .map(|s| s.length * (1.0 + s.amplitude))
        .fold(0.0, f64::max);
    let reach = (hi - lo).length().max(longest);
    let limit = 0.25 * torus.width.min(torus.height);
    if reach > limit {
        return Err(format!(
            "the body spans {}, more than a quarter of the world's smaller side ({}): enlarge the world or shrink the body",
            crate::base::text::fixed(reach, 3),
            crate::base::text::fixed(limit, 3),
        ));
    }
    Ok(())
}
