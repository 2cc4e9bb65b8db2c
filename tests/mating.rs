//! Sexual reproduction (`evolution.mating`, src/evolution/mating.rs and crossover.rs): 100,000
//! crosses along families grown by mutation all give valid bodies made of their parents' genes
//! that step; mutation's new genes get new marks; the compatibility distance is a distance that
//! parts what no mark joins; the mate is the nearest creature of the predator's species within
//! the radius; and a world under the rule is as exact as any other, with its census.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::evolution::capture::Capture;
use sticky_feet::evolution::crossover::{
    Compatibility, Crossed, cross, distance, genes, mark_unmarked, marks_of, renew_marks,
};
use sticky_feet::evolution::mating::MatingCounters;
use sticky_feet::evolution::mutation::{try_mutate_once, within_ranges};
use sticky_feet::evolution::reproduction::Breeder;
use sticky_feet::prelude::*;

/// Families of the property test, crosses in each, genomes in each.
const FAMILIES: u64 = 1_000;
const CROSSES: usize = 100;
const FAMILY: usize = 8;

/// One mutation (if any applies), its new genes marked.
fn mutate_marked(desc: &mut CreatureDesc, rng: &mut Xoshiro256PlusPlus, next: &mut u64) -> bool {
    let before = desc.clone();
    let start = *next;
    if try_mutate_once(desc, rng).is_none() {
        return false;
    }
    renew_marks(&before, desc, next);
    // Genes it kept keep their marks; every mark is one gene's; new ones are the next.
    unique_marks(desc).unwrap_or_else(|e| panic!("{e}\nbefore: {before:?}\nafter: {desc:?}"));
    let old: Vec<u64> = marks_of(&before).collect();
    for m in marks_of(desc) {
        assert!(
            old.contains(&m) || (start..*next).contains(&m),
            "mark {m} is neither kept nor new"
        );
    }
    true
}

/// Every gene has a mark, and no two genes of one kind share one.
fn unique_marks(desc: &CreatureDesc) -> Result<(), String> {
    let kinds: [Vec<Option<u64>>; 3] = [
        desc.points.iter().map(|p| p.mark).collect(),
        desc.segments.iter().map(|s| s.mark).collect(),
        desc.segments
            .iter()
            .filter_map(|s| s.sensor.as_ref().map(|x| x.mark))
            .collect(),
    ];
    for (kind, marks) in ["point", "segment", "sensor"].iter().zip(kinds) {
        let mut seen: Vec<u64> = Vec::new();
        for m in marks {
            let m = m.ok_or(format!("a {kind} without a mark"))?;
            if seen.contains(&m) {
                return Err(format!("two {kind}s carry mark {m}"));
            }
            seen.push(m);
        }
    }
    Ok(())
}

/// What the checks saw over all crosses.
#[derive(Default, Debug)]
struct Tally {
    crosses: usize,
    took_from_mate: usize,
    ends: usize,
    organs: usize,
    positions: usize,
    whole: usize,
    largest: usize,
}

/// The child of `p` and `m` is valid, has `p`'s genes in `p`'s order, and each of its genes is
/// `p`'s or the matching one of `m`'s.
fn check(p: &CreatureDesc, m: &CreatureDesc, c: &Crossed) -> Result<(), String> {
    let child = &c.child;
    within_ranges(child)?;
    unique_marks(child)?;
    let marks = |d: &CreatureDesc| marks_of(d).collect::<Vec<_>>();
    if marks(child) != marks(p) {
        return Err("the child's genes are not the predator's".into());
    }
    for (k, s) in child.segments.iter().enumerate() {
        let numbers = |x: &sticky_feet::body::creature::SegmentDesc| {
            (
                x.length.to_bits(),
                x.amplitude.to_bits(),
                x.frequency.to_bits(),
                x.phase.to_bits(),
                x.friction.to_bits(),
            )
        };
        let theirs = m.segments.iter().find(|t| t.mark == s.mark);
        if numbers(s) != numbers(&p.segments[k]) && theirs.is_none_or(|t| numbers(s) != numbers(t))
        {
            return Err(format!("segment {k}'s numbers are neither parent's"));
        }
        if let Some(x) = &s.sensor {
            let mates = m
                .segments
                .iter()
                .filter_map(|t| t.sensor.as_ref())
                .find(|y| y.mark == x.mark);
            if Some(x) != p.segments[k].sensor.as_ref() && mates != Some(x) {
                return Err(format!("segment {k}'s sensor is neither parent's"));
            }
        }
    }
    for (i, q) in child.points.iter().enumerate() {
        let theirs = m.points.iter().find(|t| t.mark == q.mark);
        let at = |x: &sticky_feet::body::creature::PointDesc| (x.x.to_bits(), x.y.to_bits());
        if at(q) != at(&p.points[i]) && theirs.is_none_or(|t| at(q) != at(t)) {
            return Err(format!("point {i}'s position is neither parent's"));
        }
    }
    if c.from_mate == 0 && child != p {
        return Err("nothing taken from the mate, yet the child is not the predator".into());
    }
    Ok(())
}

