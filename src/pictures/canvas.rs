//! A small vector canvas: shapes and text in pixel coordinates, written as SVG, rasterised to PNG
//! in pure Rust (resvg) with the font shipped in `assets/fonts/` (DejaVu Sans) built into the
//! program, so a PNG looks the same on every machine and needs no system fonts.
//!
//! Every picture this crate draws ([`crate::pictures::render`], [`crate::pictures::gallery`], [`crate::pictures::plots`]) is
//! built on a [`Canvas`]. Numbers are written with three decimals, so equal inputs give
//! byte-identical files.
//!
//! ```
//! use sticky_feet::pictures::canvas::{Canvas, Colour, Style, TextStyle};
//! let mut c = Canvas::new(200.0, 100.0);
//! c.rect(0.0, 0.0, 200.0, 100.0, &Style::fill(Colour::WHITE));
//! c.circle(50.0, 50.0, 20.0, &Style::fill(Colour::RED), Some("heart"));
//! c.text(120.0, 55.0, "hello", &TextStyle::new(14.0));
//! assert!(c.to_svg().starts_with("<svg"));
//! assert_eq!(c.to_png(1.0).map(|p| p.len() > 100), Ok(true));
//! ```

use std::fmt::Write as _;
use std::path::Path;
use std::sync::{Arc, OnceLock};

use crate::base::error::{Error, Result};

/// The font every text is set in, shipped in `assets/fonts/` with its licence.
pub const FONT_FAMILY: &str = "DejaVu Sans";
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Colour(pub u8, pub u8, pub u8);

impl Colour {
    pub const BLACK: Colour = Colour(0, 0, 0);
    pub const WHITE: Colour = Colour(255, 255, 255);
    pub const RED: Colour = Colour(220, 30, 30);
    pub const GREY: Colour = Colour(150, 150, 150);
    pub const LIGHT_GREY: Colour = Colour(225, 225, 225);

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }

    /// The colour of hue `h` (degrees), saturation `s` and lightness `l` (both in [0, 1]).
    pub fn hsl(h: f64, s: f64, l: f64) -> Colour {
        let h = h.rem_euclid(360.0) / 60.0;
        let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
        let x = c * (1.0 - (h % 2.0 - 1.0).abs());
        let (r, g, b) = match h as u32 {
            0 => (c, x, 0.0),
            1 => (x, c, 0.0),
            2 => (0.0, c, x),
            3 => (0.0, x, c),
            4 => (x, 0.0, c),
            _ => (c, 0.0, x),
        };
        let m = l - c / 2.0;
        let to = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
        Colour(to(r), to(g), to(b))
    }
}

/// How a shape is stroked and filled.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    pub stroke: Option<Colour>,
    pub stroke_width: f64,
    pub fill: Option<Colour>,
    /// 0 (transparent) to 1.
    pub opacity: f64,
    /// Dash and gap lengths, for a dashed stroke.
    pub dash: Option<(f64, f64)>,
}

impl Style {
    /// A stroke of colour `c` and width `w`, no fill.
    pub fn stroke(c: Colour, w: f64) -> Style {
        Style {
            stroke: Some(c),
            stroke_width: w,
            fill: None,
            opacity: 1.0,
            dash: None,
        }
    }

    /// A fill of colour `c`, no stroke.
    pub fn fill(c: Colour) -> Style {
        Style {
            stroke: None,
            stroke_width: 0.0,
            fill: Some(c),
            opacity: 1.0,
            dash: None,
        }
    }

    pub fn with_fill(mut self, c: Colour) -> Style {
        self.fill = Some(c);
        self
    }

    pub fn with_opacity(mut self, o: f64) -> Style {
        self.opacity = o;
        self
    }

    pub fn dashed(mut self, dash: f64, gap: f64) -> Style {
        self.dash = Some((dash, gap));
        self
    }

