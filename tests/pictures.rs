//! `stickyfeet render`, `gallery` and `plot`: what the pictures hold, measured, and one clear
//! error (nothing written) for bad input.

mod common;

use std::path::Path;
use std::process::Output;

use common::*;
use sticky_feet::io::recording::RunFolder;

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A lone-ancestor run of `steps` steps in `dir/run`, recording every 500 steps, with a
/// checkpoint at the end.
fn short_run(dir: &Path, steps: u64) {
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let steps = steps.to_string();
    ok(&stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8 path"),
            "--steps",
            &steps,
            "--record-every",
            "500",
            "--checkpoint-every",
            &steps,
            "--out",
            "run",
            "--quiet",
        ],
        dir,
    ));
}

/// Pixels of the PNG at `path`: (width, height, RGBA bytes).
fn pixels(path: &Path) -> (u32, u32, Vec<u8>) {
    let p = resvg::tiny_skia::Pixmap::load_png(path).expect("a PNG");
    (p.width(), p.height(), p.data().to_vec())
}

fn count(svg: &str, class: &str) -> usize {
    svg.matches(&format!(r#"class="{class}""#)).count()
}

#[test]
fn a_snapshot_draws_every_recorded_creature_with_its_heart_and_mouth() {
    let dir = tempfile::tempdir().expect("temp dir");
    short_run(dir.path(), 3000);
    ok(&stickyfeet(
        &["render", "run", "--step", "1500", "--out", "w.svg"],
        dir.path(),
    ));
    let svg = std::fs::read_to_string(dir.path().join("w.svg")).expect("svg");
    let run = RunFolder::open(&dir.path().join("run")).expect("run");
    let frames = run.positions().expect("read").expect("positions");
    let frame = frames.iter().find(|f| f.step == 1500).expect("step 1500");
    let hunters = frame
        .creatures
        .iter()
        .filter(|c| !run.is_food(c.species))
        .count();
    assert_eq!(count(&svg, "creature"), frame.creatures.len());
    // A body across the seam is drawn twice, so at least one heart per creature.
    assert!(count(&svg, "heart") >= frame.creatures.len());
    assert!(count(&svg, "mouth") >= hunters && hunters >= 1);
    assert!(svg.contains("step 1500"), "caption names the step");

    // The PNG: the world at 12 px per unit plus the caption, hearts in red.
    ok(&stickyfeet(
        &["render", "run", "--out", "w.png"],
        dir.path(),
    ));
    let (w, h, data) = pixels(&dir.path().join("w.png"));
    assert_eq!((w, h), (840, 654));
    let red = data
        .chunks(4)
        .filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60)
        .count();
    assert!(red > 100 * 30, "{red} red pixels: hearts missing");
    // The same command gives the same bytes.
    ok(&stickyfeet(
        &["render", "run", "--out", "again.png"],
        dir.path(),
    ));
    let first = std::fs::read(dir.path().join("w.png")).expect("png");
    let again = std::fs::read(dir.path().join("again.png")).expect("png");
    assert!(first == again, "two renders of one run differ");
}

#[test]
fn a_checkpoint_renders_its_creatures_and_sensors() {
    let dir = tempfile::tempdir().expect("temp dir");
    short_run(dir.path(), 2000);
    let cp = "run/checkpoints/step_0000002000.json";
    ok(&stickyfeet(
        &["render", cp, "--sensors", "--out", "c.svg"],
        dir.path(),
    ));
    let svg = std::fs::read_to_string(dir.path().join("c.svg")).expect("svg");
    let checkpoint =
        sticky_feet::io::checkpoint::Checkpoint::load(&dir.path().join(cp)).expect("checkpoint");
    assert_eq!(count(&svg, "creature"), checkpoint.creatures.len());
    // Only live sensors (radius and strength not 0: the ancestor's is inert) are drawn, at
    // least once each (twice across the seam).
    let live = checkpoint
        .creatures
        .iter()
        .flat_map(|c| &c.segments)
        .filter(|s| {
            s.sensor
                .is_some_and(|(x, _)| x.radius > 0.0 && x.strength != 0.0)
        })
        .count();
    let drawn = count(&svg, "sensor");
    assert!(
        drawn >= live && (live > 0) == (drawn > 0),
        "{drawn} drawn, {live} live"
    );
    ok(&stickyfeet(&["render", cp, "--out", "n.svg"], dir.path()));
    let plain = std::fs::read_to_string(dir.path().join("n.svg")).expect("svg");
    assert_eq!(count(&plain, "sensor"), 0, "sensors only with --sensors");
    // The same step from the run folder draws the same creatures.
    ok(&stickyfeet(
        &["render", "run", "--step", "2000", "--out", "r.svg"],
        dir.path(),
    ));
    let from_run = std::fs::read_to_string(dir.path().join("r.svg")).expect("svg");
    assert_eq!(count(&from_run, "creature"), checkpoint.creatures.len());
}

#[test]
fn bad_render_requests_fail_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    short_run(dir.path(), 1000);
    let cases: [(&[&str], &str, i32); 4] = [
        (
            &["render", "nope", "--out", "x.png"],
            "nope: not a run folder",
            2,
        ),
        (
            &["render", "run", "--out", "x.jpg"],
            "x.jpg: name a picture file ending in .svg or .png",
            2,
        ),
        (
            &["render", "run", "--step", "777", "--out", "x.png"],
            "nothing to draw at step 777",
            2,
        ),
        (
            &["render", "run", "--out", "missing/x.png"],
            "missing/x.png: cannot write",
            1,
        ),
    ];
    for (args, message, code) in cases {
        let out = stickyfeet(args, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
    }
    for f in ["x.png", "x.jpg", "missing"] {
        assert!(!dir.path().join(f).exists(), "{f} written");
    }
    assert!(!dir.path().join("missing").exists());
}

#[test]
fn a_gallery_shows_the_most_numerous_hunters_with_their_labels() {
    let dir = tempfile::tempdir().expect("temp dir");
    short_run(dir.path(), 20000);
    ok(&stickyfeet(
        &["gallery", "run", "--top", "4", "--out", "g.svg"],
        dir.path(),
    ));
    let svg = std::fs::read_to_string(dir.path().join("g.svg")).expect("svg");
    let run = RunFolder::open(&dir.path().join("run")).expect("run");
    let mut hunters: Vec<(u64, u32)> = run
        .types
        .iter()
        .filter(|(i, t)| t.alive > 0 && !run.is_food(**i))
        .map(|(&i, t)| (t.alive, i))
        .collect();
    hunters.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let shown = hunters.len().min(4);
    assert!(shown >= 1);
    assert_eq!(count(&svg, "creature"), shown);
    let top = &run.types[&hunters[0].1];
    assert!(
        svg.contains(&format!(">{}</text>", top.name)),
        "{}",
        top.name
    );
    assert!(svg.contains(&format!("{} captures", top.captures)));
    assert!(svg.contains(&format!("{} alive", top.alive)));
    ok(&stickyfeet(
        &["gallery", "run", "--out", "g.png"],
        dir.path(),
    ));
    let (w, _, _) = pixels(&dir.path().join("g.png"));
    assert!(w >= 180);
}

#[test]
fn plots_rebuild_the_populations_and_write_every_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    short_run(dir.path(), 20000);
    let out = stickyfeet(&["plot", "run", "--out", "plots"], dir.path());
    ok(&out);
    for name in ["lineage", "captures", "speed"] {
        for ext in ["svg", "png"] {
            let f = dir.path().join("plots").join(format!("{name}.{ext}"));
            assert!(f.exists(), "{} missing", f.display());
        }
        let (w, h, _) = pixels(&dir.path().join("plots").join(format!("{name}.png")));
        assert_eq!((w, h), (720, 480));
    }
    let run = RunFolder::open(&dir.path().join("run")).expect("run");
    let events = run.events().expect("events");
    let pops =
        sticky_feet::pictures::run_plots::populations(&run, &events, 40).expect("populations");
    // At the start: the ancestor and 99 food; at the end: what types.csv says is alive. Every
    // type is in it, with no gap in the indices.
    assert_eq!(pops.counts[0][0], 1);
    assert_eq!(pops.counts[0][1], 99);
    let end: Vec<u64> = pops.counts[40].iter().map(|&c| u64::from(c)).collect();
    let alive: Vec<u64> = run.types.values().map(|t| t.alive).collect();
    assert_eq!(end, alive);
    assert!(run.types.keys().copied().eq(0..run.types.len() as u32));
    let captures = std::fs::read_to_string(dir.path().join("plots/captures.svg")).expect("svg");
    assert!(captures.contains(&format!(
        "{} captures",
        sticky_feet::pictures::run_plots::thousands(events.len() as u64)
    )));
}