#[test]
fn a_hundred_thousand_crosses_give_valid_bodies_of_their_parents_genes_that_step() {
    let founders = [
        creature("ancestor"),
        creature("waddler"),
        creature("evolved"),
    ];
    let mut tally = Tally::default();
    let mut children = Vec::with_capacity(FAMILIES as usize * CROSSES);
    for f in 0..FAMILIES {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(f);
        let mut next = 0;
        let mut base = founders[f as usize % founders.len()].clone();
        mark_unmarked(&mut base, &mut next);
        unique_marks(&base).expect("founder marked");
        let mut family: Vec<CreatureDesc> = (0..FAMILY)
            .map(|_| {
                let mut d = base.clone();
                for _ in 0..rng.random_range(0..8) {
                    mutate_marked(&mut d, &mut rng, &mut next);
                }
                d
            })
            .collect();
        for k in 0..CROSSES {
            let i = rng.random_range(0..FAMILY);
            let j = (i + rng.random_range(1..FAMILY)) % FAMILY;
            let crossed = cross(&family[i], &family[j], &mut rng);
            check(&family[i], &family[j], &crossed).unwrap_or_else(|e| {
                panic!(
                    "family {f}, cross {k}: {e}\npredator: {:?}\nmate: {:?}\nchild: {:?}",
                    family[i], family[j], crossed.child
                )
            });
            tally.crosses += 1;
            tally.took_from_mate += (crossed.from_mate > 0) as usize;
            let r = crossed.repairs;
            tally.ends += r.ends as usize;
            tally.organs += r.organs as usize;
            tally.positions += r.positions as usize;
            tally.whole += r.whole as usize;
            tally.largest = tally.largest.max(genes(&crossed.child));
            // The child joins its family in place of one, sometimes mutated, so that lines
            // drift apart and cross again.
            let mut child = crossed.child;
            children.push(child.clone());
            for _ in 0..rng.random_range(0..3) {
                mutate_marked(&mut child, &mut rng, &mut next);
            }
            family[rng.random_range(0..FAMILY)] = child;
        }
    }
    assert_eq!(tally.crosses, 100_000);
    // The property is not vacuous: most crosses took genes from the mate, the repairs were
    // needed, and bodies grew large.
    assert!(
        tally.took_from_mate * 2 > tally.crosses,
        "few crosses took from the mate: {tally:?}"
    );
    assert!(
        tally.organs > 0 && tally.ends > 0,
        "no repair was made: {tally:?}"
    );
    assert!(tally.largest >= 20, "bodies stayed small: {tally:?}");
    // Every child steps: 10,000 at a time, apart, 30 steps each.
    let torus = Torus {
        width: 4000.0,
        height: 4000.0,
    };
    for batch in children.chunks(10_000) {
        let mut sim = Simulation::new(torus, Physics::default(), 0, Stages::PHYSICS);
        for (k, desc) in batch.iter().enumerate() {
            let centre = sticky_feet::glam::DVec2::new(
                40.0 * (k % 100) as f64 + 20.0,
                40.0 * (k / 100) as f64 + 20.0,
            );
            let species = sim.found_type(desc);
            sim.spawn(desc, Pose::centred(desc, centre, 0.0), species);
        }
        sim.try_step(30)
            .unwrap_or_else(|e| panic!("a child does not step: {e}"));
        for (e, _) in sim.creatures() {
            for p in sim.points_of(e) {
                assert!(p.position.is_finite() && p.velocity.is_finite(), "{p:?}");
            }
        }
    }
}

