//! The live viewer (`stickyfeet view`, the `viewer` feature):
//! - in a real window under Xvfb: a saved frame shows every heart where the world's state puts
//!   it, the background and the overlay; a checkpoint goes on exactly as `run --resume`; the
//!   README's and `--help`'s view examples open (stopped after a few steps);
//! - in-process, with synthetic input events into the same `Viewer::show` the window runs:
//!   pause, single step, the toggles, a click that selects a creature, export, write, read,
//!   back to the initial world, save a frame, quit.
//!
//! Xvfb is needed for the window tests; under `CI=true` they fail without it, elsewhere they
//! say so and pass (`.ci/run` installs it).
#![cfg(feature = "viewer")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use eframe::egui::{self, ColorImage, Event, Key, Modifiers, PointerButton, Pos2, RawInput, Rect};
use glam::DVec2;
use sticky_feet::body::{Creature, Organs, Points};
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::headless::Simulation;
use sticky_feet::viewer::app::{FrameRecord, ViewOptions, Viewer};
use sticky_feet::viewer::keys::KEYS;
use sticky_feet::viewer::session::{Session, Source};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_stickyfeet"))
}

fn scenario() -> PathBuf {
    repo().join("scenarios/lone_ancestor.ron")
}

/// An X server of our own, stopped when dropped.
struct Display {
    child: Child,
    name: String,
}

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn display() -> Option<Display> {
    let found = Command::new("Xvfb").arg("-help").output().is_ok();
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "Xvfb is missing: the viewer's window tests need it (.ci/run installs the xvfb package)"
        );
        eprintln!("Xvfb is missing: the viewer's window tests did not run (apt-get install xvfb)");
        return None;
    }
    // The tests run on threads of one process: one at a time picks a number, so that two never
    // start a server on the same one. A server that another process started first is not ours
    // either: ours is the one whose pid the lock file holds.
    static PICKING: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _picking = PICKING.lock().unwrap_or_else(|e| e.into_inner());
    for n in 60..99 {
        let lock = PathBuf::from(format!("/tmp/.X{n}-lock"));
        // A lock whose server is gone (a machine used before) does not hold the number: Xvfb
        // takes such a number over itself.
        let held = std::fs::read_to_string(&lock).is_ok_and(|pid| {
            pid.trim()
                .parse::<u32>()
                .is_ok_and(|pid| Path::new(&format!("/proc/{pid}")).exists())
        });
        if held || (lock.exists() && std::fs::read_to_string(&lock).is_err()) {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1600x1000x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let mut child = child;
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let ours = |child: &Child| {
            std::fs::read_to_string(&lock)
                .ok()
                .and_then(|pid| pid.trim().parse::<u32>().ok())
                == Some(child.id())
        };
        let started = Instant::now();
        let mut ready = false;
        while started.elapsed() < Duration::from_secs(10) {
            if child.try_wait().ok().flatten().is_some() {
                break; // it could not take the number
            }
            if socket.exists() && ours(&child) {
                ready = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        if ready {
            return Some(Display {
                child,
                name: format!(":{n}"),
            });
        }
        drop(Display {
            child,
            name: String::new(),
        });
    }
    panic!("no free X display number in :60–:98");
}

/// Runs `command` to its end, or kills it after two minutes and fails (a window that never
/// closes would otherwise hang the test).
fn output(command: &mut Command) -> std::process::Output {
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start stickyfeet");
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let out = child.wait_with_output().expect("output");
            panic!(
                "{command:?} did not finish in 120 s: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Runs `stickyfeet view ARGS` in a window; returns the frame it saved and its record.
fn view(display: &Display, args: &[&str], frame: &Path) -> (resvg::tiny_skia::Pixmap, FrameRecord) {
    let out = output(
        Command::new(bin())
            .arg("view")
            .args(args)
            .arg("--screenshot")
            .arg(frame)
            .env("DISPLAY", &display.name),
    );
    assert!(
        out.status.success(),
        "view {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(frame).expect("the frame was saved");
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).expect("a PNG");
    let record: FrameRecord = serde_json::from_slice(
        &std::fs::read(frame.with_extension("json")).expect("the frame's record"),
    )
    .expect("the record is JSON");
    (pixmap, record)
}

fn pixel(p: &resvg::tiny_skia::Pixmap, x: f64, y: f64) -> Option<(u8, u8, u8)> {
    if x < 0.0 || y < 0.0 {
        return None;
    }
    let c = p.pixel(x as u32, y as u32)?;
    Some((c.red(), c.green(), c.blue()))
}

fn is_heart_red((r, g, b): (u8, u8, u8)) -> bool {
    r > 170 && g < 90 && b < 90
}

/// The world a headless run of `scenario` reaches at `steps`: its hash and every heart.
fn headless(steps: u64) -> (u64, Vec<DVec2>, Vec<DVec2>) {
    let loaded = LoadedScenario::load(&scenario()).expect("scenario");
    let mut sim = Simulation::from_scenario(&loaded);
    sim.step(steps);
    let hash = sim.state_hash();
    let world = sim.world_mut();
    let mut q = world.query::<(&Creature, &Points, &Organs)>();
    let mut hearts = Vec::new();
    let mut all = Vec::new();
    for (_, p, o) in q.iter(world) {
        hearts.push(p.0[usize::from(o.heart.unwrap_or(0))].position);
        all.extend(p.0.iter().map(|x| x.position));
    }
    (hash, hearts, all)
}

#[test]
fn a_frame_in_a_window_shows_every_heart_where_the_state_puts_it() {
    let Some(display) = display() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let frame = dir.path().join("frame.png");
    let scenario = scenario();
    let (png, record) = view(
        &display,
        &[
            scenario.to_str().expect("path"),
            "--until",
            "300",
            "--size",
            "1100x760",
            "--out",
            dir.path().to_str().expect("path"),
        ],
        &frame,
    );
    let (hash, hearts, all) = headless(300);
    assert_eq!(record.step, 300);
    assert_eq!(
        record.state_hash,
        format!("{hash:016x}"),
        "the window's world is the headless one"
    );
    assert_eq!(record.creatures, 100);
    assert_eq!(hearts.len(), 100);
    // Every heart is red where the record's view puts it (within a pixel).
    for h in &hearts {
        let (x, y) = record.pixel_of(*h);
        let red = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                pixel(&png, x + f64::from(dx), y + f64::from(dy)).is_some_and(is_heart_red)
            })
        });
        assert!(
            red,
            "the heart at {h} should be red at pixel ({x:.0}, {y:.0})"
        );
    }
    // Away from every creature and the overlay, the background is white.
    let mut white = 0;
    for i in 0..40 {
        for j in 0..30 {
            let p = DVec2::new(
                70.0 * (f64::from(i) + 0.5) / 40.0,
                52.5 * (f64::from(j) + 0.5) / 30.0,
            );
            if all.iter().any(|q| (*q - p).length() < 2.0) {
                continue;
            }
            let (x, y) = record.pixel_of(p);
            if y < 120.0 * f64::from(record.pixels_per_point) {
                continue; // the overlay
            }
            assert_eq!(
                pixel(&png, x, y),
                Some((255, 255, 255)),
                "background at {p}"
            );
            white += 1;
        }
    }
    assert!(white > 300, "enough background was checked: {white}");
    // The overlay's text: dark pixels on its light box at the top left.
    let dark = (10..300)
        .flat_map(|x| (10..60).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            pixel(&png, f64::from(x), f64::from(y))
                .is_some_and(|(r, g, b)| r < 90 && g < 90 && b < 90)
        })
        .count();
    assert!(
        dark > 200,
        "the overlay's text is drawn: {dark} dark pixels"
    );
    // The side panel is right of the world's panel.
    let side_x = (record.panel[0] + record.panel[2] + 20.0) * f64::from(record.pixels_per_point);
    assert!(
        pixel(&png, side_x, 400.0).is_some_and(|(r, _, _)| r < 100),
        "the side panel"
    );
}

