//! A world as a picture sees it: each creature's points (wrapped positions and stickiness), its
//! segments, heart, mouth and sensors, and optionally the trails its heart left. Built from a
//! checkpoint, from a frame of a run's `positions.csv`, or from a live ECS world; drawn by
//! [`crate::pictures::render`].

use std::path::Path;

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::clock::SimClock;
use crate::base::error::{Error, Result};
use crate::base::torus::Torus;
use crate::body::{Creature, Frictions, Organs, Points, Segments, Sensor, Sensors};
use crate::evolution::species::{TypeRegistry, TypeTable};
use crate::io::checkpoint::Checkpoint;
use crate::io::recording::{Frame, RunFolder};

/// A sensor as drawn: where it looks and how far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSensor {
    /// The segment that carries it (index into [`SceneCreature::segments`]).
    pub segment: usize,
    pub sensor: Sensor,
}

impl SceneSensor {
    /// Whether the sensor can ever fire (radius and strength not 0).
    pub fn live(&self) -> bool {
        self.sensor.can_fire()
    }
}

/// One creature as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneCreature {
    pub id: u64,
    pub species: u32,
    /// Wrapped positions, by point index.
    pub points: Vec<DVec2>,
    /// Friction accumulation f_i ∈ [0, 1] by point index (1: fully sticky).
    pub friction: Vec<f64>,
    pub heart: usize,
    pub mouth: Option<usize>,
    /// Point index pairs.
    pub segments: Vec<(usize, usize)>,
    pub sensors: Vec<SceneSensor>,
}

impl SceneCreature {
    /// The points unwrapped next to point 0 (each by the minimum image), so a body that straddles
    /// the seam is one shape, partly outside the world.
    pub fn unwrapped(&self, torus: &Torus) -> Vec<DVec2> {
        let Some(&origin) = self.points.first() else {
            return Vec::new();
        };
        self.points
            .iter()
            .map(|&p| origin + torus.minimum_image(p - origin))
            .collect()
    }
}

/// A creature's heart over the recorded frames up to the scene's step, oldest first (wrapped).
#[derive(Debug, Clone, PartialEq)]
pub struct Trail {
    pub species: u32,
    pub path: Vec<DVec2>,
}

/// A world at one step, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub torus: Torus,
    pub step: u64,
    pub creatures: Vec<SceneCreature>,
    /// The types, by index (for colours: food types, bodies without a mouth, are grey).
    pub types: TypeTable,
    pub trails: Vec<Trail>,
}

fn sensors_of(desc: &crate::body::creature::CreatureDesc) -> Vec<SceneSensor> {
    desc.segments
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            s.sensor.as_ref().map(|x| SceneSensor {
                segment: k,
                sensor: Sensor::from(x),
            })
        })
        .collect()
}

impl Scene {
    /// Whether type `t` is a food type (no mouth).
    pub fn is_food(&self, t: u32) -> bool {
        self.types
            .get(&t)
            .and_then(|t| t.description.as_ref())
            .is_some_and(|d| d.mouth.is_none())
    }

    /// The world a checkpoint holds.
    pub fn from_checkpoint(cp: &Checkpoint) -> Scene {
        let creatures = cp
            .creatures
            .iter()
            .map(|c| SceneCreature {
                id: c.id,
                species: c.species,
                points: c.points.iter().map(|p| p.point.position).collect(),
                friction: c.points.iter().map(|p| p.point.friction).collect(),
                heart: c.points.iter().position(|p| p.heart).unwrap_or(0),
                mouth: c.points.iter().position(|p| p.mouth),
                segments: c
                    .segments
                    .iter()
                    .map(|s| (s.segment.a as usize, s.segment.b as usize))
                    .collect(),
                sensors: c
                    .segments
                    .iter()
                    .enumerate()
                    .filter_map(|(k, s)| {
                        s.sensor
                            .map(|(sensor, _)| SceneSensor { segment: k, sensor })
                    })
                    .collect(),
            })
            .collect();
        Scene {
            torus: cp.scenario.world,
            step: cp.step,
            creatures,
            types: cp.types.clone(),
            trails: Vec::new(),
        }
    }

    /// A recorded frame; each creature's segments, heart, mouth and sensors are its type's.
    pub fn from_frame(frame: &Frame, types: &TypeTable, torus: Torus) -> Scene {
        let creatures = frame
            .creatures
            .iter()
            .map(|c| {
                let desc = types.get(&c.species).and_then(|t| t.description.as_ref());
                let n = c.points.len();
                SceneCreature {
                    id: c.id,
                    species: c.species,
                    points: c.points.iter().map(|p| p.position).collect(),
                    friction: c.points.iter().map(|p| p.friction).collect(),
                    heart: desc.map_or(0, |d| d.heart as usize),
                    mouth: desc.and_then(|d| d.mouth.map(usize::from)),
                    segments: desc.map_or_else(Vec::new, |d| {
                        d.segments
                            .iter()
                            .map(|s| (s.a as usize, s.b as usize))
                            .filter(|&(a, b)| a < n && b < n)
                            .collect()
                    }),
                    sensors: desc.map_or_else(Vec::new, sensors_of),
                }
            })
            .collect();
        Scene {
            torus,
            step: frame.step,
            creatures,
            types: types.clone(),
            trails: Vec::new(),
        }
    }