#[test]
fn the_distance_is_symmetric_zero_to_itself_and_parts_what_no_mark_joins() {
    let c = Compatibility::default();
    let mut next = 0;
    let mut a = creature("ancestor");
    mark_unmarked(&mut a, &mut next);
    let mut food = creature("food");
    mark_unmarked(&mut food, &mut next);
    assert_eq!(distance(&a, &a, &c), 0.0);
    // Nothing shared: every gene of both is unmatched (N = 1 for small genomes).
    assert_eq!(distance(&a, &food, &c), (genes(&a) + genes(&food)) as f64);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let mut b = a.clone();
    let mut far = 0.0f64;
    for _ in 0..40 {
        mutate_marked(&mut b, &mut rng, &mut next);
        let (ab, ba) = (distance(&a, &b, &c), distance(&b, &a, &c));
        assert_eq!(ab, ba, "not symmetric");
        assert!(ab >= 0.0);
        far = far.max(ab);
    }
    assert!(
        far > c.threshold,
        "forty mutations should part two genomes: {far}"
    );
    // A parameter alone moves δ by at most c_p.
    let mut slower = a.clone();
    slower.segments[0].frequency = 0.0;
    let d = distance(&a, &slower, &c);
    assert!(d > 0.0 && d <= c.parameters, "{d}");
}

/// A world under the rule holding only an ancestor far away, with its scenario's folder.
fn mating_world(extra: &str) -> (tempfile::TempDir, Simulation) {
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(
        dir.path(),
        &format!("(radius: 5.0{extra})"),
        Some(&format!(
            "(creature: {:?}, placement: At(x: 60.0, y: 45.0, angle_degrees: 0.0))",
            repo().join("assets/creatures/ancestor.ron")
        )),
    );
    let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (dir, Simulation::from_scenario(&loaded))
}

fn write_scenario(dir: &Path, mating: &str, population: Option<&str>) -> PathBuf {
    let creatures = repo().join("assets/creatures");
    let population = population.map(str::to_string).unwrap_or_else(|| {
        format!(
            "(creature: {:?}, placement: At(x: 35.0, y: 26.25, angle_degrees: 17.188733853924695)),\n\
             (creature: {:?}, count: 99, placement: Random(tries: 10)),",
            creatures.join("ancestor.ron"),
            creatures.join("food.ron")
        )
    });
    let text = format!(
        "(name: \"mating_test\", seed: 3, steps: 1000,\n\
         evolution: (mating: {mating}),\n\
         population: [{population}])"
    );
    let path = dir.join("scenario.ron");
    std::fs::write(&path, text).expect("write the scenario");
    path
}

/// Spawns `desc` of type `species` with its heart at `(x, y)`, its organs' paths set as the body
/// pass would set them.
fn put(sim: &mut Simulation, desc: &CreatureDesc, species: u32, x: f64, y: f64) -> Entity {
    let heart = &desc.points[desc.heart as usize];
    let centre = sticky_feet::glam::DVec2::new(x, y);
    let pose = Pose::centred(desc, centre, 0.0);
    let e = sim.spawn(desc, pose, species);
    let world = sim.world_mut();
    let points = world.get::<Points>(e).expect("points").0.clone();
    let organs = *world.get::<Organs>(e).expect("organs");
    let mut paths = OrganPaths::of(&organs, &points);
    // Move it so that its heart is at (x, y).
    let shift = centre - paths.heart[0];
    let mut p = world.get_mut::<Points>(e).expect("points");
    for q in p.0.iter_mut() {
        q.position += shift;
        q.previous += shift;
    }
    paths.heart = [centre, centre];
    *world.get_mut::<OrganPaths>(e).expect("paths") = paths;
    let _ = heart;
    e
}

