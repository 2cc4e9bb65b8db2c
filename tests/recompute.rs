//! Every number of the committed reports, recomputed from the committed per-run files.
//!
//! - `docs/replication/report.md`: the counts, the share of later wins and the section "Against
//!   the paper", from `docs/replication/contests.csv`.
//! - each study's `study-report.md` (`docs/studies/{energy,mating,torsion,mating/sweep}`): the
//!   contest rows from the arms' `*-contests.csv` (where committed), every mean, interval,
//!   difference, p-value and Holm's correction from `winners.csv`, the cross-rule tournament's
//!   champion and group wins from `cross-bracket.md`;
//! - the numbers that the studies' write-ups (`docs/studies/*.md`) draw from those files: the
//!   torsion knockout (`knockout.csv`), the winners without hinges, the capture ratios.
//!
//! What the committed files do not hold (each run's starvations, captures, types ever, crossing
//! shares, hunters that carry a hinge) is listed in each write-up as not recomputable.
//!
//! With `STICKYFEET_BLESS=1` the test rewrites the generated parts of the reports from the
//! per-run files instead of comparing them (after a change of the report's format).

use std::collections::BTreeMap;
use std::path::Path;

use sticky_feet::experiments::against_paper::{self, Outcomes};
use sticky_feet::experiments::replication::wilson_interval;
use sticky_feet::experiments::study::{Winner, differences, mean_cells};

mod common;
use common::repo;

/// A write-up's text with its line breaks and runs of spaces made single spaces, so that a
/// claim may wrap.
fn prose(path: &Path) -> String {
    read(path).split_whitespace().collect::<Vec<_>>().join(" ")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bless() -> bool {
    std::env::var_os("STICKYFEET_BLESS").is_some_and(|v| v == "1")
}

/// A CSV file with a header, as rows of named fields (no field of these files holds a comma).
fn csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = read(path);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{}: {l}", path.display());
            header
                .iter()
                .zip(fields)
                .map(|(h, f)| (h.to_string(), f.to_string()))
                .collect()
        })
        .collect()
}

fn field<T: std::str::FromStr>(row: &BTreeMap<String, String>, name: &str) -> T {
    row[name]
        .parse()
        .unwrap_or_else(|_| panic!("field {name}: {:?}", row[name]))
}

fn optional<T: std::str::FromStr>(row: &BTreeMap<String, String>, name: &str) -> Option<T> {
    row.get(name)
        .filter(|v| !v.is_empty())
        .map(|_| field(row, name))
}

/// `winners.csv`, by arm in the file's order. Files written before hinges existed have no
/// `hinges` column: those worlds make none.
fn winners(path: &Path) -> Vec<(String, Vec<Winner>)> {
    let mut arms: Vec<(String, Vec<Winner>)> = Vec::new();
    for row in csv(path) {
        let w = Winner {
            arm: row["arm"].clone(),
            seed: field(&row, "seed"),
            r#type: field(&row, "type"),
            name: row["name"].clone(),
            alive: field(&row, "alive"),
            points: field(&row, "points"),
            segments: field(&row, "segments"),
            live_sensors: field(&row, "live_sensors"),
            speed: field(&row, "speed"),
            sensor_turn: optional(&row, "sensor_turn"),
            first_turn_step: optional(&row, "first_turn_step"),
            hinges: optional(&row, "hinges").unwrap_or(0),
        };
        match arms.iter_mut().find(|(a, _)| *a == w.arm) {
            Some((_, list)) => list.push(w),
            None => arms.push((w.arm.clone(), vec![w])),
        }
    }
    arms
}

/// What a contests file holds: its outcomes and the runs' length.
struct Tally {
    outcomes: Outcomes,
    died_out: u64,
    runs: u64,
    steps: u64,
    early_step: u64,
    /// Later captures ÷ earlier captures of each contest the later creature won.
    later_ratios: Vec<f64>,
}

