//! The world a viewer shows: where it came from (a scenario, a checkpoint, a run folder's last
//! checkpoint), the [`Simulation`] stepped as a host app steps it, and what the window keeps
//! beside it (heart trails, the census over time, steps and captures per second, captures by
//! creature). No drawing here: the window ([`crate::viewer::app`]) reads it.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_app::Update;
use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::error::{Error, Result};
use crate::base::labels::StickyFeetSystems;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::body::{Creature, Organs, Points, Segments, Sensors, Travel};
use crate::evolution::capture::Capture;
use crate::evolution::placement::Placement;
use crate::evolution::reproduction::EvolutionCounters;
use crate::evolution::spawn::describe_creature;
use crate::evolution::species::TypeRegistry;
use crate::io::checkpoint::Checkpoint;
use crate::io::original::OriginalFile;
use crate::io::output::write_atomic;
use crate::io::population::LoadedScenario;
use crate::io::recording::RunFolder;
use crate::io::scenario::Scenario;
use crate::sim::headless::Simulation;
use crate::sim::schedule::{SimulationDriver, SimulationStep, drive_simulation};

/// What `stickyfeet view PATH` opened.
#[derive(Debug, Clone)]
pub enum Source {
    /// A scenario file, at step 0 (its seed possibly replaced).
    Scenario(Box<LoadedScenario>),
    /// A checkpoint: the world as `run --resume` would take it up.
    Checkpoint {
        checkpoint: Box<Checkpoint>,
        path: PathBuf,
    },
}

impl Source {
    /// Opens `path`: a scenario (`.ron`), a checkpoint (`.json`), or a run folder (its last
    /// checkpoint). `seed` replaces a scenario's seed; a checkpoint carries its own generator, so
    /// a seed with one is refused.
    pub fn open(path: &Path, seed: Option<u64>) -> Result<Source> {
        let path = if path.is_dir() {
            let run = RunFolder::open(path)?;
            let Some((_, last)) = run.checkpoints().pop() else {
                return Err(Error::Usage(format!(
                    "{}: this run folder holds no checkpoint to open: view its scenario instead, or a run that has finished",
                    path.display()
                )));
            };
            last
        } else {
            path.to_path_buf()
        };
        let is_checkpoint = path.extension().is_some_and(|e| e == "json");
        if is_checkpoint {
            if seed.is_some() {
                return Err(Error::Usage(format!(
                    "{}: a checkpoint goes on with its own random generator, so --seed cannot be given with it",
                    path.display()
                )));
            }
            let checkpoint = Checkpoint::load(&path)?;
            Ok(Source::Checkpoint {
                checkpoint: Box::new(checkpoint),
                path,
            })
        } else {
            let mut loaded = LoadedScenario::load(&path)?;
            if let Some(seed) = seed {
                loaded.scenario.seed = seed;
            }
            Ok(Source::Scenario(Box::new(loaded)))
        }
    }

    /// The scenario the world runs under, and the file it names.
    pub fn scenario(&self) -> (&Scenario, String) {
        match self {
            Source::Scenario(loaded) => (&loaded.scenario, loaded.path.display().to_string()),
            Source::Checkpoint { checkpoint, .. } => {
                (&checkpoint.scenario, checkpoint.scenario_file.clone())
            }
        }
    }

    /// The file it came from.
    pub fn path(&self) -> &Path {
        match self {
            Source::Scenario(loaded) => &loaded.path,
            Source::Checkpoint { path, .. } => path,
        }
    }

    /// The world at its first step, as `run` (a scenario) or `run --resume` (a checkpoint)
    /// builds it, and refused as `run` refuses it (a founding body past the integrator's limits).
    pub fn build(&self) -> Result<Simulation> {
        match self {
            Source::Scenario(loaded) => {
                let mut sim = Simulation::from_scenario(loaded);
                if let Some(unstable) = sim.preflight() {
                    return Err(Error::Unstable {
                        file: loaded.path.clone(),
                        report: unstable.to_string(),
                    });
                }
                Ok(sim)
            }
            Source::Checkpoint { checkpoint, .. } => Ok(checkpoint.restore()),
        }
    }
}

