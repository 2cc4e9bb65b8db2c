//! The `stickyfeet` command line: what a run writes, and one clear error (and nothing written)
//! for each kind of bad input.

mod common;

use common::*;

const GOOD_CREATURE: &str = r#"(
    points: [(x: 1.0, y: 0.0), (x: 0.0, y: 0.0)],
    segments: [(a: 0, b: 1, length: 1.0, amplitude: 0.2, frequency: 1.0, friction: 1.0)],
    heart: 0,
    mouth: 1,
)
"#;

fn scenario_text(creature: &str) -> String {
    format!(
        r#"(
    name: "t",
    steps: 500,
    population: [
        (creature: "{creature}", count: 3),
    ],
)
"#
    )
}

/// Writes a scenario naming `creature.ron` with `creature` as its text, runs it, and checks it
/// fails with exactly one error line containing every `expect`, and writes nothing.
fn rejects(scenario: &str, creature: &str, expect: &[&str], code: i32) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("scenario.ron"), scenario).expect("write");
    std::fs::write(dir.path().join("creature.ron"), creature).expect("write");
    let out = stickyfeet(&["run", "scenario.ron", "--out", "out"], dir.path());
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert_eq!(err.lines().count(), 1, "one line, got: {err}");
    for e in expect {
        assert!(err.contains(e), "error {err:?} lacks {e:?}");
    }
    assert!(
        !dir.path().join("out").exists(),
        "output written despite the error"
    );
}

#[test]
fn a_syntax_error_names_file_line_and_column() {
    let bad = GOOD_CREATURE.replace("heart: 0,", "heart: 0");
    rejects(
        &scenario_text("creature.ron"),
        &bad,
        &["creature.ron:5:5:", "Expected comma"],
        2,
    );
    let bad_scenario = scenario_text("creature.ron").replace("steps: 500", "steps: 5x00");
    rejects(&bad_scenario, GOOD_CREATURE, &["scenario.ron:3:13:"], 2);
}

#[test]
fn an_unknown_field_is_named_with_its_position() {
    let bad = GOOD_CREATURE.replace("heart: 0,", "heart: 0,\n    colour: 3,");
    rejects(
        &scenario_text("creature.ron"),
        &bad,
        &["creature.ron:5:5:", "colour"],
        2,
    );
    let bad_scenario =
        scenario_text("creature.ron").replace("steps: 500,", "steps: 500,\n    speed: 2,");
    rejects(
        &bad_scenario,
        GOOD_CREATURE,
        &["scenario.ron:4:5:", "speed"],
        2,
    );
}

#[test]
fn a_value_out_of_range_is_named_with_its_position() {
    let bad = GOOD_CREATURE.replace("amplitude: 0.2", "amplitude: -0.2");
    rejects(
        &scenario_text("creature.ron"),
        &bad,
        &["creature.ron:3:", "-0.2", "out of range"],
        2,
    );
    let bad_scenario = scenario_text("creature.ron")
        .replace("steps: 500,", "steps: 500,\n    physics: (dt: 0.0),");
    rejects(
        &bad_scenario,
        GOOD_CREATURE,
        &["scenario.ron:4:", "out of range", "> 0"],
        2,
    );
}

#[test]
fn a_segment_naming_a_missing_point_is_an_error() {
    let bad = GOOD_CREATURE.replace("b: 1,", "b: 5,");
    rejects(
        &scenario_text("creature.ron"),
        &bad,
        &[
            "creature.ron: ",
            "segments[0].b = 5 names a missing point",
            "2 points",
        ],
        2,
    );
}

#[test]
fn a_disconnected_body_is_an_error() {
    let bad = r#"(
    points: [(x: 0.0, y: 0.0), (x: 1.0, y: 0.0), (x: 3.0, y: 0.0), (x: 4.0, y: 0.0)],
    segments: [(a: 0, b: 1, length: 1.0), (a: 2, b: 3, length: 1.0)],
    heart: 0,
    mouth: 1,
)"#;
    rejects(
        &scenario_text("creature.ron"),
        bad,
        &["creature.ron: ", "disconnected", "point 2"],
        2,
    );
}

#[test]
fn mouth_on_the_heart_is_an_error() {
    let bad = GOOD_CREATURE.replace("mouth: 1,", "mouth: 0,");
    rejects(
        &scenario_text("creature.ron"),
        &bad,
        &["creature.ron: ", "different points"],
        2,
    );
}

