//! The native half of the Python package `sticky_feet` (`sticky_feet._native`): the library's
//! headless world, its creatures as NumPy arrays, and its runs, for Python. The pure-Python half
//! (`python/sticky_feet/__init__.py`) re-exports these with their documentation.
//!
//! | file | concept |
//! |---|---|
//! | `errors` | the library's errors as `StickyFeetError`, with the same one-line message |
//! | `world` | `World`: a world opened from a scenario or a checkpoint, stepped, saved, hashed |
//! | `arrays` | the creatures and their points gathered into columns (copies) |
//! | `columns` | columns of numbers as a Python dict of NumPy arrays |
//! | `events` | captures and births since the last call |
//! | `bodies` | creature descriptions as RON text; spawning and removing creatures |
//! | `runs` | `run`, `resume`, `contest`, `batch`, `replicate`: the command line's folders |

mod arrays;
mod bodies;
mod columns;
mod errors;
mod events;
mod runs;
mod world;

/// The sticky-feet simulator (Greg Turk's "Sticky Feet", 2010) for Python: worlds, creatures
/// as NumPy arrays, runs and studies.
#[pyo3::pymodule]
mod _native {
    #[pymodule_export]
    use crate::bodies::check_creature;
    #[pymodule_export]
    use crate::errors::StickyFeetError;
    #[pymodule_export]
    use crate::runs::{batch, contest, replicate, resume, run};
    #[pymodule_export]
    use crate::world::World;
}
