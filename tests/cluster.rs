//! `stickyfeet replicate --phase P --shard I/N` and `--status`: a replication split into shards,
//! phase by phase, with shards killed and run again, gives what one process gives (the same
//! contests.csv, bracket, figure, report figures and state hashes); a phase whose inputs are
//! missing refuses and names them; the status follows each phase.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

/// The scaled replication of cluster/ci/ (4 runs, groups of 2: two groups and a final), its
/// contests and encounters shorter so that the test takes seconds.
const SCALE: [&str; 6] = [
    "--steps",
    "60000",
    "--contest-steps",
    "1500",
    "--tournament-steps",
    "1500",
];

fn file() -> PathBuf {
    common::repo().join("cluster/ci/replication.ron")
}

fn replicate(out: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(common::bin());
    c.arg("replicate")
        .arg(file())
        .args(SCALE)
        .args(["--jobs", "1", "--quiet", "--out"])
        .arg(out)
        .args(args);
    c
}

fn ok(out: &Path, args: &[&str]) -> Output {
    let o = replicate(out, args).output().expect("stickyfeet runs");
    assert!(
        o.status.success(),
        "replicate {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// report.json without what depends on the machine and the moment (wall time, bytes on disk).
fn figures(out: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&read(&out.join("report/report.json"))).expect("report.json");
    let o = v.as_object_mut().expect("an object");
    assert!(o.remove("wall_seconds").is_some() && o.remove("disk").is_some());
    v
}

/// Every `state_hash` of every run, contest and encounter under `out`, by folder.
fn hashes(out: &Path) -> Vec<(String, String)> {
    let mut found = Vec::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("a folder").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "summary.json") {
                let v: serde_json::Value = serde_json::from_str(&read(&p)).expect("summary");
                let hash = v["state_hash"].as_str().expect("a state hash").to_string();
                let rel = p.strip_prefix(out).expect("inside").display().to_string();
                found.push((rel, hash));
            }
        }
    }
    found.sort();
    found
}

/// Asserts that `b` holds the same results as `a`.
fn same(a: &Path, b: &Path) {
    for f in [
        "report/contests.csv",
        "report/bracket.md",
        "report/figure5.svg",
        "tournament/bracket.json",
    ] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f} differs");
    }
    assert_eq!(figures(a), figures(b));
    let (ha, hb) = (hashes(a), hashes(b));
    // 4 runs, the contests whose types differ, two groups and the final.
    assert!(ha.len() >= 4 + 3, "{ha:?}");
    assert_eq!(ha, hb);
}

