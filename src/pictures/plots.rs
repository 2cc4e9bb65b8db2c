//! Charts, small and general: a scatter plot (with an optional y = x diagonal, for the paper's
//! Figure 5), a line plot whose series may be filled down to zero (an area plot), and a band plot
//! (filled regions between a lower and an upper curve, for stacked areas and lineage (Muller)
//! plots). Each draws to a [`Canvas`], so to SVG and to PNG (pure Rust, the built-in font).
//!
//! ## API
//!
//! - [`Axes`]: title, axis labels, optional fixed ranges (else fitted to the data, from 0 where
//!   the data are all ≥ 0), size in pixels (default 720 × 480).
//! - [`ScatterPlot`]`{ axes, points, colour, radius, diagonal, note }`; with `diagonal` both axes
//!   get the same range and the line y = x is drawn. [`ScatterPlot::about_diagonal`] counts the
//!   points above, below and on it.
//! - [`LinePlot`]`{ axes, series, notes }`, each [`Series`]`{ name, colour, points, fill, steps,
//!   dashed }`: `fill` shades the area under the line, `steps` draws it as a staircase (a value
//!   that holds until the next point), `dashed` dashes it. Named series get a legend; `notes` are
//!   short texts placed at data points (x, y, text).
//! - [`BandPlot`]`{ axes, bands }`, each [`Band`]`{ name, colour, x, lower, upper }` drawn in
//!   order (later bands over earlier ones); bands with a name are listed in the legend.
//! - The [`Chart`] trait gives every plot `draw() -> Canvas`, `to_svg()`, `to_png()` and
//!   `save(path)` (SVG or PNG by the file's extension, written atomically).
//!
//! ```
//! use sticky_feet::pictures::plots::{Axes, Chart, ScatterPlot};
//! let mut plot = ScatterPlot::new(Axes::new(
//!     "Between-generation contests",
//!     "captures by the earlier creature",
//!     "captures by the later creature",
//! ));
//! plot.points = vec![(3.0, 10.0), (8.0, 2.0), (5.0, 5.0)];
//! plot.diagonal = true;
//! assert_eq!(plot.about_diagonal(), (1, 1, 1));
//! let svg = plot.to_svg();
//! assert_eq!(svg.matches(r#"class="dot""#).count(), 3);
//! ```

use std::path::Path;

use crate::base::error::Result;
use crate::pictures::canvas::{Anchor, Canvas, Colour, Style, TextStyle};

/// Title, labels, ranges and size of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Fixed ranges; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Size of the picture in pixels.
    pub width: f64,
    pub height: f64,
}

impl Axes {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Axes {
        Axes {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            width: 720.0,
            height: 480.0,
        }
    }
}

/// Draws itself; the rest comes with it.
pub trait Chart {
    fn draw(&self) -> Canvas;

    fn to_svg(&self) -> String {
        self.draw().to_svg()
    }

    fn to_png(&self) -> std::result::Result<Vec<u8>, String> {
        self.draw().to_png(1.0)
    }

    /// Writes the chart to `path`, SVG or PNG by its extension.
    fn save(&self, path: &Path) -> Result<()> {
        self.draw().save(path)
    }
}

/// Points on two axes, optionally with the diagonal y = x.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPlot {
    pub axes: Axes,
    pub points: Vec<(f64, f64)>,
    pub colour: Colour,
    /// Dot radius in pixels.
    pub radius: f64,
    /// Draw y = x, with the same range on both axes.
    pub diagonal: bool,
    /// A line of text under the title (for example the counts about the diagonal).
    pub note: Option<String>,
}

impl ScatterPlot {
    pub fn new(axes: Axes) -> ScatterPlot {
        ScatterPlot {
            axes,
            points: Vec::new(),
            colour: Colour(30, 90, 200),
            radius: 4.0,
            diagonal: false,
            note: None,
        }
    }

    /// Points (above y = x, below it, on it).
    pub fn about_diagonal(&self) -> (usize, usize, usize) {
        self.points.iter().fold((0, 0, 0), |(a, b, o), &(x, y)| {
            if y > x {
                (a + 1, b, o)
            } else if y < x {
                (a, b + 1, o)
            } else {
                (a, b, o + 1)
            }
        })
    }
}