#[test]
fn a_checkpoint_goes_on_in_the_window_as_run_resume_does() {
    let Some(display) = display() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let run = |args: &[&str]| {
        let out = Command::new(bin())
            .args(args)
            .args(["--no-pictures", "--quiet"])
            .output()
            .expect("run");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let a = d.join("a");
    let b = d.join("b");
    let scenario = scenario();
    run(&[
        "run",
        scenario.to_str().expect("path"),
        "--steps",
        "1000",
        "--out",
        a.to_str().expect("path"),
    ]);
    let cp = a.join("checkpoints/step_0000001000.json");
    run(&[
        "run",
        "--resume",
        cp.to_str().expect("path"),
        "--steps",
        "1400",
        "--out",
        b.to_str().expect("path"),
    ]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("summary.json")).expect("summary"))
            .expect("json");
    let resumed = summary["state_hash"]
        .as_str()
        .expect("a state hash")
        .to_string();
    for (what, path) in [
        ("the checkpoint", cp.clone()),
        ("the run folder", a.clone()),
    ] {
        let frame = d.join(format!("{}.png", what.replace(' ', "_")));
        let (_, record) = view(
            &display,
            &[
                path.to_str().expect("path"),
                "--until",
                "1400",
                "--out",
                d.to_str().expect("path"),
            ],
            &frame,
        );
        assert_eq!(record.step, 1400, "{what}");
        assert_eq!(record.state_hash, resumed, "{what} goes on as run --resume");
    }
}

