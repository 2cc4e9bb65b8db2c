//! A run's memory and checkpoints follow the living world, not its history: types leave the
//! registry as their lines die out and are streamed to `types.csv` (and the bodies that
//! mattered to `bodies.jsonl.gz`), so that nothing is lost; resumed runs write the same
//! history; earlier versions' checkpoints and `types.ron` still read.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::Path;

use common::*;
use sticky_feet::io::checkpoint::Checkpoint;

/// `types.csv`'s rows by type index, each a map from column name to value.
fn type_rows(run: &Path) -> BTreeMap<u32, BTreeMap<String, String>> {
    let text = std::fs::read_to_string(run.join("types.csv")).expect("types.csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let mut rows = BTreeMap::new();
    for line in lines {
        let fields = sticky_feet::base::text::split_csv(line).expect("a whole row");
        assert_eq!(fields.len(), header.len(), "{line}");
        let row: BTreeMap<String, String> = header.iter().cloned().zip(fields).collect();
        let index: u32 = row["type"].parse().expect("index");
        assert!(rows.insert(index, row).is_none(), "type {index} twice");
    }
    rows
}

/// The type indices in `bodies.jsonl.gz`.
fn bodies(run: &Path) -> BTreeSet<u32> {
    let file = std::fs::File::open(run.join("bodies.jsonl.gz")).expect("bodies");
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .expect("gzip");
    text.lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("json line");
            assert!(v["body"]["points"].is_array(), "{l}");
            v["type"].as_u64().expect("type") as u32
        })
        .collect()
}

fn summary(run: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).expect("summary"))
        .expect("json")
}

