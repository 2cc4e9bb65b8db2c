//! Galleries of bodies (the paper's Figure 4): the most numerous types alive at the end of a run,
//! or the most numerous hunter of each run of a batch, drawn at rest in a grid at one common
//! scale, each turned so that it crawls up the page, and labelled with its type, how many were
//! alive, its captures and its solo speed ([`crate::sim::measure::solo_motion`], per 1,000 steps).
//! Food types (bodies without a mouth) are left out.

use std::path::Path;

use glam::DVec2;

use crate::base::error::{Error, Result};
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::io::recording::RunFolder;
use crate::pictures::canvas::{Anchor, Canvas, Colour, Style, TextStyle, fit_text, text_width};
use crate::pictures::palette::type_colour;
use crate::pictures::render::{View, draw_body};
use crate::pictures::scene::{SceneCreature, SceneSensor};
use crate::sim::measure::solo_motion;

/// One body in a gallery.
#[derive(Debug, Clone, PartialEq)]
pub struct GalleryEntry {
    /// First label line (bold): the type, and the run it came from in a batch.
    pub title: String,
    pub species: u32,
    pub desc: CreatureDesc,
    pub alive: u64,
    pub captures: u64,
    /// Solo speed per 1,000 steps.
    pub speed: f64,
    /// Direction of motion from the heart→mouth direction, degrees.
    pub heading: Option<f64>,
}

/// Steps each body is simulated alone to measure its speed.
pub const SPEED_STEPS: u64 = 2000;

fn entry(run: &RunFolder, t: u32, title: String) -> Option<GalleryEntry> {
    let info = run.types.get(&t)?;
    let body = info.description.as_ref()?;
    let motion = solo_motion(body, run.physics, SPEED_STEPS);
    Some(GalleryEntry {
        title,
        species: t,
        desc: body.clone(),
        alive: info.alive,
        captures: info.captures,
        speed: motion.speed,
        heading: motion.heading_degrees,
    })
}

/// The `top` most numerous types with a mouth alive at the end of the run in `run`.
pub fn entries_of_run(run: &RunFolder, top: usize) -> Vec<GalleryEntry> {
    let mut alive: Vec<(u32, u64)> = run
        .types
        .iter()
        .filter(|(i, t)| t.alive > 0 && !run.is_food(**i))
        .map(|(&i, t)| (i, t.alive))
        .collect();
    alive.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    alive
        .into_iter()
        .take(top)
        .filter_map(|(t, _)| entry(run, t, run.types.get(&t)?.name.clone()))
        .collect()
}

/// The most numerous type with a mouth of each finished run (`seed_NNNN/` with a summary) in a
/// batch folder, in seed order.
pub fn entries_of_batch(dir: &Path) -> Result<Vec<GalleryEntry>> {
    let mut out = Vec::new();
    for path in crate::io::recording::finished_runs(dir)? {
        let run = RunFolder::open(&path)?;
        if let Some(e) = entries_of_run(&run, 1).into_iter().next() {
            out.push(GalleryEntry {
                title: format!("seed {}: {}", run.seed, e.title),
                ..e
            });
        }
    }
    Ok(out)
}

/// The gallery of `path`: a batch folder (one that holds `seed_*` runs) or a run folder (its
/// `top` most numerous types).
pub fn entries(path: &Path, top: usize) -> Result<Vec<GalleryEntry>> {
    let is_batch =
        path.join("batch.csv").exists() || !path.join(crate::io::output::SUMMARY).exists();
    let entries = if is_batch && path.is_dir() {
        entries_of_batch(path)?
    } else {
        entries_of_run(&RunFolder::open(path)?, top)
    };
    if entries.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no creature with a mouth alive at the end: an empty gallery",
            path.display()
        )));
    }
    Ok(entries.into_iter().take(top).collect())
}

/// The body of `e` at rest, turned so that it crawls up (+y), centred on the origin.
fn posed(e: &GalleryEntry) -> Vec<DVec2> {
    let d = &e.desc;
    let pts: Vec<DVec2> = d.points.iter().map(|p| DVec2::new(p.x, p.y)).collect();
    let axis = d
        .mouth
        .and_then(|m| Some(pts[m as usize] - *pts.get(d.heart as usize)?))
        .filter(|a| a.length() > 0.0)
        .unwrap_or(DVec2::Y);
    let heading = e.heading.unwrap_or(0.0).to_radians();
    let motion = DVec2::from_angle(heading).rotate(axis);
    let turn = DVec2::from_angle(std::f64::consts::FRAC_PI_2 - motion.to_angle());
    let centre = d.box_centre();
    let turned: Vec<DVec2> = pts.iter().map(|&p| turn.rotate(p - centre)).collect();
    let (lo, hi) = turned.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let mid = (lo + hi) * 0.5;
    turned.into_iter().map(|p| p - mid).collect()
}

/// The title of a gallery of `count` bodies from `path`: `NAME: N bodies`.
pub fn gallery_title(path: &Path, count: usize) -> String {
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    format!(
        "{name}: {count} {}",
        if count == 1 { "body" } else { "bodies" }
    )
}

