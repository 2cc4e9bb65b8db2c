//! The pictures a run draws of itself when it ends (`stickyfeet run` and `contest`, unless
//! `--no-pictures`), into its folder, with the functions `render`, `plot` and `gallery` use:
//!
//! | file | what |
//! |---|---|
//! | `world.png` | the last step, as `stickyfeet render RUN --trail 0` draws it |
//! | `lineage.png`, `captures.png`, `speed.png`, `energy.png` | the plots of `stickyfeet plot` ([`crate::pictures::run_plots`]), those the run has |
//! | `gallery.png` | the ten most numerous types with a mouth alive at the end, as `stickyfeet gallery RUN` draws them |
//! | `report.html` | the summary's figures and the pictures above, on one page (the pictures are beside it, not in it) |
//!
//! They are drawn from the run's files and its last checkpoint after the last step, so they
//! cannot change what the world did; a picture that cannot be drawn is left out with a warning,
//! and the run's data are written all the same. The names are
//! [`crate::io::output::RUN_PICTURES`]: part of the run's files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::base::error::Result;
use crate::io::checkpoint::Checkpoint;
use crate::io::output::write_atomic;
use crate::io::recording::RunFolder;
use crate::pictures::canvas::ImageFormat;
use crate::pictures::gallery::{GalleryOptions, draw_gallery, entries_of_run, gallery_title};
use crate::pictures::render::{RenderOptions, draw_scene};
use crate::pictures::run_plots::{run_charts, thousands};
use crate::pictures::scene::Scene;
use crate::sim::run::{DrawnPictures, Summary};

/// Types a run's gallery shows.
pub const GALLERY_TOP: usize = 10;

/// Draws the pictures of the run being finished in `dir` (its tables complete, `last` its last
/// checkpoint, `summary` what its `summary.json` will say) into `dir`.
pub fn draw_run_pictures(dir: &Path, summary: &Summary, last: &Checkpoint) -> DrawnPictures {
    let mut out = DrawnPictures::default();
    let keep = |out: &mut DrawnPictures, name: &str, result: Result<()>| match result {
        Ok(()) => out.written.push(dir.join(name)),
        Err(e) => out.skipped.push((name.to_string(), e.to_string())),
    };
    let world = draw_scene(
        &Scene::from_checkpoint(last),
        &RenderOptions {
            trails: false,
            ..RenderOptions::default()
        },
    );
    keep(&mut out, "world.png", world.save(&dir.join("world.png")));
    let run = RunFolder::of_run(
        dir,
        (&summary.scenario, &summary.scenario_file),
        summary.seed,
        summary.steps,
        summary.world,
        summary.physics,
        summary.contest.is_some(),
        (summary.captures, summary.births),
    );
    match run {
        Ok(run) => {
            if dir.join("events.csv").exists() {
                match run_charts(&run) {
                    Ok(charts) => {
                        for (name, chart) in charts {
                            let file = format!("{name}.{}", ImageFormat::Png.extension());
                            keep(&mut out, &file, chart.draw().save(&dir.join(&file)));
                        }
                    }
                    Err(e) => keep(&mut out, "the plots", Err(e)),
                }
            }
            let entries = entries_of_run(&run, GALLERY_TOP);
            if !entries.is_empty() {
                let gallery = draw_gallery(
                    &gallery_title(
                        Path::new(&format!(
                            "{} (seed {}), step {}",
                            summary.scenario,
                            summary.seed,
                            thousands(summary.steps)
                        )),
                        entries.len(),
                    ),
                    &entries,
                    &GalleryOptions::default(),
                );
                keep(
                    &mut out,
                    "gallery.png",
                    gallery.save(&dir.join("gallery.png")),
                );
            }
        }
        Err(e) => keep(&mut out, "the plots and the gallery", Err(e)),
    }
    let html = report_html(summary, &out.written);
    keep(
        &mut out,
        "report.html",
        write_atomic(&dir.join("report.html"), html.as_bytes()),
    );
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One page: the summary's figures, then each picture in `pictures` (by file name, beside it).
/// Nothing on it depends on the machine or on where the run was resumed (no wall time): the same
/// run gives the same page.
pub fn report_html(s: &Summary, pictures: &[PathBuf]) -> String {
    let mut rows: Vec<(&str, String)> = vec![
        ("scenario", format!("{} ({})", s.scenario, s.scenario_file)),
        ("seed", s.seed.to_string()),
        ("steps", thousands(s.steps)),
        ("creatures alive", thousands(s.population as u64)),
        ("captures", thousands(s.captures)),
        ("births", thousands(s.births)),
        (
            "types",
            format!("{} ever, {} alive", s.types_ever, s.live_types),
        ),
    ];
    if let Some(t) = &s.most_numerous {
        rows.push((
            "most numerous",
            format!(
                "{} (type {}): {} alive, {} points, {} segments",
                t.name, t.r#type, t.count, t.points, t.segments
            ),
        ));
    }
    if let Some(c) = &s.contest {
        let by: Vec<String> = c.captures.iter().map(|(k, v)| format!("{k} {v}")).collect();
        rows.push(("captures of another type", by.join(", ")));
        rows.push((
            "winner",
            format!(
                "{} ({})",
                c.winner.as_deref().unwrap_or("none, a tie"),
                c.decided_by
            ),
        ));
    }
    rows.push(("state hash", s.state_hash.clone()));
    let title = format!(
        "{} (seed {}), step {}",
        s.scenario,
        s.seed,
        thousands(s.steps)
    );
    let mut h = String::new();
    let _ = write!(
        h,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif;margin:1.5em;max-width:1200px}}table{{border-collapse:collapse}}\
         td{{padding:2px 12px 2px 0;vertical-align:top}}td:first-child{{color:#555}}\
         figure{{margin:1.5em 0}}img{{max-width:100%;border:1px solid #ddd}}</style></head>\n<body>\n<h1>{t}</h1>\n<table>\n",
        t = escape(&title)
    );
    for (k, v) in rows {
        let _ = writeln!(h, "<tr><td>{}</td><td>{}</td></tr>", escape(k), escape(&v));
    }
    h.push_str("</table>\n<p>The run's data: <a href=\"summary.json\">summary.json</a>");
    for f in ["census.csv", "events.csv", "types.csv"] {
        let _ = write!(h, ", <a href=\"{f}\">{f}</a>");
    }
    h.push_str(".</p>\n");
    for p in pictures {
        let Some(name) = p.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            continue;
        };
        if !name.ends_with(".png") {
            continue;
        }
        let _ = writeln!(
            h,
            "<figure><img src=\"{n}\" alt=\"{n}\"><figcaption>{n}</figcaption></figure>",
            n = escape(&name)
        );
    }
    h.push_str("</body></html>\n");
    h
}
