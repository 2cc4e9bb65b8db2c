//! Mutation properties: 100,000 mutations along lineages grown from the shipped ancestor and
//! waddler all leave valid bodies inside the ranges, each kind changes what it says and draws
//! inside its range, every kind occurs, the child mutation rates are the paper's, and the same
//! seed gives the same body.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sticky_feet::body::creature::{CreatureDesc, PointDesc, SegmentDesc, SensorDesc};
use sticky_feet::body::{MoreTargets, SensedPart, SensorTarget};
use sticky_feet::evolution::mutation::{
    AMPLITUDE_RANGE, AMPLITUDE_STRENGTH_RANGE, ANCESTOR_SENSOR, FREQUENCY_RANGE, FRICTION_RANGE,
    FRICTION_STRENGTH_RANGE, LENGTH_RANGE, MAX_SEGMENTS, MUTATE_AGAIN, MUTATION_PROBABILITY,
    Mutation, MutationRules, PHASES, SENSOR_ANGLE_RANGE, SENSOR_DISTANCE_RANGE,
    SENSOR_RADIUS_RANGE, mutate_child, mutate_once, try_mutate_once, try_mutate_once_with,
    within_ranges,
};

/// Seeds per starting creature; two creatures × 500 seeds × 100 generations = 100,000 mutations.
const SEEDS: u64 = 500;
const GENERATIONS: usize = 100;

fn creature(name: &str) -> CreatureDesc {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/creatures")
        .join(format!("{name}.ron"));
    CreatureDesc::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// What a run of lineages saw.
#[derive(Default)]
struct Tally {
    kinds: BTreeMap<Mutation, usize>,
    /// New phase values, by their bits.
    phases: BTreeMap<u64, usize>,
    max_segments: usize,
    mutations: usize,
}

/// Grows `SEEDS` lineages of `GENERATIONS` mutations each from `start` under the paper's rules,
/// checking every step.
fn grow_lineages(start: &CreatureDesc, seed_base: u64) -> Tally {
    grow_lineages_under(start, seed_base, MutationRules::default())
}

/// As [`grow_lineages`], under `rules`.
fn grow_lineages_under(start: &CreatureDesc, seed_base: u64, rules: MutationRules) -> Tally {
    let mut tally = Tally::default();
    // Every lineage's last body is spawned (in a world large enough that they need not crowd)
    // and stepped, and must read back as the body it was spawned from.
    use sticky_feet::prelude::*;
    let torus = Torus {
        width: 4000.0,
        height: 4000.0,
    };
    let mut world = Simulation::new(torus, Physics::default(), 0, Stages::PHYSICS);
    let mut spawned = Vec::new();
    for seed in seed_base..seed_base + SEEDS {
        let mut rng = rng(seed);
        let mut desc = start.clone();
        for generation in 0..GENERATIONS {
            let before = desc.clone();
            let m = try_mutate_once_with(&mut desc, rules, &mut rng).expect("a mutation");
            check(&before, &desc, m)
                .unwrap_or_else(|e| panic!("seed {seed}, generation {generation}, {m}: {e}\nbefore: {before:?}\nafter: {desc:?}"));
            *tally.kinds.entry(m).or_default() += 1;
            if m == Mutation::SegmentPhase {
                let k = changed_segment(&before, &desc).expect("checked");
                *tally
                    .phases
                    .entry(desc.segments[k].phase.to_bits())
                    .or_default() += 1;
            }
            tally.max_segments = tally.max_segments.max(desc.segments.len());
            tally.mutations += 1;
        }
        let k = seed - seed_base;
        let centre = sticky_feet::glam::DVec2::new(
            40.0 * (k % 90) as f64 + 20.0,
            40.0 * (k / 90) as f64 + 20.0,
        );
        let pose = Pose::centred(&desc, centre, 0.0);
        let species = world.found_type(&desc);
        let e = world.spawn(&desc, pose, species);
        let back = describe_creature(world.world(), e, &desc.name).expect("spawned");
        assert_eq!(
            back.segments, desc.segments,
            "seed {seed}: segments read back differ"
        );
        assert_eq!((back.heart, back.mouth), (desc.heart, desc.mouth));
        assert_eq!(
            back.hinges, desc.hinges,
            "seed {seed}: hinges read back differ"
        );
        spawned.push(e);
    }
    world.step(50);
    for e in spawned {
        for p in world.points_of(e) {
            assert!(p.position.is_finite() && p.velocity.is_finite(), "{p:?}");
        }
    }
    tally
}

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(what()) }
}

