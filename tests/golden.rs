//! Golden state hashes: the reference runs every change to the core is checked against, bit for
//! bit. A change that moves one of these hashes changes the results; it must say why (in its
//! commit and in docs/benchmarks.md) and update the hash here.
//!
//! The short runs are ordinary tests. The main job and its resumes take a few minutes in a
//! release build:
//! `cargo test --release --locked --test golden -- --include-ignored`.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

/// Runs `stickyfeet ARGS --quiet --out DIR` in `cwd` and returns the summary's state hash,
/// after checking that the world was busy (captures made, where `busy`).
fn hash(cwd: &Path, args: &[&str], out: &str, busy: bool) -> String {
    let o = Command::new(bin())
        .args(args)
        .args(["--quiet", "--out", out])
        .current_dir(cwd)
        .output()
        .expect("run stickyfeet");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(cwd.join(out).join("summary.json")).expect("summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    if busy {
        assert!(
            v["captures"].as_u64().expect("captures") > 10,
            "{args:?}: a busy world"
        );
    }
    v["state_hash"].as_str().expect("hash").to_string()
}

#[test]
fn lone_ancestor_seed_3_at_200000_steps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("lone_ancestor.ron");
    let args = ["run", &s, "--seed", "3", "--steps", "200000"];
    assert_eq!(hash(dir.path(), &args, "a", true), "f41fd79365ea6972");
}

#[test]
fn contest_seed_4() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("contest.ron");
    let args = ["contest", &s, "--seed", "4"];
    assert_eq!(hash(dir.path(), &args, "c", true), "6896271cd750036b");
}

#[test]
fn tournament() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("tournament.ron");
    let args = ["contest", &s];
    assert_eq!(hash(dir.path(), &args, "t", true), "15892d1ad0efa77d");
}

/// Moved from b9b9463112d0adc5 when the file's time came to be read as written (60333.348, not
/// the binary32 60333.34765625): every imported phase is f·time further on.
#[test]
fn original_run24_at_20000_steps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("original_run24.ron");
    let args = ["run", &s, "--steps", "20000"];
    assert_eq!(hash(dir.path(), &args, "o", false), "3845555b07436956");
}

/// The main job (2,000,000 steps, seed 3, the replication's slowest run), and resumes from its
/// checkpoints at 1,000,000 and 1,500,000 steps for 30,000 steps each.
#[test]
#[ignore = "minutes in a release build: cargo test --release --test golden -- --include-ignored"]
fn the_main_job_and_its_resumes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = scenario_file("lone_ancestor.ron");
    let args = [
        "run",
        &s,
        "--seed",
        "3",
        "--threads",
        "1",
        "--checkpoint-every",
        "500000",
    ];
    assert_eq!(hash(dir.path(), &args, "main", true), "5ac65519b99ac114");
    let resume = |from: &str, to: &str, out: &str| {
        let cp = format!("main/checkpoints/step_000{from}.json");
        hash(
            dir.path(),
            &["run", "--resume", &cp, "--steps", to],
            out,
            true,
        )
    };
    assert_eq!(resume("1500000", "1530000", "r15"), "46a21f9f14a7a873");
    assert_eq!(resume("1000000", "1030000", "r10"), "5a01daf0c76e556e");
}