/// `n` and the word for one or for many.
fn counted(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Layout of a gallery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GalleryOptions {
    pub columns: usize,
    /// Size of one cell's drawing area, pixels.
    pub cell: f64,
    pub sensors: bool,
}

impl Default for GalleryOptions {
    fn default() -> Self {
        GalleryOptions {
            columns: 5,
            cell: 180.0,
            sensors: false,
        }
    }
}

const LABEL: f64 = 48.0;
const HEADER: f64 = 34.0;
const FOOTER: f64 = 30.0;

/// Draws `entries` in a grid under `title`.
pub fn draw_gallery(title: &str, entries: &[GalleryEntry], options: &GalleryOptions) -> Canvas {
    let columns = options.columns.clamp(1, entries.len().max(1));
    let rows = entries.len().div_ceil(columns).max(1);
    let cell = options.cell;
    let width = columns as f64 * cell;
    let height = HEADER + rows as f64 * (cell + LABEL) + FOOTER;
    let mut c = Canvas::new(width, height);
    c.rect(0.0, 0.0, width, height, &Style::fill(Colour::WHITE));
    let heading = TextStyle::new(15.0).anchor(Anchor::Middle).bold();
    c.text(
        width / 2.0,
        22.0,
        &fit_text(title, &heading, width - 12.0),
        &heading,
    );
    let bodies: Vec<Vec<DVec2>> = entries.iter().map(posed).collect();
    let extent = bodies
        .iter()
        .flatten()
        .map(|p| p.abs().max_element())
        .fold(0.5, f64::max);
    // One scale for every body: the largest fills 80% of its cell.
    let scale = (0.4 * cell / (extent + 0.5)).min(60.0);
    let torus = Torus {
        width: 1e9,
        height: 1e9,
    };
    for (k, (e, body)) in entries.iter().zip(&bodies).enumerate() {
        let (col, row) = (k % columns, k / columns);
        let x0 = col as f64 * cell;
        let y0 = HEADER + row as f64 * (cell + LABEL);
        c.rect(
            x0 + 4.0,
            y0 + 2.0,
            cell - 8.0,
            cell + LABEL - 6.0,
            &Style::stroke(Colour::LIGHT_GREY, 1.0),
        );
        let view = View {
            scale,
            marks: 0.6,
            origin: (x0 + cell / 2.0, y0 + cell / 2.0),
            height: 0.0,
        };
        let creature = SceneCreature {
            id: k as u64,
            species: e.species,
            points: body.clone(),
            friction: vec![0.0; body.len()],
            heart: e.desc.heart as usize,
            mouth: e.desc.mouth.map(usize::from),
            segments: e
                .desc
                .segments
                .iter()
                .map(|s| (s.a as usize, s.b as usize))
                .collect(),
            sensors: e
                .desc
                .segments
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    s.sensor.as_ref().map(|x| SceneSensor {
                        segment: i,
                        sensor: x.into(),
                    })
                })
                .collect(),
        };
        c.begin_group(Some("creature"), None);
        draw_body(
            &mut c,
            &view,
            &creature,
            body,
            type_colour(e.species, false),
            options.sensors,
            &torus,
        );
        c.end_group();
        let cx = x0 + cell / 2.0;
        let room = cell - 14.0;
        let lines = [
            (
                e.title.clone(),
                TextStyle::new(12.0).anchor(Anchor::Middle).bold(),
            ),
            (
                format!(
                    "speed {:.2} · {}",
                    e.speed,
                    counted(e.captures as usize, "capture", "captures")
                ),
                TextStyle::new(11.0).anchor(Anchor::Middle),
            ),
            (
                format!(
                    "{} alive · {}, {}",
                    e.alive,
                    counted(e.desc.points.len(), "point", "points"),
                    counted(e.desc.segments.len(), "segment", "segments")
                ),
                TextStyle::new(11.0)
                    .anchor(Anchor::Middle)
                    .colour(Colour(90, 90, 90)),
            ),
        ];
        for ((text, style), dy) in lines.iter().zip([6.0, 21.0, 35.0]) {
            // Set a size smaller if that makes it fit, else cut.
            let smaller = TextStyle {
                size: style.size - 1.0,
                ..style.clone()
            };
            let style = if text_width(text, style) > room && text_width(text, &smaller) <= room {
                &smaller
            } else {
                style
            };
            c.text(cx, y0 + cell + dy, &fit_text(text, style, room), style);
        }
    }
    // A scale bar: 5 world units, or fewer in a narrow gallery, and the note beside it.
    let units = [5.0, 2.0, 1.0]
        .into_iter()
        .find(|u| u * scale <= width / 3.0)
        .unwrap_or(1.0);
    let bar = units * scale;
    let y = height - 12.0;
    c.line(
        (10.0, y),
        (10.0 + bar, y),
        &Style::stroke(Colour::BLACK, 2.0),
    );
    let note = TextStyle::new(11.0);
    let room = width - 22.0 - bar;
    let unit = if units == 1.0 { "unit" } else { "units" };
    let long = format!(
        "{units} world {unit} (every body at this scale, crawling up; speed per 1,000 steps alone)"
    );
    let text = if text_width(&long, &note) <= room {
        long
    } else {
        fit_text(
            &format!("{units} world {unit} (one scale, crawling up)"),
            &note,
            room,
        )
    };
    c.text(16.0 + bar, y + 4.0, &text, &note);
    c
}