/// One line of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Shown in the legend unless empty.
    pub name: String,
    pub colour: Colour,
    /// In x order.
    pub points: Vec<(f64, f64)>,
    /// Shade the area between the line and y = 0.
    pub fill: bool,
    /// Draw as a staircase: each value holds until the next point.
    pub steps: bool,
    pub dashed: bool,
}

impl Series {
    pub fn new(name: &str, colour: Colour, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            colour,
            points,
            fill: false,
            steps: false,
            dashed: false,
        }
    }
}

/// Lines (or areas) over a common x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    pub axes: Axes,
    pub series: Vec<Series>,
    /// Texts at data points: (x, y, text), drawn just above and right of the point.
    pub notes: Vec<(f64, f64, String)>,
}

impl LinePlot {
    pub fn new(axes: Axes) -> LinePlot {
        LinePlot {
            axes,
            series: Vec::new(),
            notes: Vec::new(),
        }
    }
}

/// A filled region between two curves over the same x values.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub name: String,
    pub colour: Colour,
    pub x: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// Bands drawn in order, later ones over earlier ones; named bands are listed in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct BandPlot {
    pub axes: Axes,
    pub bands: Vec<Band>,
}

impl BandPlot {
    pub fn new(axes: Axes) -> BandPlot {
        BandPlot {
            axes,
            bands: Vec::new(),
        }
    }
}

/// About `count` round tick values (1, 2 or 5 × 10ⁿ apart) covering `lo..hi`.
pub fn ticks(lo: f64, hi: f64, count: usize) -> (Vec<f64>, f64) {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let raw = span / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), step)
}

/// A tick label: 1500000 → "1.5M", 20000 → "20k" (when the ticks are that far apart).
pub fn tick_label(v: f64, step: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if v == 0.0 {
        return "0".into();
    }
    if step >= 100_000.0 && v.abs() >= 1e6 {
        return format!("{}M", trim(format!("{:.2}", v / 1e6)));
    }
    if step >= 100.0 && v.abs() >= 1e3 {
        return format!("{}k", trim(format!("{:.2}", v / 1e3)));
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    trim(format!("{v:.decimals$}"))
}

fn fit(values: impl Iterator<Item = f64>, fixed: Option<(f64, f64)>) -> (f64, f64) {
    if let Some(r) = fixed {
        return r;
    }
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let lo = if lo >= 0.0 { 0.0 } else { lo };
    if hi <= lo {
        return (lo, lo + 1.0);
    }
    // Round the top up to a tick.
    let (_, step) = ticks(lo, hi, 6);
    (lo, (hi / step).ceil() * step)
}

/// The plotting frame: pixel box and data ranges.
struct Frame {
    left: f64,
    top: f64,
    right: f64,
    bottom: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (
            self.left + fx * (self.right - self.left),
            self.bottom - fy * (self.bottom - self.top),
        )
    }
}