fn run(dir: &Path, args: &[&str]) {
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let mut all = vec!["run", scenario.to_str().expect("utf-8"), "--quiet"];
    all.extend_from_slice(args);
    let out = stickyfeet(&all, dir);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn the_history_lists_every_type_once_and_the_checkpoint_only_the_living_lines() {
    let dir = tempfile::tempdir().expect("temp dir");
    let steps = 60_000u64;
    run(
        dir.path(),
        &[
            "--seed",
            "7",
            "--steps",
            "60000",
            "--checkpoint-every",
            "60000",
            "--out",
            "r",
        ],
    );
    let r = dir.path().join("r");
    let rows = type_rows(&r);
    let ever = summary(&r)["types_ever"].as_u64().expect("types_ever") as u32;
    assert!(rows.keys().copied().eq(0..ever), "every type, once");

    // Some types left during the run; the rest were written at its end.
    let left_early = rows.values().filter(|r| r["left"] != steps.to_string());
    assert!(left_early.count() > 0, "no type left the registry");
    let cp = Checkpoint::load(&r.join("checkpoints/step_0000060000.json")).expect("checkpoint");
    let kept: BTreeSet<u32> = rows
        .iter()
        .filter(|(_, r)| r["left"] == steps.to_string())
        .map(|(&i, _)| i)
        .collect();
    assert_eq!(cp.types.keys().copied().collect::<BTreeSet<_>>(), kept);
    assert_eq!(cp.type_count, Some(ever));
    assert!(kept.len() < ever as usize);
    // What the checkpoint keeps: every founder, every type alive and all their ancestors.
    let mut wanted: BTreeSet<u32> = cp
        .types
        .iter()
        .filter(|(_, t)| t.parent.is_none())
        .map(|(&i, _)| i)
        .collect();
    for c in &cp.creatures {
        let mut t = Some(c.species);
        while let Some(i) = t {
            wanted.insert(i);
            t = cp.types.get(&i).and_then(|x| x.parent);
        }
    }
    assert_eq!(kept, wanted);

    // A type that left is written with its final counts: none alive, its extinction step
    // (unless it never lived) at most the step it left.
    for row in rows.values().filter(|r| r["left"] != steps.to_string()) {
        assert_eq!(row["alive"], "0", "{row:?}");
        if row["born"] != "0" {
            let extinct: u64 = row["extinct_step"].parse().expect("extinct");
            assert!(
                extinct <= row["left"].parse::<u64>().expect("left"),
                "{row:?}"
            );
        }
    }

    // Only founders and living types hold a body in the checkpoint: an extinct ancestor wrote
    // its body out as it died out.
    assert!(
        cp.types
            .values()
            .any(|t| t.alive == 0 && t.parent.is_some()),
        "no extinct ancestor is kept: the world was not busy enough"
    );
    for (i, t) in &cp.types {
        assert_eq!(
            t.description.is_some(),
            t.parent.is_none() || t.alive > 0,
            "type {i}: {t:?}"
        );
    }
    // Bodies: founders, types that reached 5 at once, every type kept at the end, and the
    // ancestors of living types (some of whose lines died out later); `body` says which.
    let in_file = bodies(&r);
    let expected: BTreeSet<u32> = rows
        .iter()
        .filter(|(i, r)| {
            r["parent"].is_empty()
                || r["peak"].parse::<u64>().expect("peak") >= 5
                || kept.contains(i)
        })
        .map(|(&i, _)| i)
        .collect();
    assert!(expected.is_subset(&in_file));
    let parents: BTreeSet<u32> = rows
        .values()
        .filter_map(|r| r["parent"].parse().ok())
        .collect();
    for i in in_file.difference(&expected) {
        assert!(
            parents.contains(i),
            "type {i}'s body kept, but it is no ancestor"
        );
    }
    for (i, row) in &rows {
        assert_eq!(row["body"] == "1", in_file.contains(i), "{row:?}");
    }
    assert!(in_file.len() < ever as usize, "some bodies were let go");

    // With --all-bodies: every body, and the same history otherwise, in the same world.
    run(
        dir.path(),
        &[
            "--seed",
            "7",
            "--steps",
            "60000",
            "--all-bodies",
            "--out",
            "all",
        ],
    );
    let all = dir.path().join("all");
    assert_eq!(bodies(&all), (0..ever).collect::<BTreeSet<_>>());
    let without_body = |rows: BTreeMap<u32, BTreeMap<String, String>>| {
        rows.into_values()
            .map(|mut r| {
                r.remove("body");
                r
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(without_body(type_rows(&all)), without_body(rows));
    assert_eq!(summary(&all)["state_hash"], summary(&r)["state_hash"]);
}

#[test]
fn a_resume_in_the_middle_of_the_history_writes_the_uninterrupted_runs_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let common = ["--seed", "7", "--census-every", "1000"];
    let args = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = common.to_vec();
        v.extend_from_slice(extra);
        v
    };
    run(
        dir.path(),
        &args(&["--steps", "45000", "--out", "straight"]),
    );
    run(
        dir.path(),
        &args(&[
            "--steps",
            "45000",
            "--checkpoint-every",
            "37000",
            "--out",
            "resumed",
        ]),
    );
    // Go back to step 37,000 of the finished run, in its own folder: the rows of types that
    // left before it are kept, the later ones written again.
    let ckpt = dir.path().join("resumed/checkpoints/step_0000037000.json");
    let out = stickyfeet(
        &["run", "--resume", ckpt.to_str().expect("utf-8"), "--quiet"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let rows = type_rows(&dir.path().join("straight"));
    let left = |r: &BTreeMap<String, String>| r["left"].parse::<u64>().expect("left");
    assert!(
        rows.values().any(|r| left(r) < 37_000)
            && rows.values().any(|r| left(r) > 37_000 && left(r) < 45_000),
        "types should leave both before and after the checkpoint: {rows:?}"
    );
    for file in ["types.csv", "bodies.jsonl.gz", "census.csv", "events.csv"] {
        let bytes = |run: &str| std::fs::read(dir.path().join(run).join(file)).expect("file");
        assert!(bytes("straight") == bytes("resumed"), "{file}");
    }
    assert_eq!(
        summary(&dir.path().join("straight"))["state_hash"],
        summary(&dir.path().join("resumed"))["state_hash"]
    );
}

#[test]
fn a_checkpoint_of_format_1_resumes_as_its_format_2_twin() {
    let dir = tempfile::tempdir().expect("temp dir");
    // At step 30,000 of seed 7 no type has left yet, so the kept types are all the types, as
    // format 1 held them: a list.
    run(
        dir.path(),
        &[
            "--seed",
            "7",
            "--steps",
            "30000",
            "--checkpoint-every",
            "30000",
            "--out",
            "new",
        ],
    );
    let path = dir.path().join("new/checkpoints/step_0000030000.json");
    let text = std::fs::read_to_string(&path).expect("checkpoint");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let count = v["type_count"].as_u64().expect("type_count");
    let types = v["types"].as_object().expect("a table").clone();
    assert_eq!(types.len() as u64, count, "every type is still kept");
    let list: Vec<serde_json::Value> = (0..count).map(|i| types[&i.to_string()].clone()).collect();
    v["format"] = 1.into();
    v["types"] = list.into();
    v.as_object_mut().expect("object").remove("type_count");
    let old = dir.path().join("old.json");
    std::fs::write(&old, serde_json::to_string(&v).expect("json")).expect("write");
    let twin = Checkpoint::load(&old).expect("format 1 reads");
    assert_eq!(twin.types, Checkpoint::load(&path).expect("format 2").types);

    for (from, out) in [(&path, "from_new"), (&old, "from_old")] {
        let out = stickyfeet(
            &[
                "run",
                "--resume",
                from.to_str().expect("utf-8"),
                "--steps",
                "45000",
                "--out",
                out,
                "--quiet",
            ],
            dir.path(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let (a, b) = (dir.path().join("from_new"), dir.path().join("from_old"));
    assert_eq!(summary(&a)["state_hash"], summary(&b)["state_hash"]);
    assert_eq!(type_rows(&a), type_rows(&b));
    assert!(type_rows(&a).values().any(|r| r["left"] != "45000"));
}

/// A run folder of the version before the streamed history (`types.ron`, every type with its
/// body): tests/data/old-run, a 40,000-step run of seed 7.
#[test]
fn an_earlier_versions_run_folder_still_reads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let old = dir.path().join("old");
    std::fs::create_dir_all(&old).expect("dir");
    for f in ["summary.json", "types.ron", "events.csv", "census.csv"] {
        std::fs::copy(repo().join("tests/data/old-run").join(f), old.join(f)).expect("copy");
    }
    let types = sticky_feet::sim::run::load_types(&old).expect("types.ron");
    assert_eq!(types.len(), 9);
    assert!(types.values().all(|t| t.description.is_some()));

    let out = stickyfeet(&["speed", "old"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let listing = String::from_utf8_lossy(&out.stdout);
    let alive: Vec<&str> = types
        .values()
        .filter(|t| t.alive > 0)
        .map(|t| t.name.as_str())
        .collect();
    assert!(!alive.is_empty());
    for name in alive {
        assert!(
            listing.contains(&format!("\t{name}\t")),
            "{name}: {listing}"
        );
    }
    let out = stickyfeet(&["plot", "old", "--out", "plots"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(dir.path().join("plots/lineage.svg").is_file());

    // A scenario naming one of its types as `types.ron#N`, as before.
    let (&hunter, _) = types
        .iter()
        .rev()
        .find(|(_, t)| t.alive > 0)
        .expect("a live type");
    std::fs::write(
        dir.path().join("c.ron"),
        format!("(steps: 50, evolution: (rule: Contest), population: [(creature: \"old/types.ron#0\", count: 3), (creature: \"old/types.ron#{hunter}\", count: 3)])"),
    )
    .expect("write");
    let out = stickyfeet(&["contest", "c.ron", "--out", "c", "--quiet"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
}

/// Every despawned creature leaves a record per component for Bevy's `RemovedComponents`;
/// nothing here reads them (observers see creatures go), and kept they grew with every capture
/// of a run. The stepping loop lets them go, as `App::update` does for a host.
#[test]
fn the_records_of_despawned_creatures_do_not_pile_up() {
    let mut sim = sticky_feet::sim::headless::Simulation::from_scenario(&scenario("waddler"));
    let pending = |sim: &sticky_feet::sim::headless::Simulation| -> usize {
        sim.world()
            .removed_components()
            .iter()
            .map(|(_, m)| m.len())
            .sum()
    };
    let gone: Vec<_> = sim.creatures().into_iter().map(|(e, _)| e).collect();
    assert!(!gone.is_empty());
    for e in gone {
        sim.world_mut().despawn(e);
    }
    assert!(pending(&sim) > 0, "a despawn leaves records");
    sim.step(2 * sticky_feet::sim::schedule::TICK_CHECK_STEPS);
    assert_eq!(pending(&sim), 0);
}
