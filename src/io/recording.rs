//! Reading a finished run folder back (the files of [`crate::sim::run`]): its summary, types,
//! recorded positions, capture events, census and checkpoints. The pictures, plots and replays
//! are drawn from these.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::Deserialize;

use crate::base::error::{Error, Result};
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::evolution::species::TypeTable;
use crate::io::checkpoint::Checkpoint;

/// A run folder: what its `summary.json` says, and every type that lived in it.
#[derive(Debug, Clone)]
pub struct RunFolder {
    pub dir: PathBuf,
    pub scenario: String,
    pub seed: u64,
    pub steps: u64,
    pub torus: Torus,
    pub physics: Physics,
    /// Every type that lived in it, by index; a type whose body the run did not keep has none.
    pub types: TypeTable,
    /// A contest or tournament (its summary has a `contest` section): captures are counted, not
    /// logged in `events.csv`.
    pub contest: bool,
    /// Captures and births in all, as the summary says.
    pub captures: u64,
    pub births: u64,
}

#[derive(Deserialize)]
struct SummaryHead {
    scenario: String,
    #[serde(default)]
    scenario_file: String,
    seed: u64,
    steps: u64,
    physics: Physics,
    #[serde(default)]
    world: Option<Torus>,
    #[serde(default)]
    contest: Option<serde::de::IgnoredAny>,
    #[serde(default)]
    captures: u64,
    #[serde(default)]
    births: u64,
}

impl RunFolder {
    /// Opens a run folder: its `summary.json` (required), its types from `types.csv` (or an
    /// earlier version's `types.ron`), else from
    /// its last checkpoint, else from the founders of the scenario it ran.
    pub fn open(dir: &Path) -> Result<RunFolder> {
        let summary = dir.join(crate::io::output::SUMMARY);
        if !dir.is_dir() {
            return Err(Error::Usage(format!(
                "{}: not a run folder (no such folder)",
                dir.display()
            )));
        }
        let text = std::fs::read_to_string(&summary).map_err(|e| {
            Error::io(
                &summary,
                "read the run's summary (is this a run folder?)",
                e,
            )
        })?;
        let head: SummaryHead = serde_json::from_str(&text)
            .map_err(|e| Error::input(&summary, Some((e.line(), e.column())), e.to_string()))?;
        RunFolder::with_head(dir, head)
    }

    /// A run folder whose summary is not written yet, from what it will say (the run that
    /// writes it draws its pictures before its summary): its types are read as [`RunFolder::open`]
    /// reads them.
    #[allow(clippy::too_many_arguments)]
    pub fn of_run(
        dir: &Path,
        (scenario, scenario_file): (&str, &str),
        seed: u64,
        steps: u64,
        torus: Torus,
        physics: Physics,
        contest: bool,
        (captures, births): (u64, u64),
    ) -> Result<RunFolder> {
        let head = SummaryHead {
            scenario: scenario.into(),
            scenario_file: scenario_file.into(),
            seed,
            steps,
            physics,
            world: Some(torus),
            contest: contest.then_some(serde::de::IgnoredAny),
            captures,
            births,
        };
        RunFolder::with_head(dir, head)
    }