fn in_range(v: f64, r: std::ops::Range<f64>) -> bool {
    r.contains(&v)
}

/// The only segment that differs, for mutations that keep the topology.
fn changed_segment(before: &CreatureDesc, after: &CreatureDesc) -> Result<usize, String> {
    ensure(
        before.points == after.points
            && before.heart == after.heart
            && before.mouth == after.mouth
            && before.segments.len() == after.segments.len(),
        || "the topology or the organs changed".into(),
    )?;
    let changed: Vec<usize> = (0..before.segments.len())
        .filter(|&k| before.segments[k] != after.segments[k])
        .collect();
    ensure(changed.len() == 1, || {
        format!("segments {changed:?} changed, not exactly one")
    })?;
    Ok(changed[0])
}

/// Checks the invariants of every mutated body and what kind `m` should have done.
fn check(before: &CreatureDesc, after: &CreatureDesc, m: Mutation) -> Result<(), String> {
    after.validate()?;
    within_ranges(after)?;
    ensure(after.segments.len() <= MAX_SEGMENTS, || {
        "too many segments".into()
    })?;
    let n = after.points.len();
    let mouth = after.mouth.ok_or("the mouth is gone")?;
    ensure(
        (mouth as usize) < n && (after.heart as usize) < n && mouth != after.heart,
        || format!("mouth {mouth}, heart {} of {n} points", after.heart),
    )?;
    ensure(after.name == before.name, || "the name changed".into())?;
    ensure(after != before, || "nothing changed".into())?;

    let (ns, np) = (before.segments.len(), before.points.len());
    let (ms, mp) = (after.segments.len(), after.points.len());
    use Mutation::*;
    match m {
        SegmentLength | SegmentAmplitude | SegmentFrequency | SegmentFriction | SegmentPhase => {
            let k = changed_segment(before, after)?;
            let (old, new) = (&before.segments[k], &after.segments[k]);
            let (expected, value, ok) = match m {
                SegmentLength => (
                    SegmentDesc {
                        length: new.length,
                        ..old.clone()
                    },
                    new.length,
                    in_range(new.length, LENGTH_RANGE),
                ),
                SegmentAmplitude => (
                    SegmentDesc {
                        amplitude: new.amplitude,
                        ..old.clone()
                    },
                    new.amplitude,
                    in_range(new.amplitude, AMPLITUDE_RANGE),
                ),
                SegmentFrequency => (
                    SegmentDesc {
                        frequency: new.frequency,
                        ..old.clone()
                    },
                    new.frequency,
                    in_range(new.frequency, FREQUENCY_RANGE),
                ),
                SegmentFriction => (
                    SegmentDesc {
                        friction: new.friction,
                        ..old.clone()
                    },
                    new.friction,
                    in_range(new.friction, FRICTION_RANGE),
                ),
                _ => (
                    SegmentDesc {
                        phase: new.phase,
                        ..old.clone()
                    },
                    new.phase,
                    PHASES.contains(&new.phase) && new.phase != old.phase,
                ),
            };
            ensure(*new == expected, || "another field changed too".into())?;
            ensure(ok, || {
                format!("new value {value} out of range (old {old:?})")
            })?;
        }
        SensorCopy
        | SensorAngle
        | SensorRadius
        | SensorDistance
        | SensorSensedPart
        | SensorTargetAmplitude
        | SensorTargetFrictionTerm
        | SensorTargetFrictionMagnitude => {
            let k = changed_segment(before, after)?;
            let (old, new) = (&before.segments[k], &after.segments[k]);
            ensure(
                SegmentDesc {
                    sensor: new.sensor.clone(),
                    ..old.clone()
                } == *new,
                || "a segment field other than the sensor changed".into(),
            )?;
            let s = new.sensor.clone().ok_or("the sensor is gone")?;
            let was = old.sensor.clone().unwrap_or(ANCESTOR_SENSOR);
            let (expected, ok) = match m {
                SensorCopy => {
                    let donor =
                        (0..ms).any(|j| j != k && after.segments[j].sensor.as_ref() == Some(&s));
                    (s.clone(), donor && old.sensor.as_ref() != Some(&s))
                }
                SensorAngle => (
                    SensorDesc {
                        angle_degrees: s.angle_degrees,
                        ..was
                    },
                    in_range(s.angle_degrees, SENSOR_ANGLE_RANGE),
                ),
                SensorRadius => (
                    SensorDesc {
                        radius: s.radius,
                        ..was
                    },
                    in_range(s.radius, SENSOR_RADIUS_RANGE),
                ),
                SensorDistance => (
                    SensorDesc {
                        distance: s.distance,
                        ..was
                    },
                    in_range(s.distance, SENSOR_DISTANCE_RANGE),
                ),
                SensorSensedPart => {
                    let other = match was.senses {
                        SensedPart::Heart => SensedPart::Mouth,
                        SensedPart::Mouth | SensedPart::Plant => SensedPart::Heart,
                    };
                    (
                        SensorDesc {
                            senses: other,
                            ..was
                        },
                        true,
                    )
                }
                SensorTargetAmplitude => (
                    SensorDesc {
                        target: SensorTarget::Amplitude,
                        also: MoreTargets::NONE,
                        strength: s.strength,
                        ..was
                    },
                    in_range(s.strength, AMPLITUDE_STRENGTH_RANGE),
                ),
                SensorTargetFrictionTerm => (
                    SensorDesc {
                        target: SensorTarget::FrictionTerm,
                        also: MoreTargets::NONE,
                        strength: s.strength,
                        ..was
                    },
                    in_range(s.strength, FRICTION_STRENGTH_RANGE),
                ),
                _ => (
                    SensorDesc {
                        target: SensorTarget::FrictionMagnitude,
                        also: MoreTargets::NONE,
                        strength: s.strength,
                        ..was
                    },
                    in_range(s.strength, FRICTION_STRENGTH_RANGE),
                ),
            };
            ensure(s == expected, || {
                format!("sensor {s:?}, expected {expected:?}")
            })?;
            ensure(ok, || format!("sensor {s:?} out of range or not copied"))?;
        }
        MoveMouth | MoveHeart => {
            ensure(
                before.points == after.points && before.segments == after.segments,
                || "the body changed".into(),
            )?;
            let moved = if m == MoveMouth {
                before.heart == after.heart && before.mouth != after.mouth
            } else {
                before.mouth == after.mouth && before.heart != after.heart
            };
            ensure(moved, || "the wrong organ moved".into())?;
        }
        DeleteSegment => {
            ensure(ms + 1 == ns && mp <= np && mp + 1 >= np, || {
                format!("{ns} → {ms} segments, {np} → {mp} points")
            })?;
        }
        AddDanglingSegment => {
            ensure(ms == ns + 1 && mp == np + 1, || {
                "not one segment and one point more".into()
            })?;
            ensure(
                after.segments[..ns] == before.segments[..]
                    && after.points[..np] == before.points[..],
                || "old parts changed".into(),
            )?;
            let s = &after.segments[ns];
            let anchor = if s.a as usize == np { s.b } else { s.a };
            ensure((s.a as usize == np) != (s.b as usize == np), || {
                "not joined to the new point".into()
            })?;
            ensure(
                before.segments.iter().any(|t| {
                    SegmentDesc {
                        a: s.a,
                        b: s.b,
                        ..t.clone()
                    } == *s
                }),
                || "not a copy of a segment".into(),
            )?;
            let (p, q) = (&after.points[anchor as usize], &after.points[np]);
            let d = ((q.x - p.x).powi(2) + (q.y - p.y).powi(2)).sqrt();
            ensure((d - s.length).abs() <= 1e-9 * (1.0 + s.length), || {
                format!("new point at {d}, template length {}", s.length)
            })?;
        }
        FuseDanglingEnds => {
            ensure(ms == ns && mp + 1 == np, || {
                format!("{ns} → {ms} segments, {np} → {mp} points")
            })?;
        }
        ConnectDanglingEnds => {
            ensure(ms == ns + 1 && mp == np, || "not one segment more".into())?;
            ensure(after.segments[..ns] == before.segments[..], || {
                "old segments changed".into()
            })?;
            let s = &after.segments[ns];
            ensure((0.5..=1.5).contains(&s.length), || {
                format!("length {}", s.length)
            })?;
        }
        AddTriangle => {
            ensure(ms == ns + 2 && mp == np + 1, || {
                "not two segments and one point more".into()
            })?;
            let (s1, s2) = (&after.segments[ns], &after.segments[ns + 1]);
            let apex = np as u16;
            ensure(
                (s1.a == apex || s1.b == apex) && (s2.a == apex || s2.b == apex),
                || "new segments miss the apex".into(),
            )?;
            // The side is U[0.5, 1.5) or the base length clamped to [0.5, 1.5].
            ensure(
                s1.length == s2.length && (0.5..=1.5).contains(&s1.length),
                || format!("sides {} and {}", s1.length, s2.length),
            )?;
        }
        // The torsion rules' kinds (tests/torsion.rs grows lineages with them).
        AddHinge => {
            ensure(
                after.hinges.len() == before.hinges.len() + 1
                    && after.segments == before.segments
                    && after.points == before.points,
                || "not one hinge more, the rest the same".into(),
            )?;
        }
        RemoveHinge => {
            ensure(after.hinges.len() + 1 == before.hinges.len(), || {
                "not one hinge fewer".into()
            })?;
        }
        HingeAngle | HingeAmplitude | HingePhase | HingeStiffness | HingeSensed => {
            let changed = before
                .hinges
                .iter()
                .zip(&after.hinges)
                .filter(|(a, b)| a != b)
                .count();
            ensure(
                after.hinges.len() == before.hinges.len() && changed == 1,
                || format!("{changed} hinges changed"),
            )?;
        }
    }
    Ok(())
}

