//! Inputs that parse but are wrong: damaged checkpoints, worlds too large to place, unknown
//! placement fields, scenario names that are paths, and numbers in error messages. Each is one
//! clear error (exit code 2 at the command line), never a run that hangs or goes wrong.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use serde_json::{Value, json};
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::prelude::*;

/// A scenario's text with `population` as its population and `extra` after `steps`, creature
/// paths absolute (so that it loads from any folder).
fn scenario_with(population: &str, extra: &str) -> String {
    let ancestor = repo().join("assets/creatures/ancestor.ron");
    let population = population.replace("ANCESTOR", &ancestor.display().to_string());
    format!(
        "(\n    name: \"t\",\n    steps: 10,\n{extra}    population: [\n{population}\n    ],\n)\n"
    )
}

fn load(text: &str) -> Result<LoadedScenario, String> {
    LoadedScenario::from_ron(text, Path::new("scenario.ron")).map_err(|e| e.to_string())
}

fn refused(text: &str, expect: &[&str]) {
    let err = load(text).expect_err("the scenario should be refused");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    for e in expect {
        assert!(err.contains(e), "{err:?} lacks {e:?}");
    }
}

// ---- Scenarios -------------------------------------------------------------------------------

#[test]
fn a_population_beyond_the_world_limits_is_refused_at_load_and_by_check() {
    let huge = scenario_with(
        "        (creature: \"ANCESTOR\", count: 1000000000),",
        "    world: (width: 1000.0, height: 1000.0),\n",
    );
    refused(
        &huge,
        &[
            "scenario.ron:",
            "population[0]",
            "1000000000 creatures",
            "1000000",
        ],
    );
    // Two entries that pass only together.
    let two = scenario_with(
        "        (creature: \"ANCESTOR\", count: 600000),\n        (creature: \"ANCESTOR\", count: 600000),",
        "",
    );
    refused(&two, &["population[1]", "1200000 creatures"]);
    // The benchmarks' 100,000 creatures are well within the limits.
    let big = load(&scenario_with(
        "        (creature: \"ANCESTOR\", count: 100000),",
        "",
    ))
    .expect("100,000 creatures load");
    assert_eq!(big.requested_population(), 100_000);
    // `check` refuses it too, with one line and exit code 2.
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("huge.ron"), &huge).expect("write");
    let out = stickyfeet(&["check", "huge.ron"], dir.path());
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("1000000000 creatures"), "{err}");
}

/// A key that counts how often it is hashed or compared.
#[derive(Debug, Clone)]
struct Counted(u64);

static WORK: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl PartialEq for Counted {
    fn eq(&self, other: &Self) -> bool {
        WORK.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.0 == other.0
    }
}
impl Eq for Counted {}
impl std::hash::Hash for Counted {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        WORK.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.0.hash(h);
    }
}

/// The work of sharing out the types of `n` population entries, each of its own type but every
/// tenth, which shares the type of the entry before it.
fn type_key_work(n: u64) -> (u64, u32) {
    use std::sync::atomic::Ordering::Relaxed;
    let mut keys = sticky_feet::sim::headless::TypeKeys::default();
    let mut founded = 0;
    let before = WORK.load(Relaxed);
    for i in 0..n {
        let key = if i % 10 == 9 { i - 1 } else { i };
        keys.type_of(Counted(key), || {
            founded += 1;
            founded - 1
        });
    }
    (WORK.load(Relaxed) - before, founded)
}

#[test]
fn types_of_many_population_entries_are_shared_out_in_linear_work() {
    let (small, founded_small) = type_key_work(2_000);
    let (large, founded_large) = type_key_work(20_000);
    assert_eq!((founded_small, founded_large), (1_800, 18_000));
    // Ten times the entries, ten times the work (give or take), not a hundred times.
    assert!(
        large <= 12 * small,
        "work {small} for 2,000 entries but {large} for 20,000"
    );
    assert!(
        large <= 5 * 20_000,
        "{large} key operations for 20,000 entries"
    );
}

