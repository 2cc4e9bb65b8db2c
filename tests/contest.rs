//! The contest and tournament rules.

mod common;

use common::*;
use sticky_feet::evolution::contest::{ContestResult, ContestScores};
use sticky_feet::io::scenario::Rule;
use sticky_feet::prelude::*;

fn alive(sim: &Simulation) -> Vec<u64> {
    sim.world()
        .resource::<TypeRegistry>()
        .types
        .values()
        .map(|t| t.alive)
        .collect()
}

#[test]
fn a_contest_keeps_its_50_50_ratio_and_ignores_same_type_captures() {
    let loaded = scenario("contest");
    assert_eq!(
        loaded.scenario.evolution.map(|e| e.rule),
        Some(Rule::Contest)
    );
    assert_eq!(
        loaded.requested_population(),
        100,
        "50 copies each by default"
    );
    let mut sim = Simulation::from_scenario(&loaded);
    assert_eq!(alive(&sim), vec![50, 50]);
    sim.step(20_000);
    // Nobody died, nobody was born, nothing mutated.
    assert_eq!(alive(&sim), vec![50, 50]);
    assert_eq!(sim.creatures().len(), 100);
    let types = sim.world().resource::<TypeRegistry>();
    assert_eq!(types.types.len(), 2);
    assert!(types.types.values().all(|t| t.born == 50));
    let counters = *sim.world().resource::<EvolutionCounters>();
    let scores = sim.world().resource::<ContestScores>().clone();
    assert_eq!(counters.births, 0);
    let between: u64 = scores.captures.values().sum();
    assert_eq!(
        counters.captures, between,
        "only captures between types count"
    );
    assert!(between > 20, "the types meet: {scores:?}");
    assert!(
        scores.same_type > 0,
        "same-type captures happen and are ignored: {scores:?}"
    );
    let result = ContestResult::of(sim.world(), false).expect("a contest");
    assert_eq!(result.decided_by, "captures");
    let (a, w) = (result.captures["ancestor"], result.captures["waddler"]);
    assert_eq!(
        result.winner.as_deref(),
        Some(if a > w { "ancestor" } else { "waddler" })
    );
}

#[test]
fn a_contest_within_one_type_counts_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("same.ron");
    std::fs::write(
        &path,
        format!(
            "(steps: 1, evolution: (rule: Contest), population: [(creature: {:?})])",
            repo()
                .join("assets/creatures/ancestor.ron")
                .display()
                .to_string()
        ),
    )
    .expect("write");
    let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::from_scenario(&loaded);
    sim.step(20_000);
    let scores = sim.world().resource::<ContestScores>().clone();
    assert!(scores.captures.is_empty(), "{scores:?}");
    assert!(scores.same_type > 0);
    assert_eq!(alive(&sim), vec![50]);
    let result = ContestResult::of(sim.world(), false).expect("a contest");
    assert_eq!((result.winner, result.decided_by), (None, "tie"));
}

#[test]
fn a_tournament_ends_with_one_type() {
    let loaded = scenario("tournament");
    let mut sim = Simulation::from_scenario(&loaded);
    assert_eq!(alive(&sim), vec![10, 10]);
    let mut steps = 0;
    while sim.world().resource::<ContestScores>().decided_at.is_none() && steps < 500_000 {
        sim.step(1000);
        steps += 1000;
    }
    let decided = sim
        .world()
        .resource::<ContestScores>()
        .decided_at
        .expect("decided");
    let left = alive(&sim);
    assert_eq!(left.iter().filter(|&&n| n > 0).count(), 1, "{left:?}");
    assert_eq!(
        left.iter().sum::<u64>(),
        20 - sim
            .world()
            .resource::<EvolutionCounters>()
            .placement_failures
    );
    let result = ContestResult::of(sim.world(), true).expect("a tournament");
    assert_eq!(result.decided_by, "last type standing");
    assert_eq!(result.decided_at, Some(decided));
    // Nothing mutated: still the two founding types.
    assert_eq!(sim.world().resource::<TypeRegistry>().types.len(), 2);
}

#[test]
fn a_contest_can_take_its_types_from_a_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = std::process::Command::new(bin())
        .args([
            "run",
            repo()
                .join("scenarios/lone_ancestor.ron")
                .to_str()
                .expect("utf-8"),
            "--steps",
            "20000",
            "--out",
            "r",
            "--quiet",
        ])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let types = sticky_feet::sim::run::load_types(&dir.path().join("r")).expect("types");
    // The last type whose body the run kept; `types.ron#N`, as earlier versions named it, reads
    // the folder's types.csv too.
    let (&last, _) = types
        .iter()
        .rev()
        .find(|(_, t)| t.description.is_some())
        .expect("a kept body");
    std::fs::write(
        dir.path().join("c.ron"),
        format!("(steps: 100, evolution: (rule: Contest), population: [(creature: \"r/types.ron#0\", count: 5), (creature: \"r/types.csv#{last}\", count: 5)])"),
    )
    .expect("write");
    // A type whose body was not kept is refused with what to do.
    if let Some((&lost, _)) = types.iter().find(|(_, t)| t.description.is_none()) {
        std::fs::write(
            dir.path().join("lost.ron"),
            format!("(steps: 100, evolution: (rule: Contest), population: [(creature: \"r/types.csv#0\", count: 5), (creature: \"r/types.csv#{lost}\", count: 5)])"),
        )
        .expect("write");
        let out = std::process::Command::new(bin())
            .args(["contest", "lost.ron", "--out", "lost", "--quiet"])
            .current_dir(dir.path())
            .output()
            .expect("contest");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!("did not keep the body of type {lost}"))
                && err.contains("--all-bodies"),
            "{err}"
        );
    }
    let out = std::process::Command::new(bin())
        .args(["contest", "c.ron", "--out", "c", "--quiet"])
        .current_dir(dir.path())
        .output()
        .expect("contest");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("captures: ancestor "), "{text}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("c/summary.json")).expect("summary"),
    )
    .expect("json");
    assert_eq!(summary["population"], 10);
    assert!(
        summary["contest"]["captures"]
            .as_object()
            .expect("captures")
            .contains_key("ancestor")
    );
    // A run scenario is not a contest.
    let out = std::process::Command::new(bin())
        .args([
            "contest",
            repo()
                .join("scenarios/waddler.ron")
                .to_str()
                .expect("utf-8"),
        ])
        .current_dir(dir.path())
        .output()
        .expect("contest");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a contest"));
}