#[test]
fn a_run_without_events_has_no_plots() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/waddler.ron");
    ok(&stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8"),
            "--steps",
            "100",
            "--out",
            "run",
            "--quiet",
        ],
        dir.path(),
    ));
    let out = stickyfeet(&["plot", "run"], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no events.csv"), "{err}");
    assert!(!dir.path().join("run/plots").exists());
}

/// Every text of `svg` inside its `width` × `height` canvas, and no two covering each other
/// (boxes laid out by the built-in font, as the PNG draws them).
fn assert_texts_apart(name: &str, svg: &str, width: f64, height: f64) {
    let boxes = sticky_feet::pictures::canvas::text_boxes(svg).expect("an SVG");
    assert!(boxes.len() >= 5, "{name}: only {} texts", boxes.len());
    for b in &boxes {
        assert!(
            b.left >= 0.0 && b.top >= 0.0 && b.right <= width && b.bottom <= height,
            "{name}: `{}` is outside the {width} × {height} picture: {b:?}",
            b.text
        );
    }
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            assert!(
                !a.overlaps(b, 0.5),
                "{name}: `{}` and `{}` overlap: {a:?} {b:?}",
                a.text,
                b.text
            );
        }
    }
}

/// The pictures a run of the paper's world draws at its end: every one of a run's pictures but
/// the energy model's plot.
const PICTURES: [&str; 6] = [
    "world.png",
    "lineage.png",
    "captures.png",
    "speed.png",
    "gallery.png",
    "report.html",
];

