//! The energy model (`evolution.energy`, src/evolution/energy.rs): its books balance, a hunter
//! that never eats starves when its energy says it must and becomes food, a meal and a birth
//! share energy as the rule says, food regrows up to the capacity, and a world under the model
//! is as exact as any other (resume, threads).

mod common;

use std::path::{Path, PathBuf};

use common::*;
use sticky_feet::evolution::energy::{Energy, EnergyCensus, EnergyCounters};
use sticky_feet::evolution::reproduction::EvolutionCounters;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::prelude::*;

/// A scenario file in `dir`: the paper's starting scene (or `population`) with `energy`.
fn write_scenario(dir: &Path, energy: &str, population: Option<&str>) -> PathBuf {
    let creatures = repo().join("assets/creatures");
    let ancestor = creatures.join("ancestor.ron");
    let food = creatures.join("food.ron");
    let population = population.map(str::to_string).unwrap_or_else(|| {
        format!(
            "(creature: {ancestor:?}, placement: At(x: 35.0, y: 26.25, angle_degrees: 17.188733853924695)),\n\
             (creature: {food:?}, count: 99, placement: Random(tries: 10)),"
        )
    });
    let text = format!(
        "(name: \"energy_test\", seed: 3, steps: 1000,\n\
         evolution: (energy: {energy}),\n\
         population: [{population}])"
    );
    let path = dir.join("scenario.ron");
    std::fs::write(&path, text).expect("write the scenario");
    path
}

fn world(energy: &str, population: Option<&str>) -> (tempfile::TempDir, Simulation) {
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), energy, population);
    let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let sim = Simulation::from_scenario(&loaded);
    (dir, sim)
}

/// The creatures with a mouth, in id order.
fn hunters(sim: &mut Simulation) -> Vec<sticky_feet::bevy_ecs::entity::Entity> {
    sim.creatures()
        .into_iter()
        .map(|(e, _)| e)
        .filter(|&e| {
            sim.world()
                .get::<Organs>(e)
                .is_some_and(|o| o.mouth.is_some())
        })
        .collect()
}

fn census(sim: &mut Simulation) -> EnergyCensus {
    EnergyCensus::of(sim.world_mut()).expect("the energy model is on")
}

#[test]
fn the_books_balance_and_the_world_is_busy() {
    let (_dir, mut sim) = world("(regrowth: 0.01, capacity: 130)", None);
    let start = census(&mut sim).total;
    assert_eq!(
        start,
        100.0 * 100.0,
        "founders: 1 hunter and 99 food at 100 each"
    );
    let mut most = 0;
    for _ in 0..40 {
        sim.step(1_000);
        let c = census(&mut sim);
        let k = c.counters;
        let books = start + k.created - k.spent - k.lost;
        assert!(
            (c.total - books).abs() <= 1e-9 * books.abs().max(1.0),
            "step {}: alive {} but the books say {books}",
            sim.steps_done(),
            c.total
        );
        assert!(c.hunters + c.food <= 130, "{c:?} over the capacity");
        most = most.max(c.hunters + c.food);
    }
    let c = census(&mut sim);
    // The check above means something only if the world ate, starved and regrew.
    assert!(EvolutionCounters::of(sim.world()).captures > 100, "{c:?}");
    assert!(c.counters.starved > 10, "{c:?}");
    assert!(c.counters.regrown > 10, "{c:?}");
    assert!(
        most > 100,
        "regrowth should have raised the population past 100"
    );
}