/// Asks the world's breeder for the child of `predator` (of type `species`).
fn conceive(sim: &mut Simulation, predator: Entity, species: u32) -> Option<String> {
    let capture = Capture {
        predator,
        prey: predator,
        predator_id: 0,
        prey_id: 0,
        predator_type: species,
        prey_type: species,
        step: 0,
        time: 0.0,
    };
    sim.world_mut()
        .resource_scope(|w, mut b: Mut<Breeder>| b.0.conceive(w, &capture))
        .expect("a genome")
        .note
}

fn counters(sim: &Simulation) -> MatingCounters {
    MatingCounters::of(sim.world()).expect("the rule is on")
}

#[test]
fn the_mate_is_the_nearest_creature_of_the_predators_species_within_the_radius() {
    let (_dir, mut sim) = mating_world("");
    let mut next = 0;
    let mut a = creature("ancestor");
    mark_unmarked(&mut a, &mut next);
    // b: a's genes with another amplitude (compatible); food: its own genes (not).
    let mut b = a.clone();
    b.segments[0].amplitude = 0.1;
    let food = creature("food");
    let (ta, tb, tf) = (
        sim.found_type(&a),
        sim.found_type(&b),
        sim.found_type(&food),
    );
    let predator = put(&mut sim, &a, ta, 20.0, 20.0);
    put(&mut sim, &food, tf, 21.5, 20.0);
    let mate = put(&mut sim, &b, tb, 23.0, 20.0);
    put(&mut sim, &a, ta, 26.0, 20.0);
    // b (3 away) is nearer than the other a (6, beyond the radius); the food nearer still is
    // of another species.
    let note = conceive(&mut sim, predator, ta);
    let c = counters(&sim);
    assert_eq!((c.crossed, c.same_type, c.alone), (1, 0, 0), "{c:?}");
    assert!(
        note.as_ref()
            .is_none_or(|n| *n == format!("crossover:{tb}")),
        "{note:?}"
    );
    // The founders got marks after a's.
    assert!(c.founders_marked && c.next_mark > next, "{c:?}");
    // Without b, the other a is out of reach: alone.
    sim.world_mut().despawn(mate);
    conceive(&mut sim, predator, ta);
    assert_eq!(counters(&sim).alone, 1);
    // One of its own type within reach: a copy.
    put(&mut sim, &a, ta, 20.0, 24.0);
    assert_eq!(conceive(&mut sim, predator, ta), None);
    assert_eq!(counters(&sim).same_type, 1);
    // The radius is the rule's: 0 reaches no one.
    let (_dir, mut sim) = mating_world(", compatibility: (threshold: 10.0)");
    let ta = sim.found_type(&a);
    let tb = sim.found_type(&b);
    let predator = put(&mut sim, &a, ta, 20.0, 20.0);
    put(&mut sim, &b, tb, 20.0, 23.0);
    conceive(&mut sim, predator, ta);
    assert_eq!(counters(&sim).crossed, 1);
}