/// Starts `replicate args`, kills it (SIGKILL) once `unit` exists or it ends, and returns.
fn kill_when(out: &Path, args: &[&str], unit: &Path) {
    let mut child = replicate(out, args).spawn().expect("stickyfeet starts");
    for _ in 0..2000 {
        if unit.exists() || child.try_wait().expect("wait").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn shards_killed_and_rerun_give_what_one_process_gives() {
    let dir = tempfile::tempdir().expect("temp dir");
    let one = dir.path().join("one");
    ok(&one, &[]);
    let json = figures(&one);
    assert_eq!(json["runs"], 4);
    let contests = json["contests"].as_array().expect("contests");
    assert!(
        contests.iter().any(|c| c["outcome"] != "same type"),
        "no contest was played: make the scaled replication evolve more"
    );
    assert!(one.join("tournament/final/summary.json").exists());

    // Three shards a phase, out of order.
    let sharded = dir.path().join("sharded");
    for phase in ["runs", "contests", "tournament"] {
        for shard in ["3/3", "1/3", "2/3"] {
            ok(&sharded, &["--phase", phase, "--shard", shard]);
        }
    }
    // The sharded tournament leaves the final to the unsharded phase.
    assert!(!sharded.join("tournament/final").exists());
    ok(&sharded, &["--phase", "tournament"]);
    ok(&sharded, &["--phase", "report"]);
    same(&one, &sharded);

    // Shards killed in the middle of a unit, then run again; the rest by the plain command.
    let killed = dir.path().join("killed");
    kill_when(
        &killed,
        &["--phase", "runs", "--shard", "1/2"],
        &killed.join("runs/seed_0001/.stickyfeet.json"),
    );
    ok(&killed, &["--phase", "runs", "--shard", "1/2"]);
    ok(&killed, &["--phase", "runs", "--shard", "2/2"]);
    let first_contest = contests
        .iter()
        .find(|c| c["outcome"] != "same type")
        .and_then(|c| c["seed"].as_u64())
        .expect("a contest");
    kill_when(
        &killed,
        &["--phase", "contests"],
        &killed.join(format!("contests/seed_{first_contest:04}/.stickyfeet.json")),
    );
    ok(&killed, &[]);
    same(&one, &killed);
}

#[test]
fn a_phase_whose_inputs_are_missing_refuses_and_names_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("r");
    let refused = |args: &[&str]| {
        let o = replicate(&out, args).output().expect("stickyfeet runs");
        assert!(!o.status.success(), "{args:?} should refuse");
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let e = refused(&["--phase", "contests"]);
    assert!(
        e.contains("seed 1") && e.contains("--phase runs") && e.contains("4 in all"),
        "{e}"
    );
    ok(&out, &["--phase", "runs", "--shard", "2/2"]);
    // Shard 1/2 of the contests needs seeds 1 and 3, not yet run; shard 2/2 has its runs.
    let e = refused(&["--phase", "contests", "--shard", "1/2"]);
    assert!(e.contains("seed 1, seed 3") && !e.contains("seed 2"), "{e}");
    ok(&out, &["--phase", "contests", "--shard", "2/2"]);
    let e = refused(&["--phase", "tournament"]);
    assert!(e.contains("seed 1") && e.contains("2 in all"), "{e}");
    ok(&out, &["--phase", "runs"]);
    // Seeds 1 and 3 may need no contest (the same type at both times): then the tournament is
    // what the report misses first.
    let e = refused(&["--phase", "report"]);
    assert!(
        e.contains("the report phase needs")
            && (e.contains("--phase contests") || e.contains("--phase tournament")),
        "{e}"
    );
    let e = refused(&["--phase", "report", "--shard", "1/2"]);
    assert!(e.contains("without --shard"), "{e}");
    // Nothing was written by the refusals: no report, no tournament.
    assert!(!out.join("report").exists() && !out.join("tournament").exists());
}

fn status(path: &Path, with_file: bool) -> Vec<String> {
    let mut c = Command::new(common::bin());
    c.arg("replicate");
    if with_file {
        c.arg(file()).args(SCALE).arg("--out").arg(path);
    } else {
        c.arg(path);
    }
    let o = c.arg("--status").output().expect("stickyfeet runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

fn state_of(lines: &[String], phase: &str) -> String {
    let line = lines
        .iter()
        .find(|l| l.starts_with(phase))
        .unwrap_or_else(|| panic!("no {phase} in {lines:?}"));
    ["partly done", "done", "missing"]
        .into_iter()
        .find(|s| line[phase.len()..].trim_start().starts_with(s))
        .unwrap_or_else(|| panic!("{line}"))
        .to_string()
}

#[test]
fn the_status_follows_each_phase() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("r");
    let s = status(&out, true);
    assert_eq!(s.len(), 4, "{s:?}");
    for p in ["runs", "contests", "tournament", "report"] {
        assert_eq!(state_of(&s, p), "missing", "{s:?}");
    }
    ok(&out, &["--phase", "runs", "--shard", "1/2"]);
    // From the folder alone (its replication.json).
    let s = status(&out, false);
    assert_eq!(state_of(&s, "runs"), "partly done", "{s:?}");
    assert!(
        s[0].contains("2 of 4") && s[0].contains("seed 2, seed 4"),
        "{s:?}"
    );
    // A contest waits for its run: seeds 2 and 4 have none yet.
    let contests = s
        .iter()
        .find(|l| l.starts_with("contests"))
        .expect("contests");
    assert!(
        state_of(&s, "contests") != "done"
            && contests.contains("seed 2")
            && contests.contains("seed 4"),
        "{s:?}"
    );
    ok(&out, &["--phase", "runs", "--shard", "2/2"]);
    ok(&out, &["--phase", "tournament", "--shard", "1/2"]);
    let s = status(&out, false);
    assert_eq!(state_of(&s, "runs"), "done", "{s:?}");
    let t = s
        .iter()
        .find(|l| l.starts_with("tournament"))
        .expect("tournament");
    assert!(
        state_of(&s, "tournament") == "partly done" && t.contains("final"),
        "{s:?}"
    );
    ok(&out, &[]);
    let s = status(&out, false);
    for p in ["runs", "contests", "tournament", "report"] {
        assert_eq!(state_of(&s, p), "done", "{s:?}");
    }
}