#[test]
fn a_scenario_with_many_entries_founds_one_type_per_entry_in_order() {
    let entries: String = (0..300)
        .map(|k| {
            let species = if k % 3 == 2 {
                format!("species: \"s{}\", ", k - 1)
            } else {
                format!("species: \"s{k}\", ")
            };
            format!("        (creature: \"ANCESTOR\", {species}placement: Random(tries: 40)),\n")
        })
        .collect();
    let loaded = load(&scenario_with(
        &entries,
        "    world: (width: 1000.0, height: 1000.0),\n",
    ))
    .expect("loads");
    assert_eq!(loaded.founding_types(), 200);
    let mut sim = Simulation::from_scenario(&loaded);
    let world = sim.world_mut();
    let mut species: Vec<(u64, u32)> = world
        .query::<&Creature>()
        .iter(world)
        .map(|c| (c.id, c.species))
        .collect();
    species.sort();
    let placed: Vec<u32> = species.iter().map(|s| s.1).collect();
    // Creature k (when placed) is of type 2·(k / 3) + (k % 3 == 0 ? 0 : 1).
    let want: Vec<u32> = (0..300u32)
        .map(|k| 2 * (k / 3) + u32::from(k % 3 != 0))
        .collect();
    assert_eq!(sim.placement_failures, 0);
    assert_eq!(placed, want);
}

#[test]
fn unknown_fields_of_placements_are_errors() {
    refused(
        &scenario_with(
            "        (creature: \"ANCESTOR\", placement: At(x: 1.0, y: 2.0, angle_degreez: 17.0)),",
            "",
        ),
        &["scenario.ron:", "angle_degreez"],
    );
    refused(
        &scenario_with(
            "        (creature: \"ANCESTOR\", count: 2, placement: Random(triez: 3)),",
            "",
        ),
        &["scenario.ron:", "triez"],
    );
    // The fields spelt right still load.
    load(&scenario_with(
        "        (creature: \"ANCESTOR\", placement: At(x: 1.0, y: 2.0, angle_degrees: 17.0)),\n        (creature: \"ANCESTOR\", count: 2, placement: Random(tries: 3)),",
        "",
    ))
    .expect("loads");
}

#[test]
fn a_scenario_name_that_is_a_path_is_refused() {
    let population = "        (creature: \"ANCESTOR\"),";
    for name in [
        "../../x",
        "/tmp/x",
        ".",
        "..",
        "",
        "a/b",
        "a\\\\b",
        "tab\\there",
        "nl\\nx",
    ] {
        let text =
            scenario_with(population, "").replace("name: \"t\"", &format!("name: \"{name}\""));
        refused(
            &text,
            &["scenario.ron:2:", "names are names: no path separators"],
        );
    }
    for name in ["lone_ancestor", "run 7", "tier1_01", "x.y", "évolution"] {
        let text =
            scenario_with(population, "").replace("name: \"t\"", &format!("name: \"{name}\""));
        assert_eq!(load(&text).expect("a plain name loads").scenario.name, name);
    }
    // Left out, the name is the file's stem.
    let text = scenario_with(population, "").replace("    name: \"t\",\n", "");
    assert_eq!(load(&text).expect("loads").scenario.name, "scenario");
}

#[test]
fn a_replication_name_that_is_a_path_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(repo().join("scenarios/replication.ron")).expect("read");
    let load = |name: &str| {
        let path = dir.path().join("r.ron");
        let renamed = text.replacen("name: \"replication\"", &format!("name: \"{name}\""), 1);
        assert_ne!(renamed, text);
        std::fs::write(&path, renamed).expect("write");
        sticky_feet::experiments::replication::Replication::load(&path).map_err(|e| e.to_string())
    };
    assert_eq!(load("mine").expect("a plain name loads").name, "mine");
    for name in ["../up", "/abs", ".."] {
        let err = load(name).expect_err("refused");
        assert!(err.contains("names are names: no path separators"), "{err}");
    }
}

// ---- Numbers in messages ---------------------------------------------------------------------