#[test]
fn a_run_under_the_rule_crosses_resumes_to_the_same_bits_and_writes_its_census() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "()", None);
    let scenario = path.to_str().expect("utf-8");
    let run = |args: &[&str]| {
        let out = stickyfeet(args, dir.path());
        assert!(out.status.success(), "{}", stderr(&out));
    };
    let common = ["--census-every", "5000", "--no-pictures", "--quiet"];
    run(&[
        &["run", scenario, "--steps", "60000", "--out", "straight"][..],
        &common,
    ]
    .concat());
    run(&[
        &[
            "run",
            scenario,
            "--steps",
            "30000",
            "--checkpoint-every",
            "30000",
            "--out",
            "resumed",
        ][..],
        &common,
    ]
    .concat());
    run(&[
        &[
            "run",
            "--resume",
            "resumed/checkpoints/step_0000030000.json",
            "--steps",
            "60000",
        ][..],
        &common,
    ]
    .concat());
    for file in ["mating.csv", "events.csv", "census.csv", "types.csv"] {
        let a = std::fs::read_to_string(dir.path().join("straight").join(file)).expect(file);
        let b = std::fs::read_to_string(dir.path().join("resumed").join(file)).expect(file);
        assert!(a.lines().count() > 5, "{file} should have rows: {a}");
        assert_eq!(a, b, "{file} differs after the resume");
    }
    let summary = |run: &str| -> serde_json::Value {
        let text =
            std::fs::read_to_string(dir.path().join(run).join("summary.json")).expect("summary");
        serde_json::from_str(&text).expect("json")
    };
    let (s, r) = (summary("straight"), summary("resumed"));
    assert_eq!(s["state_hash"], r["state_hash"]);
    assert_eq!(s["mating"], r["mating"]);
    // The world was busy: crosses were made and gave new types.
    let m = &s["mating"];
    assert!(m["crossed"].as_u64().is_some_and(|n| n > 10), "{m}");
    let events = std::fs::read_to_string(dir.path().join("straight/events.csv")).expect("events");
    assert!(events.contains("crossover:"), "no type was made by a cross");
    // mating.csv's last row is the summary's totals.
    let mating = std::fs::read_to_string(dir.path().join("straight/mating.csv")).expect("mating");
    let last: Vec<&str> = mating.lines().last().expect("a row").split(',').collect();
    assert_eq!(
        mating.lines().next(),
        Some("step,crossed,same_type,alone,repaired,next_mark")
    );
    assert_eq!(last[0], "60000");
    for (k, field) in ["crossed", "same_type", "alone", "repaired", "next_mark"]
        .iter()
        .enumerate()
    {
        assert_eq!(last[k + 1], m[field].to_string(), "{field}");
    }
    // Every birth is one of the three.
    let births = s["births"].as_u64().unwrap_or(0) + s["placement_failures"].as_u64().unwrap_or(0);
    let kinds = ["crossed", "same_type", "alone"]
        .iter()
        .map(|f| m[f].as_u64().unwrap_or(0))
        .sum::<u64>();
    assert!(
        kinds >= births && births > 0,
        "{kinds} kinds for {births} children"
    );
}

#[test]
fn the_papers_world_has_no_marks_and_the_rule_needs_the_lone_ancestor() {
    let mut sim = Simulation::from_scenario(&scenario("lone_ancestor"));
    sim.step(20_000);
    assert!(MatingCounters::of(sim.world()).is_none());
    assert!(!sim.world().contains_resource::<Breeder>());
    let types = sim
        .world()
        .resource::<sticky_feet::evolution::species::TypeRegistry>();
    assert!(types.count() > 2, "the world should have evolved");
    for t in types.types.values() {
        if let Some(d) = &t.description {
            assert_eq!(marks_of(d).count(), 0, "{} carries marks", t.name);
        }
    }
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = dir.path().join("contest.ron");
    let text = std::fs::read_to_string(repo().join("scenarios/contest.ron")).expect("contest.ron");
    let text = text.replace("rule: Contest", "rule: Contest, mating: ()");
    assert!(text.contains("mating: ()"), "contest.ron names its rule");
    let text = text.replace("\"../", &format!("\"{}/", repo().display()));
    std::fs::write(&path, text).expect("write");
    let Err(e) = LoadedScenario::load(&path) else {
        panic!("a contest under the mating rule should be refused")
    };
    assert!(
        e.to_string()
            .contains("`evolution.mating` works under the lone-ancestor rule only"),
        "{e}"
    );
}

