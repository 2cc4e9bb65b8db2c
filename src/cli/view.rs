//! `stickyfeet view`: a world live in a window (the `viewer` feature).

use std::path::Path;

use sticky_feet::base::error::Result;
use sticky_feet::viewer::app::{ViewOptions, run};
use sticky_feet::viewer::session::Source;

pub fn view(path: &Path, seed: Option<u64>, threads: usize, options: &ViewOptions) -> Result<()> {
    let source = Source::open(path, seed)?;
    run(source, threads, options)
}
