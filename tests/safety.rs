//! Nothing a user types loses data: every command that writes a folder either writes a new one,
//! continues its own run, or replaces (with `--force`) only what this program wrote, and only
//! once the replacement is complete. Each test is a command a user could type, and checks that
//! what was already on disk is byte for byte as it was.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

/// Exit 2 with one error line containing every `expect`.
fn refused(o: &Output, expect: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    for e in expect {
        assert!(err.contains(e), "{err:?} lacks {e:?}");
    }
}

/// Every file under `dir` (relative path → bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(dir).expect("read dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).expect("under root").to_path_buf();
                out.insert(rel, std::fs::read(&p).expect("read"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

fn turk(name: &str) -> PathBuf {
    repo().join("tests/data/turk-files").join(name)
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    serde_json::from_str(&text).expect("json")
}

// 1. import --force

#[test]
fn import_never_replaces_the_current_folder_or_its_parent() {
    let dir = tempfile::tempdir().expect("temp dir");
    let work = dir.path().join("work");
    std::fs::create_dir(&work).expect("mkdir");
    std::fs::copy(turk("run24-creatures_0200000.txt"), work.join("in.txt")).expect("copy");
    std::fs::write(work.join("notes.txt"), "my notes").expect("write");
    std::fs::write(dir.path().join("thesis.tex"), "chapter 1").expect("write");
    let before = snapshot(dir.path());
    for out in [".", "..", "./", "../work"] {
        let o = stickyfeet(&["import", "in.txt", "--out", out, "--force"], &work);
        refused(&o, &["will not replace", "--out"]);
        assert_eq!(snapshot(dir.path()), before, "--out {out} changed files");
    }
    // Nor the folder that holds the input, named from elsewhere.
    let o = stickyfeet(
        &["import", "work/in.txt", "--out", "work", "--force"],
        dir.path(),
    );
    refused(&o, &["holds the input"]);
    assert_eq!(snapshot(dir.path()), before);
}

#[test]
fn import_force_replaces_only_an_import() {
    let dir = tempfile::tempdir().expect("temp dir");
    let input = turk("run24-creatures_0200000.txt");
    let input = input.to_str().expect("utf-8");
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("data.csv"), "1,2,3").expect("write");
    let before = snapshot(&mine);
    let o = stickyfeet(&["import", input, "--out", "mine", "--force"], dir.path());
    refused(&o, &["not a folder that `stickyfeet import` wrote"]);
    assert_eq!(snapshot(&mine), before);

    // An import is replaced whole, and only once the new one is complete.
    ok(&stickyfeet(&["import", input, "--out", "imp"], dir.path()));
    let first = names(&dir.path().join("imp"));
    assert!(first.contains(&"scenario.ron".to_string()), "{first:?}");
    std::fs::write(dir.path().join("imp/creatures/stale.ron"), "()").expect("write");
    let other = turk("run06-creatures_0200000.txt");
    ok(&stickyfeet(
        &[
            "import",
            other.to_str().expect("utf-8"),
            "--out",
            "imp",
            "--force",
        ],
        dir.path(),
    ));
    assert!(!dir.path().join("imp/creatures/stale.ron").exists());
    let scenario = std::fs::read_to_string(dir.path().join("imp/scenario.ron")).expect("read");
    assert!(scenario.contains("run06"), "{scenario}");
    // Nothing left beside it.
    assert_eq!(names(dir.path()), ["imp", "mine"]);
}

// 2. and 3. resume

fn demo_run(dir: &Path, out: &str, seed: &str) {
    ok(&stickyfeet(
        &[
            "run",
            &scenario_file("lone_ancestor.ron"),
            "--steps",
            "20000",
            "--seed",
            seed,
            "--checkpoint-every",
            "10000",
            "--record-every",
            "5000",
            "--census-every",
            "5000",
            "--quiet",
            "--out",
            out,
        ],
        dir,
    ));
}

#[test]
fn a_resume_that_would_cut_a_run_back_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "r", "3");
    let events = std::fs::read_to_string(dir.path().join("r/events.csv")).expect("events");
    assert!(events.lines().count() > 1, "the world was busy: {events}");
    let before = snapshot(dir.path());
    let cp = "r/checkpoints/step_0000010000.json";
    for steps in ["5000", "10000", "15000"] {
        let o = stickyfeet(&["run", "--resume", cp, "--steps", steps], dir.path());
        refused(&o, &["--steps"]);
        assert_eq!(
            snapshot(dir.path()),
            before,
            "--steps {steps} changed files"
        );
    }
    // Without --steps the checkpoint's own total is the run's end: nothing to run past 20,000.
    let last = "r/checkpoints/step_0000020000.json";
    refused(
        &stickyfeet(&["run", "--resume", last], dir.path()),
        &["nothing to run"],
    );
    assert_eq!(snapshot(dir.path()), before);
    // Extending it is what resume is for.
    ok(&stickyfeet(
        &["run", "--resume", last, "--steps", "21000", "--quiet"],
        dir.path(),
    ));
    assert_eq!(summary(&dir.path().join("r"))["steps"], 21000);
}

