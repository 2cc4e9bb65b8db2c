//! The original program's creature files: reading every real file, lossless round trips, clear
//! errors, worlds built from them, and the speeds of evolved creatures under this physics.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use sticky_feet::glam::DVec2;
use sticky_feet::io::original::OriginalFile;
use sticky_feet::prelude::*;
use sticky_feet::sim::measure::solo_motion;

fn reference(name: &str) -> PathBuf {
    // Copies of ../shared/reference/turk-files, so that the tests run from any checkout.
    repo().join("tests/data/turk-files").join(name)
}

const FILES: [(&str, usize, usize); 4] = [
    ("run06-creatures_0200000.txt", 153, 11),
    ("run24-creatures_0200000.txt", 57, 10),
    ("run24-creatures_0600000.txt", 54, 15),
    ("run24-creatures_2000000.txt", 73, 19),
];

fn species_count(f: &OriginalFile) -> usize {
    let mut s: Vec<i64> = f.creatures.iter().map(|c| c.species).collect();
    s.sort_unstable();
    s.dedup();
    s.len()
}

#[test]
fn every_reference_file_reads_and_round_trips_losslessly() {
    for (name, creatures, species) in FILES {
        let path = reference(name);
        let text = std::fs::read_to_string(&path).expect("reference file");
        let first = OriginalFile::parse_with(&text, &path, true).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(first.creatures.len(), creatures, "{name}");
        assert_eq!(species_count(&first), species, "{name}");
        let written = first.write();
        let second = OriginalFile::parse(&written, Path::new("written.txt"))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(second.creatures.len(), creatures);
        for (a, b) in first.creatures.iter().zip(&second.creatures) {
            assert_eq!((a.species, a.individual), (b.species, b.individual));
            assert_eq!(a.body, b.body, "{name}: creature {}", a.individual);
        }
        assert_eq!(
            (first.counter, first.world_width, first.world_seed),
            (second.counter, second.world_width, second.world_seed)
        );
        // Writing again gives the same text: a fixed point.
        assert_eq!(second.write(), written, "{name}");
        // Read as the original reads it (a mouth on the heart kept), it round-trips too.
        use sticky_feet::io::original::MouthOnHeart::Keep;
        let kept = OriginalFile::parse_as(&text, &path, Keep).unwrap_or_else(|e| panic!("{e}"));
        let again = OriginalFile::parse_as(&kept.write(), Path::new("written.txt"), Keep)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let key = |f: &OriginalFile| -> Vec<(i64, i64, CreatureDesc)> {
            f.creatures
                .iter()
                .map(|c| (c.species, c.individual, c.body.clone()))
                .collect()
        };
        assert!(key(&kept) == key(&again), "{name}");
        assert_eq!(again.write(), kept.write(), "{name}");
    }
    // The one mouth on a heart among them.
    let path = reference("run24-creatures_2000000.txt");
    let text = std::fs::read_to_string(&path).expect("reference file");
    let kept = OriginalFile::parse_as(&text, &path, sticky_feet::io::original::MouthOnHeart::Keep)
        .expect("reads");
    let shared: Vec<i64> = kept
        .creatures
        .iter()
        .filter(|c| c.body.mouth_on_heart())
        .map(|c| c.species)
        .collect();
    assert_eq!(shared, [326]);
}

#[test]
fn the_fork_s_extras_read_as_documented() {
    let path = reference("run06-creatures_0200000.txt");
    let f = OriginalFile::load(&path).expect("reads");
    assert_eq!(
        (f.counter, f.world_width, f.world_seed),
        (200_000, 155.0, 7010)
    );
    assert_eq!(f.world_height(), 116.25);
    let c = &f.creatures[0];
    assert_eq!((c.species, c.individual), (1, 2));
    // point 0 is the heart, point 1 the mouth; the sensor is the ancestor's at 140°, type 2.
    assert_eq!((c.body.heart, c.body.mouth), (0, Some(1)));
    let s = c.body.segments[0].sensor.as_ref().expect("sensor");
    assert!(
        (s.angle_degrees - 140.0).abs() < 1e-5,
        "{}",
        s.angle_degrees
    );
    assert_eq!(
        (s.distance, s.radius, s.senses, s.strength),
        (3.0, 1.7f32 as f64, SensedPart::Plant, 0.0)
    );
    // The creature phase 0.9514867 is folded into the segment phase 0.97703457 (mod 1).
    let third = &f.creatures[2].body.segments[0];
    assert_eq!(third.phase, (0.97703457f32 + 0.9514867f32 - 1.0) as f64);
    // A SENSOR controller on FOOT_SHIFT (slot 2) of weight -0.96803844 becomes a friction-term
    // strength of +0.96803844 (the original subtracts it from the first point).
    let shifted: Vec<f64> = f
        .creatures
        .iter()
        .flat_map(|c| c.body.segments.iter())
        .filter_map(|s| s.sensor.as_ref())
        .filter(|s| s.target == SensorTarget::FrictionTerm && s.strength != 0.0)
        .map(|s| s.strength)
        .collect();
    assert_eq!(shifted, vec![0.96803844f32 as f64]);
}

