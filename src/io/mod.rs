//! Files: scenarios, the original program's creature files, checkpoints, reading a run folder back,
//! writing files safely, progress bars.

pub mod checkpoint;
pub mod import;
pub mod original;
pub mod output;
pub mod population;
pub mod progress;
pub mod recording;
pub mod scenario;
