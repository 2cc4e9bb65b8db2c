//! The headless runner: a world and its step schedule, run back to back as fast as the machine
//! allows, with no real-time pacing.

use bevy_app::{App, PluginGroup, PluginGroupBuilder};
use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::Serialize;

use crate::base::clock::SimClock;
use crate::base::labels::PhysicsPass;
use crate::base::physics::Physics;
use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::body::{Creature, Frictions, PointMass, Points, Segments, Travel};
use crate::dynamics::plugin::FrictionPlugin;
use crate::dynamics::plugin::OscillationPlugin;
use crate::evolution::grid::HeartRadius;
use crate::evolution::placement::{Occupancy, Placement, TorusBox};
use crate::evolution::plugin::CapturePlugin;
use crate::evolution::plugin::ReproductionPlugin;
use crate::evolution::plugin::SensingPlugin;
use crate::evolution::plugin::{ContestPlugin, TournamentPlugin};
use crate::evolution::spawn::{Pose, spawn_creature};
use crate::evolution::species::TypeRegistry;
use crate::io::population::LoadedScenario;
use crate::io::scenario::{Evolution, Rule};
use crate::sim::plugin::StickyFeetPlugins;

/// Which optional stages a world runs. Integration always runs; the grid is rebuilt when
/// sensing or capture runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Stages {
    /// Needed when any segment oscillates (amplitude ≠ 0), switches friction (m_k ≠ 0), or may
    /// come to through a sensor or a mutation.
    pub oscillation: bool,
    /// Needed when k_f ≠ 0 and any segment switches friction or may come to.
    pub friction: bool,
    /// Needed when any sensor can fire and change its segment, now or after a mutation.
    pub sensing: bool,
    /// Needed when the scenario evolves and some creature has a mouth.
    pub capture: bool,
    /// Needed with capture: what a capture does.
    pub reproduction: bool,
}

impl Stages {
    /// Every stage.
    pub const ALL: Stages = Stages {
        oscillation: true,
        friction: true,
        sensing: true,
        capture: true,
        reproduction: true,
    };

    /// Only the physics stages (no grid, sensing, capture or reproduction).
    pub const PHYSICS: Stages = Stages {
        oscillation: true,
        friction: true,
        sensing: false,
        capture: false,
        reproduction: false,
    };

    /// Only the stages these bodies under these physics and evolution rules can use: a stage
    /// whose every effect is zero is left out of the schedule.
    pub fn needed_by<'a>(
        physics: &Physics,
        evolution: Option<&Evolution>,
        bodies: impl IntoIterator<Item = &'a CreatureDesc>,
    ) -> Stages {
        let mut oscillates = false;
        let mut sticks = false;
        let mut senses = false;
        let mut mouths = false;
        for b in bodies {
            mouths |= b.mouth.is_some();
            for s in &b.segments {
                oscillates |= s.amplitude != 0.0;
                sticks |= s.friction != 0.0;
                senses |= s.sensor.as_ref().is_some_and(|x| x.can_fire());
            }
        }
        let capture = evolution.is_some() && mouths;
        // Only the lone-ancestor rule copies with mutation; contests and tournaments never do.
        let mutates = capture
            && evolution.is_some_and(|e| {
                e.rule == Rule::LoneAncestor && e.reproduction.mutation_probability > 0.0
            });
        let sensing = senses || mutates;
        Stages {
            oscillation: oscillates || sticks || sensing,
            friction: physics.friction != 0.0 && (sticks || sensing),
            sensing,
            capture,
            reproduction: capture,
        }
    }

    /// Names of the stages that run, in step order.
    pub fn names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.oscillation {
            names.push("oscillation");
        }
        if self.friction {
            names.push("friction_accumulation");
        }
        names.push("integration");
        if self.sensing || self.capture {
            names.push("grid_rebuild");
        }
        if self.sensing {
            names.push("sensing");
        }
        if self.capture {
            names.push("capture");
        }
        if self.reproduction {
            names.push("reproduction");
        }
        names
    }
}

/// The creature type of each population key: the first group with a key founds its type, later
/// ones share it. One hash lookup per group, so a population of many entries is placed in time
/// linear in their number.
#[derive(Debug, Clone)]
pub struct TypeKeys<K> {
    types: std::collections::HashMap<K, u32>,
}

impl<K> Default for TypeKeys<K> {
    fn default() -> Self {
        TypeKeys {
            types: std::collections::HashMap::new(),
        }
    }
}