fn rejects(text: &str, expect: &[&str]) {
    let err = OriginalFile::parse(text, Path::new("bad.txt"))
        .expect_err("should be refused")
        .to_string();
    for e in expect {
        assert!(err.contains(e), "{err:?} lacks {e:?}");
    }
}

const GOOD: &str = "counter 10 1.0 0.1
world_width 70.0
num_creatures 1
creature_start 2 1
color 0.0 0.0 255.0
phase 0.0
ids 1 0 2
point 10.5 29.7 1.0 false false true
point 10.1 29.0 1.0 false true false
segment 0 1 1.0 5.0 0.5 0.2 1.0 0.0 1.0
sensor -0.76604444 0.64278764 3.0 1.7 0
controller 0 1 0.0 -1
controller 1 1 0.0 -1
controller 2 1 0.0 -1
creature_end
";

#[test]
fn bad_files_are_refused_with_their_line() {
    assert_eq!(
        OriginalFile::parse(GOOD, Path::new("good.txt"))
            .expect("good")
            .creatures
            .len(),
        1
    );
    rejects(
        &GOOD.replace("color", "colour"),
        &["bad.txt:5:1:", "unknown keyword `colour`"],
    );
    rejects(
        &GOOD.replace("creature_end\n", ""),
        &["bad.txt:14:1:", "truncated", "line 4"],
    );
    rejects(
        &GOOD.replace("29.7", "29,7"),
        &["bad.txt:8:1:", "`29,7` is not a finite number"],
    );
    rejects(
        &GOOD.replace("segment 0 1", "segment 0 7"),
        &["bad.txt:10:1:", "point 7 is out of range", "2 points"],
    );
    rejects(
        &GOOD.replace("controller 1 1 0.0", "controller 1 1 0.3"),
        &["bad.txt:13:1:", "CONSTANT controller of weight 0.3"],
    );
    rejects(
        &GOOD.replace("controller 2 1 0.0 -1\n", ""),
        &["bad.txt:14:1:", "three controller lines"],
    );
    rejects(
        &GOOD.replace("num_creatures 1", "num_creatures 2"),
        &["bad.txt:3:1:", "num_creatures says 2"],
    );
    rejects(
        &GOOD
            .replace("false false true", "false false false")
            .replace("false true false", "false true true"),
        &["bad.txt:4:1:", "mouth and heart are both point 1"],
    );
    rejects(
        &GOOD.replace(
            "sensor -0.76604444 0.64278764 3.0 1.7 0",
            "sensor -0.76 0.64 3.0 1.7 5",
        ),
        &["bad.txt:11:1:", "sensor type 5"],
    );
    // A 5-field sensor line (old files) is a heart sensor.
    let old = OriginalFile::parse(&GOOD.replace("1.7 0\n", "1.7\n"), Path::new("old.txt"))
        .expect("old sensor line");
    assert_eq!(
        old.creatures[0].body.segments[0]
            .sensor
            .as_ref()
            .expect("sensor")
            .senses,
        SensedPart::Heart
    );
}

/// Speeds measured alone over steps 1,000–2,000 (per 1,000 steps) by running the original
/// program (`reference/original-measured.md`), and measured here for the same creature (each the
/// only individual of its species, so the comparison is creature for creature). The original
/// resumes a file at the time it records, so the bodies are taken on at that time.
const SPEEDS: [(&str, i64, f64, f64); 9] = [
    ("run24-creatures_0600000.txt", 97, 2.435, 2.43521),
    ("run24-creatures_0600000.txt", 85, 0.088, 0.08835),
    ("run24-creatures_2000000.txt", 324, 9.533, 9.52158),
    ("run24-creatures_2000000.txt", 247, 3.758, 3.75772),
    ("run24-creatures_2000000.txt", 328, 5.524, 5.52358),
    ("run24-creatures_2000000.txt", 330, 3.566, 3.56575),
    ("run24-creatures_2000000.txt", 293, 0.153, 0.15269),
    ("run24-creatures_0200000.txt", 30, 2.362, 2.36198),
    ("run06-creatures_0200000.txt", 8, 8.181, 8.18131),
];