/// The longest run of digits in `text`.
fn longest_digits(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

#[test]
fn a_huge_time_step_fails_with_a_short_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = scenario_with(
        "        (creature: \"ANCESTOR\", placement: At(x: 35.0, y: 26.25)),",
        "    physics: (dt: 1e300),\n",
    );
    std::fs::write(dir.path().join("s.ron"), text).expect("write");
    let out = stickyfeet(&["run", "s.ron", "--out", "o", "--quiet"], dir.path());
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // Refused before its first step (nothing written), by the numbers known at load.
    assert!(
        err.contains("s.ron: the simulation would be unstable from step 0"),
        "{err}"
    );
    assert!(err.contains("1e300"), "{err}");
    assert!(
        err.contains("Fix, any one of these in the scenario's physics: ")
            && err.contains("`dt: 0.0869`"),
        "{err}"
    );
    assert!(!dir.path().join("o").exists(), "{err}");
    assert!(longest_digits(&err) <= 12, "{err}");
    assert!(err.len() < 1000, "{} characters: {err}", err.len());
    // A value out of range is short too.
    let bad = scenario_with(
        "        (creature: \"ANCESTOR\"),",
        "    physics: (mass: -1e300),\n",
    );
    let err = load(&bad).expect_err("refused");
    assert!(
        err.contains("-1e300") && err.contains("out of range"),
        "{err}"
    );
    assert!(longest_digits(&err) <= 12, "{err}");
}

// ---- Checkpoints -----------------------------------------------------------------------------

/// A real checkpoint of the lone-ancestor world after 200 steps, as JSON.
fn real_checkpoint() -> Value {
    let loaded = scenario("lone_ancestor");
    let mut sim = Simulation::from_scenario(&loaded);
    sim.step(200);
    let cp = Checkpoint::capture(&mut sim, &loaded.scenario, "lone_ancestor.ron");
    serde_json::to_value(&cp).expect("json")
}

/// Writes `value` (or `text`, if given) as `checkpoint.json` in `dir`; returns its path.
fn write_checkpoint(dir: &Path, value: &Value) -> PathBuf {
    let path = dir.join("checkpoint.json");
    std::fs::write(&path, serde_json::to_string(value).expect("json")).expect("write");
    path
}

/// Loads `value` as a checkpoint and checks that it is refused with one line naming everything
/// in `expect`.
fn checkpoint_refused(value: &Value, expect: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_checkpoint(dir.path(), value);
    let err = Checkpoint::load(&path)
        .map(|_| ())
        .expect_err("the checkpoint should be refused")
        .to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with(&format!("{}: ", path.display())), "{err}");
    for e in expect {
        assert!(err.contains(e), "{err:?} lacks {e:?}");
    }
}

/// The first creature with at least `points` points, its index.
fn creature_with_points(cp: &Value, points: usize) -> usize {
    cp["creatures"]
        .as_array()
        .expect("creatures")
        .iter()
        .position(|c| c["points"].as_array().expect("points").len() >= points)
        .expect("such a creature")
}

#[test]
fn a_real_checkpoint_loads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cp = real_checkpoint();
    let path = write_checkpoint(dir.path(), &cp);
    let loaded = Checkpoint::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.creatures.len(), 100);
}

#[test]
fn a_segment_naming_a_missing_point_is_refused() {
    let mut cp = real_checkpoint();
    let i = creature_with_points(&cp, 2);
    let n = cp["creatures"][i]["points"]
        .as_array()
        .expect("points")
        .len();
    cp["creatures"][i]["segments"][0]["segment"]["a"] = json!(7);
    checkpoint_refused(
        &cp,
        &[&format!(
            "creatures[{i}].segments[0].segment.a: point 7 does not exist (the creature has {n} points)"
        )],
    );
}

#[test]
fn a_creature_of_an_unknown_type_is_refused() {
    let mut cp = real_checkpoint();
    let types = cp["type_count"].as_u64().expect("type_count");
    cp["creatures"][3]["species"] = json!(types);
    checkpoint_refused(
        &cp,
        &[&format!(
            "creatures[3].species: type {types} is not among the checkpoint's"
        )],
    );
}

#[test]
fn two_creatures_with_one_id_are_refused() {
    let mut cp = real_checkpoint();
    cp["creatures"][5]["id"] = cp["creatures"][2]["id"].clone();
    checkpoint_refused(&cp, &["creatures[5].id", "also the id of creatures[2]"]);
}

#[test]
fn a_next_id_at_or_below_a_live_id_is_refused() {
    let mut cp = real_checkpoint();
    let top = cp["creatures"]
        .as_array()
        .expect("creatures")
        .iter()
        .filter_map(|c| c["id"].as_u64())
        .max()
        .expect("ids");
    cp["next_id"] = json!(top);
    checkpoint_refused(&cp, &[&format!("next_id {top}"), "repeat an id"]);
}

#[test]
fn an_empty_type_list_is_refused() {
    let mut cp = real_checkpoint();
    cp["types"] = json!([]);
    checkpoint_refused(&cp, &["types is empty"]);
}

