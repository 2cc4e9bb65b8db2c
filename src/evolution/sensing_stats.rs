//! Counts of the sensing stage's work, for the benchmarks: how many sensors kept their reading,
//! how many were read in full, and what each full reading looked at (grid cells, candidate
//! organs, the reader's own organs skipped).
//!
//! Compiled in only with the `sensing-stats` feature (`cargo bench --bench evolved --features
//! sensing-stats`); without it every count is a no-op that the compiler removes, and [`take`]
//! returns `None`. The counters are process-wide and relaxed: read them from a one-thread run.

/// What is counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Counter {
    /// Probes visited (every sensor of every creature, each step).
    Probes,
    /// Readings kept on the short path (no part came or went near, the bound held).
    Kept,
    /// Readings kept after being checked against the parts that came and went near them.
    KeptAfterChanges,
    /// Full readings of a sensor that can fire.
    Reads,
    /// Grid cells in the windows of the full readings.
    Cells,
    /// Organs in those cells (the candidates tested).
    Candidates,
    /// Candidates that were the reader's own organ.
    Own,
    /// Candidates inside the sensor's circle.
    Inside,
    /// Full readings that found a part inside (value > 0).
    Firing,
    /// Full readings because the kept reading's bound no longer held ...
    LostBound,
    /// ... of which the bound would have held but for the sensed parts' travel.
    LostToTravel,
    /// Full readings because a part came or went near the kept reading.
    LostToChanges,
    /// Full readings because something moved parts (every kept reading voided).
    LostToMoved,
    /// Full readings of a sensor without a kept reading (new probes, or a margin of 0).
    Unheld,
}

const COUNTERS: usize = 14;

/// The counts since the last [`take`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SensingStats {
    pub probes: u64,
    pub kept: u64,
    pub kept_after_changes: u64,
    pub reads: u64,
    pub cells: u64,
    pub candidates: u64,
    pub own: u64,
    pub inside: u64,
    pub firing: u64,
    pub lost_bound: u64,
    pub lost_to_travel: u64,
    pub lost_to_changes: u64,
    pub lost_to_moved: u64,
    pub unheld: u64,
}

#[cfg(feature = "sensing-stats")]
static COUNTS: [std::sync::atomic::AtomicU64; COUNTERS] =
    [const { std::sync::atomic::AtomicU64::new(0) }; COUNTERS];

/// Adds `n` to `counter` (nothing without the `sensing-stats` feature).
#[inline(always)]
pub fn count(counter: Counter, n: u64) {
    #[cfg(feature = "sensing-stats")]
    COUNTS[counter as usize].fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    #[cfg(not(feature = "sensing-stats"))]
    let _ = (counter, n);
}

/// The counts since the last call, and zeroes them; `None` without the `sensing-stats` feature.
pub fn take() -> Option<SensingStats> {
    #[cfg(feature = "sensing-stats")]
    {
        let t = |c: Counter| COUNTS[c as usize].swap(0, std::sync::atomic::Ordering::Relaxed);
        Some(SensingStats {
            probes: t(Counter::Probes),
            kept: t(Counter::Kept),
            kept_after_changes: t(Counter::KeptAfterChanges),
            reads: t(Counter::Reads),
            cells: t(Counter::Cells),
            candidates: t(Counter::Candidates),
            own: t(Counter::Own),
            inside: t(Counter::Inside),
            firing: t(Counter::Firing),
            lost_bound: t(Counter::LostBound),
            lost_to_travel: t(Counter::LostToTravel),
            lost_to_changes: t(Counter::LostToChanges),
            lost_to_moved: t(Counter::LostToMoved),
            unheld: t(Counter::Unheld),
        })
    }
    #[cfg(not(feature = "sensing-stats"))]
    {
        let _ = COUNTERS;
        None
    }
}