    fn attrs(&self, out: &mut String) {
        match self.fill {
            Some(c) => {
                let _ = write!(out, r#" fill="{}""#, c.hex());
            }
            None => out.push_str(r#" fill="none""#),
        }
        if let Some(c) = self.stroke {
            let _ = write!(
                out,
                r#" stroke="{}" stroke-width="{}" stroke-linecap="round" stroke-linejoin="round""#,
                c.hex(),
                num(self.stroke_width)
            );
            if let Some((d, g)) = self.dash {
                let _ = write!(out, r#" stroke-dasharray="{} {}""#, num(d), num(g));
            }
        }
        if self.opacity < 1.0 {
            let _ = write!(out, r#" opacity="{}""#, num(self.opacity));
        }
    }
}

/// Where a text's anchor point is along its baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// How a text is set.
#[derive(Debug, Clone, PartialEq)]
pub struct TextStyle {
    pub size: f64,
    pub colour: Colour,
    pub anchor: Anchor,
    pub bold: bool,
    /// Degrees clockwise about the anchor point (−90 for a vertical axis label).
    pub rotate: f64,
}

impl TextStyle {
    /// Black, left-aligned, upright text of `size` pixels.
    pub fn new(size: f64) -> TextStyle {
        TextStyle {
            size,
            colour: Colour::BLACK,
            anchor: Anchor::Start,
            bold: false,
            rotate: 0.0,
        }
    }

    pub fn anchor(mut self, a: Anchor) -> TextStyle {
        self.anchor = a;
        self
    }

    pub fn colour(mut self, c: Colour) -> TextStyle {
        self.colour = c;
        self
    }

    pub fn bold(mut self) -> TextStyle {
        self.bold = true;
        self
    }

    pub fn rotate(mut self, degrees: f64) -> TextStyle {
        self.rotate = degrees;
        self
    }
}

/// A picture being drawn: a width and height in pixels and the SVG elements so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: f64,
    height: f64,
    defs: String,
    body: String,
    open_groups: usize,
}

/// A number as written into the SVG: three decimals, trailing zeros dropped.
fn num(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let mut s = format!("{v:.3}");
    while s.ends_with('0') {
        s.pop();
    }
    if s.ends_with('.') {
        s.pop();
    }
    if s == "-0" { "0".into() } else { s }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl Canvas {
    pub fn new(width: f64, height: f64) -> Canvas {
        Canvas {
            width,
            height,
            defs: String::new(),
            body: String::new(),
            open_groups: 0,
        }
    }

    pub fn width(&self) -> f64 {
        self.width
    }

    pub fn height(&self) -> f64 {
        self.height
    }

    /// Defines a rectangular clip region named `id`, for [`Canvas::begin_group`].
    pub fn clip_rect(&mut self, id: &str, x: f64, y: f64, w: f64, h: f64) {
        let _ = write!(
            self.defs,
            r#"<clipPath id="{}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            escape(id),
            num(x),
            num(y),
            num(w),
            num(h)
        );
    }

    /// Opens a group: `class` names what it holds (for tests and style sheets), `clip` a region
    /// from [`Canvas::clip_rect`]. Close it with [`Canvas::end_group`].
    pub fn begin_group(&mut self, class: Option<&str>, clip: Option<&str>) {
        self.body.push_str("<g");
        if let Some(c) = class {
            let _ = write!(self.body, r#" class="{}""#, escape(c));
        }
        if let Some(c) = clip {
            let _ = write!(self.body, r#" clip-path="url(#{})""#, escape(c));
        }
        self.body.push('>');
        self.open_groups += 1;
    }

    pub fn end_group(&mut self) {
        if self.open_groups > 0 {
            self.body.push_str("</g>");
            self.open_groups -= 1;
        }
    }

    fn element(&mut self, head: String, style: &Style, class: Option<&str>) {
        self.body.push_str(&head);
        if let Some(c) = class {
            let _ = write!(self.body, r#" class="{}""#, escape(c));
        }
        let mut attrs = String::new();
        style.attrs(&mut attrs);
        self.body.push_str(&attrs);
        self.body.push_str("/>");
    }

    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: &Style) {
        let head = format!(
            r#"<rect x="{}" y="{}" width="{}" height="{}""#,
            num(x),
            num(y),
            num(w),
            num(h)
        );
        self.element(head, style, None);
    }

    pub fn line(&mut self, (x1, y1): (f64, f64), (x2, y2): (f64, f64), style: &Style) {
        let head = format!(
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}""#,
            num(x1),
            num(y1),
            num(x2),
            num(y2)
        );
        self.element(head, style, None);
    }

    /// A circle; `class` labels it (the renderer marks hearts, mouths and points this way).
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, style: &Style, class: Option<&str>) {
        let head = format!(
            r#"<circle cx="{}" cy="{}" r="{}""#,
            num(cx),
            num(cy),
            num(r)
        );
        self.element(head, style, class);
    }

    fn points_attr(points: &[(f64, f64)]) -> String {
        let mut s = String::new();
        for (i, (x, y)) in points.iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            let _ = write!(s, "{},{}", num(*x), num(*y));
        }
        s
    }

    /// An open path through `points` (nothing for fewer than two).
    pub fn polyline(&mut self, points: &[(f64, f64)], style: &Style) {
        if points.len() < 2 {
            return;
        }
        let head = format!(r#"<polyline points="{}""#, Canvas::points_attr(points));
        self.element(head, style, None);
    }

    /// A closed shape through `points` (nothing for fewer than three).
    pub fn polygon(&mut self, points: &[(f64, f64)], style: &Style) {
        if points.len() < 3 {
            return;
        }
        let head = format!(r#"<polygon points="{}""#, Canvas::points_attr(points));
        self.element(head, style, None);
    }

    /// One line of text with its anchor at (x, y) on the baseline.
    pub fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle) {
        let anchor = match style.anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let _ = write!(
            self.body,
            r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{anchor}""#,
            num(x),
            num(y),
            num(style.size),
            style.colour.hex()
        );
        if style.bold {
            self.body.push_str(r#" font-weight="bold""#);
        }
        if style.rotate != 0.0 {
            let _ = write!(
                self.body,
                r#" transform="rotate({} {} {})""#,
                num(style.rotate),
                num(x),
                num(y)
            );
        }
        let _ = write!(self.body, ">{}</text>", escape(text));
    }

    /// The picture as an SVG document.
    pub fn to_svg(&self) -> String {
        let mut s = String::with_capacity(self.body.len() + 512);
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}, sans-serif">"#,
            w = num(self.width),
            h = num(self.height)
        );
        s.push('\n');
        if !self.defs.is_empty() {
            let _ = writeln!(s, "<defs>{}</defs>", self.defs);
        }
        s.push_str(&self.body);
        for _ in 0..self.open_groups {
            s.push_str("</g>");
        }
        s.push_str("\n</svg>\n");
        s
    }

    /// The picture rasterised at `scale` pixels per canvas pixel, as PNG bytes.
    pub fn to_png(&self, scale: f64) -> std::result::Result<Vec<u8>, String> {
        svg_to_png(&self.to_svg(), scale)
    }

    /// Writes the picture to `path` (atomically), as SVG or PNG by its extension.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = match ImageFormat::of(path)? {
            ImageFormat::Svg => self.to_svg().into_bytes(),
            ImageFormat::Png => self.to_png(1.0).map_err(|e| {
                Error::Usage(format!("{}: cannot draw the PNG: {e}", path.display()))
            })?,
        };
        crate::io::output::write_atomic(path, &bytes)
    }
}

/// The picture formats files can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

impl ImageFormat {
    /// The format a file name asks for: `.svg` or `.png`, else an error naming the file.
    pub fn of(path: &Path) -> Result<ImageFormat> {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref()
        {
            Some("svg") => Ok(ImageFormat::Svg),
            Some("png") => Ok(ImageFormat::Png),
            _ => Err(Error::Usage(format!(
                "{}: name a picture file ending in .svg or .png",
                path.display()
            ))),
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Svg => "svg",
            ImageFormat::Png => "png",
        }
    }
}

fn options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family(FONT_FAMILY);
        resvg::usvg::Options {
            font_family: FONT_FAMILY.into(),
            fontdb: Arc::new(db),
            ..Default::default()
        }
    })
}