#[test]
fn a_generator_of_all_zeros_is_refused() {
    fn zero(v: &mut Value) {
        match v {
            Value::Number(_) => *v = json!(0),
            Value::Array(a) => a.iter_mut().for_each(zero),
            Value::Object(o) => o.values_mut().for_each(zero),
            _ => {}
        }
    }
    let mut cp = real_checkpoint();
    zero(&mut cp["rng"]);
    checkpoint_refused(&cp, &["rng:", "all zeros"]);
}

#[test]
fn a_creature_without_points_is_refused() {
    let mut cp = real_checkpoint();
    cp["creatures"][4]["points"] = json!([]);
    cp["creatures"][4]["segments"] = json!([]);
    checkpoint_refused(&cp, &["creatures[4].points is empty"]);
}

#[test]
fn a_wrong_number_of_hearts_or_mouths_is_refused() {
    let base = real_checkpoint();
    // The ancestor: heart and mouth on its two points.
    let i = base["creatures"]
        .as_array()
        .expect("creatures")
        .iter()
        .position(|c| {
            c["points"]
                .as_array()
                .expect("points")
                .iter()
                .any(|p| p["mouth"] == json!(true))
        })
        .expect("a creature with a mouth");
    let flag = |cp: &Value, part: &str| -> usize {
        (0..2)
            .find(|&j| cp["creatures"][i]["points"][j][part] == json!(true))
            .expect("flagged")
    };
    let (heart, mouth) = (flag(&base, "heart"), flag(&base, "mouth"));
    // Two hearts.
    let mut cp = base.clone();
    cp["creatures"][i]["points"][mouth]["heart"] = json!(true);
    checkpoint_refused(
        &cp,
        &[
            &format!("creatures[{i}].points[{mouth}].heart"),
            "both the heart",
        ],
    );
    // No heart.
    let mut cp = base.clone();
    cp["creatures"][i]["points"][heart]["heart"] = json!(false);
    checkpoint_refused(
        &cp,
        &[&format!("creatures[{i}].points"), "no point is the heart"],
    );
    // Two mouths: a third point, flagged as a mouth too.
    let mut cp = base.clone();
    let mut third = cp["creatures"][i]["points"][mouth].clone();
    third["point"]["index"] = json!(2);
    cp["creatures"][i]["points"]
        .as_array_mut()
        .expect("points")
        .push(third);
    checkpoint_refused(
        &cp,
        &[&format!("creatures[{i}].points[2].mouth"), "both the mouth"],
    );
    // Mouth on the heart.
    let mut cp = base.clone();
    cp["creatures"][i]["points"][heart]["mouth"] = json!(true);
    cp["creatures"][i]["points"][mouth]["mouth"] = json!(false);
    checkpoint_refused(&cp, &["both heart and mouth"]);
    // A point out of its place.
    let mut cp = base.clone();
    cp["creatures"][i]["points"][1]["point"]["index"] = json!(0);
    checkpoint_refused(&cp, &[&format!("creatures[{i}].points[1].point.index")]);
}

#[test]
fn numbers_out_of_range_are_refused() {
    let mut cp = real_checkpoint();
    cp["creatures"][1]["points"][0]["point"]["position"] = json!([1e300, 3.0]);
    checkpoint_refused(
        &cp,
        &[
            "creatures[1].points[0].point.position",
            "1e300",
            "outside the world",
        ],
    );
    let mut cp = real_checkpoint();
    cp["creatures"][1]["points"][0]["point"]["mass"] = json!(-1.0);
    checkpoint_refused(&cp, &["creatures[1].points[0].point.mass", "> 0"]);
    let mut cp = real_checkpoint();
    cp["creatures"][1]["segments"][0]["segment"]["stiffness"] = json!(-5.0);
    checkpoint_refused(&cp, &["creatures[1].segments[0].segment.stiffness", "≥ 0"]);
    // A number too large for a float (no JSON number is infinite) is refused where it stands.
    let mut cp = real_checkpoint();
    cp["creatures"][1]["points"][0]["point"]["velocity"] = json!([12345.678, 0.0]);
    let text = serde_json::to_string(&cp)
        .expect("json")
        .replace("12345.678", "1e999");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("checkpoint.json");
    std::fs::write(&path, text).expect("write");
    let err = Checkpoint::load(&path)
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(err.contains("checkpoint.json:1:"), "{err}");
}

