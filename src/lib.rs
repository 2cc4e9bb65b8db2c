//! # sticky-feet
//!
//! A headless, entity-component-system simulation of Greg Turk's "Sticky Feet: Evolution in a
//! Multi-Creature Physical Simulation" (Artificial Life XII, 2010), on Bevy's ECS.
//!
//! Creatures are point masses joined by oscillating damped springs; they crawl by making their
//! points sticky or slippery in time with the oscillation.
//!
//! ## Where each concept lives
//!
//! The folders are the layers, lowest first: a module names only modules of its own folder or
//! of a folder above it in this list (`tests/layers.rs` fails on any other import, and on an
//! import cycle). How a step runs, and who reads and writes what, is in `docs/architecture.md`.
//!
//! | folder | concept | file |
//! |---|---|---|
//! | [`base`] | the step schedule's label, its sets, which physics stages run | [`labels`](base::labels) |
//! | | world size, torus wrap, minimum image | [`torus`](base::torus) |
//! | | physical constants, the integrator choice | [`physics`](base::physics) |
//! | | the step counter and drift-free phases | [`clock`](base::clock) |
//! | | the one seeded random generator | [`rng`](base::rng) |
//! | | threads, and passes over the creatures shared among them | [`parallel`](base::parallel) |
//! | | errors; numbers in messages; the ranges scenario fields must keep | [`error`](base::error), [`text`](base::text), [`bounds`](base::bounds) |
//! | [`body`] | a creature's body as components on its entity | [`body`] |
//! | | creature files | [`creature`](body::creature) |
//! | [`dynamics`] | what the physics adds to an app: the body pass and the stage plugins | [`plugin`](dynamics::plugin) |
//! | | the body pass: stages 1–3 body by body | [`body_pass`](dynamics::body_pass) |
//! | | stage 1: rest length and friction term | [`oscillation`](dynamics::oscillation) |
//! | | stage 2: friction accumulation | [`friction`](dynamics::friction) |
//! | | stage 3: springs, friction, integrator, wrap | [`integration`](dynamics::integration) |
//! | | the integrators and the continuous model they solve | [`integrators`](dynamics::integrators) |
//! | | stability limits, the instability guard, automatic substeps | [`stability`](dynamics::stability) |
//! | [`evolution`] | what evolution adds to an app: one plugin per stage 4–7, the contest rules | [`plugin`](evolution::plugin) |
//! | | stage 4: grids of hearts and mouths | [`grid`](evolution::grid) |
//! | | stage 5: sensors | [`sensing`](evolution::sensing) |
//! | | stage 6: swept mouth–heart capture, capture messages | [`capture`](evolution::capture) |
//! | | stage 7: reproduction (lone-ancestor rules) | [`reproduction`](evolution::reproduction) |
//! | | the contest and tournament rules | [`contest`](evolution::contest) |
//! | | mutations | [`mutation`](evolution::mutation) |
//! | | placing creatures without overlap | [`placement`](evolution::placement) |
//! | | creature types and lineage | [`species`](evolution::species) |
//! | | spawning and reading back bodies | [`spawn`](evolution::spawn) |
//! | [`io`] | scenario files | [`scenario`](io::scenario) |
//! | | a scenario with its creature files read | [`population`](io::population) |
//! | | the original program's creature files; importing and exporting them | [`original`](io::original), [`import`](io::import) |
//! | | checkpoints (the file) | [`checkpoint`](io::checkpoint) |
//! | | reading a run folder back | [`recording`](io::recording) |
//! | | writing files safely; progress bars | [`output`](io::output), [`progress`](io::progress) |
//! | [`sim`] | the plugin group a host adds, and the core plugin that makes the schedule | [`plugin`](sim::plugin) |
//! | | the step schedule's sets, who fills each, and the step runner | [`schedule`](sim::schedule) |
//! | | the headless runner and state hash | [`headless`](sim::headless) |
//! | | checkpoints taken of a world and restored | [`resume`](sim::resume) |
//! | | a body's solo speed, heading and sensor response | [`measure`](sim::measure) |
//! | | a whole run and its output files | [`run`](sim::run) |
//! | `pictures` | a vector canvas written as SVG or PNG (built-in font), colours | `canvas`, `palette` |
//! | | a world as a picture sees it; snapshots; galleries | `scene`, `render`, `gallery` |
//! | | charts; a run's census, captures, lineage and speed as plots | `plots`, `run_plots` |
//! | | the browser replay viewer | `replay` |
//! | [`experiments`] | the work-precision study (`stickyfeet accuracy`) | [`accuracy`](experiments::accuracy) |
//! | | many seeds, resumable and sharded | [`batch`](experiments::batch) |
//! | | the two-tier tournament and the paper's whole replication | [`replication`](experiments::replication) |
//! | | the physics on plain arrays, for benchmarks and tests | [`reference`](experiments::reference) |
//!
//! | `viewer` | the live window: the world, keys, camera, drawing, the window | `session`, `keys`, `camera`, `draw`, `app` |
//!
//! The `viewer` folder needs the `viewer` feature (off by default); the `pictures` folder needs the `pictures` feature; the command line (and
//! [`progress`](io::progress)'s bars) the `cli` feature. Both are on by default; a host app
//! embedding the simulation can leave them out (`default-features = false`).
//!
//! ## Schedules and sets
//!
//! One step is one run of [`SimulationStep`](base::labels::SimulationStep), single-threaded,
//! its sets [`StickyFeetSystems`](base::labels::StickyFeetSystems) chained: `StepBodies
//! (oscillation, friction, integration, body by body) → GridRebuild → Sensing → Capture →
//! Reproduction → Clock`. A host app adds [`StickyFeetPlugins`](sim::plugin::StickyFeetPlugins),
//! which steps the schedule from `FixedUpdate` (or a schedule the host names); the headless
//! [`Simulation`](sim::headless::Simulation) steps it directly.