fn tally(path: &Path) -> Tally {
    let rows = csv(path);
    let count = |o: &str| rows.iter().filter(|r| r["outcome"] == o).count() as u64;
    let same_type = count("same type");
    Tally {
        outcomes: Outcomes {
            later: count("later"),
            earlier: count("earlier"),
            ties: count("tie") + same_type,
            same_type,
        },
        died_out: count("died out"),
        runs: rows.len() as u64,
        steps: rows
            .iter()
            .map(|r| field::<u64>(r, "late_step"))
            .max()
            .unwrap_or(0),
        early_step: rows
            .iter()
            .map(|r| field::<u64>(r, "early_step"))
            .max()
            .unwrap_or(0),
        later_ratios: rows
            .iter()
            .filter(|r| r["outcome"] == "later")
            .map(|r| field::<f64>(r, "late_captures") / field::<f64>(r, "early_captures"))
            .collect(),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    assert!(n > 0, "a median of nothing");
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The contest cells of one arm, as the study's report writes them.
fn contest_cells(t: &Tally) -> Vec<(&'static str, String)> {
    let o = t.outcomes;
    let held = t.runs - t.died_out;
    let (lo, hi) = wilson_interval(o.later, held);
    vec![
        ("runs × steps", format!("{} × {}", t.runs, t.steps)),
        (
            "later / earlier / ties (same type)",
            format!("{} / {} / {} ({})", o.later, o.earlier, o.ties, o.same_type),
        ),
        (
            "runs whose hunters died out (no contest)",
            t.died_out.to_string(),
        ),
        (
            "share of later wins among contests (95 %, Wilson)",
            format!(
                "{:.2} ({lo:.2} to {hi:.2})",
                o.later as f64 / held.max(1) as f64
            ),
        ),
    ]
}

/// The report's first table: its arms (the header) and its rows, label → cells.
fn table(md: &str) -> (Vec<String>, Vec<(String, Vec<String>)>) {
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let mut lines = md.lines().skip_while(|l| !l.starts_with('|'));
    let header = cells(lines.next().expect("a table"));
    let rows = lines
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let mut c = cells(l);
            let label = c.remove(0);
            (label, c)
        })
        .collect();
    (header[1..].to_vec(), rows)
}

/// The committed contests file of `arm` in `dir`, if any (`study_paper` → `paper-contests.csv`).
fn contests_of(dir: &Path, arm: &str) -> Option<std::path::PathBuf> {
    let file = dir.join(format!(
        "{}-contests.csv",
        arm.strip_prefix("study_").unwrap_or(arm)
    ));
    file.exists().then_some(file)
}