#[test]
fn a_damaged_checkpoint_is_not_resumed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut cp = real_checkpoint();
    let i = creature_with_points(&cp, 2);
    cp["creatures"][i]["segments"][0]["segment"]["b"] = json!(40);
    write_checkpoint(dir.path(), &cp);
    let out = stickyfeet(
        &[
            "run",
            "--resume",
            "checkpoint.json",
            "--out",
            "o",
            "--steps",
            "300",
            "--quiet",
        ],
        dir.path(),
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(&format!(
            "creatures[{i}].segments[0].segment.b: point 40 does not exist"
        )),
        "{err}"
    );
    assert!(
        !dir.path().join("o").exists(),
        "output written despite the error"
    );
}

// ---- Coincident points -----------------------------------------------------------------------

#[test]
fn a_segment_between_coincident_points_is_refused_and_never_made_by_mutation() {
    // Its spring has no direction at zero length, so before this check the body stayed
    // collapsed for ever (speed 0, exit 0).
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("collapsed.ron");
    std::fs::write(
        &path,
        "(name: \"collapsed\", points: [(x: 1.0, y: 2.0), (x: 1.0, y: 2.0), (x: 2.0, y: 2.0)],\n segments: [(a: 1, b: 2, length: 1.0), (a: 0, b: 1, length: 1.0)], heart: 0, mouth: 2)\n",
    )
    .expect("write");
    let err = CreatureDesc::load(&path).expect_err("refused").to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "collapsed.ron: creature `collapsed`: segments[1] joins points 0 and 1, which are both at (1, 2), with length 1",
        "has no direction",
        "move one of the points, or give the segment length 0",
    ] {
        assert!(err.contains(part), "{err} lacks {part}");
    }
    let out = stickyfeet(&["check", "collapsed.ron"], dir.path());
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // At length 0 the same points are a joint, and load.
    let joint = std::fs::read_to_string(&path)
        .expect("read")
        .replace("(a: 0, b: 1, length: 1.0)", "(a: 0, b: 1, length: 0.0)");
    std::fs::write(&path, joint).expect("write");
    let desc = CreatureDesc::load(&path).expect("a zero-length joint loads");
    assert_eq!(desc.coincident_segment(), None);

    // Mutation never makes one. Body A: points 0 and 2 coincide, unjoined, both dangling from
    // point 1 (connecting them would join them at length 0.5). Body B: a zero-length joint
    // (a new length would pull it to 0.5–1.5 with no direction to push along).
    let point = |x: f64, y: f64| sticky_feet::body::creature::PointDesc {
        mark: None,
        x,
        y,
        mass: None,
    };
    let seg = |a: u16, b: u16, length: f64| sticky_feet::body::creature::SegmentDesc {
        mark: None,
        a,
        b,
        length,
        amplitude: 0.1,
        frequency: 1.0,
        phase: 0.0,
        friction: 1.0,
        stiffness: None,
        damping: None,
        sensor: None,
    };
    let a = CreatureDesc {
        name: "a".into(),
        points: vec![point(0.0, 0.0), point(1.0, 0.0), point(0.0, 0.0)],
        segments: vec![seg(0, 1, 1.0), seg(1, 2, 1.0)],
        heart: 1,
        mouth: None,
        hinges: Vec::new(),
    };
    let b = CreatureDesc {
        name: "b".into(),
        points: vec![point(0.0, 0.0), point(0.0, 0.0), point(1.0, 0.0)],
        segments: vec![seg(0, 1, 0.0), seg(1, 2, 1.0)],
        heart: 2,
        mouth: None,
        hinges: Vec::new(),
    };
    for body in [&a, &b] {
        body.validate().expect("valid");
        let mut changed = 0;
        for seed in 0..3000u64 {
            use rand::SeedableRng;
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut child = body.clone();
            sticky_feet::evolution::mutation::try_mutate_once(&mut child, &mut rng)
                .expect("a mutation applies");
            assert_eq!(
                child.coincident_segment(),
                None,
                "{}, seed {seed}: {child:?}",
                body.name
            );
            child.validate().expect("a valid child");
            changed += usize::from(child != *body);
        }
        assert_eq!(changed, 3000, "{}", body.name);
    }
}