impl<K: std::hash::Hash + Eq> TypeKeys<K> {
    /// The type of `key`: the one `found` makes the first time the key is seen.
    pub fn type_of(&mut self, key: K, found: impl FnOnce() -> u32) -> u32 {
        *self.types.entry(key).or_insert_with(found)
    }
}

/// How a headless world is put together beyond its settings: how its physics stages run, and
/// any change to the plugin group (a stage replaced, say: `|p|
/// p.disable::<FrictionPlugin>().add(MyFriction)`).
#[derive(Debug, Clone, Copy)]
pub struct Assembly {
    /// The headless runner's default is [`PhysicsPass::Fused`]: it holds no host systems, and
    /// the fused pass is the faster in large worlds (the same bits either way).
    pub pass: PhysicsPass,
    /// Applied to the plugin group last, after the stages the world needs were chosen.
    pub plugins: fn(PluginGroupBuilder) -> PluginGroupBuilder,
}

impl Default for Assembly {
    fn default() -> Self {
        Assembly {
            pass: PhysicsPass::Fused,
            plugins: |p| p,
        }
    }
}

impl Assembly {
    /// The default assembly with the physics stages run as `pass` says.
    pub fn with_pass(pass: PhysicsPass) -> Assembly {
        Assembly {
            pass,
            ..Assembly::default()
        }
    }
}

/// One world, stepped headless.
pub struct Simulation {
    app: App,
    stages: Stages,
    occupancy: Occupancy,
    /// Creatures the initial placement could not fit.
    pub placement_failures: u64,
}

impl Simulation {
    /// An empty world with these settings (the original's evolution settings where the stages
    /// need them).
    pub fn new(torus: Torus, physics: Physics, seed: u64, stages: Stages) -> Simulation {
        Simulation::with_evolution(torus, physics, &Evolution::default(), seed, stages)
    }

    /// An empty world with these settings.
    pub fn with_evolution(
        torus: Torus,
        physics: Physics,
        evolution: &Evolution,
        seed: u64,
        stages: Stages,
    ) -> Simulation {
        Simulation::assembled(torus, physics, evolution, seed, stages, Assembly::default())
    }

    /// An empty world with these settings, put together as `assembly` says.
    pub fn assembled(
        torus: Torus,
        physics: Physics,
        evolution: &Evolution,
        seed: u64,
        stages: Stages,
        assembly: Assembly,
    ) -> Simulation {
        let mut app = App::new();
        app.insert_resource(torus)
            .insert_resource(physics)
            .insert_resource(SimRng::seeded(seed))
            .insert_resource(HeartRadius(evolution.heart_radius))
            .insert_resource(evolution.response())
            .insert_resource(crate::evolution::sensing::SensingWraps(evolution.wraps()))
            .insert_resource(evolution.mutation_rules())
            .insert_resource(evolution.reproduction);
        let mut plugins = StickyFeetPlugins::headless()
            .with_pass(assembly.pass)
            .build();
        if !stages.oscillation {
            plugins = plugins.disable::<OscillationPlugin>();
        }
        if !stages.friction {
            plugins = plugins.disable::<FrictionPlugin>();
        }
        if !stages.sensing {
            plugins = plugins.disable::<SensingPlugin>();
        }
        if !stages.capture {
            plugins = plugins.disable::<CapturePlugin>();
        }
        if !stages.reproduction || evolution.rule != Rule::LoneAncestor {
            plugins = plugins.disable::<ReproductionPlugin>();
        }
        if stages.reproduction {
            match evolution.rule {
                Rule::LoneAncestor => {}
                Rule::Contest => plugins = plugins.add(ContestPlugin),
                Rule::Tournament => plugins = plugins.add(TournamentPlugin),
            }
        }
        if stages.reproduction
            && evolution.rule == Rule::LoneAncestor
            && let Some(model) = evolution.energy
        {
            plugins = plugins.add(crate::evolution::plugin::EnergyPlugin(model));
        }
        if stages.reproduction
            && evolution.rule == Rule::LoneAncestor
            && let Some(rule) = evolution.mating
        {
            plugins = plugins.add(crate::evolution::plugin::MatingPlugin(rule));
        }
        if stages.reproduction && evolution.rule == Rule::LoneAncestor && evolution.torsion {
            plugins = plugins.add(crate::evolution::plugin::TorsionPlugin);
        }
        app.add_plugins((assembly.plugins)(plugins));
        app.finish();
        app.cleanup();
        let mut occupancy = Occupancy::default();
        occupancy.clear(&torus);
        Simulation {
            app,
            stages,
            occupancy,
            placement_failures: 0,
        }
    }