/// Draws the background, title, axes, ticks and labels; returns the canvas and frame.
fn axes_frame(
    axes: &Axes,
    x: (f64, f64),
    y: (f64, f64),
    right_margin: f64,
    note: Option<&str>,
) -> (Canvas, Frame) {
    let mut c = Canvas::new(axes.width, axes.height);
    c.rect(
        0.0,
        0.0,
        axes.width,
        axes.height,
        &Style::fill(Colour::WHITE),
    );
    let top = if note.is_some() { 58.0 } else { 42.0 };
    let f = Frame {
        left: 72.0,
        top,
        right: axes.width - right_margin,
        bottom: axes.height - 56.0,
        x,
        y,
    };
    c.text(
        axes.width / 2.0,
        24.0,
        &axes.title,
        &TextStyle::new(16.0).anchor(Anchor::Middle).bold(),
    );
    if let Some(n) = note {
        c.text(
            axes.width / 2.0,
            44.0,
            n,
            &TextStyle::new(12.0)
                .anchor(Anchor::Middle)
                .colour(Colour(70, 70, 70)),
        );
    }
    let grid = Style::stroke(Colour::LIGHT_GREY, 1.0);
    let label = TextStyle::new(11.0).colour(Colour(60, 60, 60));
    let (xt, xs) = ticks(x.0, x.1, 6);
    for v in xt {
        let (px, _) = f.px((v, y.0));
        c.line((px, f.top), (px, f.bottom), &grid);
        c.text(
            px,
            f.bottom + 16.0,
            &tick_label(v, xs),
            &label.clone().anchor(Anchor::Middle),
        );
    }
    let (yt, ys) = ticks(y.0, y.1, 6);
    for v in yt {
        let (_, py) = f.px((x.0, v));
        c.line((f.left, py), (f.right, py), &grid);
        c.text(
            f.left - 6.0,
            py + 4.0,
            &tick_label(v, ys),
            &label.clone().anchor(Anchor::End),
        );
    }
    c.rect(
        f.left,
        f.top,
        f.right - f.left,
        f.bottom - f.top,
        &Style::stroke(Colour(90, 90, 90), 1.0),
    );
    c.text(
        (f.left + f.right) / 2.0,
        axes.height - 18.0,
        &axes.x_label,
        &TextStyle::new(13.0).anchor(Anchor::Middle),
    );
    c.text(
        20.0,
        (f.top + f.bottom) / 2.0,
        &axes.y_label,
        &TextStyle::new(13.0).anchor(Anchor::Middle).rotate(-90.0),
    );
    c.clip_rect("plot", f.left, f.top, f.right - f.left, f.bottom - f.top);
    (c, f)
}

fn legend(c: &mut Canvas, x: f64, y: f64, entries: &[(&str, Colour)]) {
    let room = ((c.height() - y - 60.0) / 18.0).max(0.0) as usize;
    for (k, (name, colour)) in entries.iter().take(room).enumerate() {
        let yy = y + k as f64 * 18.0;
        c.rect(x, yy - 9.0, 14.0, 10.0, &Style::fill(*colour));
        c.text(x + 20.0, yy, name, &TextStyle::new(11.0));
    }
}

impl Chart for ScatterPlot {
    fn draw(&self) -> Canvas {
        let (mut x, mut y) = (
            fit(self.points.iter().map(|p| p.0), self.axes.x_range),
            fit(self.points.iter().map(|p| p.1), self.axes.y_range),
        );
        if self.diagonal && self.axes.x_range.is_none() && self.axes.y_range.is_none() {
            let r = (x.0.min(y.0), x.1.max(y.1));
            x = r;
            y = r;
        }
        let top = if self.note.is_some() { 58.0 } else { 42.0 };
        let right = if self.diagonal {
            // A square plotting area, so that the diagonal is at 45°.
            let side = self.axes.height - 56.0 - top;
            (self.axes.width - 72.0 - side).max(20.0)
        } else {
            20.0
        };
        let (mut c, f) = axes_frame(&self.axes, x, y, right, self.note.as_deref());
        c.begin_group(Some("data"), Some("plot"));
        if self.diagonal {
            let lo = x.0.max(y.0);
            let hi = x.1.min(y.1);
            c.line(
                f.px((lo, lo)),
                f.px((hi, hi)),
                &Style::stroke(Colour(120, 120, 120), 1.5).dashed(6.0, 4.0),
            );
        }
        for &p in &self.points {
            let (px, py) = f.px(p);
            c.circle(
                px,
                py,
                self.radius,
                &Style::fill(self.colour).with_opacity(0.75),
                Some("dot"),
            );
        }
        c.end_group();
        c
    }
}

