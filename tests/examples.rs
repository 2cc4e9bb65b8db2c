//! Every example of the README and of `stickyfeet --help` runs as pasted, in the order shown.
//!
//! Each set runs in a scratch folder that holds what a clone holds for the examples to read
//! (`scenarios/`, `assets/`, `tests/data/`, linked, never written), so that the examples' own
//! outputs (`runs/…`, `imports/…`, `docs/accuracy`) land there and not in the repository.
//!
//! Two kinds of line are not run as pasted, and each is listed here with its reason:
//! - the development commands of the README (`cargo test …`, `cargo fmt …`): CI runs them;
//! - the Python package's install (`python3 -m venv … pip install ./python`): `python/ci.sh`
//!   builds the package, and `python/tests/test_readme.py` runs the README's Python lines;
//! - examples at the paper's scale, which take minutes to hours: [`SCALED`] gives each the
//!   options the test adds to make it small. A scaled example that is no longer shown fails the
//!   test, so the list stays true.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::repo;

/// Examples at the paper's scale, and the options the test appends to each.
const SCALED: &[(&str, &str)] = &[
    // the README's main job: 2,000,000 steps, minutes
    (
        "run scenarios/lone_ancestor.ron --out runs/lone_ancestor",
        "--steps 20000",
    ),
    // `replicate --help`'s first example: the paper's whole study, hours
    (
        "replicate scenarios/replication.ron --out runs/replication",
        "--runs 2 --steps 20000 --contest-steps 2000 --tournament-steps 2000 --quiet",
    ),
    // `replicate --help`'s shard of the runs: 10 of the paper's runs, an hour or more (here at the
    // first example's scale, into its folder: 2 runs, none of them in shard 3 of 10)
    (
        "replicate scenarios/replication.ron --out runs/replication --phase runs --shard 3/10",
        "--runs 2 --steps 20000 --contest-steps 2000 --tournament-steps 2000 --quiet",
    ),
    // the README's and `study --help`'s whole study: 2 arms of 20 runs of 500,000 steps, about 20 minutes
    (
        "study scenarios/study_paper.ron scenarios/study_energy.ron --out runs/study",
        "--runs 2 --steps 20000 --contest-steps 2000 --tournament-steps 2000 --quiet",
    ),
    // the README's study of sexual reproduction: the same size
    (
        "study scenarios/study_paper.ron scenarios/study_mating.ron --out runs/study-mating",
        "--runs 2 --steps 20000 --contest-steps 2000 --tournament-steps 2000 --quiet",
    ),
    // the README's study of torsional springs: the same size
    (
        "study scenarios/study_paper.ron scenarios/study_torsion.ron --out runs/study-torsion",
        "--runs 2 --steps 20000 --contest-steps 2000 --tournament-steps 2000 --quiet",
    ),
];

/// A scratch folder holding links to what the examples read.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("scratch folder");
    for part in ["scenarios", "assets"] {
        std::os::unix::fs::symlink(repo().join(part), dir.path().join(part)).expect("link");
    }
    std::fs::create_dir(dir.path().join("tests")).expect("tests folder");
    std::os::unix::fs::symlink(repo().join("tests/data"), dir.path().join("tests/data"))
        .expect("link");
    dir
}

/// The host app example, as `cargo test` builds it beside the test binaries.
fn host_app_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary");
    // target/<profile>/deps/examples-… → target/<profile>/examples/host_app
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .expect("the test binary's profile folder");
    let bin = profile.join("examples/host_app");
    assert!(
        bin.exists(),
        "{} is missing: `cargo test` builds it with the tests; with `--test examples` alone, \
         build it first (`cargo build --example host_app`, in the same profile)",
        bin.display()
    );
    bin
}

/// Runs one example; the scaled ones with their options added. Returns its standard output.
fn run(dir: &Path, program: &Path, args: &str, used: &mut BTreeSet<&'static str>) -> String {
    assert!(
        !args.contains(['"', '\'', '$', '|', '&', ';', '*', '`']),
        "an example needs a shell to run, which this test does not have: {args}"
    );
    let mut words: Vec<String> = args.split_whitespace().map(str::to_owned).collect();
    for (example, extra) in SCALED {
        if args == *example {
            used.insert(example);
            words.extend(extra.split_whitespace().map(str::to_owned));
        }
    }
    let out = Command::new(program)
        .args(&words)
        .current_dir(dir)
        .output()
        .expect("start the example");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "example failed ({}): {} {}\nstdout:\n{stdout}\nstderr:\n{}",
        out.status,
        program.display(),
        words.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The lines of the README's `sh` blocks, comments and blank lines left out, in order.
fn readme_lines(readme: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let code = t.split(" # ").next().unwrap_or("").trim();
        if !code.is_empty() && !code.starts_with('#') {
            lines.push(code.to_owned());
        }
    }
    lines
}

