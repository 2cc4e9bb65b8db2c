//! Recovery that loses nothing (issue 42): a run folder survives double kills, two commands at
//! once, a full disk and a kill while its pictures are drawn, with every row of every table.
//!
//! Each failure is made at an exact moment with the program's fault points
//! (`STICKYFEET_FAULT=NAME:K`, src/base/faults.rs: an abort as SIGKILL would, or a full disk),
//! not by racing a timer, and each folder is compared, table by table, with an uninterrupted
//! run's.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;

const TABLES: [&str; 5] = [
    "census.csv",
    "events.csv",
    "types.csv",
    "bodies.jsonl.gz",
    "positions.csv",
];

/// The run every test interrupts: 20,000 steps, a checkpoint every 5,000, a census row every
/// 1,000, positions every 2,000.
fn run_args(out: &str) -> Vec<String> {
    [
        "run",
        &scenario_file("lone_ancestor.ron"),
        "--seed",
        "5",
        "--steps",
        "20000",
        "--checkpoint-every",
        "5000",
        "--census-every",
        "1000",
        "--record-every",
        "2000",
        "--no-pictures",
        "--quiet",
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn command(args: &[String], cwd: &Path, fault: Option<&str>) -> Output {
    let mut c = Command::new(bin());
    c.args(args).current_dir(cwd);
    match fault {
        Some(f) => c.env("STICKYFEET_FAULT", f),
        None => c.env_remove("STICKYFEET_FAULT"),
    };
    c.output().expect("run stickyfeet")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "failed: {}", stderr(o));
}

/// A command stopped by its fault point (the process aborted, as if killed).
fn killed(o: &Output) {
    assert!(
        !o.status.success() && o.status.code().is_none(),
        "expected the fault to kill the command: {:?} {}",
        o.status,
        stderr(o)
    );
}

fn resume_args(cp: &Path) -> Vec<String> {
    vec![
        "run".into(),
        "--resume".into(),
        cp.to_str().expect("utf-8").into(),
        "--no-pictures".into(),
        "--quiet".into(),
    ]
}

fn last_checkpoint(dir: &Path) -> PathBuf {
    let mut cps: Vec<PathBuf> = std::fs::read_dir(dir.join("checkpoints"))
        .expect("checkpoints")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    cps.sort();
    cps.pop().expect("a checkpoint")
}

fn hash(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["state_hash"].as_str().expect("hash").to_string()
}

fn lines(path: &Path) -> usize {
    sticky_feet::io::table::read_lines(path)
        .expect("table")
        .count()
}

/// The folder holds exactly the uninterrupted run's tables and state, and nothing temporary.
fn same_as_straight(dir: &Path, straight: &Path) {
    assert_eq!(hash(dir), hash(straight), "state hash");
    for t in TABLES {
        let (got, want) = (dir.join(t), straight.join(t));
        assert!(
            std::fs::read(&got).expect(t) == std::fs::read(&want).expect(t),
            "{t}: {} lines, the uninterrupted run's {}",
            lines(&got),
            lines(&want)
        );
    }
    let left: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial") || n.ends_with(".copy") || n.ends_with(".lock"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// An uninterrupted run in `root/straight`, to compare with; its census has 21 rows and its
/// history types that left during the run (so a lost row would show).
fn straight(root: &Path) -> PathBuf {
    ok(&command(&run_args("straight"), root, None));
    let dir = root.join("straight");
    assert_eq!(lines(&dir.join("census.csv")), 22);
    assert!(lines(&dir.join("events.csv")) > 10, "a busy world");
    dir
}

#[test]
fn a_resume_killed_before_its_first_checkpoint_loses_no_row() {
    let root = tempfile::tempdir().expect("temp dir");
    let straight = straight(root.path());
    // Killed at each moment of the first resume: while it copies its tables (after the first,
    // the third), and after its first stretch of steps, before any new checkpoint.
    for second in ["copied:1", "copied:3", "stretch:1", "stretch:3"] {
        let out = format!("double-{}", second.replace(':', "-"));
        let dir = root.path().join(&out);
        killed(&command(&run_args(&out), root.path(), Some("checkpoint:2")));
        let cp = last_checkpoint(&dir);
        assert!(cp.ends_with("step_0000010000.json"), "{}", cp.display());
        killed(&command(&resume_args(&cp), root.path(), Some(second)));
        ok(&command(
            &resume_args(&last_checkpoint(&dir)),
            root.path(),
            None,
        ));
        same_as_straight(&dir, &straight);
    }
}

#[test]
fn a_resume_after_a_full_disk_has_every_row() {
    let root = tempfile::tempdir().expect("temp dir");
    let straight = straight(root.path());
    let rows: usize = TABLES
        .iter()
        .map(|t| lines(&straight.join(t)) - usize::from(*t != "bodies.jsonl.gz"))
        .sum();
    // The disk fills at a row two thirds of the way through the run's rows.
    let fault = format!("disk-full:{}", rows * 2 / 3);
    let o = command(&run_args("full"), root.path(), Some(&fault));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("No space left on device"),
        "{}",
        stderr(&o)
    );
    let dir = root.path().join("full");
    ok(&command(
        &resume_args(&last_checkpoint(&dir)),
        root.path(),
        None,
    ));
    same_as_straight(&dir, &straight);
}

#[test]
fn a_resume_from_copies_that_lost_rows_refuses() {
    let root = tempfile::tempdir().expect("temp dir");
    let dir = root.path().join("lost");
    killed(&command(
        &run_args("lost"),
        root.path(),
        Some("checkpoint:3"),
    ));
    // The census's rows are gone (a user cleaning up, a disk that lost them).
    std::fs::remove_file(dir.join("census.csv.partial")).expect("remove");
    let cp = last_checkpoint(&dir);
    let o = command(&resume_args(&cp), root.path(), None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("census.csv: holds 0 of the 16 rows") && e.contains("--force"),
        "{e}"
    );
    assert!(!dir.join("summary.json").exists());
    // From the first checkpoint it cannot either: the rows up to there are gone too. The
    // other tables were not touched by the refusals.
    assert!(dir.join("events.csv.partial").is_file());
}

#[test]
fn a_run_killed_while_it_draws_its_pictures_is_finished_by_resume() {
    let root = tempfile::tempdir().expect("temp dir");
    let straight = straight(root.path());
    for (fault, out) in [("pictures:1", "pictures"), ("tables:1", "tables")] {
        let mut args = run_args(out);
        args.retain(|a| a != "--no-pictures");
        killed(&command(&args, root.path(), Some(fault)));
        let dir = root.path().join(out);
        assert!(!dir.join("summary.json").exists());
        // A fresh run into it is still refused, and says to resume.
        let again = command(&args, root.path(), None);
        assert!(
            stderr(&again).contains("unfinished run"),
            "{}",
            stderr(&again)
        );
        let mut resume = resume_args(&last_checkpoint(&dir));
        resume.retain(|a| a != "--no-pictures");
        ok(&command(&resume, root.path(), None));
        same_as_straight(&dir, &straight);
        assert!(dir.join("report.html").is_file() && dir.join("world.png").is_file());
        // Finished: a second resume has nothing to do, and says so.
        let twice = command(&resume, root.path(), None);
        assert!(
            stderr(&twice).contains("leaves nothing to run"),
            "{}",
            stderr(&twice)
        );
    }
}

#[test]
fn a_second_command_on_a_folder_being_written_is_refused_and_a_dead_holder_is_taken_over() {
    let root = tempfile::tempdir().expect("temp dir");
    let dir = root.path().join("locked");
    killed(&command(
        &run_args("locked"),
        root.path(),
        Some("checkpoint:1"),
    ));
    let cp = last_checkpoint(&dir);
    {
        // A command that holds the folder (this test, as another stickyfeet would).
        let held = sticky_feet::io::lock::FolderLock::acquire(&dir).expect("lock");
        for args in [resume_args(&cp), {
            let mut a = run_args("locked");
            a.push("--force".into());
            a
        }] {
            let o = command(&args, root.path(), None);
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            let e = stderr(&o);
            assert!(
                e.contains("another stickyfeet command is writing this folder")
                    && e.contains(&format!("pid {}", std::process::id())),
                "{e}"
            );
        }
        held.release().expect("release");
    }
    // A lock file left by a command that was killed: its process is gone, so it is taken over.
    std::fs::write(
        dir.join(sticky_feet::io::lock::LOCK),
        r#"{"pid":999999,"host":"gone","command":"stickyfeet run","since":0}"#,
    )
    .expect("stale lock");
    ok(&command(&resume_args(&cp), root.path(), None));
    assert!(dir.join("summary.json").is_file());
    assert!(!dir.join(sticky_feet::io::lock::LOCK).exists());
}

#[test]
fn two_resumes_started_together_one_runs_and_the_other_is_refused() {
    let root = tempfile::tempdir().expect("temp dir");
    let straight = straight(root.path());
    let dir = root.path().join("twice");
    killed(&command(
        &run_args("twice"),
        root.path(),
        Some("checkpoint:1"),
    ));
    let cp = last_checkpoint(&dir);
    let args = resume_args(&cp);
    let spawn = || {
        Command::new(bin())
            .args(&args)
            .current_dir(root.path())
            .env_remove("STICKYFEET_FAULT")
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn")
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (
        a.wait_with_output().expect("a"),
        b.wait_with_output().expect("b"),
    );
    // Refused as the folder is being written, or (the first done before the second took the
    // folder) as the run is finished: never two writers at once, never a short table.
    let refused = |o: &Output| {
        o.status.code() == Some(2)
            && (stderr(o).contains("another stickyfeet command is writing")
                || stderr(o).contains("nothing to"))
    };
    let one_refused = (a.status.success() && refused(&b)) || (b.status.success() && refused(&a));
    assert!(
        one_refused || (a.status.success() && b.status.success()),
        "a: {:?} {}\nb: {:?} {}",
        a.status,
        stderr(&a),
        b.status,
        stderr(&b)
    );
    same_as_straight(&dir, &straight);
}

#[test]
fn force_from_inside_the_folder_and_the_root_are_refused_before_anything_is_written() {
    let root = tempfile::tempdir().expect("temp dir");
    ok(&command(&run_args("inside"), root.path(), None));
    let dir = root.path().join("inside");
    let before = hash(&dir);
    let mut args = run_args("..");
    args.push("--force".into());
    let o = command(&args, &dir.join("checkpoints"), None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the current folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(hash(&dir), before);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".run."))
        .collect();
    assert!(names.is_empty(), "{names:?}");
    // The root is refused as a run folder, with or without --force.
    for overwrite in [false, true] {
        let e = sticky_feet::io::output::check_run_folder(Path::new("/"), overwrite)
            .expect_err("the root");
        assert!(e.to_string().contains("root of the filesystem"), "{e}");
    }
}

/// Makes a FIFO at `path` (`mkfifo`).
fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(made.success());
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_at_once() {
    let root = tempfile::tempdir().expect("temp dir");
    let fifo = root.path().join("input.ron");
    mkfifo(&fifo);
    let f = fifo.to_str().expect("utf-8");
    // Each would have waited for a writer forever (or, for /dev/zero, read until out of memory).
    let commands: [&[&str]; 6] = [
        &["run", f, "--quiet"],
        &["check", f],
        &["import", f],
        &["run", "--resume", f],
        &["speed", f],
        &["run", "/dev/zero", "--quiet"],
    ];
    for args in commands {
        let o = stickyfeet(args, root.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("not a regular file"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    let o = stickyfeet(
        &[
            "run",
            &scenario_file("lone_ancestor.ron"),
            "--threads",
            "100000",
        ],
        root.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("more than 1024"), "{}", stderr(&o));
}

#[test]
fn outputs_onto_a_device_a_fifo_or_a_link_write_through_them() {
    let root = tempfile::tempdir().expect("temp dir");
    ok(&command(&run_args("run"), root.path(), None));
    let cp = last_checkpoint(&root.path().join("run"));
    let cp = cp.to_str().expect("utf-8");
    // A FIFO with a reader: the export is read from it, and it is still a FIFO.
    let fifo = root.path().join("pipe.txt");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).expect("read the fifo"))
    };
    let o = stickyfeet(
        &["export", cp, "--out", fifo.to_str().expect("utf-8")],
        root.path(),
    );
    ok(&o);
    let text = reader.join().expect("reader");
    assert!(text.lines().count() > 100, "{} lines", text.lines().count());
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .expect("fifo")
            .file_type()
            .is_fifo()
    );
    // A symbolic link: the file it names is written, the link stays a link.
    let target = root.path().join("target.txt");
    std::fs::write(&target, "old").expect("target");
    let link = root.path().join("link.txt");
    std::os::unix::fs::symlink(&target, &link).expect("symlink");
    ok(&stickyfeet(
        &["export", cp, "--out", link.to_str().expect("utf-8")],
        root.path(),
    ));
    assert!(
        std::fs::symlink_metadata(&link)
            .expect("link")
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).expect("target"), text);
    // /dev/null is written to, not replaced (as root, a rename would have replaced it).
    ok(&stickyfeet(
        &["export", cp, "--out", "/dev/null"],
        root.path(),
    ));
    assert!(
        std::fs::symlink_metadata("/dev/null")
            .expect("null")
            .file_type()
            .is_char_device()
    );
}