fn assert_every_kind(tally: &Tally, start: &str) {
    let missing: Vec<Mutation> = Mutation::ALL
        .into_iter()
        .filter(|m| !tally.kinds.contains_key(m))
        .collect();
    assert!(
        missing.is_empty(),
        "{start}: never saw {missing:?}; saw {:?}",
        tally.kinds
    );
    assert_eq!(tally.kinds.values().sum::<usize>(), tally.mutations);
}

fn assert_phases(tally: &Tally) {
    for p in tally.phases.keys() {
        assert!(
            PHASES.contains(&f64::from_bits(*p)),
            "phase {}",
            f64::from_bits(*p)
        );
    }
    // All six values occur.
    assert_eq!(tally.phases.len(), 6, "{:?}", tally.phases);
}

#[test]
fn ancestor_lineages_stay_valid_and_use_every_kind() {
    let tally = grow_lineages(&creature("ancestor"), 0);
    assert_eq!(tally.mutations, (SEEDS as usize) * GENERATIONS);
    assert_every_kind(&tally, "ancestor");
    assert_phases(&tally);
    assert_eq!(
        tally.max_segments, MAX_SEGMENTS,
        "lineages should reach the segment limit"
    );
    eprintln!("ancestor: {:?}", tally.kinds);
}

#[test]
fn torsion_lineages_stay_valid_and_use_every_kind_the_hinges_too() {
    let rules = MutationRules {
        hinges: true,
        ..MutationRules::default()
    };
    let tally = grow_lineages_under(&creature("ancestor"), 2_000_000, rules);
    assert_every_kind(&tally, "ancestor under the torsion rules");
    let missing: Vec<Mutation> = Mutation::HINGES
        .into_iter()
        .filter(|m| !tally.kinds.contains_key(m))
        .collect();
    assert!(missing.is_empty(), "never saw {missing:?}");
}