/// The study report of `dir` as its committed files give it: the contest rows checked against
/// the contests files (where `contests_dir` has them), the winners' rows, differences and
/// tests recomputed, the cross-rule section checked against `cross-bracket.md`.
fn recomputed_study_report(dir: &Path, contests_dir: &Path) -> String {
    let committed = read(&dir.join("study-report.md"));
    let arms = winners(&dir.join("winners.csv"));
    let (header, rows) = table(&committed);
    let names: Vec<&str> = arms.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(header, names, "{}: the table's arms", dir.display());

    // The contest rows: kept as committed, each cell checked where its contests are committed.
    let mean_labels: Vec<String> = mean_cells(&arms[0].1).into_iter().map(|c| c.0).collect();
    let mut checked = 0;
    for (k, (arm, _)) in arms.iter().enumerate() {
        let Some(file) = contests_of(contests_dir, arm) else {
            continue;
        };
        for (label, cell) in contest_cells(&tally(&file)) {
            let row = rows
                .iter()
                .find(|r| r.0 == label)
                .unwrap_or_else(|| panic!("{}: no row {label:?}", dir.display()));
            assert_eq!(row.1[k], cell, "{}: {arm}, {label}", dir.display());
            checked += 1;
        }
    }
    assert!(
        checked >= 8,
        "{}: too few contest cells checked",
        dir.display()
    );

    let mut s = String::from("# Study: the same experiment under each rule\n\n| | ");
    s.push_str(&names.join(" | "));
    s.push_str(" |\n|---|");
    s.push_str(&"---|".repeat(names.len()));
    s.push('\n');
    for (label, cells) in rows.iter().filter(|r| !mean_labels.contains(&r.0)) {
        s.push_str(&format!("| {label} | {} |\n", cells.join(" | ")));
    }
    let means: Vec<Vec<(String, String)>> = arms.iter().map(|a| mean_cells(&a.1)).collect();
    for (k, label) in mean_labels.iter().enumerate() {
        let cells: Vec<&str> = means.iter().map(|m| m[k].1.as_str()).collect();
        s.push_str(&format!("| {label} | {} |\n", cells.join(" | ")));
    }
    let base = (arms[0].0.as_str(), arms[0].1.as_slice());
    for (name, list) in &arms[1..] {
        s.push_str(&differences((name, list), base));
    }

    // The cross-rule tournament, from its bracket.
    let cross = committed
        .find("\n## Cross-rule tournament")
        .map(|at| &committed[at..])
        .expect("a cross-rule section");
    let bracket = read(&dir.join("cross-bracket.md"));
    let champion = bracket
        .lines()
        .find_map(|l| l.strip_prefix("Champion: **"))
        .and_then(|l| l.strip_suffix("**"))
        .expect("the bracket's champion");
    assert!(
        cross.contains(&format!("Champion: **{champion}**")),
        "{}",
        dir.display()
    );
    let tier1: Vec<&str> = bracket
        .lines()
        .filter(|l| l.starts_with("| tier1_"))
        .collect();
    for name in &names {
        let won = tier1
            .iter()
            .filter(|l| l.contains(&format!("| **{name}: ")))
            .count();
        assert!(
            cross.contains(&format!("{name} {won}")),
            "{}: {name} won {won} first-tier groups",
            dir.display()
        );
    }
    assert!(cross.contains(&format!("(of {})", tier1.len())));
    s.push_str(cross);
    s
}

fn check_or_bless(path: &Path, expected: &str) {
    if bless() {
        std::fs::write(path, expected).expect("write");
        return;
    }
    let committed = read(path);
    assert!(
        committed == expected,
        "{} differs from what its committed per-run files give (STICKYFEET_BLESS=1 rewrites it):\n{expected}",
        path.display()
    );
}

#[test]
fn every_study_report_is_its_committed_per_run_files() {
    let studies = repo().join("docs/studies");
    for (dir, contests) in [
        ("energy", "energy"),
        ("mating", "mating"),
        ("torsion", "torsion"),
        // The sweep's new arms' contests are not committed; its first two arms' are mating's.
        ("mating/sweep", "mating"),
    ] {
        let dir = studies.join(dir);
        let expected = recomputed_study_report(&dir, &studies.join(contests));
        check_or_bless(&dir.join("study-report.md"), &expected);
    }
}

#[test]
fn the_replication_report_is_its_contests_file() {
    let dir = repo().join("docs/replication");
    let t = tally(&dir.join("contests.csv"));
    let o = t.outcomes;
    let path = dir.join("report.md");
    let committed = read(&path);
    for row in [
        format!("| later creature wins | {} | 87 |", o.later),
        format!("| earlier creature wins | {} | 11 |", o.earlier),
        format!(
            "| ties | {} (of which {} same type) | 2 |",
            o.ties, o.same_type
        ),
    ] {
        assert!(committed.contains(&row), "{row}");
    }
    let (lo, hi) = wilson_interval(o.later, t.runs - t.died_out);
    let share = format!(
        "Share of later wins: {:.2}, 95 % interval (Wilson) {lo:.2}–{hi:.2}.",
        o.later as f64 / t.runs as f64
    );
    assert!(committed.contains(&share), "{share}");
    let section = against_paper::markdown(o, (t.steps, t.early_step), 100_000, 500_000);
    let before = committed
        .find("## Against the paper")
        .map_or(committed.as_str(), |at| &committed[..at]);
    check_or_bless(&path, &format!("{}\n\n{section}", before.trim_end()));
}

