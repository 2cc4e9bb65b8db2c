//! Checkpoints taken of a running world, and worlds restored from them: what makes a resumed
//! run give the same bits as a straight one. The file itself is [`crate::io::checkpoint`].

use bevy_ecs::prelude::*;

use crate::base::clock::SimClock;
use crate::base::rng::SimRng;
use crate::body::hinge::Hinges;
use crate::body::{
    BodyBundle, Creature, Frictions, Organs, PointMass, Points, Segments, SensorReading,
    SensorReadings, Sensors, Springs, Travel,
};
use crate::evolution::energy::{Energy, EnergyCounters};
use crate::evolution::mating::MatingCounters;
use crate::evolution::reproduction::EvolutionCounters;
use crate::evolution::spawn::CreatureIds;
use crate::evolution::species::TypeRegistry;
use crate::io::checkpoint::{
    Checkpoint, FORMAT, SavedCreature, SavedPoint, SavedSegment, SavedStages,
};
use crate::io::scenario::Scenario;
use crate::sim::headless::{Simulation, Stages};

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
            let organs = entity.get::<Organs>().copied().unwrap_or_default();
            let frictions = entity.get::<Frictions>().map_or(&[][..], |f| &f.0);
            let points: Vec<SavedPoint> = entity
                .get::<Points>()
                .map_or(&[][..], |p| &p.0)
                .iter()
                .enumerate()
                .map(|(i, p)| SavedPoint {
                    point: PointMass::of(i, p, frictions.get(i).copied().unwrap_or(0.0)),
                    heart: organs.heart == Some(i as u16),
                    mouth: organs.mouth == Some(i as u16),
                })
                .collect();
            let springs = entity.get::<Springs>().map_or(&[][..], |s| &s.0);
            let sensors = entity.get::<Sensors>().map_or(&[][..], |s| &s.0);
            let readings = entity.get::<SensorReadings>().map_or(&[][..], |s| &s.0);
            let segments = entity
                .get::<Segments>()
                .map_or(&[][..], |s| &s.0)
                .iter()
                .enumerate()
                .map(|(k, segment)| SavedSegment {
                    segment: *segment,
                    drive: springs.get(k).map(|s| s.drive).unwrap_or_default(),
                    sensor: sensors.get(k).copied().flatten().map(|x| {
                        let value = readings.get(k).copied().unwrap_or(0.0);
                        (x, SensorReading { value })
                    }),
                })
                .collect();
            creatures.push(SavedCreature {
                id: c.id,
                species: c.species,
                travel,
                points,
                segments,
                energy: entity.get::<Energy>().map(|e| e.value),
                hinges: entity
                    .get::<Hinges>()
                    .map_or_else(Vec::new, |h| h.0.clone()),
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
            type_count: Some(world.resource::<TypeRegistry>().count()),
            creatures,
            numerics: world
                .get_resource::<crate::dynamics::numerics::NumericsRecord>()
                .map(|r| Box::new(*r)),
            energy: EnergyCounters::of(world).map(Box::new),
            mating: MatingCounters::of(world).map(Box::new),
            tables: None,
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
        // A format-1 checkpoint holds every type that ever lived: the types nothing keeps
        // leave at once (dropped: a run resumed from it writes types.csv from here on).
        let mut types = TypeRegistry::from_table(
            self.types.clone(),
            self.type_count.unwrap_or(self.types.len() as u32),
        );
        let indices: Vec<u32> = types.types.keys().rev().copied().collect();
        for i in indices {
            types.release(i, self.step);
        }
        world.insert_resource(types);
        if world.contains_resource::<EvolutionCounters>() {
            world.insert_resource(self.counters);
        }
        for c in &self.creatures {
            let entity = spawn_saved(world, c);
            if let (Some(value), Some(mut energy)) = (c.energy, world.get_mut::<Energy>(entity)) {
                energy.value = value;
            }
        }
        if let (Some(counters), true) = (
            self.energy.as_deref(),
            world.contains_resource::<EnergyCounters>(),
        ) {
            world.insert_resource(*counters);
        }
        if let (Some(counters), true) = (
            self.mating.as_deref(),
            world.contains_resource::<MatingCounters>(),
        ) {
            world.insert_resource(*counters);
        }
        // A checkpoint from before the record (format 1 or 2): kept from here on.
        world.insert_resource(self.numerics.as_deref().copied().unwrap_or(
            crate::dynamics::numerics::NumericsRecord {
                since: self.step,
                ..Default::default()
            },
        ));
        sim
    }
}

fn spawn_saved(world: &mut World, c: &SavedCreature) -> Entity {
    let index = |f: fn(&SavedPoint) -> bool| c.points.iter().position(f).map(|i| i as u16);
    let mut entity = world.spawn(BodyBundle::new(
        Creature {
            id: c.id,
            species: c.species,
        },
        c.travel,
        c.points.iter().map(|p| p.point.state()).collect(),
        c.points.iter().map(|p| p.point.friction).collect(),
        c.segments.iter().map(|s| s.segment).collect(),
        c.segments.iter().map(|s| s.drive),
        c.segments.iter().map(|s| s.sensor.map(|x| x.0)).collect(),
        c.segments
            .iter()
            .map(|s| s.sensor.map_or(0.0, |x| x.1.value))
            .collect(),
        Organs {
            heart: index(|p| p.heart),
            mouth: index(|p| p.mouth),
        },
    ));
    if !c.hinges.is_empty() {
        entity.insert(Hinges(c.hinges.clone()));
    }
    entity.id()
}