/// Captures made while the window was open, by the predator's creature id: a creature's own
/// count (the world keeps only its type's). Filled by [`tally_captures`] inside the step.
#[derive(Resource, Debug, Clone, Default)]
pub struct CaptureTally {
    pub by_predator: HashMap<u64, u64>,
    pub total: u64,
}

/// Counts the step's captures by predator, between [`StickyFeetSystems::Capture`] and
/// [`StickyFeetSystems::Reproduction`]: it reads the capture messages and writes only
/// [`CaptureTally`].
pub fn tally_captures(mut captures: MessageReader<Capture>, mut tally: ResMut<CaptureTally>) {
    for c in captures.read() {
        *tally.by_predator.entry(c.predator_id).or_default() += 1;
        tally.total += 1;
    }
}

/// Heart positions sampled every [`Trails::EVERY`] steps, the last [`Trails::LENGTH`] of each live
/// creature (wrapped positions; the drawing unwraps them).
#[derive(Debug, Clone, Default)]
pub struct Trails {
    pub paths: HashMap<u64, VecDeque<DVec2>>,
    last_sample: Option<u64>,
}

impl Trails {
    pub const EVERY: u64 = 50;
    pub const LENGTH: usize = 40;

    fn sample(&mut self, step: u64, hearts: &[(u64, DVec2)]) {
        if self
            .last_sample
            .is_some_and(|s| step < s + Self::EVERY && step >= s)
        {
            return;
        }
        self.last_sample = Some(step);
        let alive: std::collections::HashSet<u64> = hearts.iter().map(|h| h.0).collect();
        self.paths.retain(|id, _| alive.contains(id));
        for &(id, p) in hearts {
            let path = self.paths.entry(id).or_default();
            if path.len() == Self::LENGTH {
                path.pop_front();
            }
            path.push_back(p);
        }
    }
}

/// The population by type over time, sampled every `every` steps; when [`Census::MAX`] samples
/// are held, every other one is dropped and `every` doubles, so the history of a run of any
/// length fits.
#[derive(Debug, Clone)]
pub struct Census {
    pub every: u64,
    /// (step, creatures alive by type)
    pub samples: Vec<(u64, BTreeMap<u32, u64>)>,
}

impl Default for Census {
    fn default() -> Self {
        Census {
            every: 1_000,
            samples: Vec::new(),
        }
    }
}

impl Census {
    pub const MAX: usize = 400;

    fn sample(&mut self, step: u64, types: &TypeRegistry) {
        if self
            .samples
            .last()
            .is_some_and(|(s, _)| step < s + self.every && step >= *s)
        {
            return;
        }
        let counts = types
            .types
            .iter()
            .filter(|(_, t)| t.alive > 0)
            .map(|(&i, t)| (i, t.alive))
            .collect();
        self.samples.push((step, counts));
        if self.samples.len() > Self::MAX {
            let kept: Vec<_> = self
                .samples
                .drain(..)
                .enumerate()
                .filter(|(k, _)| k % 2 == 0)
                .map(|(_, s)| s)
                .collect();
            self.samples = kept;
            self.every *= 2;
        }
    }

    /// The `n` types with the most creatures in the last sample, most first (ties by index).
    pub fn top(&self, n: usize) -> Vec<(u32, u64)> {
        let Some((_, last)) = self.samples.last() else {
            return Vec::new();
        };
        let mut v: Vec<(u32, u64)> = last.iter().map(|(&i, &c)| (i, c)).collect();
        v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        v.truncate(n);
        v
    }
}

/// Steps and captures per second over the last two seconds of wall time.
#[derive(Debug, Clone, Default)]
pub struct Rates {
    window: VecDeque<(Instant, u64, u64)>,
}

impl Rates {
    fn note(&mut self, now: Instant, step: u64, captures: u64) {
        self.window.push_back((now, step, captures));
        while self
            .window
            .front()
            .is_some_and(|(t, _, _)| now.duration_since(*t).as_secs_f64() > 2.0)
            && self.window.len() > 2
        {
            self.window.pop_front();
        }
    }

