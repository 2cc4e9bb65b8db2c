//! The browser replay viewer (`stickyfeet replay`): one self-contained HTML file that plays a
//! recorded run. The page is `assets/replay.html`, built into the program; the run's recorded
//! positions (`positions.csv`), its types (bodies, lineage, parameters) and its captures are
//! embedded in it as JSON, so it needs no network and no other file.
//!
//! In the page: play/pause (space), speed, a scrubber (and ← →), trails and sensors on or off,
//! and a click on a creature shows its type, parent type, mutations, birth and parameters. The
//! page keeps `#status` up to date with `data-frame`, `data-step`, `data-drawn` (creatures drawn
//! in the frame shown), `data-recorded` (creatures in that frame's data) and `data-painted`
//! (pixels that are not background), for tests. The address may end in `#frame=K` (pause at
//! frame K; negative counts from the end), `&sensors`, `&notrails`, `&select=ID`, `&play`.

use std::path::Path;

use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::io::recording::{Frame, RunFolder};
use crate::pictures::palette::type_colour;

/// The page, with `/*STICKYFEET_DATA*/null` where the data go.
pub const TEMPLATE: &str = include_str!("../../assets/replay.html");
const SLOT: &str = "/*STICKYFEET_DATA*/null";

/// A sensor as the page reads it (see [`TypeData::sensors`]).
type SensorRow = (usize, f64, f64, f64, String, Vec<(String, f64)>);

#[derive(Serialize)]
struct TypeData<'a> {
    name: &'a str,
    parent: Option<u32>,
    parent_name: Option<&'a str>,
    food: bool,
    colour: String,
    heart: u16,
    mouth: Option<u16>,
    /// `[a, b, length, amplitude, frequency, phase, friction]`.
    segments: Vec<(u16, u16, f64, f64, f64, f64, f64)>,
    /// `[segment, angle_degrees, distance, radius, senses, [[target, strength], …]]`: every
    /// target the sensor drives, its first first.
    sensors: Vec<SensorRow>,
    mutations: &'a [String],
    first_step: u64,
    extinct_step: Option<u64>,
    peak: u64,
    born: u64,
    captures: u64,
    alive: u64,
}

#[derive(Serialize)]
struct FrameData {
    step: u64,
    /// Per creature `[id, type, x0, y0, f0, x1, y1, f1, …]`.
    c: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct Data<'a> {
    scenario: &'a str,
    seed: u64,
    steps: u64,
    world: [f64; 2],
    /// By type index (a JSON object), the types whose bodies the run kept.
    types: std::collections::BTreeMap<u32, TypeData<'a>>,
    frames: Vec<FrameData>,
    /// `[step, predator, predator_type, prey, prey_type, child or null]`.
    events: Vec<(u64, u64, u32, u64, u32, Option<u64>)>,
}

fn round(v: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    (v * k).round() / k
}

/// Which of `n` frames a replay keeps when at most `max` are wanted: every k-th, and the last.
pub fn kept_frames(n: usize, max: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let every = n.div_ceil(max.max(1)).max(1);
    let mut kept: Vec<usize> = (0..n).step_by(every).collect();
    if kept.last() != Some(&(n - 1)) {
        kept.push(n - 1);
    }
    kept
}

/// The replay page of the run in `dir`, with at most `max_frames` of its recorded frames.
pub fn replay_html(dir: &Path, max_frames: usize) -> Result<String> {
    let run = RunFolder::open(dir)?;
    let Some(frames) = run.positions()? else {
        return Err(Error::Usage(format!(
            "{}: this run recorded no positions; run it with --record-every K (for example --record-every 500) to replay it",
            dir.display()
        )));
    };
    if frames.is_empty() {
        return Err(Error::Usage(format!(
            "{}: positions.csv holds no frames",
            dir.display()
        )));
    }
    let events = run.events()?;
    Ok(page(&run, &frames, &events, max_frames))
}

fn page(
    run: &RunFolder,
    frames: &[Frame],
    events: &[crate::io::recording::CaptureEvent],
    max_frames: usize,
) -> String {
    let types = run
        .types
        .iter()
        .filter_map(|(&i, t)| Some((i, t, t.description.as_ref()?)))
        .map(|(i, t, d)| {
            let data = TypeData {
                name: &t.name,
                parent: t.parent,
                parent_name: t
                    .parent
                    .map(|p| run.types.get(&p).map_or("?", |x| x.name.as_str())),
                food: d.mouth.is_none(),
                colour: type_colour(i, d.mouth.is_none()).hex(),
                heart: d.heart,
                mouth: d.mouth,
                segments: d
                    .segments
                    .iter()
                    .map(|s| {
                        (
                            s.a,
                            s.b,
                            s.length,
                            s.amplitude,
                            s.frequency,
                            s.phase,
                            s.friction,
                        )
                    })
                    .collect(),
                sensors: d
                    .segments
                    .iter()
                    .enumerate()
                    .filter_map(|(k, s)| {
                        s.sensor.as_ref().map(|x| {
                            (
                                k,
                                x.angle_degrees,
                                x.distance,
                                x.radius,
                                format!("{:?}", x.senses),
                                x.drives()
                                    .map(|m| (format!("{:?}", m.target), m.strength))
                                    .collect(),
                            )
                        })
                    })
                    .collect(),
                mutations: &t.mutations,
                first_step: t.first_step,
                extinct_step: t.extinct_step,
                peak: t.peak,
                born: t.born,
                captures: t.captures,
                alive: t.alive,
            };
            (i, data)
        })
        .collect();
    let frames = kept_frames(frames.len(), max_frames)
        .into_iter()
        .map(|k| {
            let f = &frames[k];
            FrameData {
                step: f.step,
                c: f.creatures
                    .iter()
                    .map(|c| {
                        let mut v = Vec::with_capacity(2 + 3 * c.points.len());
                        v.push(c.id as f64);
                        v.push(f64::from(c.species));
                        for p in &c.points {
                            v.push(round(p.position.x, 3));
                            v.push(round(p.position.y, 3));
                            v.push(round(p.friction, 2));
                        }
                        v
                    })
                    .collect(),
            }
        })
        .collect();
    let data = Data {
        scenario: &run.scenario,
        seed: run.seed,
        steps: run.steps,
        world: [run.torus.width, run.torus.height],
        types,
        frames,
        events: events
            .iter()
            .map(|e| {
                (
                    e.step,
                    e.predator,
                    e.predator_type,
                    e.prey,
                    e.prey_type,
                    e.child.map(|c| c.0),
                )
            })
            .collect(),
    };
    // Plain data always serialise; `</` is escaped so that no string can end the script.
    let json = serde_json::to_string(&data)
        .unwrap_or_else(|_| "null".into())
        .replace("</", "<\\/");
    TEMPLATE.replacen(SLOT, &json, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_one_slot() {
        assert_eq!(TEMPLATE.matches(SLOT).count(), 1);
    }

    #[test]
    fn frames_are_thinned_evenly_and_keep_the_last() {
        assert_eq!(kept_frames(5, 10), vec![0, 1, 2, 3, 4]);
        assert_eq!(kept_frames(10, 4), vec![0, 3, 6, 9]);
        assert_eq!(kept_frames(11, 4), vec![0, 3, 6, 9, 10]);
        assert!(kept_frames(0, 4).is_empty());
    }
}
