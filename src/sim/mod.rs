//! A world that runs: the plugin group and the step runner, the headless simulation and its state
//! hash, a body's solo measurements, a whole run and its output files.

pub mod headless;
pub mod measure;
pub mod plugin;
pub mod resume;
pub mod run;
pub mod schedule;
pub mod stall;