#[test]
fn a_spring_between_coincident_points_is_repaired_with_the_predators_positions() {
    // A chain 0–1–2; the mate (the same genes) has point 2 on point 1, joined by a segment of
    // length 0, as a file may hold. A child that takes the mate's point 2 and the predator's
    // segment (length 1) would hold a spring without direction.
    let text = |x2: f64, length: f64| {
        format!(
            "(points: [(x: 0.0, y: 0.0, mark: 0), (x: 1.0, y: 0.0, mark: 1), (x: {x2}, y: 0.0, mark: 2)],
              segments: [(a: 0, b: 1, length: 1.0, amplitude: 0.1, frequency: 1.0, friction: 1.0, mark: 3),
                         (a: 1, b: 2, length: {length}, mark: 4)],
              heart: 0, mouth: 2)"
        )
    };
    let parse = |t: String| {
        CreatureDesc::from_ron(&t, Path::new("inline.ron")).unwrap_or_else(|e| panic!("{e}"))
    };
    let (p, m) = (parse(text(2.0, 1.0)), parse(text(1.0, 0.0)));
    p.validate().expect("the predator is valid");
    m.validate().expect("the mate is valid");
    let mut seen = 0;
    for seed in 0..64 {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let c = cross(&p, &m, &mut rng);
        within_ranges(&c.child).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        if c.repairs.positions {
            seen += 1;
            let at = |d: &CreatureDesc| d.points.iter().map(|q| (q.x, q.y)).collect::<Vec<_>>();
            assert_eq!(at(&c.child), at(&p), "the predator's positions");
        }
    }
    assert!(seen > 0, "the repair never fired in 64 crosses");
}

#[test]
fn with_no_mate_in_reach_the_rule_is_the_papers_world() {
    // Radius 0: every child is an asexual copy, so the rule draws nothing and the world steps
    // as the paper's does, creature for creature; only the genomes carry marks.
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "(radius: 0.0)", None);
    let mut mating = Simulation::from_scenario(&LoadedScenario::load(&path).expect("scenario"));
    let paper_path = dir.path().join("paper.ron");
    let text = std::fs::read_to_string(&path).expect("scenario");
    std::fs::write(&paper_path, text.replace("mating: (radius: 0.0)", "")).expect("write");
    let mut paper = Simulation::from_scenario(&LoadedScenario::load(&paper_path).expect("paper"));
    mating.step(30_000);
    paper.step(30_000);
    let c = counters(&mating);
    assert!(c.alone > 50 && c.crossed == 0 && c.same_type == 0, "{c:?}");
    let (a, b) = (mating.creatures(), paper.creatures());
    assert_eq!(a.len(), b.len());
    for ((ea, ca), (eb, cb)) in a.iter().zip(&b) {
        assert_eq!(ca, cb);
        assert_eq!(
            mating.points_of(*ea),
            paper.points_of(*eb),
            "creature {}",
            ca.id
        );
    }
    assert_ne!(
        mating.state_hash(),
        paper.state_hash(),
        "the next mark is in the hash"
    );
}

#[test]
fn the_rule_composes_with_the_energy_model() {
    // Both avenues at once: the energy model's books still balance, and children are crossed.
    let dir = tempfile::tempdir().expect("a temp folder");
    let path = write_scenario(dir.path(), "()", None);
    let text = std::fs::read_to_string(&path).expect("scenario");
    let text = text.replace(
        "mating: ()",
        "mating: (), energy: (regrowth: 0.01, capacity: 130)",
    );
    std::fs::write(&path, text).expect("write");
    let mut sim = Simulation::from_scenario(&LoadedScenario::load(&path).expect("scenario"));
    use sticky_feet::evolution::energy::EnergyCensus;
    let start = EnergyCensus::of(sim.world_mut())
        .expect("the energy model is on")
        .total;
    sim.step(40_000);
    let e = EnergyCensus::of(sim.world_mut()).expect("the energy model is on");
    let k = e.counters;
    let books = start + k.created - k.spent - k.lost;
    assert!(
        (e.total - books).abs() <= 1e-9 * books.abs(),
        "{} against {books}",
        e.total
    );
    let c = counters(&sim);
    assert!(c.crossed > 0 && k.starved + k.regrown > 0, "{c:?} {k:?}");
}

#[test]
fn the_studys_sweep_files_are_valid() {
    // docs/studies/mating.md's sweep names these files: `check` takes them as they are.
    let sweep = repo().join("docs/studies/mating/sweep");
    let mut files: Vec<String> = std::fs::read_dir(&sweep)
        .expect("the sweep's folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 4, "{files:?}");
    let args: Vec<&str> = std::iter::once("check")
        .chain(files.iter().map(String::as_str))
        .collect();
    let out = stickyfeet(&args, &repo());
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stdout(&out).matches("is valid").count(),
        4,
        "{}",
        stdout(&out)
    );
}
