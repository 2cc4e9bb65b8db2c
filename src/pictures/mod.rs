//! Pictures (the `pictures` feature): a vector canvas written as SVG or PNG, colours, charts, snapshots,
//! galleries, a run's plots, the browser replay page.

pub mod canvas;
pub mod gallery;
pub mod palette;
pub mod plots;
pub mod render;
pub mod replay;
pub mod run_plots;
pub mod run_report;
pub mod scene;