    /// (steps per second, captures per second), once two notes are apart in time.
    pub fn per_second(&self) -> Option<(f64, f64)> {
        let (a, b) = (self.window.front()?, self.window.back()?);
        let dt = b.0.duration_since(a.0).as_secs_f64();
        (dt > 0.0).then(|| {
            (
                b.1.saturating_sub(a.1) as f64 / dt,
                b.2.saturating_sub(a.2) as f64 / dt,
            )
        })
    }

    fn clear(&mut self) {
        self.window.clear();
    }
}

/// What the inspector shows of one creature.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    pub id: u64,
    pub species: u32,
    pub type_name: String,
    /// Its type's ancestors' names, parent first.
    pub lineage: Vec<String>,
    /// The mutations that made its type from the parent type.
    pub mutations: Vec<String>,
    /// Steps it has been integrated (its age).
    pub age: u64,
    /// Captures it made while the window was open.
    pub captures: u64,
    /// Captures made by creatures of its type (the world's count).
    pub type_captures: u64,
    /// Creatures of its type alive.
    pub type_alive: u64,
    /// Mean speed over its life, world units per 1,000 steps.
    pub speed: f64,
    pub points: usize,
    pub segments: usize,
    /// One line per sensor: its segment, radius, what it senses and what it drives.
    pub sensors: Vec<String>,
    /// Its heart, wrapped.
    pub heart: DVec2,
    /// Its energy, under the energy model.
    pub energy: Option<f64>,
}

/// A world in a window.
pub struct Session {
    pub source: Source,
    pub sim: Simulation,
    threads: usize,
    pub trails: Trails,
    pub census: Census,
    pub rates: Rates,
}

impl Session {
    /// Opens `source` on `threads` threads (0: all cores) and makes it a host app's world: its
    /// `Update` schedule runs [`drive_simulation`], which steps the simulation
    /// [`SimulationDriver::steps_per_run`] times per update.
    pub fn new(source: Source, threads: usize) -> Result<Session> {
        let sim = Self::host(&source, threads)?;
        let mut session = Session {
            source,
            sim,
            threads,
            trails: Trails::default(),
            census: Census::default(),
            rates: Rates::default(),
        };
        session.sample();
        Ok(session)
    }

    fn host(source: &Source, threads: usize) -> Result<Simulation> {
        let mut sim = source.build()?;
        sim.set_threads(threads);
        let app = sim.app_mut();
        app.insert_resource(SimulationDriver {
            paused: true,
            steps_per_run: 1,
        })
        .init_resource::<CaptureTally>()
        .add_systems(Update, drive_simulation);
        if app.world().contains_resource::<Messages<Capture>>() {
            app.add_systems(
                SimulationStep,
                tally_captures
                    .after(StickyFeetSystems::Capture)
                    .before(StickyFeetSystems::Reproduction),
            );
        }
        Ok(sim)
    }

    /// Back to the world as it was opened (`i`).
    pub fn reset(&mut self) -> Result<()> {
        self.sim = Self::host(&self.source, self.threads)?;
        self.trails = Trails::default();
        self.census = Census::default();
        self.rates.clear();
        self.sample();
        Ok(())
    }

    /// The step the world is at.
    pub fn step(&self) -> u64 {
        self.sim.steps_done()
    }

    /// Runs `n` steps through the host schedule (one `App::update`); stops early at a fault of
    /// the stability guard. Returns the steps taken.
    pub fn advance(&mut self, n: u32) -> u64 {
        if n == 0 || self.sim.instability().is_some() {
            return 0;
        }
        let before = self.step();
        let app = self.sim.app_mut();
        *app.world_mut().resource_mut::<SimulationDriver>() = SimulationDriver {
            paused: false,
            steps_per_run: n,
        };
        app.update();
        app.world_mut().resource_mut::<SimulationDriver>().paused = true;
        self.sample();
        self.step() - before
    }

    /// Notes the rates, the trails and the census at the current step.
    fn sample(&mut self) {
        let step = self.step();
        let captures = self.captures();
        self.rates.note(Instant::now(), step, captures);
        let hearts = self.hearts();
        self.trails.sample(step, &hearts);
        let world = self.sim.world();
        if let Some(types) = world.get_resource::<TypeRegistry>() {
            self.census.sample(step, types);
        }
    }

    /// Captures in the world so far.
    pub fn captures(&self) -> u64 {
        EvolutionCounters::of(self.sim.world()).captures
    }

