//! `stickyfeet batch`: resuming an interrupted batch and merging shards give the whole batch.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

fn batch(dir: &Path, args: &[&str]) {
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let out = Command::new(bin())
        .args([
            "batch",
            scenario.to_str().expect("utf-8"),
            "--runs",
            "4",
            "--first-seed",
            "5",
            "--steps",
            "3000",
            "--quiet",
        ])
        .args(args)
        .current_dir(dir)
        .output()
        .expect("batch");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// batch.csv without the wall-time column (the only one that may differ between runs).
fn table(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("batch.csv"))
        .expect("batch.csv")
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
        .collect()
}

#[test]
fn resumed_and_sharded_batches_equal_the_whole() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    batch(d, &["--out", "whole", "--jobs", "2"]);
    let whole = table(&d.join("whole"));
    assert_eq!(whole.len(), 5, "{whole:?}");
    assert!(
        whole[1].starts_with("5,3000,100,") && whole[4].starts_with("8,3000,100,"),
        "{whole:?}"
    );
    // Seeds differ, so their worlds do.
    let hashes: std::collections::BTreeSet<&str> = whole[1..]
        .iter()
        .map(|r| r.rsplit(',').next().expect("hash"))
        .collect();
    assert_eq!(hashes.len(), 4);

    // Interrupted: one run lost its summary (killed before the end) and one never started.
    batch(d, &["--out", "resumed", "--jobs", "1"]);
    let kept = std::fs::read(d.join("resumed/seed_0005/summary.json")).expect("summary");
    std::fs::remove_file(d.join("resumed/seed_0006/summary.json")).expect("remove");
    std::fs::remove_dir_all(d.join("resumed/seed_0008")).expect("remove");
    batch(d, &["--out", "resumed"]);
    assert_eq!(
        std::fs::read(d.join("resumed/seed_0005/summary.json")).expect("summary"),
        kept,
        "a finished run was redone"
    );
    assert_eq!(table(&d.join("resumed")), whole);

    // Two shards into one folder, then a merge.
    batch(d, &["--out", "sharded", "--shard", "2/2"]);
    assert_eq!(
        table(&d.join("sharded")).len(),
        3,
        "shard 2/2 holds seeds 6 and 8"
    );
    batch(d, &["--out", "sharded", "--shard", "1/2"]);
    batch(d, &["--out", "sharded", "--merge"]);
    assert_eq!(table(&d.join("sharded")), whole);
}

#[test]
fn a_bad_shard_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = Command::new(bin())
        .args(["batch", "x.ron", "--shard", "3/2"])
        .current_dir(dir.path())
        .output()
        .expect("batch");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("I must be from 1 to N"));
}
