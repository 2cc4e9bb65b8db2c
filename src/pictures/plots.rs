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
use crate::pictures::canvas::{Anchor, Canvas, Colour, Style, TextStyle, fit_text, text_width};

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
    /// More points, each group in its own colour and named in a legend.
    pub groups: Vec<DotGroup>,
}

/// Points of a [`ScatterPlot`] drawn in one colour and named in its legend.
#[derive(Debug, Clone, PartialEq)]
pub struct DotGroup {
    pub name: String,
    pub colour: Colour,
    pub points: Vec<(f64, f64)>,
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
            groups: Vec::new(),
        }
    }

    fn all_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points
            .iter()
            .chain(self.groups.iter().flat_map(|g| g.points.iter()))
            .copied()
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
    /// Texts at data points: (x, y, text), drawn just above and right of the point; one that
    /// would cover another text is left out (its point is still marked).
    pub notes: Vec<(f64, f64, String)>,
    /// A line of text under the title.
    pub note: Option<String>,
}

impl LinePlot {
    pub fn new(axes: Axes) -> LinePlot {
        LinePlot {
            axes,
            series: Vec::new(),
            notes: Vec::new(),
            note: None,
        }
    }
}

/// A filled region between two curves over the same x values.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// In the legend, unless empty.
    pub name: String,
    /// Written inside the band where it is thickest (across it, or along it if it is tall and
    /// narrow), if it fits there and covers no other text.
    pub label: Option<String>,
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
    /// A line of text under the title.
    pub note: Option<String>,
}