#[test]
fn a_checkpoint_of_another_run_does_not_resume_into_this_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "mine", "3");
    demo_run(dir.path(), "other", "4");
    std::fs::copy(
        dir.path().join("other/checkpoints/step_0000010000.json"),
        dir.path().join("mine/checkpoints/foreign.json"),
    )
    .expect("copy");
    let before = snapshot(&dir.path().join("mine"));
    let o = stickyfeet(
        &[
            "run",
            "--resume",
            "mine/checkpoints/foreign.json",
            "--steps",
            "30000",
        ],
        dir.path(),
    );
    refused(&o, &["seed 4", "another run", "--out"]);
    assert_eq!(snapshot(&dir.path().join("mine")), before);
    // Into a folder of its own it resumes.
    ok(&stickyfeet(
        &[
            "run",
            "--resume",
            "mine/checkpoints/foreign.json",
            "--steps",
            "30000",
            "--out",
            "apart",
            "--quiet",
        ],
        dir.path(),
    ));
    assert_eq!(summary(&dir.path().join("apart"))["seed"], 4);
}

// 4. run --force

#[test]
fn a_forced_run_replaces_the_old_one_whole_and_only_when_it_succeeds() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "o", "3");
    std::fs::write(dir.path().join("o/my-notes.md"), "keep me").expect("write");
    let before = snapshot(&dir.path().join("o"));

    // A new run that blows up (an evolving world, so its tables are written as it runs): the
    // old run is untouched.
    let text = std::fs::read_to_string(scenario_file("lone_ancestor.ron")).expect("read");
    let coarse = text
        .replace("dt: 0.1", "dt: 0.2")
        .replace("../assets", &repo().join("assets").display().to_string());
    std::fs::write(dir.path().join("coarse.ron"), coarse).expect("write");
    let o = stickyfeet(&["run", "coarse.ron", "--out", "o", "--force"], dir.path());
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_eq!(snapshot(&dir.path().join("o")), before);

    // One that succeeds replaces every file of the old run, and only those.
    ok(&stickyfeet(
        &[
            "run",
            &scenario_file("waddler.ron"),
            "--steps",
            "100",
            "--out",
            "o",
            "--force",
        ],
        dir.path(),
    ));
    assert_eq!(summary(&dir.path().join("o"))["scenario"], "waddler");
    // Its pictures too: the old run's plots (a world that does not evolve has none) are gone.
    assert_eq!(
        names(&dir.path().join("o")),
        [
            ".stickyfeet.json",
            "checkpoints",
            "gallery.png",
            "my-notes.md",
            "report.html",
            "summary.json",
            "world.png"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("o/my-notes.md")).expect("read"),
        "keep me"
    );
}