    fn with_head(dir: &Path, head: SummaryHead) -> Result<RunFolder> {
        let checkpoints = list_checkpoints(dir);
        let last_checkpoint = || {
            checkpoints
                .last()
                .and_then(|(_, p)| Checkpoint::load(p).ok())
        };
        let types = if crate::io::history::has_types(dir) {
            crate::io::history::load_types(dir)?
        } else if let Some(cp) = last_checkpoint() {
            cp.types
        } else {
            founders_of(&head.scenario_file)?
        };
        let torus = match head.world {
            Some(t) => t,
            None => last_checkpoint()
                .map(|c| c.scenario.world)
                .or_else(|| {
                    crate::io::population::LoadedScenario::load(Path::new(&head.scenario_file))
                        .ok()
                        .map(|l| l.scenario.world)
                })
                .unwrap_or_default(),
        };
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            scenario: head.scenario,
            seed: head.seed,
            steps: head.steps,
            torus,
            physics: head.physics,
            types,
            contest: head.contest.is_some(),
            captures: head.captures,
            births: head.births,
        })
    }

    /// The checkpoints in the folder, by step.
    pub fn checkpoints(&self) -> Vec<(u64, PathBuf)> {
        list_checkpoints(&self.dir)
    }

    /// `positions.csv`, if the run recorded positions.
    pub fn positions(&self) -> Result<Option<Vec<Frame>>> {
        let path = self.dir.join("positions.csv");
        if !path.exists() {
            return Ok(None);
        }
        read_positions(&path).map(Some)
    }

    /// `events.csv` (empty for a world that does not evolve).
    pub fn events(&self) -> Result<Vec<CaptureEvent>> {
        let path = self.dir.join("events.csv");
        if !path.exists() {
            return Ok(Vec::new());
        }
        read_events(&path)
    }

    /// `energy_events.csv` (empty for a world not under the energy model).
    pub fn energy_events(&self) -> Result<Vec<crate::evolution::energy::EnergyEvent>> {
        let path = self.dir.join("energy_events.csv");
        if !path.exists() {
            return Ok(Vec::new());
        }
        let mut out = Vec::new();
        for (n, line) in lines(&path)? {
            let line = line?;
            if line.is_empty() {
                continue;
            }
            let cols: Vec<&str> = line.split(',').collect();
            let starved = match cols.get(1).copied() {
                Some("starved") => true,
                Some("food") => false,
                other => {
                    return Err(Error::input(
                        &path,
                        Some((n, 1)),
                        format!(
                            "event {:?}: expected `starved` or `food` (step,event,creature,type)",
                            other.unwrap_or("")
                        ),
                    ));
                }
            };
            out.push(crate::evolution::energy::EnergyEvent {
                step: field(&path, n, &cols, 0, "step")?,
                starved,
                creature: field(&path, n, &cols, 2, "creature")?,
                species: field(&path, n, &cols, 3, "type")?,
            });
        }
        Ok(out)
    }

    /// `census.csv` (empty for a world that does not evolve).
    pub fn census(&self) -> Result<Vec<CensusRow>> {
        let path = self.dir.join("census.csv");
        if !path.exists() {
            return Ok(Vec::new());
        }
        read_census(&path)
    }

    /// Whether type `t` is a food type (a body without a mouth).
    pub fn is_food(&self, t: u32) -> bool {
        self.types
            .get(&t)
            .and_then(|t| t.description.as_ref())
            .is_some_and(|d| d.mouth.is_none())
    }
}

/// The founding types of a scenario, in the order a fresh world registers them.
fn founders_of(scenario_file: &str) -> Result<TypeTable> {
    let loaded = crate::io::population::LoadedScenario::load(Path::new(scenario_file))?;
    let mut keys: Vec<&str> = Vec::new();
    let mut registry = crate::evolution::species::TypeRegistry::default();
    for g in &loaded.groups {
        if keys.contains(&g.type_key.as_str()) {
            continue;
        }
        keys.push(&g.type_key);
        registry.found(&g.desc, 0);
    }
    Ok(registry.types)
}

fn list_checkpoints(dir: &Path) -> Vec<(u64, PathBuf)> {
    crate::io::audit::checkpoints(dir)
}

/// One point of a recorded creature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedPoint {
    /// Wrapped position.
    pub position: DVec2,
    /// Friction accumulation f_i in [0, 1]: 1 is fully sticky.
    pub friction: f64,
}

/// One creature in a recorded frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedCreature {
    pub id: u64,
    pub species: u32,
    /// By point index.
    pub points: Vec<RecordedPoint>,
}

/// Every creature at one recorded step, in id order.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub step: u64,
    pub creatures: Vec<RecordedCreature>,
}

fn field<T: std::str::FromStr>(
    path: &Path,
    line: usize,
    cols: &[&str],
    k: usize,
    name: &str,
) -> Result<T> {
    cols.get(k)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| Error::input(path, Some((line, 1)), format!("bad or missing `{name}`")))
}

fn lines(path: &Path) -> Result<impl Iterator<Item = (usize, Result<String>)>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, "read", e))?;
    let owned = path.to_path_buf();
    Ok(BufReader::new(file)
        .lines()
        .enumerate()
        .skip(1)
        .map(move |(i, l)| (i + 1, l.map_err(|e| Error::io(&owned, "read", e)))))
}

