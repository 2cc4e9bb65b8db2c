//! Experiments on top of runs: the work-precision study, batches of seeds, the flat reference kernel,
//! the paper's replication, the tests its reports use, the study of a rule against the paper's world, the fuzzers' entry
//! points.

pub mod accuracy;
pub mod against_paper;
pub mod batch;
#[doc(hidden)]
pub mod fuzzing;
pub mod phase;
pub mod reference;
pub mod replication;
pub mod statistics;
pub mod study;