#[test]
fn force_does_not_replace_files_stickyfeet_did_not_write() {
    let dir = tempfile::tempdir().expect("temp dir");
    let o = dir.path().join("o");
    std::fs::create_dir(&o).expect("mkdir");
    std::fs::write(o.join("census.csv"), "my own census").expect("write");
    let before = snapshot(&o);
    let r = stickyfeet(
        &[
            "run",
            &scenario_file("waddler.ron"),
            "--out",
            "o",
            "--force",
        ],
        dir.path(),
    );
    refused(&r, &["census.csv", "did not write"]);
    assert_eq!(snapshot(&o), before);
}

#[test]
fn an_unfinished_run_is_not_replaced_without_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "o", "3");
    std::fs::remove_file(dir.path().join("o/summary.json")).expect("rm");
    let before = snapshot(dir.path());
    let r = stickyfeet(
        &["run", &scenario_file("waddler.ron"), "--out", "o"],
        dir.path(),
    );
    refused(&r, &["unfinished run", "--resume", "--force"]);
    assert_eq!(snapshot(dir.path()), before);
}

// 5. the guard keeps the captures it saw

#[test]
fn a_run_the_guard_stops_keeps_its_captures() {
    // The lone-ancestor world with one more creature, a damped spring (k_s = 8, k_d = 2) that
    // the preflight accepts. After 3,000 steps (the ancestor's first captures are at steps 195
    // and 1880) its damping is taken out of the checkpoint, which a resume does not preflight:
    // modified Euler's growth (h·ω²/2 = 0.8 against base damping 0.5) then takes the spring
    // past the guard's limits, and the resumed run is stopped with the captures it saw. (The
    // preflight refuses such a spring in a scenario: numerics round 3.)
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("wobbly.ron"),
        "(name: \"wobbly\", points: [(x: 0.0, y: 0.0), (x: 1.01, y: 0.0)],\n segments: [(a: 0, b: 1, length: 1.0, stiffness: 8.0, damping: 2.0)], heart: 0)\n",
    )
    .expect("write");
    let text = std::fs::read_to_string(scenario_file("lone_ancestor.ron")).expect("read");
    let food = "placement: Random(tries: 10)),";
    assert!(text.contains(food));
    let text = text
        .replace(
            food,
            &format!(
                "{food}\n        (creature: \"{}\", placement: At(x: 5.0, y: 5.0, angle_degrees: 0.0)),",
                dir.path().join("wobbly.ron").display()
            ),
        )
        .replace("../assets", &repo().join("assets").display().to_string());
    std::fs::write(dir.path().join("wobbly_world.ron"), text).expect("write");
    let o = stickyfeet(
        &[
            "run",
            "wobbly_world.ron",
            "--seed",
            "1",
            "--steps",
            "3000",
            "--out",
            "o",
            "--no-pictures",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cp = dir.path().join("o/checkpoints/step_0000003000.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cp).expect("checkpoint")).expect("json");
    v["scenario"]["steps"] = 30_000.into();
    let wobbly = v["creatures"]
        .as_array_mut()
        .expect("creatures")
        .iter_mut()
        .find(|c| c["id"] == 100)
        .expect("creature 100");
    wobbly["segments"][0]["segment"]["damping"] = 0.0.into();
    // And a kick: a spring damped to rest would stay at rest.
    wobbly["points"][1]["point"]["velocity"][0] = 0.1.into();
    std::fs::write(&cp, v.to_string()).expect("write");
    let o = stickyfeet(
        &[
            "run",
            "--resume",
            cp.to_str().expect("utf-8"),
            "--no-pictures",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("creature 100") && stderr(&o).contains("unstable at step"),
        "{}",
        stderr(&o)
    );
    let census = std::fs::read_to_string(dir.path().join("o/census.csv")).expect("census");
    let events = std::fs::read_to_string(dir.path().join("o/events.csv")).expect("events");
    // The census's last row counts the captures up to the fault; events.csv lists them all.
    let captures: Vec<u64> = census
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .nth(4)
                .expect("captures")
                .parse()
                .expect("number")
        })
        .collect();
    let rows = events.lines().count() - 1;
    assert!(rows > 0, "a capture before the fault: {events}");
    assert!(captures.iter().all(|&c| c as usize <= rows), "{census}");
}

// 6. batch

#[test]
fn a_batch_does_not_take_another_batchs_runs_as_its_own() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |name: &str, steps: &str| {
        stickyfeet(
            &[
                "batch",
                &scenario_file(name),
                "--runs",
                "2",
                "--steps",
                steps,
                "--out",
                "b",
                "--quiet",
            ],
            dir.path(),
        )
    };
    ok(&run("waddler.ron", "200"));
    let before = snapshot(dir.path());
    refused(&run("crowd.ron", "200"), &["seed_0001", "another scenario"]);
    assert_eq!(snapshot(dir.path()), before);
    refused(&run("waddler.ron", "300"), &["200 steps", "--steps"]);
    assert_eq!(snapshot(dir.path()), before);
    // The same batch again finds its runs finished.
    ok(&run("waddler.ron", "200"));
    assert_eq!(snapshot(dir.path()), before);
}