/// The file's time is read as the decimal it is written (into f64), not rounded to binary32:
/// feet switch on the sign of cos θ once a step, so a clock off by 2·10⁻³ (197024.78 read as
/// 197024.78125) moves some bodies' speeds by several tenths of a per cent. With the clock as
/// written, species 247 and 328 of run 24 at 2,000,000 steps crawl within 0.1 % of the
/// original's speeds (3.758, 5.524); on the rounded clock they were 0.2 % off (3.76528,
/// 5.53492).
#[test]
fn the_files_clock_is_read_as_written() {
    let file = "run24-creatures_2000000.txt";
    let text = std::fs::read_to_string(reference(file)).expect("file");
    let f = OriginalFile::parse_with(&text, &reference(file), true).expect("reads");
    assert_eq!(f.time, 197024.78);
    assert_ne!(f.time, f64::from(197024.78_f32));
    for (species, original) in [(247, 3.758), (328, 5.524)] {
        let (_, body) = f
            .bodies()
            .find(|(c, _)| c.species == species)
            .expect("species present");
        let speed = solo_motion(&body, Physics::default(), 2000).speed;
        assert!(
            (speed - original).abs() < 0.001 * original,
            "species {species}: {speed} vs the original's {original}"
        );
    }
}

#[test]
fn evolved_creatures_crawl_here_as_fast_as_in_the_original() {
    for (file, species, original, here) in SPEEDS {
        let text = std::fs::read_to_string(reference(file)).expect("file");
        let f = OriginalFile::parse_with(&text, &reference(file), true).expect("reads");
        let (_, body) = f
            .bodies()
            .find(|(c, _)| c.species == species)
            .expect("species present");
        let speed = solo_motion(&body, Physics::default(), 2000).speed;
        assert!(
            (speed - here).abs() < 1e-4,
            "{file} species {species}: {speed} (measured {here})"
        );
        // Within 1% of the original, or 0.001 for the nearly motionless.
        assert!(
            (speed - original).abs() < (0.01 * original).max(0.001),
            "{file} species {species}: {speed} vs the original's {original}"
        );
    }
}

#[test]
fn a_scenario_can_name_an_original_file_as_its_population() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = format!(
        "(steps: 100, evolution: (), population: [(creature: {:?})])",
        reference("run24-creatures_0200000.txt")
            .display()
            .to_string()
    );
    let path = dir.path().join("s.ron");
    std::fs::write(&path, scenario).expect("write");
    let loaded = LoadedScenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.requested_population(), 57);
    assert_eq!(loaded.founding_types(), 10);
    let mut sim = Simulation::from_scenario(&loaded);
    assert_eq!(sim.creatures().len(), 57);
    assert_eq!(sim.world().resource::<TypeRegistry>().types.len(), 10);
    sim.step(100);
    // A count or placement for such an entry is refused.
    std::fs::write(
        &path,
        format!(
            "(steps: 1, population: [(creature: {:?}, count: 2)])",
            reference("run24-creatures_0200000.txt")
                .display()
                .to_string()
        ),
    )
    .expect("write");
    let err = LoadedScenario::load(&path)
        .expect_err("refused")
        .to_string();
    assert!(err.contains("leave out `count` and `placement`"), "{err}");
}