#[test]
fn a_hunter_that_never_eats_starves_on_time_and_becomes_food() {
    // The ancestor alone but for one food creature far away; no work cost, so each step costs
    // exactly basal · points · dt.
    let creatures = repo().join("assets/creatures");
    let population = format!(
        "(creature: {:?}, placement: At(x: 10.0, y: 10.0, angle_degrees: 0.0)),\
         (creature: {:?}, placement: At(x: 50.0, y: 40.0, angle_degrees: 0.0)),",
        creatures.join("ancestor.ron"),
        creatures.join("food.ron")
    );
    let (_dir, mut sim) = world(
        "(initial: 2.0, food: 7.0, basal: 0.05, work: 0.0)",
        Some(&population),
    );
    let hunter = hunters(&mut sim).into_iter().next().expect("the ancestor");
    let points = sim.points_of(hunter).len();
    let heart_index = sim.world().get::<Organs>(hunter).and_then(|o| o.heart);
    // The same arithmetic as the rule: pay min(cost, what is left) until nothing is left.
    let cost = 0.05 * points as f64 * 0.1;
    let (mut e, mut steps) = (2.0_f64, 0u64);
    while e > 0.0 {
        e -= cost.min(e);
        steps += 1;
    }
    let heart_of =
        |sim: &Simulation| sim.points_of(hunter)[heart_index.expect("a heart") as usize].position;
    sim.step(steps - 1);
    let left = sim.world().get::<Energy>(hunter).expect("alive").value;
    assert!(
        left > 0.0 && left <= cost,
        "one step's cost left, not {left}"
    );
    let heart = heart_of(&sim);
    // Its last step moves the heart by a fraction of a segment (about 0.5 long).
    let reach = 0.01;
    sim.step(1);
    assert!(sim.world().get_entity(hunter).is_err(), "it starved");
    let c = census(&mut sim);
    assert_eq!((c.hunters, c.food, c.counters.starved), (0, 2, 1));
    assert_eq!(c.total, 7.0 + 7.0);
    // The new food creature's heart is where the hunter's was.
    let newest = sim
        .creatures()
        .into_iter()
        .max_by_key(|c| c.1.id)
        .expect("food");
    let organs = *sim.world().get::<Organs>(newest.0).expect("organs");
    assert_eq!(organs.mouth, None);
    let its_heart = sim.points_of(newest.0)[organs.heart.expect("a heart") as usize].position;
    assert!(
        (its_heart - heart).length() <= reach,
        "{its_heart} against {heart} (±{reach})"
    );
}

#[test]
fn a_meal_and_a_birth_share_energy_as_the_rule_says() {
    // No costs: the only changes are meals and births. Predator 100 eats prey 100 at 80 %,
    // then gives its child half: 90 and 90, and 20 lost.
    let (_dir, mut sim) = world(
        "(basal: 0.0, work: 0.0, efficiency: 0.8, child_share: 0.5)",
        None,
    );
    let mut steps = 0;
    while EvolutionCounters::of(sim.world()).captures == 0 {
        sim.step(1);
        steps += 1;
        assert!(steps < 200_000, "the ancestor never ate");
    }
    let counters = EvolutionCounters::of(sim.world());
    assert_eq!((counters.captures, counters.births), (1, 1));
    let mut hunters: Vec<f64> = hunters(&mut sim)
        .into_iter()
        .map(|e| sim.world().get::<Energy>(e).expect("energy").value)
        .collect();
    hunters.sort_by(f64::total_cmp);
    assert_eq!(hunters, vec![90.0, 90.0]);
    let c = census(&mut sim);
    assert_eq!(c.counters.lost, 20.0);
    assert_eq!(c.total, 98.0 * 100.0 + 180.0);
}

#[test]
fn a_checkpoint_resumes_to_the_same_bits_on_any_number_of_threads() {
    let (_dir, mut straight) = world("(regrowth: 0.02, capacity: 120)", None);
    let (dir, mut first) = world("(regrowth: 0.02, capacity: 120)", None);
    straight.step(30_000);
    first.step(15_000);
    let scenario_path = dir.path().join("scenario.ron");
    let loaded = LoadedScenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
    let checkpoint = Checkpoint::capture(&mut first, &loaded.scenario, "scenario.ron");
    let path = dir.path().join("step.json");
    checkpoint.save(&path).unwrap_or_else(|e| panic!("{e}"));
    let saved = Checkpoint::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(saved.energy.is_some());
    assert!(saved.creatures.iter().all(|c| c.energy.is_some()));
    let mut resumed = saved.restore();
    resumed.set_threads(2);
    resumed.step(15_000);
    let (a, b) = (census(&mut straight), census(&mut resumed));
    assert!(a.counters.starved > 0 && a.counters.regrown > 0, "{a:?}");
    assert_eq!(a, b);
    assert_eq!(straight.state_hash(), resumed.state_hash());
    // Energy is in the hash: the same world with one creature's energy changed hashes otherwise.
    let before = resumed.state_hash();
    let (e, _) = resumed.creatures()[0];
    resumed
        .world_mut()
        .get_mut::<Energy>(e)
        .expect("energy")
        .value += 1.0;
    assert_ne!(before, resumed.state_hash());
}