#[test]
fn batch_seeds_past_two_to_the_64_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let o = stickyfeet(
        &[
            "batch",
            &scenario_file("waddler.ron"),
            "--runs",
            "3",
            "--first-seed",
            "18446744073709551614",
            "--out",
            "b",
        ],
        dir.path(),
    );
    refused(&o, &["--first-seed"]);
    assert!(!dir.path().join("b").exists());
}

// 8. a full disk (here: a file size limit, which fails writes the same way)

/// Runs stickyfeet with writes beyond `kib` KiB failing (EFBIG, as a full disk fails them).
#[cfg(target_os = "linux")]
fn with_file_limit(kib: u64, args: &[&str], cwd: &Path) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f {}; exec \"$0\" \"$@\"",
            kib * 2
        ))
        .arg(bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run sh")
}

/// Every file and folder under `dir` whose name says it is temporary.
fn leftovers(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).expect("dir").flatten() {
        let p = e.path();
        let n = e.file_name().to_string_lossy().into_owned();
        if n.contains("partial") || n.contains(".old") || n.ends_with(".resume") {
            found.push(p.clone());
        }
        if p.is_dir() {
            found.extend(leftovers(&p));
        }
    }
    found
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_leaves_no_temporary_files_and_loses_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "o", "3");
    let before = snapshot(dir.path());
    let args = [
        "run",
        &scenario_file("lone_ancestor.ron"),
        "--steps",
        "2000",
        "--record-every",
        "10",
        "--quiet",
        "--out",
    ];
    // Over the old run, with --force.
    let mut forced = args.to_vec();
    forced.extend(["o", "--force"]);
    let r = with_file_limit(256, &forced, dir.path());
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("cannot write"), "{}", stderr(&r));
    assert_eq!(snapshot(dir.path()), before);
    assert_eq!(leftovers(dir.path()), Vec::<PathBuf>::new());
    // Into a new folder: nothing half-written under a final name; the tables' rows stay under
    // their temporary names, for a resume once there is room (tests/recovery.rs).
    let mut fresh = args.to_vec();
    fresh.push("n");
    let r = with_file_limit(256, &fresh, dir.path());
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let left = leftovers(dir.path());
    assert!(
        left.iter()
            .all(|p| p.parent() == Some(&dir.path().join("n"))
                && p.to_string_lossy().ends_with(".partial")
                && !p.to_string_lossy().contains("summary")),
        "{left:?}"
    );
    assert!(!dir.path().join("n/summary.json").exists());
}

// Inputs and error lines