    /// A live world: every entity with a [`Creature`], its parts and the [`TypeRegistry`].
    pub fn from_world(world: &mut World) -> Scene {
        let torus = world.get_resource::<Torus>().copied().unwrap_or_default();
        let step = world.get_resource::<SimClock>().map_or(0, |c| c.step);
        let types = world
            .get_resource::<TypeRegistry>()
            .map_or_else(TypeTable::new, |t| t.types.clone());
        let mut q = world.query::<(&Creature, &Points, &Frictions, &Organs, &Segments, &Sensors)>();
        let mut creatures: Vec<SceneCreature> = q
            .iter(world)
            .map(
                |(c, points, frictions, organs, segments, sensors)| SceneCreature {
                    id: c.id,
                    species: c.species,
                    points: points.0.iter().map(|p| p.position).collect(),
                    friction: frictions.0.to_vec(),
                    heart: organs.heart.map_or(0, usize::from),
                    mouth: organs.mouth.map(usize::from),
                    segments: segments
                        .0
                        .iter()
                        .map(|s| (s.a as usize, s.b as usize))
                        .collect(),
                    sensors: sensors
                        .0
                        .iter()
                        .enumerate()
                        .filter_map(|(k, x)| x.map(|sensor| SceneSensor { segment: k, sensor }))
                        .collect(),
                },
            )
            .collect();
        creatures.sort_by_key(|c| c.id);
        Scene {
            torus,
            step,
            creatures,
            types,
            trails: Vec::new(),
        }
    }

    /// Adds, for every creature in the scene, the path of its heart over `frames` (those at or
    /// before the scene's step; the last `length` of them).
    pub fn add_trails(&mut self, frames: &[Frame], length: usize) {
        let upto = frames.partition_point(|f| f.step <= self.step);
        let from = upto.saturating_sub(length);
        let window = &frames[from..upto];
        self.trails = self
            .creatures
            .iter()
            .filter_map(|c| {
                let path: Vec<DVec2> = window
                    .iter()
                    .filter_map(|f| {
                        let k = f.creatures.binary_search_by_key(&c.id, |r| r.id).ok()?;
                        f.creatures[k].points.get(c.heart).map(|p| p.position)
                    })
                    .collect();
                (path.len() >= 2).then_some(Trail {
                    species: c.species,
                    path,
                })
            })
            .collect();
    }

    /// The scene `stickyfeet render PATH --step N` draws. `path` is a checkpoint (`.json`) or a
    /// run folder: its `positions.csv` frame at `step` (default: the last), or if it recorded no
    /// positions at that step, its checkpoint there. With `trail` > 0, the trails of the last
    /// `trail` recorded frames (when the run recorded positions).
    pub fn load(path: &Path, step: Option<u64>, trail: usize) -> Result<Scene> {
        if path.is_file() {
            let cp = Checkpoint::load(path)?;
            if let Some(s) = step
                && s != cp.step
            {
                return Err(Error::Usage(format!(
                    "{}: this checkpoint holds step {}, not {s}",
                    path.display(),
                    cp.step
                )));
            }
            let mut scene = Scene::from_checkpoint(&cp);
            // A checkpoint inside a run folder that recorded positions has trails too.
            if trail > 0
                && let Some(run) = path.parent().and_then(Path::parent)
                && let Ok(run) = RunFolder::open(run)
                && let Ok(Some(frames)) = run.positions()
            {
                scene.add_trails(&frames, trail);
            }
            return Ok(scene);
        }
        let run = RunFolder::open(path)?;
        let frames = run.positions()?;
        if let Some(frames) = &frames {
            let frame = match step {
                None => frames.last(),
                Some(s) => frames.iter().find(|f| f.step == s),
            };
            if let Some(frame) = frame {
                let mut scene = Scene::from_frame(frame, &run.types, run.torus);
                if trail > 0 {
                    scene.add_trails(frames, trail);
                }
                return Ok(scene);
            }
        }
        let checkpoints = run.checkpoints();
        let chosen = match step {
            None => checkpoints.last(),
            Some(s) => checkpoints.iter().find(|(k, _)| *k == s),
        };
        if let Some((_, cp)) = chosen {
            let mut scene = Scene::from_checkpoint(&Checkpoint::load(cp)?);
            if let Some(frames) = &frames
                && trail > 0
            {
                scene.add_trails(frames, trail);
            }
            return Ok(scene);
        }
        let recorded = frames
            .as_ref()
            .filter(|f| !f.is_empty())
            .map(|f| {
                format!(
                    "positions.csv holds steps {} to {} ({} frames)",
                    f[0].step,
                    f[f.len() - 1].step,
                    f.len()
                )
            })
            .unwrap_or_else(|| "it recorded no positions (run it with --record-every K)".into());
        let cps = if checkpoints.is_empty() {
            "no checkpoints".to_string()
        } else {
            let steps: Vec<String> = checkpoints.iter().map(|(s, _)| s.to_string()).collect();
            format!("checkpoints at steps {}", steps.join(", "))
        };
        Err(Error::Usage(format!(
            "{}: nothing to draw{}: {recorded}; {cps}",
            path.display(),
            step.map_or(String::new(), |s| format!(" at step {s}")),
        )))
    }
}
