//! The subcommands of `stickyfeet`, one file each; `main.rs` parses the command line and calls them.

pub mod accuracy;
pub mod batch;
pub mod check;
pub mod contest;
pub mod import;
pub mod pictures;
pub mod replicate;
pub mod run;
pub mod speed;
#[cfg(feature = "viewer")]
pub mod view;

/// `n` and the word for one or for many.
pub fn count(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

pub fn cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}