    /// Captures made while the window was open.
    pub fn tallied(&self) -> &CaptureTally {
        self.sim
            .world()
            .get_resource::<CaptureTally>()
            .expect("the session inserts the tally")
    }

    pub fn torus(&self) -> Torus {
        self.sim
            .world()
            .get_resource::<Torus>()
            .copied()
            .unwrap_or_default()
    }

    /// Every creature's id and heart (wrapped), by id.
    pub fn hearts(&mut self) -> Vec<(u64, DVec2)> {
        let world = self.sim.world_mut();
        let mut q = world.query::<(&Creature, &Points, &Organs)>();
        let mut v: Vec<(u64, DVec2)> = q
            .iter(world)
            .filter_map(|(c, p, o)| {
                let h = p.0.get(usize::from(o.heart.unwrap_or(0)))?;
                Some((c.id, h.position))
            })
            .collect();
        v.sort_by_key(|h| h.0);
        v
    }

    /// The creature whose heart is nearest `at` (minimum image), if within `radius`.
    pub fn pick(&mut self, at: DVec2, radius: f64) -> Option<u64> {
        let torus = self.torus();
        self.hearts()
            .into_iter()
            .map(|(id, h)| (id, torus.minimum_image(h - at).length()))
            .filter(|&(_, d)| d <= radius)
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map(|(id, _)| id)
    }

    fn entity_of(&mut self, id: u64) -> Option<Entity> {
        let world = self.sim.world_mut();
        let mut q = world.query::<(Entity, &Creature)>();
        q.iter(world).find(|(_, c)| c.id == id).map(|(e, _)| e)
    }

    /// What the inspector shows of creature `id`, if it is alive.
    pub fn inspect(&mut self, id: u64) -> Option<Inspection> {
        let entity = self.entity_of(id)?;
        let captures = self.tallied().by_predator.get(&id).copied().unwrap_or(0);
        let world = self.sim.world();
        let e = world.get_entity(entity).ok()?;
        let creature = e.get::<Creature>()?.clone();
        let points = e.get::<Points>()?;
        let organs = e.get::<Organs>().copied().unwrap_or_default();
        let segments = e.get::<Segments>().map_or(0, |s| s.0.len());
        let travel = e.get::<Travel>().copied().unwrap_or_default();
        let energy = e.get::<crate::evolution::energy::Energy>().map(|e| e.value);
        let sensors = e.get::<Sensors>().map_or_else(Vec::new, |s| {
            s.0.iter()
                .enumerate()
                .filter_map(|(k, x)| x.map(|x| (k, x)))
                .map(|(k, x)| {
                    let drives: Vec<String> = x
                        .drives()
                        .filter(|m| m.strength != 0.0)
                        .map(|m| format!("{:?} {:+.3}", m.target, m.strength))
                        .collect();
                    format!(
                        "segment {k}: senses {:?} within {:.2}{}",
                        x.senses,
                        x.radius,
                        if drives.is_empty() {
                            ", drives nothing".to_string()
                        } else {
                            format!(", drives {}", drives.join(", "))
                        }
                    )
                })
                .collect()
        });
        let types = world.get_resource::<TypeRegistry>()?;
        let info = types.types.get(&creature.species);
        let mut lineage = Vec::new();
        let mut parent = info.and_then(|t| t.parent);
        while let Some(p) = parent {
            lineage.push(types.name(p).to_string());
            parent = types.types.get(&p).and_then(|t| t.parent);
            if lineage.len() > 1_000 {
                break;
            }
        }
        let heart = points
            .0
            .get(usize::from(organs.heart.unwrap_or(0)))
            .map_or(DVec2::ZERO, |p| p.position);
        Some(Inspection {
            id,
            species: creature.species,
            type_name: types.name(creature.species).to_string(),
            lineage,
            mutations: info.map_or_else(Vec::new, |t| t.mutations.clone()),
            age: travel.steps,
            captures,
            type_captures: info.map_or(0, |t| t.captures),
            type_alive: info.map_or(0, |t| t.alive),
            speed: if travel.steps > 0 {
                travel.displacement.length() / travel.steps as f64 * 1_000.0
            } else {
                0.0
            },
            points: points.0.len(),
            segments,
            sensors,
            heart,
            energy,
        })
    }