/// A text of a picture and the box it covers, in canvas pixels, as the PNG sets it (the SVG text
/// box: the advance of its glyphs, the font's ascent to its descent).
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    pub text: String,
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
}

impl TextBox {
    /// Whether the two boxes share more than `slack` pixels each way.
    pub fn overlaps(&self, other: &TextBox, slack: f64) -> bool {
        self.left + slack < other.right
            && other.left + slack < self.right
            && self.top + slack < other.bottom
            && other.top + slack < self.bottom
    }
}

/// Every text of an SVG document with the box it covers, laid out with the built-in font
/// exactly as [`svg_to_png`] draws it (rotations included).
pub fn text_boxes(svg: &str) -> std::result::Result<Vec<TextBox>, String> {
    fn walk(group: &resvg::usvg::Group, out: &mut Vec<TextBox>) {
        for node in group.children() {
            match node {
                resvg::usvg::Node::Group(g) => walk(g, out),
                resvg::usvg::Node::Text(t) => {
                    let b = t.abs_bounding_box();
                    out.push(TextBox {
                        text: t.chunks().iter().map(|c| c.text()).collect(),
                        left: f64::from(b.left()),
                        top: f64::from(b.top()),
                        right: f64::from(b.right()),
                        bottom: f64::from(b.bottom()),
                    });
                }
                _ => {}
            }
        }
    }
    let tree = resvg::usvg::Tree::from_str(svg, options()).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    walk(tree.root(), &mut out);
    Ok(out)
}