#[test]
fn the_energy_write_up_s_capture_ratios_are_its_contests() {
    let dir = repo().join("docs/studies/energy");
    let doc = prose(&repo().join("docs/studies/energy.md"));
    for (file, arm) in [
        ("paper-contests.csv", "paper's world"),
        ("energy-contests.csv", "energy model"),
    ] {
        let ratio = median(tally(&dir.join(file)).later_ratios);
        let text = format!("{ratio:.2}");
        assert!(doc.contains(&text), "{arm}: the median ratio {text}");
    }
}

/// The torsion write-up's knockout: each hinged winner's speed with and without its hinges.
#[test]
fn the_torsion_write_up_s_knockout_and_hinge_counts_are_its_files() {
    let dir = repo().join("docs/studies/torsion");
    let doc = prose(&repo().join("docs/studies/torsion.md"));
    let knockout = csv(&dir.join("knockout.csv"));
    let arms = winners(&dir.join("winners.csv"));
    let torsion = &arms
        .iter()
        .find(|a| a.0 == "study_torsion")
        .expect("torsion")
        .1;
    let paper = &arms.iter().find(|a| a.0 == "study_paper").expect("paper").1;

    let none = torsion.iter().filter(|w| w.hinges == 0).count();
    assert!(doc.contains(&format!(
        "{none} of the {} winners have none",
        torsion.len()
    )));
    assert_eq!(knockout.len() + none, torsion.len());

    let change: Vec<f64> = knockout
        .iter()
        .map(|r| field::<f64>(r, "speed_without") - field::<f64>(r, "speed_with"))
        .collect();
    let faster = change.iter().filter(|c| **c > 0.0).count() as u64;
    let slower = change.iter().filter(|c| **c < 0.0).count() as u64;
    let big = change.iter().filter(|c| c.abs() > 1.0).count();
    let typical = median(change.iter().map(|c| c.abs()).collect());
    // Each change as a share of the faster of the winner's two speeds.
    let share = median(
        knockout
            .iter()
            .zip(&change)
            .map(|(r, c)| {
                let faster = field::<f64>(r, "speed_with").max(field(r, "speed_without"));
                c.abs() / faster
            })
            .collect(),
    );
    // The sign test: faster against slower, two-sided, a binomial of one half.
    let n = faster + slower;
    let tail: f64 = (0..=faster.min(slower))
        .map(|k| binomial(n, k) / 2f64.powi(n as i32))
        .sum();
    let sign_p = (2.0 * tail).min(1.0);
    let mean_of = |name: &str| {
        knockout.iter().map(|r| field::<f64>(r, name)).sum::<f64>() / knockout.len() as f64
    };
    for claim in [
        format!(
            "{:.2} per 1,000 steps with them, {:.2} without",
            mean_of("speed_with"),
            mean_of("speed_without")
        ),
        format!("{faster} of the {} hinged winners faster", knockout.len()),
        format!("{slower} slower"),
        format!("{big} of the {} change by more than 1", knockout.len()),
        format!("median change {typical:.1} per 1,000 steps"),
        format!("{:.0} % of the faster of its two speeds", 100.0 * share),
        format!("sign test p = {:.2}", sign_p),
    ] {
        assert!(doc.contains(&claim), "torsion.md should say {claim:?}");
    }

    // The winners' speed with each hinged winner's hinges taken out, against the paper's.
    let mut without: BTreeMap<u64, f64> = knockout
        .iter()
        .map(|r| (field::<u64>(r, "seed"), field::<f64>(r, "speed_without")))
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let speeds: Vec<f64> = torsion.iter().map(|w| w.speed).collect();
    let stripped: Vec<f64> = torsion
        .iter()
        .map(|w| without.remove(&w.seed).unwrap_or(w.speed))
        .collect();
    let paper_speed = mean(&paper.iter().map(|w| w.speed).collect::<Vec<_>>());
    let (with_all, stripped_all) = (mean(&speeds), mean(&stripped));
    for claim in [
        format!("{stripped_all:.2} against the paper's {paper_speed:.2}"),
        format!(
            "{:.2} of the {:.2} gap",
            stripped_all - with_all,
            paper_speed - with_all
        ),
    ] {
        assert!(doc.contains(&claim), "torsion.md should say {claim:?}");
    }
}

fn binomial(n: u64, k: u64) -> f64 {
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
}