#[test]
fn import_writes_a_world_that_loads_and_nothing_on_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |args: &[&str]| {
        std::process::Command::new(bin())
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run")
    };
    let src = reference("run24-creatures_2000000.txt");
    let src = src.to_str().expect("utf-8");
    // A bad line: refused, nothing written.
    let text = std::fs::read_to_string(src).expect("file");
    let broken = dir.path().join("broken.txt");
    std::fs::write(
        &broken,
        text.replacen("world_width 70.0", "world_width seventy", 1),
    )
    .expect("write");
    let out = run(&["import", "broken.txt", "--out", "w"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("broken.txt:2:1:"));
    assert!(!dir.path().join("w").exists() && !dir.path().join("w.partial").exists());
    // One creature (species 326, at line 1899) has its mouth on its heart: the original allows
    // it, and so does the scenario written (`preset: Original`); no flag is needed.
    let out = run(&["import", src, "--out", "w"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout)
            .contains("73 creatures of 19 species, world 70 × 52.5")
    );
    assert_eq!(
        std::fs::read_dir(dir.path().join("w/creatures"))
            .expect("dir")
            .count(),
        73
    );
    let loaded =
        LoadedScenario::load(&dir.path().join("w/scenario.ron")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (loaded.requested_population(), loaded.founding_types()),
        (73, 19)
    );
    assert_eq!(
        loaded.scenario.preset,
        sticky_feet::io::scenario::Preset::Original
    );
    let shared: Vec<&str> = loaded
        .groups
        .iter()
        .filter(|g| g.desc.mouth_on_heart())
        .map(|g| g.desc.name.as_str())
        .collect();
    assert_eq!(shared.len(), 1, "{shared:?}");
    // Under the paper's preset, that body is refused, naming what to do.
    let scenario = std::fs::read_to_string(dir.path().join("w/scenario.ron")).expect("scenario");
    assert!(scenario.contains("preset: Original,"));
    let refused = |name: &str, text: String| {
        std::fs::write(dir.path().join(name), text).expect("write");
        LoadedScenario::load(&dir.path().join(name))
            .expect_err("refused")
            .to_string()
    };
    let err = refused("w/paper.ron", scenario.replace("preset: Original,", ""));
    assert!(
        err.contains("mouth and heart are both point") && err.contains("`preset: Original`"),
        "{err}"
    );
    // So is the original file named straight by a scenario of the paper's preset, at its line.
    let err = refused(
        "direct.ron",
        format!("(steps: 1, population: [(creature: {src:?})])"),
    );
    assert!(
        err.contains("run24-creatures_2000000.txt:1899:1:") && err.contains("preset: Original"),
        "{err}"
    );
    // --drop-mouth-on-heart still reads it without a mouth.
    let out = run(&["import", src, "--out", "d", "--drop-mouth-on-heart"]);
    assert!(out.status.success());
    let dropped = LoadedScenario::load(&dir.path().join("d/scenario.ron")).expect("loads");
    assert!(dropped.groups.iter().all(|g| !g.desc.mouth_on_heart()));
    let sim = Simulation::from_scenario(&loaded);
    // Every creature where it was: the first creature's first point.
    let f = OriginalFile::parse_with(
        &std::fs::read_to_string(src).expect("file"),
        Path::new(src),
        true,
    )
    .expect("reads");
    let mut sim = sim;
    let (e, _) = sim.creatures()[0];
    let p = sim.points_of(e)[0].position;
    let want = f.creatures[0].body.points[0].clone();
    assert_eq!(
        (p.x, p.y),
        (want.x.rem_euclid(70.0), want.y.rem_euclid(52.5))
    );
}

#[test]
fn export_of_a_checkpoint_reads_back_as_the_same_creatures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let out = std::process::Command::new(bin())
        .args([
            "run",
            scenario.to_str().expect("utf-8"),
            "--steps",
            "3000",
            "--checkpoint-every",
            "3000",
            "--out",
            "r",
            "--quiet",
        ])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ckpt = dir.path().join("r/checkpoints/step_0000003000.json");
    let out = std::process::Command::new(bin())
        .args(["export", ckpt.to_str().expect("utf-8"), "--out", "w.txt"])
        .current_dir(dir.path())
        .output()
        .expect("export");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("w.txt")).expect("exported");
    assert!(
        text.starts_with("counter 3000 300.0 0.1\nworld_width 70.0\n"),
        "{}",
        &text[..60]
    );
    let back = OriginalFile::parse(&text, Path::new("w.txt")).expect("reads back");
    let cp = sticky_feet::io::checkpoint::Checkpoint::load(&ckpt).expect("checkpoint");
    assert_eq!(back.creatures.len(), cp.creatures.len());
    for (c, saved) in back.creatures.iter().zip(&cp.creatures) {
        assert_eq!(
            (c.species, c.individual),
            (saved.species as i64, saved.id as i64)
        );
        let desc = saved.describe(&Physics::default(), &Torus::default());
        assert_eq!(c.body.segments.len(), desc.segments.len());
        for (p, q) in c.body.points.iter().zip(&desc.points) {
            // Positions as binary32, as the original keeps them: equal to the nearest binary32.
            assert_eq!((p.x, p.y), (q.x as f32 as f64, q.y as f32 as f64));
        }
    }
}