#[test]
fn the_readmes_and_helps_view_examples_open() {
    let Some(display) = display() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    // What the examples name: the README's main job (cut short) at runs/lone_ancestor.
    let out = Command::new(bin())
        .current_dir(dir.path())
        .args([
            "run",
            scenario().to_str().expect("path"),
            "--steps",
            "2000",
            "--out",
            "runs/lone_ancestor",
            "--no-pictures",
            "--quiet",
        ])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::os::unix::fs::symlink(repo().join("scenarios"), dir.path().join("scenarios"))
        .expect("link");
    let readme = std::fs::read_to_string(repo().join("README.md")).expect("README");
    let help = Command::new(bin())
        .args(["view", "--help"])
        .output()
        .expect("help");
    let help = String::from_utf8_lossy(&help.stdout).to_string();
    let mut examples: Vec<String> = readme
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("cargo run --release --features viewer -- view ")
        })
        .map(|s| s.split(" # ").next().unwrap_or("").trim().to_string())
        .collect();
    assert!(
        !examples.is_empty(),
        "the README shows how to open the viewer"
    );
    examples.extend(
        help.lines()
            .filter_map(|l| l.trim().strip_prefix("stickyfeet view "))
            .map(str::to_string),
    );
    assert!(examples.len() >= 3, "{examples:?}");
    for (k, example) in examples.iter().enumerate() {
        let mut args: Vec<String> = example.split_whitespace().map(str::to_string).collect();
        // Stopped a few steps on (an example with its own --until and --screenshot keeps them).
        if !args.iter().any(|a| a == "--until") {
            args.extend(["--until".into(), "50".into()]);
        }
        let shot = dir.path().join(format!("example_{k}.png"));
        if let Some(i) = args.iter().position(|a| a == "--screenshot") {
            args.remove(i + 1);
            args.remove(i);
        }
        args.extend(["--screenshot".into(), shot.display().to_string()]);
        let out = output(
            Command::new(bin())
                .current_dir(dir.path())
                .arg("view")
                .args(&args)
                .env("DISPLAY", &display.name),
        );
        assert!(
            out.status.success(),
            "view {example}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(shot.exists(), "view {example} saved its frame");
    }
    // Every key is in --help.
    for (key, _, _) in KEYS {
        assert!(
            help.contains(&format!("{key}  ")),
            "--help lists the key `{key}`"
        );
    }
}

#[test]
fn without_a_display_the_viewer_says_what_to_do() {
    let out = Command::new(bin())
        .args(["view", scenario().to_str().expect("path"), "--until", "10"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("view");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot open a window") && err.contains("Xvfb"),
        "{err}"
    );
    let bad = Command::new(bin())
        .args(["view", "no/such/file.ron"])
        .output()
        .expect("view");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no/such/file.ron"));
}

// ---- in-process: synthetic input into the viewer's frame function --------------------------

struct Harness {
    ctx: egui::Context,
    viewer: Viewer,
    events: Vec<Event>,
    out: tempfile::TempDir,
    last: Option<egui::FullOutput>,
}

impl Harness {
    fn new(paused: bool) -> Harness {
        let out = tempfile::tempdir().expect("tempdir");
        let source = Source::open(&scenario(), None).expect("scenario");
        let session = Session::new(source, 1).expect("session");
        let options = ViewOptions {
            paused,
            steps_per_frame: Some(5),
            out_dir: out.path().to_path_buf(),
            ..Default::default()
        };
        let mut h = Harness {
            ctx: egui::Context::default(),
            viewer: Viewer::new(session, &options),
            events: Vec::new(),
            out,
            last: None,
        };
        h.frame();
        h
    }

    fn frame(&mut self) {
        let input = RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, egui::vec2(1100.0, 760.0))),
            events: std::mem::take(&mut self.events),
            ..Default::default()
        };
        let viewer = &mut self.viewer;
        self.last = Some(self.ctx.run_ui(input, |ui| viewer.show(ui)));
    }

    fn key(&mut self, key: Key) {
        for pressed in [true, false] {
            self.events.push(Event::Key {
                key,
                physical_key: None,
                pressed,
                repeat: false,
                modifiers: Modifiers::NONE,
            });
        }
        self.frame();
    }

    fn click(&mut self, at: Pos2) {
        self.events.push(Event::PointerMoved(at));
        self.frame();
        self.events.push(Event::PointerButton {
            pos: at,
            button: PointerButton::Primary,
            pressed: true,
            modifiers: Modifiers::NONE,
        });
        self.frame();
        self.events.push(Event::PointerButton {
            pos: at,
            button: PointerButton::Primary,
            pressed: false,
            modifiers: Modifiers::NONE,
        });
        self.frame();
    }

    fn step(&self) -> u64 {
        self.viewer.session.step()
    }

    /// Answers the screenshot the last frame asked the window for, as the window would, with a
    /// small white image.
    fn complete_screenshot(&self, what: &str) {
        let shot = self
            .last
            .as_ref()
            .and_then(|o| {
                o.viewport_output.values().find_map(|v| {
                    v.commands.iter().find_map(|c| match c {
                        egui::ViewportCommand::Screenshot(cb) => Some(cb.clone()),
                        _ => None,
                    })
                })
            })
            .expect(what);
        shot.complete(Arc::new(ColorImage::filled([40, 30], egui::Color32::WHITE)));
    }

    fn files(&self, ext: &str) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(self.out.path())
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        v.retain(|p| p.extension().is_some_and(|e| e == ext));
        v.sort();
        v
    }
}

