//! The ground floor: the step schedule's labels, errors, the world's geometry and constants, the clock,
//! the random generator, the thread pool, numbers in messages. Imports nothing else of the crate.

pub mod bounds;
pub mod clock;
pub mod error;
pub mod faults;
pub mod input;
pub mod labels;
pub mod parallel;
pub mod physics;
pub mod rng;
pub mod text;
pub mod torus;
