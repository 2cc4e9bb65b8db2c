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
//! | concept | file |
//! |---|---|
//! | a creature's body as components on its entity | [`body`] |
//! | world size, torus wrap, minimum image | [`torus`] |
//! | physical constants, integrators | [`physics`] |
//! | the step counter and drift-free phases | [`clock`] |
//! | the body pass: stages 1–3 body by body | [`body_pass`] |
//! | stage 1: rest length and friction term | [`oscillation`] |
//! | stage 2: friction accumulation | [`friction`] |
//! | stage 3: springs, friction, integrator, wrap | [`integration`] |
//! | the integrators and the continuous model they solve | [`integrators`] |
//! | stability limits, the instability guard, automatic substeps | [`stability`] |
//! | the work-precision study (`stickyfeet accuracy`) | [`accuracy`] |
//! | stage 4: grids of hearts and mouths | [`grid`] |
//! | stage 5: sensors | [`sensing`] |
//! | stage 6: swept mouth–heart capture, capture messages | [`capture`] |
//! | stage 7: reproduction (lone-ancestor rules) | [`reproduction`] |
//! | mutations | [`mutation`] |
//! | the contest and tournament rules | [`contest`] |
//! | creature types and lineage | [`species`] |
//! | the step schedule's label and its sets | [`labels`] |
//! | the step schedule, the plugins that fill its sets | [`schedule`] |
//! | creature files | [`creature`] |
//! | spawning and reading back bodies | [`spawn`] |
//! | threads, and passes over the creatures shared among them | [`parallel`] |
//! | the physics on plain arrays, for benchmarks and tests | [`reference`] |
//! | placing creatures without overlap | [`placement`] |
//! | scenario files | [`scenario`] |
//! | the original program's creature files | [`original`] |
//! | importing and exporting them | [`import`] |
//! | the headless runner and state hash | [`headless`] |
//! | a whole run and its output files | [`run`] |
//! | many seeds, resumable and sharded | [`batch`] |
//! | the two-tier tournament and the paper's whole replication | [`replication`] |
//! | checkpoints and resume | [`checkpoint`] |
//! | a body's solo speed, heading and sensor response | [`measure`] |
//! | writing files safely | [`output`] |
//! | numbers in messages, in short form | [`text`] |
//! | a vector canvas written as SVG or PNG (built-in font) | [`canvas`] |
//! | one colour per type | [`palette`] |
//! | reading a run folder back | [`recording`] |
//! | a world as a picture sees it | [`scene`] |
//! | snapshots of a world | [`render`] |
//! | galleries of bodies | [`gallery`] |
//! | charts: scatter, line, area and band plots | [`plots`] |
//! | a run's census, captures, lineage and speed as plots | [`run_plots`] |
//! | the browser replay viewer | [`replay`] |
//!
//! The picture modules (canvas to replay) need the `pictures` feature; the command line (and
//! [`progress`]'s bars) the `cli` feature. Both are on by default; a host app embedding the
//! simulation can leave them out (`default-features = false`).
//!
//! ## Schedules and sets
//!
//! One step is one run of [`schedule::SimulationStep`], single-threaded, its sets
//! [`schedule::StickyFeetSystems`] chained: `StepBodies (oscillation, friction, integration) →
//! GridRebuild → Sensing → Capture → Reproduction → Clock`. A host app adds
//! [`schedule::StickyFeetPlugins`], which steps the schedule from `FixedUpdate` (or a schedule
//! the host names); the headless [`headless::Simulation`] steps it directly.

pub mod accuracy;
pub mod batch;
pub mod body;
pub mod body_pass;
pub mod bounds;
#[cfg(feature = "pictures")]
pub mod canvas;
pub mod capture;
pub mod checkpoint;
pub mod clock;
pub mod contest;
pub mod creature;
pub mod error;
pub mod friction;
#[doc(hidden)]
pub mod fuzzing;
#[cfg(feature = "pictures")]
pub mod gallery;
pub mod grid;
pub mod headless;
pub mod import;
pub mod integration;
pub mod integrators;
pub mod labels;
pub mod measure;
pub mod mutation;
pub mod original;
pub mod oscillation;
pub mod output;
#[cfg(feature = "pictures")]
pub mod palette;
pub mod parallel;
pub mod physics;
pub mod placement;
#[cfg(feature = "pictures")]
pub mod plots;
pub mod progress;
pub mod recording;
pub mod reference;
#[cfg(feature = "pictures")]
pub mod render;
#[cfg(feature = "pictures")]
pub mod replay;
pub mod replication;
pub mod reproduction;
pub mod rng;
pub mod run;
#[cfg(feature = "pictures")]
pub mod run_plots;
pub mod scenario;
#[cfg(feature = "pictures")]
pub mod scene;
pub mod schedule;
pub mod sensing;
pub mod spawn;
pub mod species;
pub mod stability;
pub mod text;
pub mod torus;

pub use bevy_app;
pub use bevy_ecs;
pub use bevy_time;
pub use glam;

/// The types most users need.
pub mod prelude {
    pub use crate::body::{
        BodyCount, Creature, Frictions, OrganPaths, Organs, PointMass, PointState, Points, Segment,
        SegmentDrive, Segments, SensedPart, Sensor, SensorReading, SensorReadings, SensorTarget,
        Sensors, Spring, Springs, Travel,
    };
    pub use crate::capture::{Capture, CapturePlugin};
    pub use crate::clock::SimClock;
    pub use crate::creature::CreatureDesc;
    pub use crate::friction::FrictionPlugin;
    pub use crate::grid::{GridPlugin, HeartRadius};
    pub use crate::headless::{Simulation, Stages};
    pub use crate::integration::IntegrationPlugin;
    pub use crate::oscillation::OscillationPlugin;
    pub use crate::parallel::Parallelism;
    pub use crate::physics::{Integrator, Physics};
    pub use crate::placement::Placement;
    pub use crate::reproduction::{EvolutionCounters, ReproductionPlugin, ReproductionSettings};
    pub use crate::rng::SimRng;
    pub use crate::scenario::{LoadedScenario, Scenario};
    pub use crate::schedule::{
        SimulationCorePlugin, SimulationDriver, SimulationStep, StickyFeetPlugins,
        StickyFeetSystems,
    };
    pub use crate::sensing::{SensingPlugin, SensorResponse};
    pub use crate::spawn::{Pose, describe_creature, spawn_creature};
    pub use crate::species::TypeRegistry;
    pub use crate::torus::Torus;
}