#[test]
fn keys_pause_step_and_toggle() {
    let mut h = Harness::new(false);
    let at = h.step();
    h.frame();
    assert!(h.step() > at, "running, the world steps every frame");
    h.key(Key::Space);
    let paused_at = h.step();
    for _ in 0..5 {
        h.frame();
    }
    assert!(!h.viewer.running);
    assert_eq!(h.step(), paused_at, "paused, the clock stands still");
    h.key(Key::S);
    assert_eq!(h.step(), paused_at + 1, "s takes one step");
    h.key(Key::S);
    assert_eq!(h.step(), paused_at + 2);
    h.key(Key::Space);
    h.frame();
    assert!(h.step() > paused_at + 2, "space runs it again");
    h.key(Key::Space);

    let before = (
        h.viewer.layers,
        h.viewer.show_info,
        h.viewer.show_help,
        h.viewer.fast,
    );
    for k in [Key::X, Key::T, Key::D, Key::H, Key::F] {
        h.key(k);
    }
    assert!(
        h.viewer.layers.sensors != before.0.sensors && h.viewer.layers.trails != before.0.trails
    );
    assert!(
        h.viewer.show_info != before.1
            && h.viewer.show_help != before.2
            && h.viewer.fast != before.3
    );
    assert!(!h.viewer.quitting);
    h.key(Key::Q);
    assert!(h.viewer.quitting, "q quits");
    let closed = h.last.as_ref().is_some_and(|o| {
        o.viewport_output.values().any(|v| {
            v.commands
                .iter()
                .any(|c| matches!(c, egui::ViewportCommand::Close))
        })
    });
    assert!(closed, "q closes the window");
}

#[test]
fn a_click_on_a_heart_selects_that_creature_and_export_writes_a_file_check_accepts() {
    let mut h = Harness::new(true);
    let torus = h.viewer.session.torus();
    let hearts = h.viewer.session.hearts();
    // The creature with the most room around its heart, so that the click is unambiguous.
    let (id, heart) = *hearts
        .iter()
        .max_by(|a, b| {
            let room = |p: DVec2| {
                hearts
                    .iter()
                    .filter(|q| q.1 != p)
                    .map(|q| torus.minimum_image(q.1 - p).length())
                    .fold(f64::INFINITY, f64::min)
            };
            room(a.1).total_cmp(&room(b.1))
        })
        .expect("creatures");
    let q = h.viewer.screen_of(heart).expect("the world was drawn");
    h.click(Pos2::new(q.x as f32, q.y as f32 + 1.0));
    assert_eq!(
        h.viewer.selected,
        Some(id),
        "the click picked the creature under it"
    );
    let shown = h.viewer.session.inspect(id).expect("alive");
    assert_eq!(shown.id, id);
    assert!(shown.points >= 2 && shown.segments >= 1);

    h.key(Key::E);
    let files = h.files("ron");
    assert_eq!(files.len(), 1, "e exported the creature: {files:?}");
    let check = Command::new(bin())
        .arg("check")
        .arg(&files[0])
        .output()
        .expect("check");
    assert!(
        check.status.success(),
        "check accepts it: {}",
        String::from_utf8_lossy(&check.stderr)
    );

    // Following keeps it in the middle of the view as the world steps.
    h.key(Key::C);
    assert!(h.viewer.follow);
    for _ in 0..3 {
        h.key(Key::S);
    }
    let heart_now = h
        .viewer
        .session
        .hearts()
        .into_iter()
        .find(|x| x.0 == id)
        .map(|x| x.1);
    if let Some(p) = heart_now {
        let off = torus.minimum_image(p - h.viewer.camera.centre);
        assert!(off.length() < 1e-6, "the view follows it: {off}");
    }
}