    /// The world a scenario describes, populated, at step 0.
    pub fn from_scenario(loaded: &LoadedScenario) -> Simulation {
        Simulation::from_scenario_with(loaded, Assembly::default())
    }

    /// The world a scenario describes, populated, at step 0, put together as `assembly` says.
    pub fn from_scenario_with(loaded: &LoadedScenario, assembly: Assembly) -> Simulation {
        let s = &loaded.scenario;
        let stages = Stages::needed_by(
            &s.physics,
            s.evolution.as_ref(),
            loaded.groups.iter().map(|g| &g.desc),
        );
        let evolution = s.evolution.unwrap_or_default();
        let mut sim =
            Simulation::assembled(s.world, s.physics, &evolution, s.seed, stages, assembly);
        let mut founded = TypeKeys::default();
        for g in &loaded.groups {
            let species = founded.type_of(g.type_key.as_str(), || sim.found_type(&g.desc));
            for _ in 0..g.count {
                sim.place(&g.desc, g.placement, species);
            }
        }
        sim.prime_sensors();
        sim
    }

    /// Registers a founding creature type with body `desc`; returns its index.
    pub fn found_type(&mut self, desc: &CreatureDesc) -> u32 {
        let step = self.steps_done();
        self.app
            .world_mut()
            .resource_mut::<TypeRegistry>()
            .found(desc, step)
    }

    /// Reads every sensor from the current positions, as the end of a step would, so that the
    /// first step's oscillation already feels what its creatures sense. (Each later step's
    /// sensing stage feeds the step after it.)
    pub fn prime_sensors(&mut self) {
        if self.stages.sensing {
            let world = self.app.world_mut();
            let _ = world.run_system_cached(crate::evolution::grid::rebuild_grids);
            let _ = world.run_system_cached(crate::evolution::sensing::sense);
        }
    }

    /// Places one creature; returns its entity, or `None` (counted in
    /// [`Simulation::placement_failures`]) if a random placement found no clear spot.
    pub fn place(
        &mut self,
        desc: &CreatureDesc,
        placement: Placement,
        species: u32,
    ) -> Option<Entity> {
        let torus = *self.app.world().resource::<Torus>();
        let pose = match placement {
            Placement::AsAuthored => Pose::IDENTITY,
            Placement::At {
                x,
                y,
                angle_degrees,
            } => Pose::centred(desc, DVec2::new(x, y), angle_degrees.to_radians()),
            Placement::Random { tries } => {
                let world = self.app.world_mut();
                let mut rng = world.resource_mut::<SimRng>();
                match self.occupancy.place_randomly(desc, tries, &torus, &mut rng) {
                    Some(pose) => pose,
                    None => {
                        self.placement_failures += 1;
                        return None;
                    }
                }
            }
        };
        if !matches!(placement, Placement::Random { .. }) {
            self.occupancy.insert(TorusBox::of(desc, pose, &torus));
        }
        Some(self.spawn(desc, pose, species))
    }

    /// Spawns a creature in `pose` with no overlap check.
    pub fn spawn(&mut self, desc: &CreatureDesc, pose: Pose, species: u32) -> Entity {
        spawn_creature(self.app.world_mut(), desc, pose, species)
    }

    /// Lets the stages use up to `threads` threads (0: one per core) in worlds large enough
    /// for it to pay; the results are the same bits whatever the number.
    pub fn set_threads(&mut self, threads: usize) {
        self.app
            .world_mut()
            .insert_resource(crate::base::parallel::Parallelism::with_threads(threads));
    }

    /// Runs `n` steps, or fewer if the stability guard stops the world (see
    /// [`Simulation::instability`]).
    pub fn step(&mut self, n: u64) {
        crate::sim::schedule::run_steps(self.app.world_mut(), n);
    }

    /// The check before the first step ([`crate::dynamics::stability::preflight`]): the
    /// creature of lowest id whose stability numbers exceed the integrator's limits at the
    /// substeps it would use, as the guard would report it; `None` if every body is within them.
    pub fn preflight(&mut self) -> Option<crate::dynamics::stability::Unstable> {
        crate::dynamics::stability::preflight(self.app.world_mut())
    }

