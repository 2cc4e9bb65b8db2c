//! A stateful property test of a run folder (issue 42, item 13): random sequences of commands on
//! one folder — a fresh run, a `--force` rerun, a resume from the last checkpoint, each killed at
//! a random moment (inside the checkpoints' writes, the copy of a resumed table, the end phase,
//! the swap of a replaced run) or stopped by a full disk, and two resumes at once — then resumes
//! until the run is finished.
//!
//! Invariants: no command panics; every refusal is one `error:` line and leaves the folder as it
//! was; every command that succeeds leaves exactly the uninterrupted run's tables and state; and
//! once finished, the folder is the uninterrupted run's, with nothing temporary left.
//!
//! `STICKYFEET_PROPERTY_SEQUENCES=N` sets the number of sequences (CI: 12; the documented run in
//! docs/recovery.md: 1,000), `STICKYFEET_PROPERTY_SEED` the first sequence's seed.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::*;

const TABLES: [&str; 5] = [
    "census.csv",
    "events.csv",
    "types.csv",
    "bodies.jsonl.gz",
    "positions.csv",
];

/// A short run with every table: 6,000 steps, a checkpoint every 1,500.
fn run_args(out: &Path, force: bool) -> Vec<String> {
    let mut a: Vec<String> = [
        "run",
        &scenario_file("lone_ancestor.ron"),
        "--seed",
        "9",
        "--steps",
        "6000",
        "--checkpoint-every",
        "1500",
        "--census-every",
        "500",
        "--record-every",
        "1000",
        "--no-pictures",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if force {
        a.push("--force".into());
    }
    a
}

fn resume_args(cp: &Path) -> Vec<String> {
    [
        "run",
        "--resume",
        cp.to_str().expect("utf-8"),
        "--no-pictures",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn last_checkpoint(dir: &Path) -> Option<PathBuf> {
    sticky_feet::io::audit::checkpoints(dir)
        .pop()
        .map(|(_, p)| p)
}

/// A small generator (SplitMix64): the sequences depend on the seed alone.
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A random moment to fail at, or none.
fn fault(d: &mut Draw) -> Option<String> {
    match d.below(9) {
        0 => Some(format!("checkpoint:{}", 1 + d.below(4))),
        1 => Some(format!("stretch:{}", 1 + d.below(12))),
        2 => Some(format!("copied:{}", 1 + d.below(5))),
        3 => Some("tables:1".into()),
        4 => Some("pictures:1".into()),
        5 => Some(format!("commit:{}", 1 + d.below(14))),
        6 => Some(format!("disk-full:{}", 1 + d.below(400))),
        _ => None,
    }
}

fn command(args: &[String], cwd: &Path, fault: Option<&str>) -> Command {
    let mut c = Command::new(bin());
    c.args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    match fault {
        Some(f) => c.env("STICKYFEET_FAULT", f),
        None => c.env_remove("STICKYFEET_FAULT"),
    };
    c
}

/// Every file under `dir` with its bytes (what "nothing changed" compares), leaving out the
/// lock file a killed command leaves.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .file_name()
                .is_some_and(|n| n != sticky_feet::io::lock::LOCK)
            {
                let rel = p.strip_prefix(dir).expect("under").to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap_or_default());
            }
        }
    }
    out
}

fn hash(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["state_hash"].as_str().expect("hash").to_string()
}

/// The folder is the uninterrupted run's: its state, its tables, nothing temporary.
fn whole(dir: &Path, straight: &Path, history: &[String]) {
    assert_eq!(hash(dir), hash(straight), "state hash after {history:?}");
    for t in TABLES {
        assert!(
            std::fs::read(dir.join(t)).ok() == std::fs::read(straight.join(t)).ok(),
            "{t} differs from the uninterrupted run's after {history:?}"
        );
    }
    let left: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.contains(".partial")
                || n.ends_with(".copy")
                || n.ends_with(".resume")
                || n.ends_with(".zipping")
                || n == ".run.old"
        })
        .collect();
    assert!(left.is_empty(), "left {left:?} after {history:?}");
}

