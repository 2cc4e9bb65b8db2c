//! `stickyfeet replicate` and `stickyfeet tournament` at a small scale: every output is written,
//! the counts add up, the figure has one dot per contest, and a resumed replication changes
//! nothing.

mod common;

use std::path::Path;
use std::process::Command;

use sticky_feet::experiments::replication::wilson_interval;

fn replicate(out: &Path) -> std::process::Output {
    Command::new(common::bin())
        .args(["replicate"])
        .arg(common::repo().join("scenarios/replication.ron"))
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

#[test]
fn wilsons_interval_matches_the_textbook_values() {
    let (lo, hi) = wilson_interval(87, 100);
    assert!(
        (lo - 0.790_196).abs() < 1e-5 && (hi - 0.922_428).abs() < 1e-5,
        "{lo} {hi}"
    );
    let (lo, hi) = wilson_interval(8, 10);
    assert!(
        (lo - 0.490_162).abs() < 1e-5 && (hi - 0.943_318).abs() < 1e-5,
        "{lo} {hi}"
    );
    assert_eq!(wilson_interval(0, 4).0, 0.0);
}

#[test]
fn a_small_replication_writes_its_whole_report_and_resumes_unchanged() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("rep");
    let first = replicate(&out);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let report = out.join("report");
    for f in [
        "report.md",
        "report.json",
        "contests.csv",
        "figure5.svg",
        "figure5.png",
        "bracket.md",
        "winners.svg",
        "winners.png",
    ] {
        assert!(report.join(f).exists(), "{f} missing");
    }
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("report.json")).expect("report.json"),
    )
    .expect("report.json parses");
    let n = |k: &str| json[k].as_u64().expect(k);
    assert_eq!(n("runs"), 3);
    assert_eq!(n("early_step"), 10_000);
    assert_eq!(n("later_wins") + n("earlier_wins") + n("ties"), 3);
    // The disk it takes, part by part, adds up.
    let disk = &json["disk"];
    let part = |k: &str| disk[k].as_u64().expect(k);
    assert!(part("run_checkpoints") > 0 && part("run_tables") > 0);
    assert_eq!(
        part("run_checkpoints") + part("run_tables") + part("contests") + part("tournament"),
        part("total")
    );
    let md = std::fs::read_to_string(report.join("report.md")).expect("report.md");
    assert!(
        md.contains("Disk: ") && md.contains("the runs' checkpoints"),
        "{md}"
    );
    let contests = json["contests"].as_array().expect("contests");
    assert_eq!(contests.len(), 3);
    let csv = std::fs::read_to_string(report.join("contests.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 4, "{csv}");
    // One dot per contest actually run (not for a run whose type did not change).
    let run = contests
        .iter()
        .filter(|c| c["outcome"] != "same type")
        .count();
    let svg = std::fs::read_to_string(report.join("figure5.svg")).expect("svg");
    assert_eq!(svg.matches(r#"class="dot""#).count(), run);
    assert_eq!(part("contests") > 0, run > 0);
    for c in contests.iter().filter(|c| c["outcome"] != "same type") {
        let seed = c["seed"].as_u64().expect("seed");
        let dir = out.join(format!("contests/seed_{seed:04}"));
        assert!(dir.join("scenario.ron").exists() && dir.join("summary.json").exists());
    }
    let (lo, hi) = (
        json["later_share_95"][0].as_f64().expect("lo"),
        json["later_share_95"][1].as_f64().expect("hi"),
    );
    let share = json["later_share"].as_f64().expect("share");
    assert!(lo <= share && share <= hi && hi <= 1.0 && lo >= 0.0);
    // The champion is one of the runs' final winners.
    let champion = json["champion"].as_str().expect("champion");
    assert!(champion.starts_with("seed "), "{champion}");
    let bracket = std::fs::read_to_string(report.join("bracket.md")).expect("bracket");
    assert!(bracket.contains(&format!("Champion: **{champion}**")));

    // Again: everything is finished, so nothing changes.
    let again = replicate(&out);
    assert!(again.status.success());
    let csv_again = std::fs::read_to_string(report.join("contests.csv")).expect("csv");
    assert_eq!(csv, csv_again);
    let json_again: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("report.json")).expect("report.json"),
    )
    .expect("parses");
    assert_eq!(json_again["contests"], json["contests"]);
    assert_eq!(json_again["champion"], json["champion"]);
}

#[test]
fn a_tournament_of_a_batch_names_one_champion_from_each_tier() {
    let dir = tempfile::tempdir().expect("temp dir");
    let batch = dir.path().join("batch");
    let ok = Command::new(common::bin())
        .arg("batch")
        .arg(common::repo().join("scenarios/lone_ancestor.ron"))
        .args([
            "--runs",
            "4",
            "--steps",
            "20000",
            "--checkpoint-every",
            "20000",
            "--quiet",
            "--out",
        ])
        .arg(&batch)
        .status()
        .expect("batch runs");
    assert!(ok.success());
    let out = dir.path().join("t");
    let t = Command::new(common::bin())
        .arg("tournament")
        .arg(&batch)
        .args([
            "--group", "2", "--copies", "4", "--steps", "2000", "--quiet", "--out",
        ])
        .arg(&out)
        .output()
        .expect("tournament runs");
    assert!(t.status.success(), "{}", String::from_utf8_lossy(&t.stderr));
    let bracket: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("bracket.json")).expect("bracket.json"),
    )
    .expect("parses");
    let tier1 = bracket["tier1"].as_array().expect("tier1");
    assert_eq!(tier1.len(), 2);
    let winners: Vec<&str> = tier1
        .iter()
        .map(|e| e["winner"].as_str().expect("winner"))
        .collect();
    for (e, w) in tier1.iter().zip(&winners) {
        let entrants: Vec<&str> = e["entrants"]
            .as_array()
            .expect("entrants")
            .iter()
            .filter_map(|x| x.as_str())
            .collect();
        assert_eq!(entrants.len(), 2);
        assert!(entrants.contains(w));
    }
    let final_ = &bracket["final_"];
    let champion = bracket["champion"].as_str().expect("champion");
    assert!(winners.contains(&champion));
    assert_eq!(final_["winner"].as_str(), Some(champion));
    assert!(out.join("tier1_01/scenario.ron").exists() && out.join("final/summary.json").exists());
    // Run again into the same folder with other settings: no finished encounter of the old
    // settings is taken for one of the new.
    let again = Command::new(common::bin())
        .arg("tournament")
        .arg(&batch)
        .args([
            "--group", "2", "--copies", "3", "--steps", "2000", "--quiet", "--out",
        ])
        .arg(&out)
        .output()
        .expect("tournament runs");
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    for encounter in ["tier1_01", "tier1_02", "final"] {
        let scenario =
            std::fs::read_to_string(out.join(encounter).join("scenario.ron")).expect("scenario");
        assert!(
            scenario.contains("count: 3") && !scenario.contains("count: 4"),
            "{encounter}: {scenario}"
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(encounter).join("summary.json")).expect("summary"),
        )
        .expect("parses");
        let alive: u64 = summary["contest"]["alive"]
            .as_object()
            .expect("alive")
            .values()
            .filter_map(|v| v.as_u64())
            .sum();
        assert!(alive <= 6, "{encounter}: {alive} alive from 2 × 3 copies");
    }
}