/// The text of reference file run06 with its first `from` replaced by `to`.
fn run06_with(from: &str, to: &str) -> String {
    let text =
        std::fs::read_to_string(reference("run06-creatures_0200000.txt")).expect("reference");
    assert!(text.contains(from), "{from:?} is not in run06");
    text.replacen(from, to, 1)
}

#[test]
fn a_negative_counter_is_refused() {
    rejects(
        &run06_with("counter 200000 ", "counter -600000 "),
        &["bad.txt:1:1:", "-600000", "≥ 0"],
    );
}

#[test]
fn a_negative_species_or_individual_is_refused() {
    rejects(
        &run06_with("ids 1 0 2\n", "ids -1 0 101\n"),
        &["bad.txt:12:1:", "-1", "species", "≥ 0"],
    );
    rejects(
        &run06_with("ids 1 0 2\n", "ids 1 0 -2\n"),
        &["bad.txt:12:1:", "individual"],
    );
}

#[test]
fn a_short_ids_line_is_refused() {
    rejects(
        &run06_with("ids 1 0 2\n", "ids 1 0\n"),
        &["bad.txt:12:1:", "`ids` needs species, group and individual"],
    );
    rejects(&run06_with("ids 1 0 2\n", "ids 1\n"), &["bad.txt:12:1:"]);
}

#[test]
fn negative_header_counts_are_refused() {
    rejects(
        &run06_with("num_creatures 153", "num_creatures -153"),
        &["bad.txt:6:1:", "num_creatures", "≥ 0"],
    );
    rejects(
        &run06_with("birth_count 162", "birth_count -162"),
        &["bad.txt:4:1:", "birth_count"],
    );
    rejects(
        &run06_with("species_count 12", "species_count -12"),
        &["bad.txt:5:1:", "species_count"],
    );
}

#[test]
fn a_time_step_that_is_not_positive_is_refused() {
    for dt in ["0.0", "-0.1", "-0.0"] {
        rejects(
            &run06_with("19959.494 0.1\n", &format!("19959.494 {dt}\n")),
            &["bad.txt:1:1:", "time step", "> 0"],
        );
    }
    for dt in ["NaN", "inf", "1e99"] {
        rejects(
            &run06_with("19959.494 0.1\n", &format!("19959.494 {dt}\n")),
            &["bad.txt:1:1:", "not a finite number"],
        );
    }
}

#[test]
fn two_hearts_or_two_mouths_on_one_creature_are_refused() {
    // Point 1 (line 15) is the mouth; flagged as a heart too, besides point 0.
    rejects(
        &run06_with(
            "point 10.138999 29.029293 1.0 false true false",
            "point 10.138999 29.029293 1.0 false true true",
        ),
        &["bad.txt:15:1:", "heart", "point 0 already is"],
    );
    // Point 0 (line 14) is the heart; flagged as a mouth too, before point 1.
    rejects(
        &run06_with(
            "point 10.587331 29.729578 1.0 false false true",
            "point 10.587331 29.729578 1.0 false true true",
        ),
        &["bad.txt:15:1:", "mouth", "point 0 already is"],
    );
}

/// Directions measured from the original program (`reference/original-measured.md`): each
/// species' heading, degrees from the heart→mouth axis, averaged over the window and over its
/// individuals on the circle. Here: the same average of [`solo_motion`]'s headings.
const HEADINGS: [(&str, i64, f64); 15] = [
    ("run24-creatures_0200000.txt", 6, 66.0),
    ("run24-creatures_0200000.txt", 3, 17.0),
    ("run24-creatures_0200000.txt", 12, 67.0),
    ("run24-creatures_0600000.txt", 98, 71.0),
    ("run24-creatures_0600000.txt", 90, 59.0),
    ("run24-creatures_2000000.txt", 219, 65.0),
    ("run24-creatures_2000000.txt", 255, 65.0),
    ("run24-creatures_2000000.txt", 240, 72.0),
    ("run24-creatures_2000000.txt", 313, 43.0),
    ("run24-creatures_2000000.txt", 267, 45.0),
    ("run24-creatures_2000000.txt", 319, 59.0),
    ("run24-creatures_2000000.txt", 118, 52.0),
    ("run24-creatures_2000000.txt", 316, 59.0),
    ("run24-creatures_2000000.txt", 324, 44.0),
    ("run06-creatures_0200000.txt", 6, 90.0),
];