/// Reads `positions.csv` (`step,creature,type,point,x,y,friction`) into frames.
pub fn read_positions(path: &Path) -> Result<Vec<Frame>> {
    let mut frames: Vec<Frame> = Vec::new();
    let mut current: BTreeMap<u64, RecordedCreature> = BTreeMap::new();
    let mut step = None;
    let flush =
        |step: u64, current: &mut BTreeMap<u64, RecordedCreature>, frames: &mut Vec<Frame>| {
            frames.push(Frame {
                step,
                creatures: std::mem::take(current).into_values().collect(),
            });
        };
    for (n, line) in lines(path)? {
        let line = line?;
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        let s: u64 = field(path, n, &cols, 0, "step")?;
        let id: u64 = field(path, n, &cols, 1, "creature")?;
        let species: u32 = field(path, n, &cols, 2, "type")?;
        let index: usize = field(path, n, &cols, 3, "point")?;
        let x: f64 = field(path, n, &cols, 4, "x")?;
        let y: f64 = field(path, n, &cols, 5, "y")?;
        let friction: f64 = field(path, n, &cols, 6, "friction")?;
        if step != Some(s) {
            if let Some(prev) = step {
                flush(prev, &mut current, &mut frames);
            }
            step = Some(s);
        }
        let c = current.entry(id).or_insert_with(|| RecordedCreature {
            id,
            species,
            points: Vec::new(),
        });
        if index != c.points.len() {
            return Err(Error::input(
                path,
                Some((n, 1)),
                format!(
                    "point {index} of creature {id} is out of order (expected point {})",
                    c.points.len()
                ),
            ));
        }
        c.points.push(RecordedPoint {
            position: DVec2::new(x, y),
            friction,
        });
    }
    if let Some(prev) = step {
        flush(prev, &mut current, &mut frames);
    }
    Ok(frames)
}

/// One row of `events.csv`: a capture.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureEvent {
    pub step: u64,
    pub predator: u64,
    pub predator_type: u32,
    pub prey: u64,
    pub prey_type: u32,
    /// The child placed (id, type), if it found a place.
    pub child: Option<(u64, u32)>,
    pub mutations: String,
}

/// Reads `events.csv`.
pub fn read_events(path: &Path) -> Result<Vec<CaptureEvent>> {
    let mut out = Vec::new();
    for (n, line) in lines(path)? {
        let line = line?;
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        let child = match cols.get(6) {
            Some(a) if !a.is_empty() => Some((
                field(path, n, &cols, 6, "child")?,
                field(path, n, &cols, 7, "child_type")?,
            )),
            _ => None,
        };
        out.push(CaptureEvent {
            step: field(path, n, &cols, 0, "step")?,
            predator: field(path, n, &cols, 2, "predator")?,
            predator_type: field(path, n, &cols, 3, "predator_type")?,
            prey: field(path, n, &cols, 4, "prey")?,
            prey_type: field(path, n, &cols, 5, "prey_type")?,
            child,
            mutations: cols.get(8).map_or(String::new(), |s| s.to_string()),
        });
    }
    Ok(out)
}

/// One row of `census.csv` (running totals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CensusRow {
    pub step: u64,
    pub population: u64,
    pub live_types: u64,
    pub births: u64,
    pub captures: u64,
    pub placement_failures: u64,
    pub top_type: u32,
    pub top_count: u64,
}

/// Reads `census.csv`.
pub fn read_census(path: &Path) -> Result<Vec<CensusRow>> {
    let mut out = Vec::new();
    for (n, line) in lines(path)? {
        let line = line?;
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        out.push(CensusRow {
            step: field(path, n, &cols, 0, "step")?,
            population: field(path, n, &cols, 1, "population")?,
            live_types: field(path, n, &cols, 2, "live_types")?,
            births: field(path, n, &cols, 3, "births")?,
            captures: field(path, n, &cols, 4, "captures")?,
            placement_failures: field(path, n, &cols, 5, "placement_failures")?,
            top_type: field(path, n, &cols, 6, "top_type")?,
            top_count: field(path, n, &cols, 7, "top_count")?,
        });
    }
    Ok(out)
}

/// The finished runs (`seed_NNNN/` folders with a summary) of a batch folder, in seed order.
pub fn finished_runs(dir: &Path) -> Result<Vec<PathBuf>> {
    let listing = std::fs::read_dir(dir).map_err(|e| Error::io(dir, "read the batch folder", e))?;
    let mut runs: Vec<PathBuf> = listing
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("seed_"))
                && p.join(crate::io::output::SUMMARY).exists()
        })
        .collect();
    runs.sort();
    Ok(runs)
}
