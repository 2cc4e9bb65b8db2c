//! Crash safety: a run killed with SIGKILL leaves only complete files under their final names,
//! and resuming from its last checkpoint ends exactly where an uninterrupted run ends.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use common::*;

fn hash(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("complete json");
    v["state_hash"].as_str().expect("hash").to_string()
}

#[test]
fn a_killed_run_resumes_to_the_same_state() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let s = scenario.to_str().expect("utf-8");
    let args = [
        "run",
        s,
        "--seed",
        "21",
        "--steps",
        "60000",
        "--checkpoint-every",
        "3000",
        "--census-every",
        "1000",
        "--quiet",
    ];

    let straight = Command::new(bin())
        .args(args)
        .args(["--out", "straight"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(
        straight.status.success(),
        "{}",
        String::from_utf8_lossy(&straight.stderr)
    );

    let mut child = Command::new(bin())
        .args(args)
        .args(["--out", "killed"])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // Wait for the first checkpoint, then kill at a random moment within the next 400 ms.
    let first = dir.path().join("killed/checkpoints/step_0000003000.json");
    let started = Instant::now();
    while !first.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no checkpoint appeared"
        );
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the run ended ({status}) before it could be killed");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    std::thread::sleep(Duration::from_millis(u64::from(nanos % 400)));
    child.kill().expect("SIGKILL");
    let status = child.wait().expect("wait");
    let killed = dir.path().join("killed");

    // Every file under its final name is complete: checkpoints parse, and the other outputs
    // are renamed into place only once the run has finished.
    let mut checkpoints: Vec<_> = std::fs::read_dir(killed.join("checkpoints"))
        .expect("checkpoints")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    checkpoints.sort();
    assert!(!checkpoints.is_empty());
    for c in &checkpoints {
        sticky_feet::io::checkpoint::Checkpoint::load(c)
            .unwrap_or_else(|e| panic!("{}: {e}", c.display()));
    }
    let straight_dir = dir.path().join("straight");
    for e in std::fs::read_dir(&killed).expect("dir") {
        let p = e.expect("entry").path();
        let name = p.file_name().expect("name").to_string_lossy().into_owned();
        // The lock a killed command leaves is taken over by the next (tests/recovery.rs).
        if name.ends_with(".partial")
            || name == "checkpoints"
            || name == sticky_feet::io::lock::LOCK
            || status.success()
        {
            continue;
        }
        // The kill came after the last step, while the files were being renamed into place
        // one by one: each one already there is whole, the uninterrupted run's own.
        if name == "summary.json" {
            assert_eq!(hash(&killed), hash(&straight_dir), "{name}");
        } else {
            let (got, whole) = (
                std::fs::read(&p).expect("file"),
                std::fs::read(straight_dir.join(&name)).expect("file"),
            );
            assert!(
                got == whole,
                "a killed run left {name} under its final name, not whole ({} bytes, the \
                 uninterrupted run's {})",
                got.len(),
                whole.len()
            );
        }
    }

    let last = checkpoints.last().expect("a checkpoint");
    let resumed = Command::new(bin())
        .args(["run", "--resume", last.to_str().expect("utf-8"), "--quiet"])
        .current_dir(dir.path())
        .output()
        .expect("resume");
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(hash(&killed), hash(&straight_dir));
    for file in ["census.csv", "events.csv", "types.csv", "bodies.jsonl.gz"] {
        assert!(
            std::fs::read(killed.join(file)).expect("file")
                == std::fs::read(dir.path().join("straight").join(file)).expect("file"),
            "{file} differs from the uninterrupted run's"
        );
    }
    // The history held types that left during the run, not only those kept at its end.
    let types = std::fs::read_to_string(killed.join("types.csv")).expect("types.csv");
    assert!(
        types.lines().skip(1).any(|l| !l.starts_with("60000,")),
        "no type left the registry: {types}"
    );
    assert!(
        std::fs::read_dir(&killed).expect("dir").all(|e| !e
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .ends_with(".partial")),
        "the resumed run left temporary files"
    );
}