impl BandPlot {
    pub fn new(axes: Axes) -> BandPlot {
        BandPlot {
            axes,
            bands: Vec::new(),
            note: None,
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
    let (title, title_style, note) = title_lines(axes, note);
    let top = if note.is_some() { 58.0 } else { 42.0 };
    let f = Frame {
        left: 72.0,
        top,
        right: axes.width - right_margin,
        bottom: axes.height - 56.0,
        x,
        y,
    };
    c.text(axes.width / 2.0, 24.0, &title, &title_style);
    if let Some(n) = &note {
        c.text(axes.width / 2.0, 44.0, n, &note_style());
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

fn note_style() -> TextStyle {
    TextStyle::new(12.0)
        .anchor(Anchor::Middle)
        .colour(Colour(70, 70, 70))
}

/// The title (and its style) and the note line under it, made to fit the picture's width: a
/// title too long for one line is split at its first `": "`, its second part going to the head
/// of the note line; what still does not fit is set smaller (down to 12 px), then cut with "…".
fn title_lines(axes: &Axes, note: Option<&str>) -> (String, TextStyle, Option<String>) {
    let room = axes.width - 40.0;
    let bold = |size: f64| TextStyle::new(size).anchor(Anchor::Middle).bold();
    let mut title = axes.title.clone();
    let mut note = note.map(str::to_string);
    if text_width(&title, &bold(16.0)) > room
        && let Some((head, tail)) = axes.title.split_once(": ")
    {
        note = Some(match note {
            Some(n) => format!("{tail} · {n}"),
            None => tail.to_string(),
        });
        title = head.to_string();
    }
    let mut size = 16.0;
    while size > 12.0 && text_width(&title, &bold(size)) > room {
        size -= 1.0;
    }
    let style = bold(size);
    let title = fit_text(&title, &style, room);
    let note = note.map(|n| fit_text(&n, &note_style(), room));
    (title, style, note)
}

fn legend(c: &mut Canvas, x: f64, y: f64, entries: &[(&str, Colour)]) {
    let room = ((c.height() - y - 60.0) / 18.0).max(0.0) as usize;
    let style = TextStyle::new(11.0);
    let width = c.width() - x - 24.0;
    for (k, (name, colour)) in entries.iter().take(room).enumerate() {
        let yy = y + k as f64 * 18.0;
        c.rect(x, yy - 9.0, 14.0, 10.0, &Style::fill(*colour));
        c.text(x + 20.0, yy, &fit_text(name, &style, width), &style);
    }
}

/// A text's box in pixels (left, top, right, bottom) set at (x, y) in `style` (upright, or
/// turned by −90°), with `margin` pixels round it: what the layouts keep apart.
fn text_box(x: f64, y: f64, text: &str, style: &TextStyle, margin: f64) -> [f64; 4] {
    text_box_of_width(x, y, text_width(text, style), style, margin)
}

/// [`text_box`] of a text `w` pixels wide.
fn text_box_of_width(x: f64, y: f64, w: f64, style: &TextStyle, margin: f64) -> [f64; 4] {
    // The built-in font's ascent and descent, a little over.
    let (up, down) = (0.95 * style.size, 0.25 * style.size);
    let start = match style.anchor {
        Anchor::Start => 0.0,
        Anchor::Middle => -w / 2.0,
        Anchor::End => -w,
    };
    let b = if style.rotate == -90.0 {
        [x - up, y - start - w, x + down, y - start]
    } else {
        [x + start, y - up, x + start + w, y + down]
    };
    [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin]
}

fn boxes_overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

fn inside(a: &[f64; 4], f: &Frame) -> bool {
    a[0] >= f.left && a[2] <= f.right && a[1] >= f.top && a[3] <= f.bottom
}

impl Chart for ScatterPlot {
    fn draw(&self) -> Canvas {
        let (mut x, mut y) = (
            fit(self.all_points().map(|p| p.0), self.axes.x_range),
            fit(self.all_points().map(|p| p.1), self.axes.y_range),
        );
        if self.diagonal && self.axes.x_range.is_none() && self.axes.y_range.is_none() {
            let r = (x.0.min(y.0), x.1.max(y.1));
            x = r;
            y = r;
        }
        let mut axes = self.axes.clone();
        let right = if self.groups.is_empty() { 24.0 } else { 150.0 };
        if self.diagonal {
            // A square plotting area, so that the diagonal is at 45°, and a picture as wide as
            // it: the title takes a second line if it needs one.
            let width = |top: f64| 72.0 + (self.axes.height - 56.0 - top) + right;
            axes.width = width(58.0);
            let (_, _, note) = title_lines(&axes, self.note.as_deref());
            axes.width = width(if note.is_some() { 58.0 } else { 42.0 });
        }
        let (mut c, f) = axes_frame(&axes, x, y, right, self.note.as_deref());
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
        let groups = std::iter::once((self.colour, &self.points))
            .chain(self.groups.iter().map(|g| (g.colour, &g.points)));
        for (colour, points) in groups {
            for &p in points {
                let (px, py) = f.px(p);
                c.circle(
                    px,
                    py,
                    self.radius,
                    &Style::fill(colour).with_opacity(0.75),
                    Some("dot"),
                );
            }
        }
        c.end_group();
        if !self.groups.is_empty() {
            let named: Vec<(&str, Colour)> = self
                .groups
                .iter()
                .map(|g| (g.name.as_str(), g.colour))
                .collect();
            legend(&mut c, f.right + 14.0, f.top + 10.0, &named);
        }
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
        let (mut c, f) = axes_frame(&self.axes, x, y, right, self.note.as_deref());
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
        // Each note beside its point, on the first side where it stays in the frame and covers
        // no note already placed; none if there is no such side.
        let mut placed: Vec<[f64; 4]> = Vec::new();
        let style = TextStyle::new(10.0).colour(Colour(60, 60, 60));
        for (x, y, text) in &self.notes {
            let (px, py) = f.px((*x, *y));
            c.circle(px, py, 2.5, &Style::fill(Colour(60, 60, 60)), Some("note"));
            let sides = [
                (px + 3.0, py - 5.0, Anchor::Start),
                (px + 3.0, py + 13.0, Anchor::Start),
                (px - 3.0, py - 5.0, Anchor::End),
                (px - 3.0, py + 13.0, Anchor::End),
            ];
            for (tx, ty, anchor) in sides {
                let style = style.clone().anchor(anchor);
                let b = text_box(tx, ty, text, &style, 1.5);
                if inside(&b, &f) && !placed.iter().any(|p| boxes_overlap(p, &b)) {
                    placed.push(b);
                    c.text(tx, ty, text, &style);
                    break;
                }
            }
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
        let (mut c, f) = axes_frame(&self.axes, x, y, right, self.note.as_deref());
        c.begin_group(Some("data"), Some("plot"));
        for b in &self.bands {
            let n = b.x.len().min(b.lower.len()).min(b.upper.len());
            let mut poly: Vec<(f64, f64)> = (0..n).map(|k| f.px((b.x[k], b.upper[k]))).collect();
            poly.extend((0..n).rev().map(|k| f.px((b.x[k], b.lower[k]))));
            c.polygon(&poly, &Style::fill(b.colour));
        }
        let columns: Vec<Vec<(f64, f64, f64)>> =
            self.bands.iter().map(|b| band_columns(b, &f)).collect();
        let mut placed: Vec<[f64; 4]> = Vec::new();
        for (k, b) in self.bands.iter().enumerate() {
            if let Some(label) = &b.label
                && let Some((x, y, style)) = band_label(k, b, label, &columns, &f, &placed)
            {
                placed.push(text_box(x, y, label, &style, 1.0));
                c.text(x, y, label, &style);
            }
        }
        c.end_group();
        legend(&mut c, f.right + 14.0, f.top + 10.0, &named);
        c
    }
}

/// A band's pixel columns: x, top and bottom at each of its x values.
fn band_columns(b: &Band, f: &Frame) -> Vec<(f64, f64, f64)> {
    let n = b.x.len().min(b.lower.len()).min(b.upper.len());
    (0..n)
        .map(|k| {
            let (x, top) = f.px((b.x[k], b.upper[k]));
            let (_, bottom) = f.px((b.x[k], b.lower[k]));
            (x, top, bottom)
        })
        .collect()
}

/// Where `label` goes inside band `k` (`columns` every band's [`band_columns`]): where most of
/// it shows (the bands drawn after it cover it), centred there, across the band if it fits so,
/// else along it (turned by −90°); `None` if it fits neither way or would cover a placed text.
fn band_label(
    k: usize,
    b: &Band,
    label: &str,
    columns: &[Vec<(f64, f64, f64)>],
    f: &Frame,
    placed: &[[f64; 4]],
) -> Option<(f64, f64, TextStyle)> {
    let own = &columns[k];
    let later = &columns[k + 1..];
    // Whether (top, bottom) at column `j` shows band k: inside it, under no later band.
    let shows = |j: usize, top: f64, bottom: f64| {
        let (_, t, b) = own[j];
        t <= top
            && b >= bottom
            && later.iter().all(|c| {
                c.get(j)
                    .is_none_or(|&(_, t, b)| b - t < 0.01 || b <= top || t >= bottom)
            })
    };
    // The largest part of column `j` that shows band k: (length, middle).
    let gap = |j: usize| -> (f64, f64) {
        let (_, top, bottom) = own[j];
        let mut cuts: Vec<(f64, f64)> = later
            .iter()
            .filter_map(|c| c.get(j).copied())
            .filter(|&(_, t, b)| b - t >= 0.01 && b > top && t < bottom)
            .map(|(_, t, b)| (t.max(top), b.min(bottom)))
            .collect();
        cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = (0.0, (top + bottom) / 2.0);
        let mut from = top;
        for (t, b) in cuts.into_iter().chain([(bottom, bottom)]) {
            if t - from > best.0 {
                best = (t - from, (from + t) / 2.0);
            }
            from = from.max(b);
        }
        best
    };
    let gaps: Vec<(f64, f64)> = (0..own.len()).map(gap).collect();
    // Dark text on light bands, white on dark ones.
    let Colour(r, g, bl) = b.colour;
    let light = 0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(bl) > 150.0;
    let ink = if light {
        Colour(20, 20, 20)
    } else {
        Colour::WHITE
    };
    let style = TextStyle::new(10.0).anchor(Anchor::Middle).colour(ink);
    let w = text_width(label, &style);
    let fits = |bx: &[f64; 4]| {
        inside(bx, f)
            && !placed.iter().any(|p| boxes_overlap(p, bx))
            && (0..own.len())
                .filter(|&j| own[j].0 >= bx[0] - 1.0 && own[j].0 <= bx[2] + 1.0)
                .all(|j| shows(j, bx[1], bx[3]))
    };
    // The columns where most of the band shows first; across the band (the baseline a little
    // under the middle, so that the text is centred), else along it.
    let mut order: Vec<usize> = (0..own.len()).filter(|&j| gaps[j].0 >= 12.0).collect();
    order.sort_by(|&i, &j| gaps[j].0.total_cmp(&gaps[i].0).then(i.cmp(&j)));
    for j in order {
        let (cx, cy) = (own[j].0, gaps[j].1);
        let across = (cx, cy + 3.5, style.clone());
        if fits(&text_box_of_width(across.0, across.1, w, &across.2, 1.0)) {
            return Some(across);
        }
        let along = (cx + 3.5, cy, style.clone().rotate(-90.0));
        if gaps[j].0 >= w + 4.0 && fits(&text_box_of_width(along.0, along.1, w, &along.2, 1.0)) {
            return Some(along);
        }
    }
    None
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

    /// Every text of `c` inside it, and no two covering each other, as the PNG sets them.
    fn assert_texts_apart(c: &Canvas) -> Vec<crate::pictures::canvas::TextBox> {
        let boxes = crate::pictures::canvas::text_boxes(&c.to_svg()).expect("svg");
        for b in &boxes {
            assert!(
                b.left >= 0.0 && b.top >= 0.0 && b.right <= c.width() && b.bottom <= c.height(),
                "`{}` is outside the {} × {} picture: {b:?}",
                b.text,
                c.width(),
                c.height()
            );
        }
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(!a.overlaps(b, 0.5), "`{}` covers `{}`", a.text, b.text);
            }
        }
        boxes
    }

    #[test]
    fn labels_stay_apart_and_inside_however_many_and_long() {
        // The speed plot of a long run: a long title, a takeover every few pixels.
        let mut p = LinePlot::new(Axes::new(
            "Speed of the most numerous hunter in a_scenario_with_a_long_name (seed 123456): t18283 at the end, 9.14",
            "step (45 changes of the most numerous type)",
            "solo speed per 1,000 steps",
        ));
        let pts: Vec<(f64, f64)> = (0..80)
            .map(|k| (k as f64 * 25_000.0, 3.0 + f64::from(k % 7) * 0.1))
            .collect();
        p.series.push(Series::new("", Colour::BLACK, pts.clone()));
        p.notes = pts
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| (x, y, format!("t{}", 10_000 + k)))
            .collect();
        let boxes = assert_texts_apart(&p.draw());
        // The title is whole: its head on the first line, the rest on the second.
        assert!(boxes.iter().any(|b| b.text
            == "Speed of the most numerous hunter in a_scenario_with_a_long_name (seed 123456)"));
        assert!(boxes.iter().any(|b| b.text == "t18283 at the end, 9.14"));
        let named = boxes.iter().filter(|b| b.text.starts_with("t1")).count();
        assert!((5..80).contains(&named), "{named} notes drawn");

        // A lineage plot of a long run: stripes, one type after another taking the whole
        // population, each labelled; a long legend.
        let mut bands = BandPlot::new(Axes::new("Lineage", "step", "creatures"));
        let x: Vec<f64> = (0..=300).map(|k| f64::from(k) * 1000.0).collect();
        for t in 0..20 {
            let from = f64::from(t) * 15.0;
            let upper: Vec<f64> = x
                .iter()
                .map(|&xk| {
                    let k = xk / 1000.0;
                    if k >= from && k < from + 15.0 {
                        100.0
                    } else {
                        0.0
                    }
                })
                .collect();
            bands.bands.push(Band {
                name: if t < 12 {
                    format!("a_type_with_a_long_name_{t} (peak 99)")
                } else {
                    String::new()
                },
                label: Some(format!("t{}", 1000 + t)),
                colour: Colour::hsl(f64::from(t) * 40.0, 0.7, 0.5),
                x: x.clone(),
                lower: vec![0.0; x.len()],
                upper,
            });
        }
        let boxes = assert_texts_apart(&bands.draw());
        assert!(boxes.iter().filter(|b| b.text.starts_with("t10")).count() >= 5);

        // Figure 5: the square frame fills the picture, no empty third on the right.
        let mut fig5 = ScatterPlot::new(Axes::new(
            "Between-generation contests (paper's Figure 5)",
            "captures by the earlier creature (step 500000)",
            "captures by the later creature (step 2000000)",
        ));
        fig5.points = vec![(12.0, 40.0), (30.0, 8.0), (3.0, 3.0)];
        fig5.diagonal = true;
        fig5.note = Some("later 1 · earlier 1 · ties 1 of 3".into());
        let c = fig5.draw();
        let boxes = assert_texts_apart(&c);
        let right = boxes.iter().map(|b| b.right).fold(0.0, f64::max);
        assert!(
            c.width() - right < 40.0,
            "{} wide, texts end at {right}",
            c.width()
        );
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
        assert_eq!(pixmap.height(), 480);
        // As wide as the square frame and its margins: no empty space on the right.
        assert!(pixmap.width() < 480, "{}", pixmap.width());
    }
}