    /// The energy model's census of the world, if it is under the model.
    pub fn energy(&mut self) -> Option<crate::evolution::energy::EnergyCensus> {
        crate::evolution::energy::EnergyCensus::of(self.sim.world_mut())
    }

    /// The mating rule's totals, if the world is under the rule.
    pub fn mating(&self) -> Option<crate::evolution::mating::MatingCounters> {
        crate::evolution::mating::MatingCounters::of(self.sim.world())
    }

    /// Creature `id`'s body as a creature file (its rest shape), if it is alive.
    pub fn describe(&mut self, id: u64) -> Option<CreatureDesc> {
        let entity = self.entity_of(id)?;
        let world = self.sim.world();
        let species = world.get::<Creature>(entity)?.species;
        let name = world
            .get_resource::<TypeRegistry>()
            .map_or_else(|| format!("creature {id}"), |t| t.name(species).to_string());
        describe_creature(world, entity, &name)
    }

    /// Writes creature `id` as a creature file in `dir` (a new file: `creature_<id>_step_<N>.ron`,
    /// numbered on if taken). Returns its path.
    pub fn export_creature(&mut self, id: u64, dir: &Path) -> Result<PathBuf> {
        let Some(desc) = self.describe(id) else {
            return Err(Error::Usage(format!(
                "creature {id} is no longer alive: select another"
            )));
        };
        let path = fresh_path(dir, &format!("creature_{id}_step_{}", self.step()), "ron")?;
        write_atomic(&path, desc.to_ron().as_bytes())?;
        Ok(path)
    }

    /// Writes the world (`w`): a checkpoint that `run --resume` and `view` take up, and the same
    /// world in the original program's format. Returns the paths written and, when the original's
    /// format cannot hold this world, why (the checkpoint is written in any case).
    pub fn write_world(&mut self, dir: &Path) -> Result<(Vec<PathBuf>, Option<String>)> {
        let (scenario, file) = self.source.scenario();
        let (scenario, file) = (scenario.clone(), file);
        let checkpoint =
            crate::io::checkpoint::Checkpoint::capture(&mut self.sim, &scenario, &file);
        let base = format!("world_step_{:010}", self.step());
        let json = fresh_path(dir, &base, "json")?;
        checkpoint.save(&json)?;
        let mut written = vec![json.clone()];
        match crate::io::import::export_original(&json) {
            Ok((original, note)) => {
                let txt = json.with_extension("txt");
                write_atomic(&txt, original.write().as_bytes())?;
                written.push(txt);
                Ok((written, note))
            }
            Err(e) => Ok((written, Some(format!("not in the original's format: {e}")))),
        }
    }

    /// Reads the creatures of a creature file (`.ron`) or an original-format file into the
    /// world, each at a random free place (`r`). Returns how many were placed and how many found
    /// no place.
    pub fn read_creatures(&mut self, path: &Path) -> Result<(usize, usize)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
        let bodies: Vec<CreatureDesc> = if OriginalFile::recognise(&text) {
            OriginalFile::parse(&text, path)?
                .bodies()
                .map(|(_, d)| d)
                .collect()
        } else {
            vec![CreatureDesc::from_ron(&text, path)?]
        };
        let step = self.step();
        let (mut placed, mut failed) = (0, 0);
        for desc in &bodies {
            let species = {
                let world = self.sim.world_mut();
                world.resource_mut::<TypeRegistry>().found(desc, step)
            };
            if self
                .sim
                .place(desc, Placement::Random { tries: 200 }, species)
                .is_some()
            {
                placed += 1;
            } else {
                failed += 1;
            }
        }
        self.sample();
        Ok((placed, failed))
    }
}

/// `dir/base.ext`, or `dir/base-2.ext`, … : a name no file has yet (nothing is overwritten).
pub fn fresh_path(dir: &Path, base: &str, ext: &str) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    let mut path = dir.join(format!("{base}.{ext}"));
    let mut k = 2;
    while path.exists() {
        path = dir.join(format!("{base}-{k}.{ext}"));
        k += 1;
    }
    Ok(path)
}
