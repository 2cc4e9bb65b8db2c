//! `stickyfeet study` at a small scale: the paper's world and the energy model as two arms, every
//! output written, the counts adding up, the rule on in one arm only, a cross-rule tournament
//! whose groups mix the arms, and a second invocation that reruns nothing.

mod common;

use std::path::Path;

fn study(out: &Path) -> std::process::Output {
    std::process::Command::new(common::bin())
        .arg("study")
        .arg(common::repo().join("scenarios/study_paper.ron"))
        .arg(common::repo().join("scenarios/study_energy.ron"))
        .args([
            "--runs",
            "3",
            "--steps",
            "40000",
            "--contest-steps",
            "3000",
            "--tournament-steps",
            "3000",
            "--jobs",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(out)
        .output()
        .expect("stickyfeet runs")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_small_study_of_two_arms_writes_everything_and_resumes_unchanged() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let out = dir.path().join("study");
    let first = study(&out);
    assert!(first.status.success(), "{}", common::stderr(&first));

    for arm in ["study_paper", "study_energy"] {
        assert!(out.join(arm).join("report/report.md").is_file(), "{arm}");
        for seed in 1..=3 {
            let run = out.join(arm).join(format!("runs/seed_{seed:04}"));
            // The rule is on in the energy arm only.
            assert_eq!(
                run.join("energy.csv").exists(),
                arm == "study_energy",
                "{}",
                run.display()
            );
        }
    }

    let json: serde_json::Value =
        serde_json::from_str(&read(&out.join("study.json"))).expect("study.json");
    let arms = json["arms"].as_array().expect("arms");
    assert_eq!(arms.len(), 2);
    for arm in arms {
        let r = &arm["report"];
        let n = |k: &str| r[k].as_u64().expect("a count");
        assert_eq!(n("later_wins") + n("earlier_wins") + n("ties"), 3);
        assert_eq!(arm["winners"].as_array().expect("winners").len(), 3);
    }

    // winners.csv: one row per run and arm, each body's size as its checkpoint has it.
    let csv = read(&out.join("winners.csv"));
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6);
    for row in &rows {
        let (arm, seed, t) = (row[0], row[1], row[2]);
        let cp_path = out
            .join(arm)
            .join(format!(
                "runs/seed_{:04}",
                seed.parse::<u64>().expect("seed")
            ))
            .join("checkpoints/step_0000040000.json");
        let cp: serde_json::Value = serde_json::from_str(&read(&cp_path)).expect("checkpoint");
        let body = &cp["types"][t]["description"];
        assert_eq!(
            body["points"].as_array().expect("points").len().to_string(),
            row[5],
            "{row:?}"
        );
        assert_eq!(
            body["segments"]
                .as_array()
                .expect("segments")
                .len()
                .to_string(),
            row[6],
            "{row:?}"
        );
        let speed: f64 = row[8].parse().expect("speed");
        assert!(speed.is_finite() && speed >= 0.0, "{row:?}");
    }

    // The cross-rule tournament: 6 entrants, taken in turn from each arm.
    let bracket: serde_json::Value =
        serde_json::from_str(&read(&out.join("cross/bracket.json"))).expect("bracket");
    let entrants: Vec<&str> = bracket["tier1"][0]["entrants"]
        .as_array()
        .expect("entrants")
        .iter()
        .filter_map(|e| e.as_str())
        .collect();
    assert_eq!(entrants.len(), 6, "{entrants:?}");
    assert!(entrants[0].starts_with("study_paper: ") && entrants[1].starts_with("study_energy: "));
    let champion = json["cross"]["champion"].as_str().expect("champion");
    let arm = json["champion_arm"].as_str().expect("champion arm");
    assert!(
        champion.starts_with(&format!("{arm}: ")),
        "{champion} from {arm}"
    );
    assert!(out.join("winners.png").is_file() && out.join("winners.svg").is_file());
    let report = read(&out.join("report.md"));
    assert!(
        report.contains("study_energy minus study_paper"),
        "{report}"
    );
    assert!(report.contains(champion), "{report}");

    // Again: everything is found on disk and nothing changes.
    let summary = out.join("study_energy/runs/seed_0001/summary.json");
    let before = std::fs::metadata(&summary)
        .and_then(|m| m.modified())
        .expect("mtime");
    let again = study(&out);
    assert!(again.status.success(), "{}", common::stderr(&again));
    assert_eq!(read(&out.join("report.md")), report);
    assert_eq!(read(&out.join("winners.csv")), csv);
    let after = std::fs::metadata(&summary)
        .and_then(|m| m.modified())
        .expect("mtime");
    assert_eq!(before, after, "a finished run was run again");
}

#[test]
fn two_arms_of_one_name_are_refused() {
    let temp = tempfile::tempdir().expect("a temp folder");
    let dir = temp.path().join("out");
    let paper = common::repo().join("scenarios/study_paper.ron");
    let out = std::process::Command::new(common::bin())
        .arg("study")
        .arg(&paper)
        .arg(&paper)
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("stickyfeet runs");
    assert_eq!(out.status.code(), Some(2));
    let err = common::stderr(&out);
    assert!(
        err.contains("study_paper.ron") && err.contains("its own name"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing written");
}

#[test]
fn a_replication_whose_hunters_die_out_reports_it_instead_of_failing() {
    // The ancestor starts with almost nothing and starves long before the early step.
    let temp = tempfile::tempdir().expect("a temp folder");
    let dir = temp.path();
    let creatures = common::repo().join("assets/creatures");
    std::fs::write(
        dir.join("starving.ron"),
        format!(
            "(name: \"starving\", steps: 4000,\n\
             evolution: (energy: (initial: 0.5)),\n\
             population: [(creature: {:?}, placement: At(x: 35.0, y: 26.25, angle_degrees: 0.0)),\n\
             (creature: {:?}, count: 20)])",
            creatures.join("ancestor.ron"),
            creatures.join("food.ron")
        ),
    )
    .expect("scenario");
    std::fs::write(
        dir.join("replication.ron"),
        "(name: \"starving\", world: \"starving.ron\", runs: 2,\n\
         contest: (copies: 5, steps: 100), tournament: (group: 2, copies: 2, steps: 100, seed: 1))",
    )
    .expect("replication");
    let out = std::process::Command::new(common::bin())
        .arg("replicate")
        .arg(dir.join("replication.ron"))
        .args(["--quiet", "--out"])
        .arg(dir.join("out"))
        .output()
        .expect("stickyfeet runs");
    assert!(out.status.success(), "{}", common::stderr(&out));
    let report: serde_json::Value =
        serde_json::from_str(&read(&dir.join("out/report/report.json"))).expect("report");
    assert_eq!(report["died_out"], 2);
    assert_eq!(report["later_wins"], 0);
    assert_eq!(report["champion"], "–");
    let csv = read(&dir.join("out/report/contests.csv"));
    assert_eq!(
        csv.lines().filter(|l| l.ends_with(",died out")).count(),
        2,
        "{csv}"
    );
    assert!(
        read(&dir.join("out/report/report.md")).contains("Hunters died out in 2 of the 2 runs")
    );
    // Each run's summary says why: its one hunter starved.
    let summary: serde_json::Value =
        serde_json::from_str(&read(&dir.join("out/runs/seed_0001/summary.json"))).expect("summary");
    assert_eq!(summary["energy"]["hunters"], 0, "{summary}");
    assert_eq!(summary["energy"]["starved"], 1, "{summary}");
}

/// The small study of two arms, its phases in shards (`--phase P --shard I/N`), gives what one
/// process gives: every arm's contests, the cross-rule bracket, winners.csv, report.md.
#[test]
fn a_study_in_sharded_phases_gives_what_one_process_gives() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let run = |out: &Path, args: &[&str]| {
        let o = std::process::Command::new(common::bin())
            .arg("study")
            .arg(common::repo().join("scenarios/study_paper.ron"))
            .arg(common::repo().join("scenarios/study_energy.ron"))
            .args([
                "--runs",
                "3",
                "--steps",
                "20000",
                "--contest-steps",
                "1500",
                "--tournament-steps",
                "1500",
                "--jobs",
                "1",
                "--quiet",
                "--out",
            ])
            .arg(out)
            .args(args)
            .output()
            .expect("stickyfeet runs");
        assert!(o.status.success(), "{args:?}: {}", common::stderr(&o));
    };
    let one = dir.path().join("one");
    run(&one, &[]);
    let sharded = dir.path().join("sharded");
    // The report refuses before its inputs exist.
    let refused = std::process::Command::new(common::bin())
        .arg("study")
        .arg(common::repo().join("scenarios/study_paper.ron"))
        .args(["--phase", "report", "--out"])
        .arg(&sharded)
        .output()
        .expect("stickyfeet runs");
    assert!(!refused.status.success());
    assert!(common::stderr(&refused).contains("--phase runs"));
    for phase in ["runs", "contests", "tournament"] {
        for shard in ["2/2", "1/2"] {
            run(&sharded, &["--phase", phase, "--shard", shard]);
        }
    }
    run(&sharded, &["--phase", "tournament"]);
    run(&sharded, &["--phase", "report"]);
    let mut files = vec![
        "winners.csv".to_string(),
        "report.md".to_string(),
        "cross/bracket.json".to_string(),
    ];
    for arm in ["study_paper", "study_energy"] {
        files.push(format!("{arm}/report/contests.csv"));
        files.push(format!("{arm}/tournament/bracket.json"));
    }
    for f in &files {
        assert_eq!(read(&one.join(f)), read(&sharded.join(f)), "{f} differs");
    }
}