impl Chart for LinePlot {
    fn draw(&self) -> Canvas {
        // The notes are inside the frame too.
        let all = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter().copied())
                .chain(self.notes.iter().map(|n| (n.0, n.1)))
        };
        let x = fit(all().map(|p| p.0), self.axes.x_range);
        let y = fit(all().map(|p| p.1), self.axes.y_range);
        let named: Vec<(&str, Colour)> = self
            .series
            .iter()
            .filter(|s| !s.name.is_empty())
            .map(|s| (s.name.as_str(), s.colour))
            .collect();
        let right = if named.is_empty() { 20.0 } else { 150.0 };
        let (mut c, f) = axes_frame(&self.axes, x, y, right, None);
        c.begin_group(Some("data"), Some("plot"));
        for s in &self.series {
            let mut pts: Vec<(f64, f64)> = Vec::with_capacity(s.points.len() * 2);
            for (k, &p) in s.points.iter().enumerate() {
                if s.steps && k > 0 {
                    pts.push((p.0, s.points[k - 1].1));
                }
                pts.push(p);
            }
            let px: Vec<(f64, f64)> = pts.iter().map(|&p| f.px(p)).collect();
            if s.fill && px.len() >= 2 {
                let mut area = px.clone();
                area.push(f.px((pts[pts.len() - 1].0, 0f64.max(y.0))));
                area.push(f.px((pts[0].0, 0f64.max(y.0))));
                c.polygon(&area, &Style::fill(s.colour).with_opacity(0.35));
            }
            let line = Style::stroke(s.colour, 2.0);
            c.polyline(
                &px,
                &if s.dashed {
                    line.dashed(6.0, 4.0)
                } else {
                    line
                },
            );
        }
        for (x, y, text) in &self.notes {
            let (px, py) = f.px((*x, *y));
            c.circle(px, py, 2.5, &Style::fill(Colour(60, 60, 60)), Some("note"));
            c.text(
                px + 3.0,
                py - 5.0,
                text,
                &TextStyle::new(10.0).colour(Colour(60, 60, 60)),
            );
        }
        c.end_group();
        legend(&mut c, f.right + 14.0, f.top + 10.0, &named);
        c
    }
}

impl Chart for BandPlot {
    fn draw(&self) -> Canvas {
        let x = fit(
            self.bands.iter().flat_map(|b| b.x.iter().copied()),
            self.axes.x_range,
        );
        let y = fit(
            self.bands
                .iter()
                .flat_map(|b| b.lower.iter().chain(b.upper.iter()).copied()),
            self.axes.y_range,
        );
        let named: Vec<(&str, Colour)> = self
            .bands
            .iter()
            .filter(|b| !b.name.is_empty())
            .map(|b| (b.name.as_str(), b.colour))
            .collect();
        let right = if named.is_empty() { 20.0 } else { 150.0 };
        let (mut c, f) = axes_frame(&self.axes, x, y, right, None);
        c.begin_group(Some("data"), Some("plot"));
        for b in &self.bands {
            let n = b.x.len().min(b.lower.len()).min(b.upper.len());
            let mut poly: Vec<(f64, f64)> = (0..n).map(|k| f.px((b.x[k], b.upper[k]))).collect();
            poly.extend((0..n).rev().map(|k| f.px((b.x[k], b.lower[k]))));
            c.polygon(&poly, &Style::fill(b.colour));
        }
        c.end_group();
        legend(&mut c, f.right + 14.0, f.top + 10.0, &named);
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(ticks(0.0, 10.0, 5).0, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(ticks(0.0, 2_000_000.0, 6).1, 500_000.0);
        assert_eq!(tick_label(1_500_000.0, 500_000.0), "1.5M");
        assert_eq!(tick_label(20_000.0, 10_000.0), "20k");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(7.0, 1.0), "7");
    }

    #[test]
    fn a_line_plot_draws_each_series_and_names_it() {
        let mut p = LinePlot::new(Axes::new("t", "x", "y"));
        p.series.push(Series::new(
            "births",
            Colour::RED,
            vec![(0.0, 1.0), (1.0, 3.0)],
        ));
        p.series.push(Series::new(
            "captures",
            Colour::BLACK,
            vec![(0.0, 2.0), (1.0, 0.0)],
        ));
        let svg = p.to_svg();
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains(">births</text>") && svg.contains(">captures</text>"));
    }

    #[test]
    fn the_diagonal_runs_corner_to_corner_of_a_square_frame() {
        let mut p = ScatterPlot::new(Axes::new("t", "x", "y"));
        p.points = vec![(0.0, 0.0), (40.0, 10.0)];
        p.diagonal = true;
        let svg = p.to_svg();
        assert_eq!(svg.matches("stroke-dasharray").count(), 1);
        assert_eq!(p.about_diagonal(), (0, 1, 1));
        let png = p.to_png().expect("png");
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).expect("decode");
        assert_eq!((pixmap.width(), pixmap.height()), (720, 480));
    }
}