/// The width in pixels of `text` set in `style` with the built-in font, as [`svg_to_png`]
/// draws it: what a layout measures to keep labels apart and inside the picture.
pub fn text_width(text: &str, style: &TextStyle) -> f64 {
    if text.trim().is_empty() {
        return 0.0;
    }
    let mut c = Canvas::new(1.0, 1.0);
    c.text(
        0.0,
        0.0,
        text,
        &TextStyle {
            rotate: 0.0,
            ..style.clone()
        },
    );
    text_boxes(&c.to_svg())
        .ok()
        .and_then(|b| b.first().map(|b| b.right - b.left))
        // The font cannot be read (it is built in, so this does not happen): a wide guess.
        .unwrap_or(0.62 * style.size * text.chars().count() as f64)
}

/// The longest start of `text` (whole words where it can) that fits in `width` pixels set in
/// `style`, with "…" if it had to be cut.
pub fn fit_text(text: &str, style: &TextStyle, width: f64) -> String {
    if text_width(text, style) <= width {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let head: String = chars[..mid].iter().collect::<String>() + "…";
        if text_width(&head, style) <= width {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    let head: String = chars[..lo].iter().collect();
    let head = match head.rfind(' ') {
        Some(k) if k > head.len() / 2 => head[..k].trim_end().to_string(),
        _ => head,
    };
    format!("{}…", head.trim_end_matches([',', ':', ';', '·', ' ']))
}

/// Rasterises an SVG document at `scale`, on its own background (transparent where it draws
/// nothing), to PNG bytes.
pub fn svg_to_png(svg: &str, scale: f64) -> std::result::Result<Vec<u8>, String> {
    let tree = resvg::usvg::Tree::from_str(svg, options()).map_err(|e| e.to_string())?;
    let size = tree.size();
    let w = (f64::from(size.width()) * scale).ceil().max(1.0) as u32;
    let h = (f64::from(size.height()) * scale).ceil().max(1.0) as u32;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h)
        .ok_or_else(|| format!("a picture of {w} × {h} pixels is too large"))?;
    let s = scale as f32;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(2.5), "2.5");
        assert_eq!(num(1.23456), "1.235");
    }

    #[test]
    fn text_is_drawn_with_the_built_in_font() {
        // A canvas with text draws dark pixels where there is no other shape.
        let mut c = Canvas::new(120.0, 40.0);
        c.rect(0.0, 0.0, 120.0, 40.0, &Style::fill(Colour::WHITE));
        c.text(10.0, 30.0, "Sticky", &TextStyle::new(24.0));
        let png = c.to_png(1.0).expect("png");
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).expect("decode");
        let dark = pixmap
            .pixels()
            .iter()
            .filter(|p| p.red() < 100 && p.green() < 100)
            .count();
        assert!(dark > 100, "only {dark} dark pixels: no text drawn");
    }

    #[test]
    fn hsl_primaries() {
        assert_eq!(Colour::hsl(0.0, 1.0, 0.5), Colour(255, 0, 0));
        assert_eq!(Colour::hsl(120.0, 1.0, 0.5), Colour(0, 255, 0));
        assert_eq!(Colour::hsl(240.0, 1.0, 0.5), Colour(0, 0, 255));
    }
}