    /// What the numerics met so far ([`crate::dynamics::numerics::NumericsRecord`]).
    pub fn numerics(&self) -> crate::dynamics::numerics::NumericsRecord {
        self.world()
            .get_resource::<crate::dynamics::numerics::NumericsRecord>()
            .copied()
            .unwrap_or_default()
    }

    /// A step-doubling estimate of the next step of the live creature with a mouth of lowest
    /// id ([`crate::dynamics::numerics::step_doubling`]), added to the world's
    /// [`crate::dynamics::numerics::NumericsRecord`]; the world's state is not changed.
    pub fn estimate_step_error(&mut self) -> Option<crate::dynamics::numerics::StepDoubling> {
        let estimate = crate::dynamics::numerics::step_doubling(self.world_mut())?;
        if let Some(mut record) = self
            .world_mut()
            .get_resource_mut::<crate::dynamics::numerics::NumericsRecord>()
        {
            record.estimate(&estimate);
        }
        Some(estimate)
    }

    /// A note when the splitting would run this world stable but inaccurate (damping too stiff
    /// for its step: see [`crate::dynamics::stability::stiff_damping_note`]).
    pub fn stiff_damping_note(&mut self) -> Option<String> {
        crate::dynamics::stability::stiff_damping_note(self.app.world_mut())
    }

    /// Runs `n` steps; the guard's finding if it stopped the world first.
    pub fn try_step(&mut self, n: u64) -> Result<(), Box<crate::dynamics::stability::Unstable>> {
        self.step(n);
        match self.instability() {
            Some(fault) => Err(Box::new(fault.clone())),
            None => Ok(()),
        }
    }

    /// The systems one step runs, in the order it runs them (each by its function's name, e.g.
    /// `integrate`).
    pub fn system_names(&mut self) -> Vec<String> {
        let world = self.app.world_mut();
        world.schedule_scope(crate::sim::schedule::SimulationStep, |world, schedule| {
            schedule.initialize(world).ok();
            schedule
                .systems()
                .map(|systems| {
                    systems
                        .map(|(_, system)| {
                            let name = system.name().to_string();
                            let short = name.split('<').next().unwrap_or(&name);
                            short.rsplit("::").next().unwrap_or(short).to_string()
                        })
                        .collect()
                })
                .unwrap_or_default()
        })
    }

    /// Which physics stages the body pass runs ([`crate::dynamics::body_pass`]).
    pub fn body_stages(&self) -> crate::base::labels::BodyStages {
        self.app
            .world()
            .get_resource::<crate::base::labels::BodyStages>()
            .copied()
            .unwrap_or_default()
    }

    /// What the stability guard found, if it stopped the world.
    pub fn instability(&self) -> Option<&crate::dynamics::stability::Unstable> {
        self.app
            .world()
            .get_resource::<crate::dynamics::stability::Instability>()
            .and_then(|i| i.0.as_deref())
    }

    /// Steps completed.
    pub fn steps_done(&self) -> u64 {
        self.app.world().resource::<SimClock>().step
    }

    /// The stages this world runs.
    pub fn stages(&self) -> Stages {
        self.stages
    }

    pub fn world(&self) -> &World {
        self.app.world()
    }

    pub fn world_mut(&mut self) -> &mut World {
        self.app.world_mut()
    }

    pub fn app_mut(&mut self) -> &mut App {
        &mut self.app
    }

    /// Creature entities in id order.
    pub fn creatures(&mut self) -> Vec<(Entity, Creature)> {
        let world = self.app.world_mut();
        let mut list: Vec<(Entity, Creature)> = world
            .query::<(Entity, &Creature)>()
            .iter(world)
            .map(|(e, c)| (e, c.clone()))
            .collect();
        list.sort_by_key(|(_, c)| c.id);
        list
    }

    /// The points of creature `entity`, by local index.
    pub fn points_of(&self, entity: Entity) -> Vec<PointMass> {
        let world = self.app.world();
        let frictions = world.get::<Frictions>(entity).map_or(&[][..], |f| &f.0);
        world
            .get::<Points>(entity)
            .map_or(&[][..], |p| &p.0)
            .iter()
            .enumerate()
            .map(|(i, p)| PointMass::of(i, p, frictions.get(i).copied().unwrap_or(0.0)))
            .collect()
    }