#[test]
fn waddler_lineages_stay_valid_and_use_every_kind() {
    let tally = grow_lineages(&creature("waddler"), 1_000_000);
    assert_every_kind(&tally, "waddler");
    assert_phases(&tally);
    assert_eq!(tally.max_segments, MAX_SEGMENTS);
    eprintln!("waddler: {:?}", tally.kinds);
}

#[test]
fn category_weights_are_one_to_one_to_one() {
    // From the waddler (where every sensor and segment kind applies), a third each.
    let start = creature("waddler");
    let mut counts = [0usize; 3];
    let trials = 30_000;
    let mut rng = rng(42);
    for _ in 0..trials {
        let mut desc = start.clone();
        let m = mutate_once(&mut desc, &mut rng);
        let category = Mutation::ALL.iter().position(|&k| k == m).expect("listed");
        counts[match category {
            0..=4 => 0,
            5..=12 => 1,
            _ => 2,
        }] += 1;
    }
    for c in counts {
        let share = c as f64 / trials as f64;
        assert!((share - 1.0 / 3.0).abs() < 0.015, "{counts:?}");
    }
}

#[test]
fn child_mutation_rates_are_the_papers() {
    let start = creature("ancestor");
    let mut rng = rng(2010);
    let calls = 200_000;
    let mut mutated = 0usize;
    let mut mutated_first = 0usize;
    let mut total = 0usize;
    let mut singles = 0usize;
    for call in 0..calls {
        let mut desc = start.clone();
        let applied = mutate_child(&mut desc, &mut rng);
        // (A mutated child may still equal its parent: a later mutation can undo an earlier one.)
        if applied.is_empty() {
            assert_eq!(desc, start, "call {call}");
        }
        if !applied.is_empty() {
            within_ranges(&desc).unwrap_or_else(|e| panic!("call {call}: {e}"));
            mutated += 1;
            if call < 20_000 {
                mutated_first += 1;
            }
            total += applied.len();
            singles += usize::from(applied.len() == 1);
        }
    }
    let share = mutated_first as f64 / 20_000.0;
    assert!(
        (share - MUTATION_PROBABILITY).abs() <= 0.01,
        "share {share} over 20,000 calls"
    );
    let share = mutated as f64 / calls as f64;
    assert!(
        (share - MUTATION_PROBABILITY).abs() <= 0.003,
        "share {share} over {calls} calls"
    );
    let mean = total as f64 / mutated as f64;
    let expected = 1.0 / (1.0 - MUTATE_AGAIN);
    assert!(
        (mean - expected).abs() <= 0.05,
        "mean {mean}, expected {expected}"
    );
    let single = singles as f64 / mutated as f64;
    assert!((single - 0.6).abs() <= 0.02, "P(1 mutation) = {single}");
    eprintln!("share {share}, mean {mean}, P(1) {single} of {mutated} mutated children");
}