/// What a finished command may have done.
fn judge(
    o: &Output,
    before: &BTreeMap<PathBuf, Vec<u8>>,
    dir: &Path,
    step: &str,
    history: &[String],
) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(
        o.status.code(),
        Some(101),
        "{step} panicked after {history:?}: {err}"
    );
    if o.status.code() == Some(2) {
        // A refusal: one clear line, and nothing in the folder changed.
        assert!(
            err.starts_with("error: ") && err.trim_end().lines().count() == 1,
            "{step}: not one clear line after {history:?}: {err}"
        );
        // (A command that found a `--force` killed mid-swap first puts that right.)
        let interrupted_swap = before
            .keys()
            .any(|p| p.starts_with(".run.partial") || p.starts_with(".run.old"));
        assert!(
            interrupted_swap || snapshot(dir) == *before,
            "{step} was refused ({err}) but changed the folder, after {history:?}"
        );
    }
}

fn sequence(seed: u64, root: &Path, straight: &Path) {
    let mut d = Draw(seed);
    let dir = root.join(format!("seq{seed}"));
    let mut history: Vec<String> = Vec::new();
    let ops = 2 + d.below(6);
    for _ in 0..ops {
        let kind = d.below(10);
        let f = fault(&mut d);
        let before = snapshot(&dir);
        let cp = last_checkpoint(&dir);
        let (label, args) = match (kind, cp) {
            (0..=2, _) | (3..=7, None) => ("run", run_args(&dir, false)),
            (8, _) => ("force", run_args(&dir, true)),
            (3..=7, Some(cp)) => ("resume", resume_args(&cp)),
            (_, Some(cp)) => {
                // Two resumes at once: one may be refused, neither may spoil the folder.
                let a = command(&resume_args(&cp), root, f.as_deref())
                    .spawn()
                    .expect("a");
                let b = command(&resume_args(&cp), root, None).spawn().expect("b");
                let (a, b) = (
                    a.wait_with_output().expect("a"),
                    b.wait_with_output().expect("b"),
                );
                for o in [&a, &b] {
                    let err = String::from_utf8_lossy(&o.stderr);
                    assert_ne!(o.status.code(), Some(101), "panicked: {err}");
                }
                history.push(format!("two resumes ({f:?})"));
                if a.status.success() || b.status.success() {
                    whole(&dir, straight, &history);
                }
                continue;
            }
            (_, None) => ("run", run_args(&dir, false)),
        };
        let o = command(&args, root, f.as_deref()).output().expect("run");
        history.push(format!("{label} ({f:?}) -> {:?}", o.status.code()));
        judge(&o, &before, &dir, label, &history);
        if o.status.success() {
            whole(&dir, straight, &history);
        }
    }
    // Then finish it as a user would: resume from the last checkpoint until it is done, or,
    // with no checkpoint to resume from, run it again with --force.
    for _ in 0..4 {
        if dir.join("summary.json").is_file() {
            break;
        }
        let args = match last_checkpoint(&dir) {
            Some(cp) => resume_args(&cp),
            None => run_args(&dir, true),
        };
        let o = command(&args, root, None).output().expect("finish");
        history.push(format!("finish -> {:?}", o.status.code()));
        assert!(
            o.status.success(),
            "finishing failed after {history:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    whole(&dir, straight, &history);
}

#[test]
fn random_sequences_of_kills_resumes_and_reruns_lose_nothing() {
    let count: u64 = std::env::var("STICKYFEET_PROPERTY_SEQUENCES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12);
    let first: u64 = std::env::var("STICKYFEET_PROPERTY_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    let root = tempfile::tempdir().expect("temp dir");
    let straight = root.path().join("straight");
    let o = command(&run_args(&straight, false), root.path(), None)
        .output()
        .expect("straight");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for seed in first..first + count {
        sequence(seed, root.path(), &straight);
        let _ = std::fs::remove_dir_all(root.path().join(format!("seq{seed}")));
    }
}