/// The files the README's "A first run" table says the main job's folder holds.
fn first_run_files(readme: &str) -> Vec<String> {
    let section = readme
        .split("\n## A first run")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the README has a section \"A first run\"");
    let mut files = Vec::new();
    for row in section.lines().filter(|l| l.starts_with("| `")) {
        let first = row.split('|').nth(1).unwrap_or("");
        files.extend(first.split('`').skip(1).step_by(2).map(str::to_owned));
    }
    assert!(
        files.len() >= 5,
        "the table lists the run's files: {files:?}"
    );
    files
}

#[test]
fn the_readmes_examples_run_as_pasted_in_order() {
    let readme = std::fs::read_to_string(repo().join("README.md")).expect("README.md");
    let lines = readme_lines(&readme);
    let dir = scratch();
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_stickyfeet"));
    let mut used = BTreeSet::new();
    let mut ran = 0;
    for line in &lines {
        if let Some(args) = line.strip_prefix("cargo run --release -- ") {
            run(dir.path(), &bin, args, &mut used);
        } else if let Some(args) = line.strip_prefix("cargo run --release --example host_app -- ") {
            let out = run(dir.path(), &host_app_binary(), args, &mut used);
            assert!(out.starts_with("host: "), "the host app reports: {out}");
        } else if line.starts_with("cargo run --release --features viewer -- view ") {
            continue; // a window: tests/viewer.rs runs these under Xvfb
        } else if line.starts_with("cargo test ") || line.starts_with("cargo fmt ") {
            continue; // development commands: CI runs them
        } else if line.starts_with("python3 -m venv ") {
            // the Python package's install: python/ci.sh builds it (a second build of the
            // library, minutes) and python/tests/test_readme.py runs the README's Python lines
            continue;
        } else {
            panic!("the README shows a command this test does not know how to run: {line}");
        }
        ran += 1;
    }
    assert!(ran >= 10, "the README's examples ran: {ran} of {lines:?}");

    // The main job's folder holds what "A first run" says (its steps cut, so its checkpoint's
    // name has the step it reached).
    let main_job = dir.path().join("runs/lone_ancestor");
    for file in first_run_files(&readme) {
        let file = if file.starts_with("checkpoints/step_") {
            "checkpoints/step_0000020000.json".to_owned()
        } else {
            file
        };
        assert!(
            main_job.join(&file).exists(),
            "the README says the main job writes {file}; its folder holds {:?}",
            std::fs::read_dir(&main_job)
                .map(|d| d.flatten().map(|e| e.file_name()).collect::<Vec<_>>())
                .unwrap_or_default()
        );
    }
    for (example, _) in SCALED.iter().filter(|(e, _)| e.starts_with("run ")) {
        assert!(
            used.contains(example),
            "the README no longer shows `{example}`"
        );
    }
}

/// The examples of `stickyfeet --help`, then of each command's `--help`, in the order the
/// commands are listed.
fn help_examples(bin: &Path) -> Vec<String> {
    let help = |args: &[&str]| {
        let out = Command::new(bin).args(args).output().expect("help");
        assert!(out.status.success(), "{args:?}");
        String::from_utf8(out.stdout).expect("UTF-8 help")
    };
    let examples = |text: &str| -> Vec<String> {
        text.lines()
            .skip_while(|l| !l.starts_with("Example"))
            .filter_map(|l| l.strip_prefix("  stickyfeet "))
            .map(|l| l.trim().to_owned())
            .collect()
    };
    let top = help(&["--help"]);
    let mut all = examples(&top);
    let commands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        // `view` opens a window: tests/viewer.rs runs its examples under Xvfb.
        .filter(|c| *c != "help" && *c != "view")
        .map(str::to_owned)
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");
    for c in &commands {
        let found = examples(&help(&[c, "--help"]));
        assert!(
            !found.is_empty(),
            "`stickyfeet {c} --help` shows no example"
        );
        all.extend(found);
    }
    all
}

#[test]
fn the_help_examples_run_as_pasted_in_order() {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_stickyfeet"));
    let examples = help_examples(&bin);
    let dir = scratch();
    let mut used = BTreeSet::new();
    for args in &examples {
        run(dir.path(), &bin, args, &mut used);
    }
    for (example, _) in SCALED.iter().filter(|(e, _)| e.starts_with("replicate ")) {
        assert!(
            used.contains(example),
            "`--help` no longer shows `{example}`"
        );
    }
    // Spot checks that the chain did what it shows: the resume reached its new total, the
    // replication wrote its report.
    let summary = std::fs::read_to_string(dir.path().join("runs/demo/summary.json"))
        .expect("runs/demo/summary.json");
    assert!(summary.contains("\"steps\": 300000"), "{summary}");
    assert!(
        dir.path()
            .join("runs/replication/report/report.md")
            .exists()
    );
}