#[test]
fn headings_are_measured_as_the_originals_figures_are() {
    for (file, species, original) in HEADINGS {
        let text = std::fs::read_to_string(reference(file)).expect("file");
        let f = OriginalFile::parse_with(&text, &reference(file), true).expect("reads");
        let mut sum = DVec2::ZERO;
        for (_, body) in f.bodies().filter(|(c, _)| c.species == species) {
            let heading = solo_motion(&body, Physics::default(), 2000)
                .heading_degrees
                .expect("it moves");
            sum += DVec2::from_angle(heading.to_radians());
        }
        let mean = sum.to_angle().to_degrees();
        let off = (mean - original + 180.0).rem_euclid(360.0) - 180.0;
        assert!(
            off.abs() < 1.5,
            "{file} species {species}: heading {mean:.1}° vs the original's {original}°"
        );
    }
}

#[test]
fn speed_per_creature_lists_every_individual() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = reference("run24-creatures_2000000.txt");
    let out = stickyfeet(
        &["speed", file.to_str().expect("utf-8"), "--per-creature"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let f = OriginalFile::parse_with(&std::fs::read_to_string(&file).expect("file"), &file, true)
        .expect("reads");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), f.creatures.len());
    for (row, c) in rows.iter().zip(&f.creatures) {
        assert!(
            row.starts_with(&format!(
                "{}\ts{}-i{}\t",
                c.species, c.species, c.individual
            )),
            "{row}"
        );
    }
    // A run folder holds types, not creatures.
    let run = repo().join("tests/data/old-run");
    let out = stickyfeet(
        &["speed", run.to_str().expect("utf-8"), "--per-creature"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("give one of its checkpoints"),
        "{}",
        stderr(&out)
    );
}

/// `run24-creatures_0200000.txt` with a second and a third controller of four segments turned to
/// SENSOR, as the original's "switch what the sensor modifies" mutations leave them
/// (tests/data/README.md): sensors that drive two or three targets.
fn several_targets() -> PathBuf {
    repo().join("tests/data/several-targets/creatures_0200000.txt")
}

/// Every target a sensor drives, with its strength, the first first.
fn drives(body: &CreatureDesc, segment: usize) -> Vec<(SensorTarget, f64)> {
    body.segments[segment]
        .sensor
        .as_ref()
        .expect("a sensor")
        .drives()
        .map(|m| (m.target, m.strength))
        .collect()
}

#[test]
fn sensors_that_drive_several_targets_read_and_round_trip() {
    use SensorTarget::{Amplitude, FrictionMagnitude, FrictionTerm};
    let path = several_targets();
    let text = std::fs::read_to_string(&path).expect("test file");
    let file = OriginalFile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let body = |species: i64, individual: i64| -> CreatureDesc {
        file.creatures
            .iter()
            .find(|c| (c.species, c.individual) == (species, individual))
            .expect("creature")
            .body
            .clone()
    };
    // Numbers as the binary32 values written; FOOT_SHIFT's weight w is f_k −w.
    let w = |v: f32| v as f64;
    let a = body(28, 277);
    assert_eq!(
        drives(&a, 0),
        [
            (Amplitude, w(-0.14236164)),
            (FrictionMagnitude, w(0.35)),
            (FrictionTerm, w(0.4))
        ]
    );
    assert_eq!(
        drives(&a, 1),
        [(Amplitude, w(-0.14236164)), (FrictionTerm, w(-0.25))]
    );
    assert_eq!(drives(&a, 2), [(Amplitude, w(-0.14236164))]);
    let b = body(12, 311);
    // No AMP controller: the first target is the foot magnitude.
    assert_eq!(
        drives(&b, 0),
        [(FrictionMagnitude, w(0.6)), (FrictionTerm, w(0.3))]
    );
    assert_eq!(
        b.segments[0].sensor.as_ref().map(|s| s.senses),
        Some(SensedPart::Mouth)
    );
    assert_eq!(
        drives(&b, 3),
        [
            (Amplitude, w(0.1)),
            (FrictionMagnitude, w(-0.2)),
            (FrictionTerm, w(-0.5))
        ]
    );
    // The other 55 creatures read as in the unchanged reference file.
    let plain = reference("run24-creatures_0200000.txt");
    let plain = OriginalFile::parse(&std::fs::read_to_string(&plain).expect("file"), &plain)
        .expect("reads");
    let changed = file
        .creatures
        .iter()
        .zip(&plain.creatures)
        .filter(|(x, y)| x.body != y.body)
        .count();
    assert_eq!((file.creatures.len(), changed), (57, 2));
    // Written, every controller comes back as it was, and reading it back gives the same bodies.
    let written = file.write();
    for line in [
        "controller 1 2 0.35 -1",
        "controller 2 2 -0.4 -1",
        "controller 2 2 0.25 -1",
        "controller 0 2 0.1 -1",
    ] {
        assert!(written.contains(line), "{line}");
    }
    let controllers = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("controller"))
            .map(String::from)
            .collect()
    };
    assert_eq!(controllers(&written), controllers(&text));
    let back = OriginalFile::parse(&written, Path::new("written.txt")).expect("reads back");
    for (x, y) in file.creatures.iter().zip(&back.creatures) {
        assert_eq!(x.body, y.body, "creature {}", x.individual);
    }
    assert_eq!(back.write(), written);
    // A creature file holds them as `also`, and reads back the same.
    let ron = a.to_ron();
    assert!(
        ron.contains("also: [") && ron.contains("target: FrictionMagnitude"),
        "{ron}"
    );
    assert_eq!(
        CreatureDesc::from_ron(&ron, Path::new("a.ron")).expect("reads"),
        a
    );
}