pub mod base;
pub mod body;
pub mod dynamics;
pub mod evolution;
pub mod experiments;
pub mod io;
#[cfg(feature = "pictures")]
pub mod pictures;
pub mod sim;
#[cfg(feature = "viewer")]
pub mod viewer;

pub use bevy_app;
pub use bevy_ecs;
pub use bevy_time;
pub use glam;

/// The types most users need.
pub mod prelude {
    pub use crate::base::clock::SimClock;
    pub use crate::base::labels::PhysicsPass;
    pub use crate::base::parallel::Parallelism;
    pub use crate::base::physics::{Integrator, Physics};
    pub use crate::base::rng::SimRng;
    pub use crate::base::torus::Torus;
    pub use crate::body::creature::CreatureDesc;
    pub use crate::body::{
        BodyCount, Creature, Frictions, Modulation, MoreTargets, OrganPaths, Organs, PointMass,
        PointState, Points, Segment, SegmentDrive, Segments, SensedPart, Sensor, SensorReading,
        SensorReadings, SensorTarget, Sensors, Spring, Springs, Travel,
    };
    pub use crate::dynamics::plugin::{FrictionPlugin, IntegrationPlugin, OscillationPlugin};
    pub use crate::evolution::capture::Capture;
    pub use crate::evolution::grid::HeartRadius;
    pub use crate::evolution::placement::Placement;
    pub use crate::evolution::plugin::{
        CapturePlugin, GridPlugin, ReproductionPlugin, SensingPlugin,
    };
    pub use crate::evolution::reproduction::{EvolutionCounters, ReproductionSettings};
    pub use crate::evolution::sensing::SensorResponse;
    pub use crate::evolution::spawn::{Pose, describe_creature, spawn_creature};
    pub use crate::evolution::species::TypeRegistry;
    pub use crate::io::population::LoadedScenario;
    pub use crate::io::scenario::Scenario;
    pub use crate::sim::headless::{Simulation, Stages};
    pub use crate::sim::plugin::{SimulationCorePlugin, StickyFeetPlugins};
    pub use crate::sim::schedule::{SimulationDriver, SimulationStep, StickyFeetSystems};
}
