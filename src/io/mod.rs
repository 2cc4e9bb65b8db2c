//! Files: scenarios, the original program's creature files, checkpoints, a run's tables and type
//! history, reading a run folder back, writing files safely, progress bars.

pub mod audit;
pub mod checkpoint;
pub mod history;
pub mod import;
pub mod lock;
pub mod original;
pub mod output;
pub mod population;
pub mod progress;
pub mod recording;
pub mod scenario;
pub mod table;