#[test]
fn a_run_s_pictures_are_the_paper_world_s_and_the_energy_plot() {
    let mut all: Vec<&str> = sticky_feet::io::output::RUN_PICTURES.to_vec();
    all.retain(|p| *p != "energy.png");
    assert_eq!(all, PICTURES);
    assert_eq!(
        sticky_feet::io::output::RUN_PICTURES.len(),
        PICTURES.len() + 1
    );
}

fn pictures_in(dir: &Path) -> Vec<&'static str> {
    PICTURES
        .iter()
        .copied()
        .filter(|n| dir.join(n).exists())
        .collect()
}

#[test]
fn a_run_ends_with_its_pictures_and_a_report_of_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    let out = stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8 path"),
            "--steps",
            "20000",
            "--out",
            "run",
        ],
        dir.path(),
    );
    ok(&out);
    let err = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        err.trim_end().lines().last(),
        Some(
            "pictures: run/report.html (shows world.png, lineage.png, captures.png, speed.png, gallery.png)"
        ),
        "{err}"
    );
    let run = dir.path().join("run");
    assert_eq!(pictures_in(&run), PICTURES);
    // The world at its last step: 840 × 630 and a caption line; every heart a red disc.
    let (w, h, px) = pixels(&run.join("world.png"));
    assert_eq!((w, h), (840, 654));
    let red = px
        .chunks(4)
        .filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60)
        .count();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).expect("summary"))
            .expect("json");
    let population = summary["population"].as_u64().expect("population");
    assert!(
        red as u64 > 20 * population,
        "{red} red pixels for {population} hearts"
    );
    for name in ["lineage", "captures", "speed"] {
        let (w, h, px) = pixels(&run.join(format!("{name}.png")));
        assert_eq!((w, h), (720, 480), "{name}");
        // Drawn on: not all white.
        let ink = px.chunks(4).filter(|p| p[0] < 200 || p[1] < 200).count();
        assert!(ink > 5000, "{name}: {ink} pixels drawn");
    }
    // The gallery: the most numerous hunter in its type's colour.
    let top = summary["creatures"]
        .as_array()
        .expect("creatures")
        .iter()
        .filter(|c| c["type_name"] != "food")
        .fold(std::collections::BTreeMap::<u64, u64>::new(), |mut m, c| {
            *m.entry(c["type"].as_u64().expect("type")).or_default() += 1;
            m
        });
    let (&hunter, _) = top
        .iter()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
        .expect("a hunter alive");
    let sticky_feet::pictures::canvas::Colour(r, g, b) =
        sticky_feet::pictures::palette::type_colour(hunter as u32, false);
    let (gw, _, px) = pixels(&run.join("gallery.png"));
    assert!(gw >= 180);
    let coloured = px
        .chunks(4)
        .filter(|p| p[0] == r && p[1] == g && p[2] == b)
        .count();
    assert!(
        coloured > 100,
        "{coloured} pixels of type {hunter}'s colour"
    );
    let html = std::fs::read_to_string(run.join("report.html")).expect("report");
    for name in ["world", "lineage", "captures", "speed", "gallery"] {
        assert!(html.contains(&format!("<img src=\"{name}.png\"")), "{name}");
    }
    assert!(html.contains(summary["state_hash"].as_str().expect("hash")));
    // The plots of this run: no text over another, every one (the title too) inside.
    let folder = RunFolder::open(&run).expect("run");
    for (name, chart) in sticky_feet::pictures::run_plots::run_charts(&folder).expect("charts") {
        assert_texts_apart(name, &chart.to_svg(), 720.0, 480.0);
    }
}

