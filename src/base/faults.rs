//! Fault injection for the recovery tests: `STICKYFEET_FAULT=NAME:K` makes the program fail at
//! the K-th time (1-based) it reaches the point `NAME`, as a kill or a full disk would, so that
//! a test can stop a run at an exact moment instead of racing a timer.
//!
//! Points (each named where it is reached):
//! - `abort` points end the process at once with [`std::process::abort`]: no destructor runs, no
//!   buffer is flushed, as with SIGKILL. `checkpoint` (after a checkpoint is saved), `stretch`
//!   (after a stretch of steps, before its rows are drained), `copied` (a resumed table's rows
//!   copied, before they are put in place), `tables` (the tables put in place at the end),
//!   `pictures` (the last checkpoint saved, before the pictures and the summary), `commit` (a
//!   `--force` run moving one file of the old run aside or of the new run in).
//! - `disk-full` makes the K-th row written to a table fail as a full disk does (ENOSPC).
//!
//! Unset (every ordinary run), each point costs one relaxed load of a flag.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

struct Fault {
    name: String,
    at: u64,
    seen: AtomicU64,
}

fn fault() -> Option<&'static Fault> {
    static FAULT: OnceLock<Option<Fault>> = OnceLock::new();
    FAULT
        .get_or_init(|| {
            let spec = std::env::var("STICKYFEET_FAULT").ok()?;
            let (name, at) = spec.split_once(':').unwrap_or((&spec, "1"));
            Some(Fault {
                name: name.to_string(),
                at: at.parse().ok().filter(|&k| k > 0)?,
                seen: AtomicU64::new(0),
            })
        })
        .as_ref()
}

/// Whether this is the moment the fault `name` is set for.
pub fn hit(name: &str) -> bool {
    fault().is_some_and(|f| f.name == name && f.seen.fetch_add(1, Ordering::Relaxed) + 1 == f.at)
}

/// Ends the process here, as a kill would, if the fault `name` is set for this moment.
pub fn abort_point(name: &str) {
    if hit(name) {
        std::process::abort();
    }
}

/// The error a full disk gives, if the fault `disk-full` is set for this moment.
pub fn disk_full() -> std::io::Result<()> {
    if hit("disk-full") {
        return Err(std::io::Error::from_raw_os_error(28));
    }
    Ok(())
}