#[test]
fn the_same_seed_gives_the_same_body() {
    for (name, seed) in [
        ("ancestor", 3u64),
        ("waddler", 4),
        ("ancestor", 5),
        ("waddler", 6),
    ] {
        let start = creature(name);
        let run = |seed: u64| {
            let mut rng = rng(seed);
            let mut desc = start.clone();
            let mut log = Vec::new();
            for _ in 0..GENERATIONS {
                log.push(mutate_once(&mut desc, &mut rng));
                log.extend(mutate_child(&mut desc, &mut rng));
            }
            (desc, log, rng.random::<u64>())
        };
        let (a, b) = (run(seed), run(seed));
        assert!(a == b, "{name}, seed {seed}: two runs differ");
        assert_eq!(a.0.to_ron(), b.0.to_ron());
        assert_ne!(
            a.0,
            run(seed + 100).0,
            "{name}: another seed gives the same body"
        );
    }
}

#[test]
fn food_keeps_no_mouth() {
    let start = creature("food");
    for seed in 0..200 {
        let mut rng = rng(seed);
        let mut desc = start.clone();
        for _ in 0..50 {
            let before = desc.clone();
            let m = mutate_once(&mut desc, &mut rng);
            assert_ne!(m, Mutation::MoveMouth);
            assert_eq!(desc.mouth, None);
            assert_ne!(desc, before);
            within_ranges(&desc).unwrap_or_else(|e| panic!("seed {seed}, {m}: {e}"));
        }
    }
}

#[test]
fn a_lone_point_cannot_mutate() {
    let lone = CreatureDesc {
        name: "dot".into(),
        points: vec![PointDesc {
            mark: None,
            x: 0.0,
            y: 0.0,
            mass: None,
        }],
        segments: vec![],
        heart: 0,
        mouth: None,
        hinges: Vec::new(),
    };
    lone.validate().expect("a lone point is a valid file");
    let mut rng = rng(1);
    let mut desc = lone.clone();
    assert_eq!(try_mutate_once(&mut desc, &mut rng), None);
    for _ in 0..1000 {
        assert!(mutate_child(&mut desc, &mut rng).is_empty());
    }
    assert_eq!(desc, lone);
}

