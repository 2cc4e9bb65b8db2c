//! The live window, `stickyfeet view` (the `viewer` feature): a world stepping while you watch,
//! drawn as `render` draws it, with the original program's keys, an inspector and a census.
//!
//! The viewer is a host app in the sense of [`crate::sim::plugin::StickyFeetPlugins`]: the world
//! is built as `run` builds it (so a checkpoint goes on exactly as `run --resume` would), its
//! `Update` schedule runs [`crate::sim::schedule::drive_simulation`], and each frame sets
//! [`crate::sim::schedule::SimulationDriver::steps_per_run`] and calls `App::update`.
//!
//! | file | what |
//! |---|---|
//! | [`session`] | the world, where it came from, and what the window keeps beside it (trails, census, rates, captures by creature) |
//! | [`keys`] | the keys and what each does |
//! | [`camera`] | pan, zoom and follow on the tiled torus |
//! | [`draw`] | the world drawn into the window |
//! | [`app`] | the window itself: input, panels, saved frames |

pub mod app;
pub mod camera;
pub mod draw;
pub mod keys;
pub mod session;