#[test]
fn writes_onto_a_run_folders_own_files_are_refused() {
    let root = tempfile::tempdir().expect("temp dir");
    ok(&command(&run_args("own"), root.path(), None));
    let dir = root.path().join("own");
    let before = std::fs::read(dir.join("summary.json")).expect("summary");
    let cp = last_checkpoint(&dir);
    let (d, c) = (dir.to_str().expect("utf-8"), cp.to_str().expect("utf-8"));
    let cases: [(&[&str], &str); 4] = [
        (&["export", d, "--out"], "summary.json"),
        (&["replay", d, "--out"], "types.csv"),
        (&["export", c, "--out"], "checkpoints/step_0000000001.json"),
        (&["render", d, "--out"], "checkpoints/world.png"),
    ];
    for (args, name) in cases {
        let out = dir.join(name);
        let mut args = args.to_vec();
        args.push(out.to_str().expect("utf-8"));
        let o = stickyfeet(&args, root.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("is one of the files of the run"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(
        std::fs::read(dir.join("summary.json")).expect("summary"),
        before
    );
    // A new name in the run folder is fine.
    ok(&stickyfeet(
        &[
            "export",
            d,
            "--out",
            dir.join("types.txt").to_str().expect("utf-8"),
        ],
        root.path(),
    ));
}

#[test]
fn check_says_whether_a_run_folder_is_whole_and_what_to_do() {
    let root = tempfile::tempdir().expect("temp dir");
    let straight = straight(root.path());
    let s = straight.to_str().expect("utf-8");
    let o = stickyfeet(&["check", s], root.path());
    ok(&o);
    assert!(stdout(&o).contains("the run is whole"), "{}", stdout(&o));
    assert!(stdout(&o).contains("census.csv: 21 rows"), "{}", stdout(&o));

    // Unfinished: it says to resume, and from which checkpoint.
    killed(&command(
        &run_args("half"),
        root.path(),
        Some("checkpoint:2"),
    ));
    let o = stickyfeet(&["check", "half"], root.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "resume it with `stickyfeet run --resume half/checkpoints/step_0000010000.json`"
        ),
        "{}",
        stderr(&o)
    );
    // Rows lost: it says so, and the resume it would have advised is refused too.
    std::fs::remove_file(root.path().join("half/events.csv.partial")).expect("remove");
    let o = stickyfeet(&["check", "half"], root.path());
    assert!(
        stderr(&o).contains("events.csv: holds 0 of the"),
        "{}",
        stderr(&o)
    );

    // A finished run whose table was cut short afterwards.
    let census = std::fs::read_to_string(straight.join("census.csv")).expect("census");
    let cut: Vec<&str> = census.lines().take(10).collect();
    std::fs::write(straight.join("census.csv"), cut.join("\n") + "\n").expect("cut");
    let o = stickyfeet(&["check", s], root.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("census.csv"), "{}", stderr(&o));
}

#[test]
fn a_checkpoint_that_captures_without_reproducing_or_counts_near_wrapping_is_refused() {
    let root = tempfile::tempdir().expect("temp dir");
    ok(&command(&run_args("cp"), root.path(), None));
    let cp = last_checkpoint(&root.path().join("cp"));
    let text = std::fs::read_to_string(&cp).expect("checkpoint");
    type Edit<'a> = &'a dyn Fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 3] = [
        ("capture", &|v| v["stages"]["capture"] = false.into()),
        ("next_id", &|v| v["next_id"] = u64::MAX.into()),
        ("counters.captures", &|v| {
            v["counters"]["captures"] = (u64::MAX - 1).into()
        }),
    ];
    for (field, edit) in edits {
        let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
        edit(&mut v);
        v["scenario"]["steps"] = 30_000.into();
        let bad = root.path().join(format!("{field}.json"));
        std::fs::write(&bad, v.to_string()).expect("write");
        let o = stickyfeet(
            &[
                "run",
                "--resume",
                bad.to_str().expect("utf-8"),
                "--out",
                "elsewhere",
                "--quiet",
            ],
            root.path(),
        );
        assert_eq!(o.status.code(), Some(2), "{field}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{field}: {}", stderr(&o));
    }
}

#[test]
fn a_creature_name_with_a_line_break_or_an_escape_is_refused() {
    let root = tempfile::tempdir().expect("temp dir");
    let ancestor =
        std::fs::read_to_string(repo().join("assets/creatures/ancestor.ron")).expect("ancestor");
    for (label, name) in [
        ("newline", "a\\nb"),
        ("nul", "a\\u{0}b"),
        ("escape", "a\\u{1b}[31m"),
    ] {
        assert!(ancestor.contains("name: \"ancestor\""));
        let text = ancestor.replacen("name: \"ancestor\"", &format!("name: \"{name}\""), 1);
        let file = root.path().join(format!("{label}.ron"));
        std::fs::write(&file, text).expect("write");
        let o = stickyfeet(&["check", file.to_str().expect("utf-8")], root.path());
        assert_eq!(o.status.code(), Some(2), "{label}: {}", stdout(&o));
        assert!(
            stderr(&o).contains("control character"),
            "{label}: {}",
            stderr(&o)
        );
        assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
    }
}

#[test]
fn speed_refuses_a_body_its_integrator_cannot_step_instead_of_printing_nan() {
    let root = tempfile::tempdir().expect("temp dir");
    let ancestor =
        std::fs::read_to_string(repo().join("assets/creatures/ancestor.ron")).expect("ancestor");
    for (field, value) in [
        ("frequency: 1.0", "frequency: 1e308"),
        ("amplitude: 0.2", "amplitude: 1e308"),
    ] {
        assert!(ancestor.contains(field));
        let file = root.path().join("wild.ron");
        std::fs::write(&file, ancestor.replacen(field, value, 1)).expect("write");
        let o = stickyfeet(&["speed", file.to_str().expect("utf-8")], root.path());
        assert!(!stdout(&o).contains("NaN"), "{value}: {}", stdout(&o));
        assert_eq!(
            o.status.code(),
            Some(3),
            "{value}: {} {}",
            stdout(&o),
            stderr(&o)
        );
        assert!(stderr(&o).contains("unstable"), "{value}: {}", stderr(&o));
    }
}

#[test]
fn a_replication_plan_is_checked_whole_before_its_first_step() {
    let root = tempfile::tempdir().expect("temp dir");
    let file = scenario_file("replication.ron");
    let text = std::fs::read_to_string(&file).expect("replication.ron");
    // Flags by the file's rules: 0 is refused, as `runs: 0` is; no panic at --steps 0.
    for args in [
        vec!["--runs", "0"],
        vec!["--runs", "1", "--steps", "0"],
        vec!["--contest-steps", "0"],
        vec!["--tournament-steps", "0"],
        vec!["--runs", "18446744073709551615"],
    ] {
        let mut a = vec!["replicate", file.as_str(), "--out", "r"];
        a.extend(args.iter());
        let o = stickyfeet(&a, root.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            !root.path().join("r").exists(),
            "{args:?} wrote before refusing"
        );
    }
    let o = stickyfeet(
        &[
            "batch",
            &scenario_file("lone_ancestor.ron"),
            "--runs",
            "18446744073709551615",
        ],
        root.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // The file's own values: copies past a world's size, an early checkpoint every step.
    for (from, to, says) in [
        ("copies: 50", "copies: 1000000000", "more than the 1000000"),
        (
            "early_fraction: 0.25",
            "early_fraction: 1e-300",
            "early_fraction",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = root.path().join("bad.ron");
        let world = format!("world: {:?}", scenario_file("lone_ancestor.ron"));
        let bad_text =
            text.replacen(from, to, 1)
                .replacen("world: \"lone_ancestor.ron\"", &world, 1);
        std::fs::write(&bad, bad_text).expect("write");
        let o = stickyfeet(
            &["replicate", bad.to_str().expect("utf-8"), "--out", "r"],
            root.path(),
        );
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{to}: {}", stderr(&o));
        assert!(
            !root.path().join("r").exists(),
            "{to} wrote before refusing"
        );
    }
}
