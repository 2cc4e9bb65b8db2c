//! Checkpoints: the whole state of a world — every point's position, previous position,
//! velocity and friction, every segment's drive and sensor reading, the clock, the random
//! generator, the creature types and counters, and the scenario itself — so that a run resumed
//! from one continues exactly, bit for bit, as if it had never stopped.
//!
//! Stored as JSON (every `f64` written in its shortest exact form and read back to the same bits).

use std::path::Path;

use bevy_ecs::prelude::*;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::body::{
    Creature, Heart, Mouth, PointMass, PointOf, Points, Segment, SegmentDrive, SegmentOf, Segments,
    Sensor, SensorReading, Travel,
};
use crate::clock::SimClock;
use crate::error::{Error, Result};
use crate::headless::{Simulation, Stages};
use crate::reproduction::EvolutionCounters;
use crate::rng::SimRng;
use crate::scenario::Scenario;
use crate::spawn::CreatureIds;
use crate::species::{TypeInfo, TypeRegistry};

/// Format version of checkpoint files; a file of another version is refused.
pub const FORMAT: u32 = 1;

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
    pub types: Vec<TypeInfo>,
    pub creatures: Vec<SavedCreature>,
}

/// [`Stages`] as saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SavedStages {
    pub oscillation: bool,
    pub friction: bool,
    pub sensing: bool,
    pub capture: bool,
    pub reproduction: bool,
}

impl From<Stages> for SavedStages {
    fn from(s: Stages) -> Self {
        SavedStages {
            oscillation: s.oscillation,
            friction: s.friction,
            sensing: s.sensing,
            capture: s.capture,
            reproduction: s.reproduction,
        }
    }
}

impl From<SavedStages> for Stages {
    fn from(s: SavedStages) -> Self {
        Stages {
            oscillation: s.oscillation,
            friction: s.friction,
            sensing: s.sensing,
            capture: s.capture,
            reproduction: s.reproduction,
        }
    }
}

