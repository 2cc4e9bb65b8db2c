//! `stickyfeet replay` in a real headless Chromium (Debian's `chromium`, installed by `.ci/run`):
//! the page draws, at a given frame, as many creatures as the run recorded there, paints the
//! canvas, shows a clicked creature's type, and a screenshot of it is not blank.
//!
//! The browser test needs Chromium, so it is ignored by a plain `cargo test` (the summary counts
//! it as ignored, and names the command that runs it); `.ci/run` runs it, having installed
//! Chromium: `cargo test --release --locked --test replay_browser -- --ignored`. Asked for without
//! Chromium, it fails, saying how to install it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;
use sticky_feet::io::recording::RunFolder;

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The Chromium to use: `$CHROMIUM`, else `chromium` or `chromium-browser` on the PATH.
fn chromium() -> Option<PathBuf> {
    let candidates: Vec<PathBuf> = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .into_iter()
        .chain(["chromium", "chromium-browser"].map(PathBuf::from))
        .collect();
    candidates.into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

fn require_chromium() -> PathBuf {
    chromium().unwrap_or_else(|| {
        panic!(
            "no chromium found (tried $CHROMIUM, chromium, chromium-browser): install Debian's chromium (apt-get install -y chromium), or leave this test out (a plain `cargo test` ignores it)"
        )
    })
}

fn headless(chromium: &Path, extra: &[&str], url: &str) -> Output {
    let profile = tempfile::tempdir().expect("profile dir");
    let mut args = vec![
        "--headless".to_string(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--hide-scrollbars".into(),
        "--no-first-run".into(),
        "--disable-extensions".into(),
        "--virtual-time-budget=3000".into(),
        format!("--user-data-dir={}", profile.path().display()),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.push(url.into());
    let mut child = Command::new(chromium)
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start chromium");
    // Read its output as it comes (a full pipe would stall it), and give up after two minutes.
    let mut stdout = child.stdout.take().expect("stdout");
    let mut stderr = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stdout, &mut v);
        v
    });
    let err = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stderr, &mut v);
        v
    });
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            break status;
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    Output {
        status,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
    }
}

/// The attribute `name` of the `#status` element in a dumped DOM.
fn status_attr(dom: &str, name: &str) -> Option<String> {
    let start = dom.find(r#"id="status""#)?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!(r#"{name}=""#);
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

fn recorded_run(dir: &Path) -> RunFolder {
    let scenario = repo().join("scenarios/lone_ancestor.ron");
    ok(&stickyfeet(
        &[
            "run",
            scenario.to_str().expect("utf-8"),
            "--steps",
            "8000",
            "--record-every",
            "400",
            "--out",
            "run",
            "--quiet",
        ],
        dir,
    ));
    ok(&stickyfeet(&["replay", "run", "--out", "replay.html"], dir));
    RunFolder::open(&dir.join("run")).expect("run folder")
}

#[test]
#[ignore = "needs Chromium: cargo test --release --locked --test replay_browser -- --ignored"]
fn the_replay_page_draws_the_recorded_creatures_in_chromium() {
    let chromium = require_chromium();
    let dir = tempfile::tempdir().expect("temp dir");
    let run = recorded_run(dir.path());
    let frames = run.positions().expect("read").expect("positions");
    assert_eq!(frames.len(), 21);
    let html = std::fs::read_to_string(dir.path().join("replay.html")).expect("html");
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page loads nothing"
    );
    let page = dir.path().join("replay.html");
    let url = |hash: &str| format!("file://{}#{hash}", page.display());

    for k in [0usize, 12, 20] {
        let out = headless(&chromium, &["--dump-dom"], &url(&format!("frame={k}")));
        let dom = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && dom.contains(r#"id="status""#),
            "chromium failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let frame = status_attr(&dom, "data-frame").expect("data-frame");
        let step = status_attr(&dom, "data-step").expect("data-step");
        let drawn: usize = status_attr(&dom, "data-drawn")
            .and_then(|d| d.parse().ok())
            .expect("data-drawn");
        let painted: usize = status_attr(&dom, "data-painted")
            .and_then(|d| d.parse().ok())
            .expect("data-painted");
        assert_eq!(frame, k.to_string());
        assert_eq!(step, frames[k].step.to_string());
        assert_eq!(drawn, frames[k].creatures.len(), "frame {k}");
        assert!(drawn >= 90, "frame {k}: {drawn} creatures");
        // Every creature leaves at least its heart (a disc of a few pixels) on the canvas.
        assert!(
            painted > drawn * 15,
            "frame {k}: only {painted} pixels painted"
        );
    }

    // Selecting a creature shows its type and parent.
    let last = frames.last().expect("a frame");
    let hunter = last
        .creatures
        .iter()
        .find(|c| !run.is_food(c.species))
        .expect("a hunter");
    let out = headless(
        &chromium,
        &["--dump-dom"],
        &url(&format!("frame=-1&select={}", hunter.id)),
    );
    let dom = String::from_utf8_lossy(&out.stdout);
    let name = &run.types[&hunter.species].name;
    assert!(
        dom.contains(&format!("creature {}</b>", hunter.id))
            && dom.contains(&format!("<b>{name}</b>")),
        "the info panel lacks creature {} of type {name}",
        hunter.id
    );

    // A screenshot: the canvas is there and holds the creatures' colours, not a blank page: every
    // heart is a red disc of about 3.5 px radius (some 38 pixels) at this window size.
    let shot = dir.path().join("shot.png");
    let out = headless(
        &chromium,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1200,800",
        ],
        &url("frame=10&sensors"),
    );
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pixmap = resvg::tiny_skia::Pixmap::load_png(&shot).expect("a PNG screenshot");
    assert_eq!((pixmap.width(), pixmap.height()), (1200, 800));
    let px = pixmap.data();
    let red = px
        .chunks(4)
        .filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60)
        .count();
    let colours: std::collections::BTreeSet<(u8, u8, u8)> = px
        .chunks(4)
        .map(|p| (p[0] & 0xf0, p[1] & 0xf0, p[2] & 0xf0))
        .collect();
    assert!(
        red > frames[10].creatures.len() * 15,
        "only {red} heart-red pixels in the screenshot"
    );
    assert!(
        colours.len() > 20,
        "only {} colours: a blank page",
        colours.len()
    );
}

#[test]
fn a_run_without_positions_has_no_replay() {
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
    let out = stickyfeet(&["replay", "run", "--out", "r.html"], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--record-every"), "{err}");
    assert!(!dir.path().join("r.html").exists());
}
