//! `stickyfeet render`, `gallery`, `plot` and `replay`: pictures of a run.

use std::path::PathBuf;

use sticky_feet::base::error::{Error, Result};

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Formats {
    Svg,
    Png,
    Both,
}

pub fn render(
    path: &std::path::Path,
    step: Option<u64>,
    out: &std::path::Path,
    sensors: bool,
    trail: usize,
    scale: f64,
) -> Result<()> {
    use sticky_feet::pictures::render::{RenderOptions, draw_scene};
    sticky_feet::pictures::canvas::ImageFormat::of(out)?;
    if !(scale.is_finite() && scale > 0.0 && scale <= 200.0) {
        return Err(Error::Usage(format!(
            "--scale {scale}: give pixels per world unit, more than 0 and at most 200"
        )));
    }
    sticky_feet::io::output::check_output_file(out, &[path])?;
    let scene = sticky_feet::pictures::scene::Scene::load(path, step, trail)?;
    let options = RenderOptions {
        scale,
        sensors,
        trails: trail > 0,
        caption: true,
    };
    draw_scene(&scene, &options).save(out)?;
    println!(
        "step {}: {} creatures; wrote {}",
        scene.step,
        scene.creatures.len(),
        out.display()
    );
    Ok(())
}

pub fn gallery(
    path: &std::path::Path,
    out: &std::path::Path,
    top: usize,
    columns: usize,
    sensors: bool,
) -> Result<()> {
    use sticky_feet::pictures::gallery::{GalleryOptions, draw_gallery, entries};
    sticky_feet::pictures::canvas::ImageFormat::of(out)?;
    sticky_feet::io::output::check_output_file(out, &[path])?;
    let entries = entries(path, top.max(1))?;
    let title = sticky_feet::pictures::gallery::gallery_title(path, entries.len());
    let options = GalleryOptions {
        columns,
        sensors,
        ..GalleryOptions::default()
    };
    draw_gallery(&title, &entries, &options).save(out)?;
    println!("{} bodies; wrote {}", entries.len(), out.display());
    Ok(())
}

pub fn plot(run: &std::path::Path, out: Option<PathBuf>, format: Formats) -> Result<()> {
    use sticky_feet::pictures::canvas::ImageFormat;
    let formats = match format {
        Formats::Svg => vec![ImageFormat::Svg],
        Formats::Png => vec![ImageFormat::Png],
        Formats::Both => vec![ImageFormat::Svg, ImageFormat::Png],
    };
    let out = out.unwrap_or_else(|| run.join("plots"));
    let written = sticky_feet::pictures::run_plots::write_run_plots(run, &out, &formats)?;
    for w in written {
        println!("{}", w.display());
    }
    Ok(())
}

pub fn replay(run: &std::path::Path, out: &std::path::Path, max_frames: usize) -> Result<()> {
    sticky_feet::io::output::check_output_file(out, &[run])?;
    let html = sticky_feet::pictures::replay::replay_html(run, max_frames.max(1))?;
    sticky_feet::io::output::write_atomic(out, html.as_bytes())?;
    println!("wrote {} ({} KiB)", out.display(), html.len() / 1024);
    Ok(())
}