#[test]
fn a_missing_file_is_an_error() {
    rejects(
        &scenario_text("nope.ron"),
        GOOD_CREATURE,
        &["scenario.ron:5:20:", "no creature file", "nope.ron"],
        2,
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let out = stickyfeet(&["run", "absent.ron", "--out", "out"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("absent.ron: cannot read the scenario file"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("out").exists());
}

#[test]
fn a_run_writes_its_summary_and_sampled_positions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let out_dir = dir.path().join("run");
    let out = stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8 path"),
            "--steps",
            "2000",
            "--seed",
            "5",
            "--record-every",
            "500",
            "--out",
            out_dir.to_str().expect("utf-8 path"),
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(out_dir.join("summary.json")).expect("summary");
    let summary: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(summary["scenario"], "lone_ancestor");
    assert_eq!(summary["seed"], 5);
    assert_eq!(summary["steps"], 2000);
    assert_eq!(summary["population"], 100);
    assert!(summary["wall_seconds"].as_f64().expect("number") > 0.0);
    assert!(summary["steps_per_second"].as_f64().expect("number") > 0.0);
    let creatures = summary["creatures"].as_array().expect("array");
    assert_eq!(creatures.len(), 100);
    let movers: Vec<_> = creatures
        .iter()
        .filter(|c| c["type_name"] == "ancestor")
        .collect();
    assert_eq!(movers.len(), 1);
    // The ancestor crawled its 2,000 steps' worth; the food stayed put.
    let d = movers[0]["distance"].as_f64().expect("number");
    assert!((d - 13.43).abs() < 0.05, "ancestor moved {d}");
    let still = creatures.iter().filter(|c| c["type_name"] == "food");
    assert!(
        still.clone().count() == 99
            && still
                .into_iter()
                .all(|c| c["distance"].as_f64().expect("n") < 1e-12)
    );
    // positions.csv: a header, then 200 points × 5 samples (steps 0, 500, …, 2000).
    let csv = std::fs::read_to_string(out_dir.join("positions.csv")).expect("positions");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("step,creature,type,point,x,y,friction"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 200 * 5);
    assert!(rows.last().expect("rows").starts_with("2000,"));
    // No leftover temporary files.
    let names: Vec<String> = std::fs::read_dir(&out_dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    let mut names = names;
    names.sort();
    assert_eq!(
        names,
        [
            ".stickyfeet.json",
            "bodies.jsonl.gz",
            "captures.png",
            "census.csv",
            "checkpoints",
            "events.csv",
            "gallery.png",
            "lineage.png",
            "positions.csv",
            "report.html",
            "speed.png",
            "summary.json",
            "types.csv",
            "world.png"
        ]
    );
}

#[test]
fn an_existing_run_is_not_overwritten_without_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/waddler.ron");
    let s = scenario.to_str().expect("utf-8 path");
    let first = stickyfeet(&["run", s, "--steps", "100", "--out", "o"], dir.path());
    assert!(first.status.success());
    let before = std::fs::read(dir.path().join("o/summary.json")).expect("summary");
    let again = stickyfeet(&["run", s, "--steps", "200", "--out", "o"], dir.path());
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    assert_eq!(
        std::fs::read(dir.path().join("o/summary.json")).expect("summary"),
        before
    );
    let forced = stickyfeet(
        &["run", s, "--steps", "200", "--out", "o", "--force"],
        dir.path(),
    );
    assert!(forced.status.success());
    assert_ne!(
        std::fs::read(dir.path().join("o/summary.json")).expect("summary"),
        before
    );
}

fn hash_of(args: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", "o", "--quiet"]);
    let out = stickyfeet(&all, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("o/summary.json")).expect("summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["state_hash"].as_str().expect("hash").to_string()
}

#[test]
fn same_scenario_and_seed_give_the_same_final_state() {
    let scenario = repo().join("scenarios/crowd.ron");
    let s = scenario.to_str().expect("utf-8 path");
    let a = hash_of(&[s, "--steps", "3000", "--seed", "11"]);
    let b = hash_of(&[s, "--steps", "3000", "--seed", "11"]);
    let c = hash_of(&[s, "--steps", "3000", "--seed", "12"]);
    assert_eq!(a, b);
    assert_ne!(a, c, "another seed should place the crowd elsewhere");
    assert_eq!(a.len(), 16);
}

#[test]
fn check_reports_valid_files_and_rejects_bad_ones() {
    let root = repo();
    let out = stickyfeet(
        &[
            "check",
            "scenarios/lone_ancestor.ron",
            "assets/creatures/waddler.ron",
            "assets/creatures/ancestor.ron",
        ],
        &root,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("scenario `lone_ancestor` is valid: 100 creatures of 2 types, 2000000 steps"),
        "{text}"
    );
    assert!(
        text.contains("creature `waddler` is valid: 3 points, 3 segments, mouth and heart"),
        "{text}"
    );
    assert!(
        text.contains("creature `ancestor` is valid: 2 points, 1 segment, mouth and heart"),
        "{text}"
    );
}

#[test]
fn a_resumed_run_ends_exactly_as_an_uninterrupted_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let s = scenario.to_str().expect("utf-8 path");
    let common = ["--seed", "3", "--census-every", "500", "--quiet"];
    let run = |args: &[&str]| {
        let mut all: Vec<&str> = args.to_vec();
        all.extend_from_slice(&common);
        let out = stickyfeet(&all, dir.path());
        assert!(out.status.success(), "{}", stderr(&out));
    };
    run(&["run", s, "--steps", "12000", "--out", "straight"]);
    // Stopped at 4,000 steps, then resumed into its own folder up to 12,000.
    run(&[
        "run",
        s,
        "--steps",
        "4000",
        "--checkpoint-every",
        "2000",
        "--out",
        "resumed",
    ]);
    let ckpt = dir.path().join("resumed/checkpoints/step_0000002000.json");
    assert!(ckpt.is_file());
    let out = stickyfeet(
        &[
            "run",
            "--resume",
            ckpt.to_str().expect("utf-8"),
            "--steps",
            "12000",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |run: &str, file: &str| {
        std::fs::read_to_string(dir.path().join(run).join(file)).expect("output file")
    };
    let summary = |run: &str| -> serde_json::Value {
        serde_json::from_str(&read(run, "summary.json")).expect("json")
    };
    let (a, b) = (summary("straight"), summary("resumed"));
    assert_eq!(a["state_hash"], b["state_hash"]);
    assert_eq!(b["steps"], 12000);
    assert_eq!(b["resumed_from"], 2000);
    assert!(
        a["captures"].as_u64().expect("n") >= 5,
        "the run should evolve: {}",
        a["captures"]
    );
    for key in [
        "captures",
        "births",
        "types_ever",
        "live_types",
        "population",
        "creatures",
        "most_numerous",
        "numerics",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    // The resumed folder's tables continue the interrupted ones: identical to the straight run's.
    for file in ["census.csv", "events.csv", "types.csv", "bodies.jsonl.gz"] {
        let bytes = |run: &str| std::fs::read(dir.path().join(run).join(file)).expect("file");
        assert!(bytes("straight") == bytes("resumed"), "{file}");
    }
    assert_eq!(read("straight", "census.csv").lines().count(), 1 + 25);
}

#[test]
fn a_checkpoint_of_another_format_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("old.json"), r#"{"format": 0, "step": 5}"#).expect("write");
    let out = stickyfeet(&["run", "--resume", "old.json", "--out", "o"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("old.json: checkpoint format Some(0)"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn an_unwritable_output_folder_is_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("plain-file"), "not a folder").expect("write");
    let scenario = repo().join("scenarios/waddler.ron");
    let out = stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8"),
            "--steps",
            "10",
            "--out",
            "plain-file/run",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("plain-file/run: cannot create the output folder"),
        "{err}"
    );
}

/// Runs the waddler 10 steps into `dir/o` with a checkpoint at the end; returns its path.
fn waddler_checkpoint(dir: &std::path::Path) -> &'static str {
    let scenario = repo().join("scenarios/waddler.ron");
    let s = scenario.to_str().expect("utf-8");
    let args = [
        "run",
        s,
        "--steps",
        "10",
        "--checkpoint-every",
        "10",
        "--out",
        "o",
    ];
    let run = stickyfeet(&args, dir);
    assert!(run.status.success(), "{}", stderr(&run));
    "o/checkpoints/step_0000000010.json"
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_loses_nothing_already_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cp = waddler_checkpoint(dir.path());
    let exported = stickyfeet(&["export", cp, "--out", "x.txt"], dir.path());
    assert!(exported.status.success(), "{}", stderr(&exported));
    let before = std::fs::read(dir.path().join("x.txt")).expect("exported");
    // The next file is written to a "disk" that is full: /dev/full answers every write
    // with ENOSPC.
    std::os::unix::fs::symlink("/dev/full", dir.path().join("x.txt.partial")).expect("symlink");
    let again = stickyfeet(&["export", cp, "--out", "x.txt"], dir.path());
    assert_eq!(again.status.code(), Some(1));
    let err = stderr(&again);
    assert!(
        err.contains("x.txt: cannot write: No space left on device"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(dir.path().join("x.txt")).expect("kept"),
        before
    );
    assert!(
        !dir.path().join("x.txt.partial").exists(),
        "the temporary file is removed"
    );
}

#[test]
fn small_words_are_right() {
    let root = repo();
    // One creature of one kind is said so.
    let o = stickyfeet(&["check", "scenarios/waddler.ron"], &root);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("is valid: 1 creature of 1 type, 10000 steps"),
        "{text}"
    );
    // A lone creature file has no count alive: the column is blank, not 0.
    let o = stickyfeet(
        &["speed", "assets/creatures/ancestor.ron", "--steps", "200"],
        &root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let row: Vec<&str> = text.lines().nth(1).expect("a row").split('\t').collect();
    assert_eq!(row[1], "ancestor", "{text}");
    assert_eq!(row[2], "", "{text}");
    // --threads says what its default of 0 means.
    let o = stickyfeet(&["run", "--help"], &root);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("0, the default: one per core"), "{help}");
}

#[test]
fn export_says_what_it_wrote() {
    let dir = tempfile::tempdir().expect("temp dir");
    waddler_checkpoint(dir.path());
    let o = stickyfeet(
        &[
            "export",
            "o/checkpoints/step_0000000010.json",
            "--out",
            "x.txt",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("1 creature in the original format; wrote x.txt"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn every_run_ends_with_a_checkpoint_so_that_it_can_be_drawn_and_resumed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/waddler.ron");
    let s = scenario.to_str().expect("utf-8");
    let out = stickyfeet(
        &["run", s, "--steps", "300", "--out", "o", "--no-pictures"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out)
            .trim_end()
            .ends_with("draw its last step: stickyfeet render o --out o/world.png"),
        "{}",
        stdout(&out)
    );
    let last = dir.path().join("o/checkpoints/step_0000000300.json");
    assert!(last.is_file(), "no final checkpoint");
    let out = stickyfeet(&["render", "o", "--out", "o/world.png"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(dir.path().join("o/world.png").is_file());
    let out = stickyfeet(
        &[
            "run",
            "--resume",
            "o/checkpoints/step_0000000300.json",
            "--steps",
            "400",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        dir.path()
            .join("o/checkpoints/step_0000000400.json")
            .is_file()
    );
}

#[test]
fn a_finished_resume_run_again_says_the_run_is_already_there() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let s = scenario.to_str().expect("utf-8 path");
    let first = stickyfeet(
        &[
            "run",
            s,
            "--steps",
            "2000",
            "--checkpoint-every",
            "1000",
            "--out",
            "r",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(first.status.success(), "{}", stderr(&first));
    let ckpt = dir.path().join("r/checkpoints/step_0000001000.json");
    let summary = dir.path().join("r/summary.json");
    let before = std::fs::read(&summary).expect("summary");
    let again = stickyfeet(
        &[
            "run",
            "--resume",
            ckpt.to_str().expect("utf-8"),
            "--steps",
            "2000",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(again.status.success(), "{}", stderr(&again));
    let message = stderr(&again);
    assert!(
        message.contains("already at step 2000") && message.contains("run again"),
        "{message}"
    );
    // Redone to the same state: the hash is the first run's.
    let hash = |b: &[u8]| {
        let v: serde_json::Value = serde_json::from_slice(b).expect("json");
        v["state_hash"].as_str().expect("hash").to_string()
    };
    assert_eq!(
        hash(&std::fs::read(&summary).expect("summary")),
        hash(&before),
        "the redone run differs"
    );
    // A larger total still extends it.
    let extend = stickyfeet(
        &[
            "run",
            "--resume",
            ckpt.to_str().expect("utf-8"),
            "--steps",
            "2500",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(extend.status.success(), "{}", stderr(&extend));
}

#[test]
fn view_is_listed_in_every_build_and_says_how_to_build_it_without_the_feature() {
    let dir = tempfile::tempdir().expect("temp dir");
    let help = stickyfeet(&["--help"], dir.path());
    assert!(
        String::from_utf8_lossy(&help.stdout).contains("view"),
        "--help lists view"
    );
    if cfg!(feature = "viewer") {
        return;
    }
    for args in [
        &["view", "scenarios/lone_ancestor.ron"][..],
        &["view", "--help"][..],
        &["view"][..],
    ] {
        let out = stickyfeet(args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("--features viewer"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}