#[test]
fn no_pictures_draws_none_and_force_leaves_none_of_the_old_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let lone = repo().join("scenarios/lone_ancestor.ron");
    let contest = repo().join("scenarios/contest.ron");
    let (lone, contest) = (
        lone.to_str().expect("utf-8"),
        contest.to_str().expect("utf-8"),
    );
    ok(&stickyfeet(
        &[
            "run",
            lone,
            "--steps",
            "3000",
            "--out",
            "a",
            "--no-pictures",
        ],
        dir.path(),
    ));
    assert!(pictures_in(&dir.path().join("a")).is_empty());
    // A lone-ancestor run has every picture; a contest replacing it has no lineage or speed
    // plot (it logs no capture events), and what it does not draw of the old run's is gone.
    ok(&stickyfeet(
        &["run", lone, "--steps", "3000", "--out", "b", "--quiet"],
        dir.path(),
    ));
    assert_eq!(pictures_in(&dir.path().join("b")), PICTURES);
    let old_world = std::fs::read(dir.path().join("b/world.png")).expect("world");
    let out = stickyfeet(
        &[
            "contest", contest, "--steps", "2000", "--out", "b", "--force",
        ],
        dir.path(),
    );
    ok(&out);
    assert_eq!(
        pictures_in(&dir.path().join("b")),
        ["world.png", "captures.png", "gallery.png", "report.html"]
    );
    assert_ne!(
        std::fs::read(dir.path().join("b/world.png")).expect("world"),
        old_world
    );
    assert!(
        String::from_utf8_lossy(&out.stdout)
            .trim_end()
            .ends_with("pictures: b/report.html (shows world.png, captures.png, gallery.png)"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let html = std::fs::read_to_string(dir.path().join("b/report.html")).expect("report");
    assert!(html.contains("captures of another type") && html.contains("winner"));
    // The contest's captures plot counts the captures (from census.csv), named by type.
    let run = RunFolder::open(&dir.path().join("b")).expect("run");
    let charts = sticky_feet::pictures::run_plots::run_charts(&run).expect("charts");
    assert_eq!(charts.len(), 1);
    let svg = charts[0].1.to_svg();
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("b/summary.json")).expect("summary"),
    )
    .expect("json");
    let captures = summary["captures"].as_u64().expect("captures");
    assert!(captures > 0);
    assert!(
        svg.contains(&format!(
            ": {}</text>",
            sticky_feet::pictures::run_plots::thousands(captures)
        )),
        "{svg}"
    );
    assert_texts_apart("contest captures", &svg, 720.0, 480.0);
    // Replaced without pictures: none left.
    ok(&stickyfeet(
        &[
            "run",
            lone,
            "--steps",
            "1000",
            "--out",
            "b",
            "--force",
            "--no-pictures",
            "--quiet",
        ],
        dir.path(),
    ));
    assert!(pictures_in(&dir.path().join("b")).is_empty());
}

#[test]
fn a_resumed_run_draws_its_pictures_again_as_the_uninterrupted_run_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let lone = repo().join("scenarios/lone_ancestor.ron");
    let lone = lone.to_str().expect("utf-8");
    let run = |args: &[&str]| {
        let mut all = vec!["run"];
        all.extend_from_slice(args);
        all.push("--quiet");
        ok(&stickyfeet(&all, dir.path()));
    };
    run(&[lone, "--steps", "6000", "--out", "straight"]);
    run(&[
        lone,
        "--steps",
        "3000",
        "--checkpoint-every",
        "3000",
        "--out",
        "r",
    ]);
    let before = std::fs::read(dir.path().join("r/world.png")).expect("world");
    run(&[
        "--resume",
        "r/checkpoints/step_0000003000.json",
        "--steps",
        "6000",
    ]);
    for name in PICTURES {
        assert_eq!(
            std::fs::read(dir.path().join("r").join(name)).expect("picture"),
            std::fs::read(dir.path().join("straight").join(name)).expect("picture"),
            "{name} differs from the uninterrupted run's"
        );
    }
    assert_ne!(
        std::fs::read(dir.path().join("r/world.png")).expect("world"),
        before
    );
    let html = std::fs::read_to_string(dir.path().join("r/report.html")).expect("report");
    assert!(html.contains("step 6,000"), "{html}");
    // Resumed without pictures: the earlier state's do not stay.
    run(&[
        "--resume",
        "r/checkpoints/step_0000006000.json",
        "--steps",
        "7000",
        "--no-pictures",
    ]);
    assert!(pictures_in(&dir.path().join("r")).is_empty());
}