/// One creature with all its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedCreature {
    pub id: u64,
    pub species: u32,
    pub travel: Travel,
    pub points: Vec<SavedPoint>,
    pub segments: Vec<SavedSegment>,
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
    /// Captures the whole state of `sim`.
    pub fn capture(sim: &mut Simulation, scenario: &Scenario, scenario_file: &str) -> Checkpoint {
        let step = sim.steps_done();
        let stages = sim.stages().into();
        let initial_placement_failures = sim.placement_failures;
        let mut creatures = Vec::new();
        for (e, c) in sim.creatures() {
            let world = sim.world();
            let Ok(entity) = world.get_entity(e) else {
                continue;
            };
            let travel = entity.get::<Travel>().copied().unwrap_or_default();
            let mut points: Vec<SavedPoint> = entity
                .get::<Points>()
                .map(|p| p.entities())
                .unwrap_or_default()
                .iter()
                .filter_map(|&p| {
                    let part = world.get_entity(p).ok()?;
                    Some(SavedPoint {
                        point: *part.get::<PointMass>()?,
                        heart: part.contains::<Heart>(),
                        mouth: part.contains::<Mouth>(),
                    })
                })
                .collect();
            points.sort_by_key(|p| p.point.index);
            let segments = entity
                .get::<Segments>()
                .map(|s| s.entities())
                .unwrap_or_default()
                .iter()
                .filter_map(|&s| {
                    let part = world.get_entity(s).ok()?;
                    Some(SavedSegment {
                        segment: *part.get::<Segment>()?,
                        drive: part.get::<SegmentDrive>().copied().unwrap_or_default(),
                        sensor: part.get::<Sensor>().map(|x| {
                            (*x, part.get::<SensorReading>().copied().unwrap_or_default())
                        }),
                    })
                })
                .collect();
            creatures.push(SavedCreature {
                id: c.id,
                species: c.species,
                travel,
                points,
                segments,
            });
        }
        let world = sim.world();
        Checkpoint {
            format: FORMAT,
            version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.clone(),
            scenario_file: scenario_file.to_string(),
            stages,
            step,
            rng: world.resource::<SimRng>().0.clone(),
            next_id: world.get_resource::<CreatureIds>().map_or(0, |c| c.next),
            initial_placement_failures,
            counters: EvolutionCounters::of(world),
            types: world.resource::<TypeRegistry>().types.clone(),
            creatures,
        }
    }

    /// The world this checkpoint holds, ready to step on.
    pub fn restore(&self) -> Simulation {
        let s = &self.scenario;
        let evolution = s.evolution.unwrap_or_default();
        let mut sim =
            Simulation::with_evolution(s.world, s.physics, &evolution, s.seed, self.stages.into());
        sim.placement_failures = self.initial_placement_failures;
        let world = sim.world_mut();
        world.resource_mut::<SimClock>().step = self.step;
        world.insert_resource(SimRng(self.rng.clone()));
        world.insert_resource(CreatureIds { next: self.next_id });
        world.insert_resource(TypeRegistry {
            types: self.types.clone(),
        });
        if world.contains_resource::<EvolutionCounters>() {
            world.insert_resource(self.counters);
        }
        for c in &self.creatures {
            spawn_saved(world, c);
        }
        sim
    }

    /// Writes the checkpoint to `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec(self)
            .map_err(|e| Error::Usage(format!("cannot encode a checkpoint: {e}")))?;
        crate::output::write_atomic(path, &json)
    }

    /// Reads a checkpoint, refusing one of another format version.
    pub fn load(path: &Path) -> Result<Checkpoint> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::io(path, "read the checkpoint", e))?;
        #[derive(Deserialize)]
        struct Header {
            format: Option<u32>,
        }
        let header: Header = serde_json::from_str(&text).map_err(|e| {
            Error::input(
                path,
                Some((e.line(), e.column())),
                format!("not a checkpoint: {e}"),
            )
        })?;
        if header.format != Some(FORMAT) {
            return Err(Error::input(
                path,
                None,
                format!(
                    "checkpoint format {:?}, but this program reads format {FORMAT}: resume it with the version that wrote it",
                    header.format
                ),
            ));
        }
        serde_json::from_str(&text).map_err(|e| {
            Error::input(
                path,
                Some((e.line(), e.column())),
                format!("damaged checkpoint: {e}"),
            )
        })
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
        if header.format != Some(FORMAT) {
            return Err(Error::input(
                path,
                None,
                format!(
                    "checkpoint format {:?}, but this program reads format {FORMAT}: resume it with the version that wrote it",
                    header.format
                ),
            ));
        }
        serde_json::from_str(text).map_err(|e| {
            Error::input(
                path,
                Some((e.line(), e.column())),
                format!("damaged checkpoint: {e}"),
            )
        })
    }
}

fn spawn_saved(world: &mut World, c: &SavedCreature) -> Entity {
    let creature = world
        .spawn((
            Creature {
                id: c.id,
                species: c.species,
            },
            c.travel,
        ))
        .id();
    for p in &c.points {
        let mut e = world.spawn((PointOf(creature), p.point));
        if p.heart {
            e.insert(Heart);
        }
        if p.mouth {
            e.insert(Mouth);
        }
    }
    for s in &c.segments {
        let mut e = world.spawn((SegmentOf(creature), s.segment, s.drive));
        if let Some((sensor, reading)) = s.sensor {
            e.insert((sensor, reading));
        }
    }
    creature
}

impl SavedCreature {
    /// Its body as a description: current positions (unwrapped next to point 0), segments and
    /// sensors, mouth and heart.
    pub fn describe(
        &self,
        physics: &crate::physics::Physics,
        torus: &crate::torus::Torus,
    ) -> crate::creature::CreatureDesc {
        use crate::creature::{CreatureDesc, PointDesc, SegmentDesc};
        let origin = self
            .points
            .first()
            .map_or(glam::DVec2::ZERO, |p| p.point.position);
        CreatureDesc {
            name: String::new(),
            points: self
                .points
                .iter()
                .map(|p| {
                    let q = origin + torus.minimum_image(p.point.position - origin);
                    PointDesc {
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