#[test]
fn export_does_not_write_over_its_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    demo_run(dir.path(), "r", "3");
    let cp = "r/checkpoints/step_0000010000.json";
    let before = std::fs::read(dir.path().join(cp)).expect("read");
    refused(
        &stickyfeet(&["export", cp, "--out", cp], dir.path()),
        &["is the input"],
    );
    assert_eq!(std::fs::read(dir.path().join(cp)).expect("read"), before);
}

#[test]
fn speed_of_zero_steps_is_refused() {
    let o = stickyfeet(
        &[
            "speed",
            repo()
                .join("assets/creatures/ancestor.ron")
                .to_str()
                .expect("utf-8"),
            "--steps",
            "0",
        ],
        &repo(),
    );
    refused(&o, &["--steps 0", "at least 2"]);
    assert!(o.stdout.is_empty());
}

#[test]
fn check_checks_every_file_it_is_given() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("bad1.ron"), "(points: [").expect("write");
    std::fs::write(dir.path().join("bad2.ron"), "(nonsense: 1)").expect("write");
    let good = repo().join("assets/creatures/ancestor.ron");
    let o = stickyfeet(
        &[
            "check",
            "bad1.ron",
            good.to_str().expect("utf-8"),
            "bad2.ron",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("bad1.ron") && err.contains("bad2.ron"),
        "{err}"
    );
    assert!(err.contains("2 of 3 files failed"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ancestor.ron: creature"), "{out}");
}

#[test]
fn a_file_that_is_not_utf8_is_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("latin1.ron"), b"(name: \"caf\xe9\")").expect("write");
    for args in [
        &["check", "latin1.ron"][..],
        &["run", "latin1.ron", "--out", "o"][..],
        &["speed", "latin1.ron"][..],
        &["import", "latin1.ron", "--out", "i"][..],
    ] {
        let o = stickyfeet(args, dir.path());
        refused(&o, &["latin1.ron", "UTF-8"]);
    }
    assert_eq!(names(dir.path()), ["latin1.ron"]);
}

#[test]
fn control_bytes_in_an_input_are_not_echoed_raw() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("esc.ron"),
        "(name: \"x\", steps: 10, population: [(creature: \"\u{1b}[31mred\u{7}\")])",
    )
    .expect("write");
    let o = stickyfeet(&["check", "esc.ron"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(!err.contains('\u{1b}') && !err.contains('\u{7}'), "{err:?}");
    assert!(err.contains("\\u{1b}[31mred"), "{err:?}");
}

#[test]
fn an_error_found_in_a_staging_folder_names_the_folder_the_user_gave() {
    use sticky_feet::base::error::Error;
    let staging = Path::new("/data/.imp.partial");
    let e = Error::input(
        &staging.join("scenario.ron"),
        Some((3, 4)),
        format!(
            "no creature file at {}",
            staging.join("creatures/a.ron").display()
        ),
    )
    .moved(staging, Path::new("imp"));
    assert_eq!(
        e.to_string(),
        "imp/scenario.ron:3:4: no creature file at imp/creatures/a.ron"
    );
}

#[test]
fn a_missing_run_file_named_by_a_scenario_is_bad_input_at_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (reference, what) in [
        (
            "gone/types.ron#3",
            "no types.csv (nor an earlier version's types.ron) in gone",
        ),
        (
            "gone/types.csv#3",
            "no types.csv (nor an earlier version's types.ron) in gone",
        ),
        (
            "gone/checkpoints/step_0000001000.json#0",
            "no checkpoint at",
        ),
    ] {
        std::fs::write(
            dir.path().join("s.ron"),
            format!("(\n    steps: 10,\n    population: [\n        (creature: \"{reference}\"),\n    ],\n)\n"),
        )
        .expect("write");
        let o = stickyfeet(&["check", "s.ron"], dir.path());
        refused(&o, &["s.ron:4:", "population[0].creature", what]);
    }
}