    /// A report per creature, in id order.
    pub fn reports(&mut self) -> Vec<CreatureReport> {
        let registry = self.app.world().resource::<TypeRegistry>().clone();
        let torus = *self.app.world().resource::<Torus>();
        self.creatures()
            .into_iter()
            .map(|(e, c)| {
                let world = self.app.world();
                let travel = world.get::<Travel>(e).copied().unwrap_or_default();
                let points = self.points_of(e);
                let segments = world.get::<Segments>(e).map_or(0, |s| s.0.len());
                let centre = centre_of_mass(&points, &torus);
                let distance = travel.displacement.length();
                CreatureReport {
                    id: c.id,
                    r#type: c.species,
                    type_name: registry.name(c.species).to_string(),
                    points: points.len(),
                    segments,
                    centre: [centre.x, centre.y],
                    displacement: [travel.displacement.x, travel.displacement.y],
                    distance,
                    speed_per_1000_steps: if travel.steps > 0 {
                        distance * 1000.0 / travel.steps as f64
                    } else {
                        0.0
                    },
                }
            })
            .collect()
    }

    /// A 64-bit FNV-1a hash of the whole simulated state: step, and for every creature in id
    /// order its id, type, and every point's position, velocity and friction bits, every
    /// segment's parameters and every hinge's. Equal states give equal hashes on every platform.
    pub fn state_hash(&mut self) -> u64 {
        let mut h = Fnv::new();
        h.u64(self.steps_done());
        for (e, c) in self.creatures() {
            h.u64(c.id);
            h.u64(c.species as u64);
            for p in self.points_of(e) {
                for v in [
                    p.position.x,
                    p.position.y,
                    p.velocity.x,
                    p.velocity.y,
                    p.mass,
                    p.friction,
                ] {
                    h.u64(v.to_bits());
                }
            }
            let world = self.app.world();
            // Only a world under the energy model has it: every other world's hash is as before.
            if let Some(energy) = world.get::<crate::evolution::energy::Energy>(e) {
                h.u64(energy.value.to_bits());
            }
            for seg in world.get::<Segments>(e).map_or(&[][..], |s| &s.0) {
                {
                    h.u64(seg.a as u64 | (seg.b as u64) << 16);
                    for v in [
                        seg.length,
                        seg.amplitude,
                        seg.frequency,
                        seg.phase,
                        seg.friction,
                        seg.stiffness,
                        seg.damping,
                    ] {
                        h.u64(v.to_bits());
                    }
                }
            }
            // Only a body with torsional springs has them: every other body's hash is as before.
            use crate::body::hinge::Hinges;
            for hinge in Hinges::of(world.get::<Hinges>(e)) {
                h.u64(hinge.joint as u64 | (hinge.a as u64) << 16 | (hinge.b as u64) << 32);
                for v in [
                    hinge.angle,
                    hinge.amplitude,
                    hinge.frequency,
                    hinge.phase,
                    hinge.stiffness,
                    hinge.damping,
                    hinge.sensed,
                ] {
                    h.u64(v.to_bits());
                }
            }
        }
        // Only a world under the mating rule has it: every other world's hash is as before.
        if let Some(m) = crate::evolution::mating::MatingCounters::of(self.app.world()) {
            h.u64(m.next_mark);
        }
        h.finish()
    }
}

/// Mass-weighted centre of a body, unwrapped around its first point, then wrapped.
pub fn centre_of_mass(points: &[PointMass], torus: &Torus) -> DVec2 {
    let Some(first) = points.first() else {
        return DVec2::ZERO;
    };
    let mut sum = DVec2::ZERO;
    let mut mass = 0.0;
    for p in points {
        sum += (first.position + torus.minimum_image(p.position - first.position)) * p.mass;
        mass += p.mass;
    }
    torus.wrap(sum / mass)
}

/// What `summary.json` says of one creature.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreatureReport {
    pub id: u64,
    pub r#type: u32,
    pub type_name: String,
    pub points: usize,
    pub segments: usize,
    /// Centre of mass now (wrapped).
    pub centre: [f64; 2],
    /// Unwrapped displacement of the centre of mass since the creature was spawned.
    pub displacement: [f64; 2],
    /// Length of `displacement`.
    pub distance: f64,
    /// `distance` per 1,000 steps alive.
    pub speed_per_1000_steps: f64,
}

struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn finish(&self) -> u64 {
        self.0
    }
}