#[test]
fn the_paper_world_has_no_energy_and_a_contest_refuses_it() {
    let mut paper = Simulation::from_scenario(&scenario("lone_ancestor"));
    paper.step(10);
    assert!(paper.world().get_resource::<EnergyCounters>().is_none());
    let (e, _) = paper.creatures()[0];
    assert!(paper.world().get::<Energy>(e).is_none());

    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "()", None);
    let text = std::fs::read_to_string(&path).expect("read");
    std::fs::write(
        &path,
        text.replace("evolution: (", "evolution: (rule: Contest, "),
    )
    .expect("write");
    let out = stickyfeet(
        &["run", path.to_str().expect("utf-8"), "--out", "out"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("scenario.ron") && err.contains("lone-ancestor rule only"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists(), "nothing written");
}

#[test]
fn a_run_writes_energy_csv_and_the_summary_block() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "(regrowth: 0.01)", None);
    let out = stickyfeet(
        &[
            "run",
            path.to_str().expect("utf-8"),
            "--steps",
            "20000",
            "--census-every",
            "5000",
            "--no-pictures",
            "--out",
            "run",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.path().join("run/energy.csv")).expect("energy.csv");
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], sticky_feet::sim::run::ENERGY_HEADER);
    assert_eq!(rows.len(), 1 + 5, "step 0 and every 5000: {csv}");
    assert!(rows[1].starts_with("0,1,99,10000,100,"), "{}", rows[1]);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("run/summary.json")).expect("summary"),
    )
    .expect("json");
    let last: Vec<&str> = rows[5].split(',').collect();
    let energy = &summary["energy"];
    assert_eq!(energy["hunters"].to_string(), last[1]);
    assert_eq!(energy["food"].to_string(), last[2]);
    assert_eq!(energy["starved"].to_string(), last[5]);
    // Without the model, neither exists.
    let out = stickyfeet(
        &[
            "run",
            &scenario_file("lone_ancestor.ron"),
            "--steps",
            "100",
            "--no-pictures",
            "--out",
            "paper",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!dir.path().join("paper/energy.csv").exists());
    let summary = std::fs::read_to_string(dir.path().join("paper/summary.json")).expect("summary");
    assert!(!summary.contains("\"energy\""));
}

#[test]
fn a_run_resumed_in_its_folder_writes_the_same_energy_tables_as_a_straight_one() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "(regrowth: 0.02, capacity: 120)", None);
    let scenario = path.to_str().expect("utf-8");
    let run = |args: &[&str]| {
        let out = stickyfeet(args, dir.path());
        assert!(out.status.success(), "{}", stderr(&out));
    };
    let common = ["--census-every", "2500", "--no-pictures", "--quiet"];
    let straight = [
        &["run", scenario, "--steps", "20000", "--out", "straight"][..],
        &common,
    ]
    .concat();
    run(&straight);
    let first = [
        &[
            "run",
            scenario,
            "--steps",
            "10000",
            "--checkpoint-every",
            "10000",
            "--out",
            "resumed",
        ][..],
        &common,
    ]
    .concat();
    run(&first);
    let resume = [
        &[
            "run",
            "--resume",
            "resumed/checkpoints/step_0000010000.json",
            "--steps",
            "20000",
        ][..],
        &common,
    ]
    .concat();
    run(&resume);
    for file in [
        "energy.csv",
        "energy_events.csv",
        "events.csv",
        "census.csv",
    ] {
        let a = std::fs::read_to_string(dir.path().join("straight").join(file)).expect(file);
        let b = std::fs::read_to_string(dir.path().join("resumed").join(file)).expect(file);
        assert!(a.lines().count() > 5, "{file} should have rows: {a}");
        assert_eq!(a, b, "{file} differs after the resume");
    }
    let hash = |run: &str| {
        let text =
            std::fs::read_to_string(dir.path().join(run).join("summary.json")).expect("summary");
        let v: serde_json::Value = serde_json::from_str(&text).expect("json");
        (v["state_hash"].clone(), v["energy"].clone())
    };
    assert_eq!(hash("straight"), hash("resumed"));
}