#[test]
fn write_read_reset_and_save_a_frame() {
    let mut h = Harness::new(true);
    for _ in 0..4 {
        h.key(Key::S);
    }
    assert_eq!(h.step(), 4);
    h.key(Key::W);
    let worlds = h.files("json");
    assert_eq!(worlds.len(), 1, "w wrote a checkpoint: {worlds:?}");
    let cp = Checkpoint::load(&worlds[0]).expect("a checkpoint that loads");
    assert_eq!(cp.step, 4);
    assert_eq!(cp.creatures.len(), 100);
    assert_eq!(h.files("txt").len(), 1, "and the original-format file");
    // The checkpoint holds the window's world, bit for bit.
    assert_eq!(cp.restore().state_hash(), h.viewer.session.sim.state_hash());

    // r: read a creature file into the world, typed into the box.
    h.key(Key::R);
    let file = repo().join("assets/creatures/ancestor.ron");
    h.events.push(Event::Text(file.display().to_string()));
    h.frame();
    h.events.push(Event::Key {
        key: Key::Enter,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: Modifiers::NONE,
    });
    h.frame();
    h.frame();
    assert_eq!(
        h.viewer.session.hearts().len(),
        101,
        "r read one creature in: {:?}",
        h.viewer.status
    );

    // i: back to step 0 and the 100 creatures.
    h.key(Key::I);
    assert_eq!(h.step(), 0);
    assert_eq!(h.viewer.session.hearts().len(), 100);

    // p asks the window for its pixels; when they come, a PNG and its record are written.
    h.key(Key::P);
    h.complete_screenshot("p asks for a screenshot");
    h.frame();
    let pngs = h.files("png");
    assert_eq!(pngs.len(), 1, "{:?}", h.viewer.status);
    let record: FrameRecord =
        serde_json::from_slice(&std::fs::read(pngs[0].with_extension("json")).expect("record"))
            .expect("json");
    assert_eq!(record.step, 0);
    // A second frame at the same step gets a new name: nothing is overwritten.
    h.key(Key::P);
    h.complete_screenshot("p asks again");
    h.frame();
    assert_eq!(h.files("png").len(), 2);
}

#[test]
fn under_the_energy_model_the_inspector_and_census_show_energy() {
    let source = Source::open(&repo().join("scenarios/energy.ron"), None).expect("scenario");
    let mut session = Session::new(source, 1).expect("session");
    session.advance(2_000);
    let census = session.energy().expect("the energy model is on");
    assert_eq!(
        census.hunters + census.food,
        102,
        "1 hunter, 99 food and 2 regrown"
    );
    // The ancestor (id 0) has paid for 2,000 steps, and the inspector says what it has left.
    let ancestor = session.inspect(0).expect("the ancestor");
    let energy = ancestor.energy.expect("its energy");
    assert!(energy > 0.0 && energy < 100.0, "{energy}");
    if census.hunters == 1 {
        assert_eq!(census.mean_hunter, energy);
    }
    // The paper's world has none.
    let paper = Source::open(&scenario(), None).expect("scenario");
    let mut paper = Session::new(paper, 1).expect("session");
    assert!(paper.energy().is_none());
    assert!(paper.inspect(0).expect("the ancestor").energy.is_none());
}

#[test]
fn under_the_mating_rule_the_census_counts_the_crosses() {
    let source = Source::open(&repo().join("scenarios/mating.ron"), None).expect("scenario");
    let mut session = Session::new(source, 1).expect("session");
    session.advance(30_000);
    let m = session.mating().expect("the mating rule is on");
    assert!(m.crossed > 0 && m.alone > 0, "{m:?}");
    let paper = Source::open(&scenario(), None).expect("scenario");
    assert!(Session::new(paper, 1).expect("session").mating().is_none());
}