#[test]
fn a_world_of_several_target_sensors_imports_runs_and_exports_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let src = several_targets();
    let src = src.to_str().expect("utf-8");
    let ok = |args: &[&str]| {
        let out = stickyfeet(args, dir.path());
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    ok(&["import", src, "--out", "w"]);
    // `speed` measures every species of it, the sensor turn included.
    let speeds = ok(&["speed", src, "--steps", "2000"]);
    assert_eq!(speeds.lines().count(), 1 + 10, "{speeds}");
    ok(&[
        "run",
        "w/scenario.ron",
        "--steps",
        "1",
        "--record-every",
        "1",
        "--out",
        "r",
        "--quiet",
    ]);
    let ckpt = dir.path().join("r/checkpoints/step_0000000001.json");
    // Drawn, each further target is a ring inside its sensor's circle: 2 + 1 for creature 277,
    // 1 + 2 for creature 311 (more if one of them straddles the seam, drawn on both sides).
    ok(&[
        "render",
        ckpt.to_str().expect("utf-8"),
        "--sensors",
        "--out",
        "c.svg",
    ]);
    let svg = std::fs::read_to_string(dir.path().join("c.svg")).expect("svg");
    let rings = svg.matches(r#"class="sensor-target""#).count();
    assert!(rings >= 6 && rings.is_multiple_of(3), "{rings} rings");
    // The replay page lists every target of a sensor with its strength (a type shows its first
    // creature's body: species 28 has one, creature 277).
    ok(&["replay", "r", "--out", "r.html"]);
    let page = std::fs::read_to_string(dir.path().join("r.html")).expect("page");
    assert!(
        page.contains(
            r#"[["Amplitude",-0.14236164093017578],["FrictionMagnitude",0.3499999940395355],["FrictionTerm",0.4000000059604645]]"#
        ),
        "the replay page lacks the three targets of type s28's segment 0"
    );
    ok(&["export", ckpt.to_str().expect("utf-8"), "--out", "back.txt"]);
    let read = |p: &Path| {
        OriginalFile::parse(&std::fs::read_to_string(p).expect("file"), p).expect("reads")
    };
    let (before, after) = (read(Path::new(src)), read(&dir.path().join("back.txt")));
    assert_eq!(before.creatures.len(), after.creatures.len());
    let sensors = |body: &CreatureDesc| -> Vec<Option<sticky_feet::body::creature::SensorDesc>> {
        body.segments.iter().map(|s| s.sensor.clone()).collect()
    };
    // In the file's order (the export numbers them by this world's creature ids).
    let mut several = 0;
    for (c, d) in before.creatures.iter().zip(&after.creatures) {
        assert_eq!(
            sensors(&c.body),
            sensors(&d.body),
            "creature {}",
            c.individual
        );
        several += c
            .body
            .segments
            .iter()
            .filter(|s| s.sensor.as_ref().is_some_and(|x| !x.also.is_empty()))
            .count();
    }
    assert_eq!(several, 4);
}