#[test]
fn within_ranges_rejects_what_no_file_may_hold() {
    let ok = creature("waddler");
    within_ranges(&ok).expect("the waddler is in range");
    let bad = |f: &dyn Fn(&mut CreatureDesc)| {
        let mut d = ok.clone();
        f(&mut d);
        within_ranges(&d)
    };
    assert!(bad(&|d| d.segments[0].phase = 1.5).is_err());
    assert!(bad(&|d| d.segments[0].length = -0.1).is_err());
    assert!(bad(&|d| d.segments[0].amplitude = f64::NAN).is_err());
    assert!(bad(&|d| d.segments[0].stiffness = Some(-1.0)).is_err());
    assert!(bad(&|d| d.points[0].x = f64::INFINITY).is_err());
    assert!(bad(&|d| d.points[0].mass = Some(0.0)).is_err());
    assert!(bad(&|d| d.segments[0].sensor.as_mut().expect("sensor").radius = -1.0).is_err());
    assert!(bad(&|d| d.segments[0].sensor.as_mut().expect("sensor").strength = f64::NAN).is_err());
    assert!(bad(&|d| d.mouth = Some(d.heart)).is_err());
    assert!(bad(&|d| d.segments.clear()).is_err());
    assert!(
        bad(&|d| {
            let s = d.segments[2].clone();
            d.segments.extend(std::iter::repeat_n(s, MAX_SEGMENTS - 2));
        })
        .is_err()
    );
    // Files may hold lengths outside the mutation range, and any finite angle.
    assert!(bad(&|d| d.segments[0].length = 7.0).is_ok());
    assert!(
        bad(&|d| d.segments[0].sensor.as_mut().expect("sensor").angle_degrees = -720.0).is_ok()
    );
}

#[test]
fn a_target_mutation_switches_under_the_paper_and_adds_under_the_original() {
    use SensorTarget::{Amplitude, FrictionMagnitude, FrictionTerm};
    use sticky_feet::evolution::mutation::{MutationRules, TargetMutation, try_mutate_once_with};
    let drives = |d: &CreatureDesc| -> Vec<(SensorTarget, f64)> {
        d.segments[0]
            .sensor
            .as_ref()
            .expect("sensor")
            .drives()
            .map(|m| (m.target, m.strength))
            .collect()
    };
    let mut start = creature("ancestor");
    start.segments[0].sensor = Some(SensorDesc {
        strength: 0.1,
        ..ANCESTOR_SENSOR
    });
    let rules = |t| MutationRules {
        sensor_targets: t,
        hinges: false,
    };
    // The first seed whose first mutation gives segment 0 the friction term.
    let mutate =
        |d: &mut CreatureDesc, rule, seed| try_mutate_once_with(d, rules(rule), &mut rng(seed));
    let seed_of = |want: Mutation, from: &CreatureDesc| -> u64 {
        (0..10_000)
            .find(|&seed| mutate(&mut from.clone(), TargetMutation::Switch, seed) == Some(want))
            .expect("a seed")
    };
    let seed = seed_of(Mutation::SensorTargetFrictionTerm, &start);
    let (mut paper, mut original) = (start.clone(), start.clone());
    mutate(&mut paper, TargetMutation::Switch, seed);
    mutate(&mut original, TargetMutation::Add, seed);
    // The same draw: the paper's sensor drives only the new target, the original's both.
    let [(target, s)] = drives(&paper)[..] else {
        panic!("{:?}", drives(&paper))
    };
    assert_eq!(target, FrictionTerm);
    assert!((-1.0..1.0).contains(&s) && s != 0.0);
    assert_eq!(drives(&original), [(Amplitude, 0.1), (FrictionTerm, s)]);
    // A third target joins in controller order; validation and ranges hold.
    let seed = seed_of(Mutation::SensorTargetFrictionMagnitude, &original);
    let mut three = original.clone();
    mutate(&mut three, TargetMutation::Add, seed);
    let got = drives(&three);
    assert_eq!(
        got.iter().map(|d| d.0).collect::<Vec<_>>(),
        [Amplitude, FrictionMagnitude, FrictionTerm]
    );
    assert_eq!((got[0], got[2]), ((Amplitude, 0.1), (FrictionTerm, s)));
    within_ranges(&three).unwrap_or_else(|e| panic!("{e}"));
    // Given a target it drives, the original redraws that strength and keeps the rest.
    let seed = seed_of(Mutation::SensorTargetAmplitude, &three);
    let mut again = three.clone();
    mutate(&mut again, TargetMutation::Add, seed);
    let now = drives(&again);
    assert_eq!(now.len(), 3);
    assert_ne!(now[0].1, 0.1);
    assert!((-0.2..0.2).contains(&now[0].1));
    assert_eq!(&now[1..], &got[1..]);
    // The paper's switch on that sensor leaves one target.
    let mut switched = three.clone();
    mutate(&mut switched, TargetMutation::Switch, seed);
    assert_eq!(drives(&switched), [(Amplitude, now[0].1)]);
}
