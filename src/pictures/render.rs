//! Drawing a world as the paper draws it (its Figures 1 and 3): each segment a line, each point
//! a disc whose size grows with its stickiness (f_i), the mouth an open circle, the heart a red
//! disc, one colour per type ([`crate::pictures::palette`]); optionally each live sensor (radius and
//! strength not 0) as a dashed circle where it looks (with one smaller ring inside for each
//! further target it drives), and each heart's recent trail. A body that straddles the torus seam is drawn
//! whole on both sides, clipped to the world. World y points up, as in the paper.
//!
//! In the SVG every creature is one `<g class="creature">` (holding its copies across the seam),
//! so a picture can be checked by counting them.

use glam::DVec2;

use crate::base::torus::Torus;
use crate::evolution::sensing::sensor_centre_unwrapped;
use crate::pictures::canvas::{Anchor, Canvas, Colour, Style, TextStyle};
use crate::pictures::palette::type_colour;
use crate::pictures::scene::{Scene, SceneCreature};

/// How much smaller each further target's ring is than the sensor's circle (a fraction of its
/// radius).
const SENSOR_RING_STEP: f64 = 0.15;

/// What a snapshot shows and how large.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Pixels per world unit.
    pub scale: f64,
    /// Draw each sensor where it looks.
    pub sensors: bool,
    /// Draw the trails in [`Scene::trails`].
    pub trails: bool,
    /// A line under the world: step, creatures, types.
    pub caption: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            scale: 12.0,
            sensors: false,
            trails: true,
            caption: true,
        }
    }
}

/// Sizes in world units (the live viewer draws with them too).
pub const SEGMENT_WIDTH: f64 = 0.16;
pub const POINT_SLIPPERY: f64 = 0.16;
pub const POINT_STICKY: f64 = 0.42;
pub const HEART_RADIUS: f64 = 0.3;
pub const MOUTH_RADIUS: f64 = 0.34;
const CAPTION: f64 = 24.0;

/// The offsets at which a shape spanning `lo..hi` must be drawn again to show what lies past
/// the seam.
fn copies(lo: DVec2, hi: DVec2, torus: &Torus) -> Vec<DVec2> {
    let mut xs = vec![0.0];
    if lo.x < 0.0 {
        xs.push(torus.width);
    }
    if hi.x > torus.width {
        xs.push(-torus.width);
    }
    let mut ys = vec![0.0];
    if lo.y < 0.0 {
        ys.push(torus.height);
    }
    if hi.y > torus.height {
        ys.push(-torus.height);
    }
    xs.iter()
        .flat_map(|&x| ys.iter().map(move |&y| DVec2::new(x, y)))
        .collect()
}

/// Maps world coordinates to pixels.
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub scale: f64,
    /// Size of points, hearts and mouths relative to the world's (1 in a snapshot).
    pub marks: f64,
    pub origin: (f64, f64),
    /// The world height (y is flipped).
    pub height: f64,
}

impl View {
    pub fn px(&self, p: DVec2) -> (f64, f64) {
        (
            self.origin.0 + p.x * self.scale,
            self.origin.1 + (self.height - p.y) * self.scale,
        )
    }
}

/// Draws one body, its points given in world coordinates (already unwrapped), onto `canvas`.
/// Used by the snapshot and by the gallery.
pub fn draw_body(
    canvas: &mut Canvas,
    view: &View,
    c: &SceneCreature,
    points: &[DVec2],
    colour: Colour,
    sensors: bool,
    torus: &Torus,
) {
    let s = view.scale;
    let m = view.scale * view.marks;
    if sensors {
        for x in c.sensors.iter().filter(|x| x.live()) {
            let Some(&(a, b)) = c.segments.get(x.segment) else {
                continue;
            };
            let (Some(&pa), Some(&pb)) = (points.get(a), points.get(b)) else {
                continue;
            };
            let Some(centre) = sensor_centre_unwrapped(&x.sensor, pa, pb, torus) else {
                continue;
            };
            let mid = (pa + pb) * 0.5;
            let thin = Style::stroke(colour, 0.04 * s).with_opacity(0.6);
            canvas.line(view.px(mid), view.px(centre), &thin);
            let (cx, cy) = view.px(centre);
            let ring = Style::stroke(colour, 0.05 * s)
                .dashed(0.25 * s, 0.2 * s)
                .with_opacity(0.7);
            canvas.circle(cx, cy, x.sensor.radius * s, &ring, Some("sensor"));
            // A sensor that drives more than one target gets one inner ring per further target.
            let targets = x.sensor.drives().filter(|m| m.strength != 0.0).count();
            for i in 1..targets {
                let r = x.sensor.radius * (1.0 - SENSOR_RING_STEP * i as f64);
                canvas.circle(cx, cy, r * s, &ring, Some("sensor-target"));
            }
        }
    }
    let line = Style::stroke(colour, SEGMENT_WIDTH * s);
    for &(a, b) in &c.segments {
        if let (Some(&pa), Some(&pb)) = (points.get(a), points.get(b)) {
            canvas.line(view.px(pa), view.px(pb), &line);
        }
    }
    for (i, &p) in points.iter().enumerate() {
        if i == c.heart {
            continue;
        }
        let f = c.friction.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        let r = POINT_SLIPPERY + (POINT_STICKY - POINT_SLIPPERY) * f;
        let (x, y) = view.px(p);
        canvas.circle(x, y, r * m, &Style::fill(colour), Some("point"));
    }
    if let Some(&p) = points.get(c.heart) {
        let (x, y) = view.px(p);
        canvas.circle(
            x,
            y,
            HEART_RADIUS * m,
            &Style::fill(Colour::RED),
            Some("heart"),
        );
    }
    if let Some(mouth) = c.mouth
        && let Some(&p) = points.get(mouth)
    {
        let (x, y) = view.px(p);
        canvas.circle(
            x,
            y,
            MOUTH_RADIUS * m,
            &Style::stroke(Colour::BLACK, 0.09 * m).with_fill(Colour::WHITE),
            Some("mouth"),
        );
    }
}

/// Draws `scene` as a picture.
pub fn draw_scene(scene: &Scene, options: &RenderOptions) -> Canvas {
    let torus = scene.torus;
    let s = options.scale;
    let (w, h) = (torus.width * s, torus.height * s);
    let mut canvas = Canvas::new(w, h + if options.caption { CAPTION } else { 0.0 });
    canvas.rect(
        0.0,
        0.0,
        canvas.width(),
        canvas.height(),
        &Style::fill(Colour::WHITE),
    );
    canvas.clip_rect("world", 0.0, 0.0, w, h);
    let view = View {
        scale: s,
        marks: 1.0,
        origin: (0.0, 0.0),
        height: torus.height,
    };
    canvas.begin_group(Some("world"), Some("world"));
    if options.trails {
        canvas.begin_group(Some("trails"), None);
        for t in &scene.trails {
            let colour = type_colour(t.species, scene.is_food(t.species));
            let style = Style::stroke(colour, 0.1 * s).with_opacity(0.55);
            // Break the path where it jumps across the seam, and draw both ends.
            let mut piece: Vec<(f64, f64)> = Vec::new();
            for pair in t.path.windows(2) {
                let d = pair[1] - pair[0];
                if piece.is_empty() {
                    piece.push(view.px(pair[0]));
                }
                if d.x.abs() > torus.width / 2.0 || d.y.abs() > torus.height / 2.0 {
                    let jump = torus.minimum_image(d);
                    piece.push(view.px(pair[0] + jump));
                    canvas.polyline(&piece, &style);
                    piece = vec![view.px(pair[1] - jump), view.px(pair[1])];
                } else {
                    piece.push(view.px(pair[1]));
                }
            }
            canvas.polyline(&piece, &style);
        }
        canvas.end_group();
    }
    for c in &scene.creatures {
        let colour = type_colour(c.species, scene.is_food(c.species));
        let points = c.unwrapped(&torus);
        let (lo, hi) = points.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        // Sensors reach past the body.
        let reach = if options.sensors {
            c.sensors
                .iter()
                .filter(|x| x.live())
                .map(|x| x.sensor.distance + x.sensor.radius)
                .fold(0.0, f64::max)
        } else {
            0.0
        } + POINT_STICKY;
        canvas.begin_group(Some("creature"), None);
        for offset in copies(lo - reach, hi + reach, &torus) {
            let shifted: Vec<DVec2> = points.iter().map(|&p| p + offset).collect();
            draw_body(
                &mut canvas,
                &view,
                c,
                &shifted,
                colour,
                options.sensors,
                &torus,
            );
        }
        canvas.end_group();
    }
    canvas.end_group();
    canvas.rect(0.0, 0.0, w, h, &Style::stroke(Colour::GREY, 1.0));
    if options.caption {
        let live: std::collections::BTreeSet<u32> =
            scene.creatures.iter().map(|c| c.species).collect();
        let text = format!(
            "step {}   ·   {} creatures   ·   {} types alive   ·   world {} × {}",
            scene.step,
            scene.creatures.len(),
            live.len(),
            torus.width,
            torus.height
        );
        canvas.text(
            w / 2.0,
            h + CAPTION - 7.0,
            &text,
            &TextStyle::new(13.0).anchor(Anchor::Middle),
        );
    }
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_across_the_seam_is_drawn_on_both_sides() {
        let t = Torus::default();
        assert_eq!(
            copies(DVec2::new(1.0, 1.0), DVec2::new(5.0, 5.0), &t).len(),
            1
        );
        assert_eq!(
            copies(DVec2::new(-1.0, 1.0), DVec2::new(2.0, 5.0), &t),
            vec![DVec2::ZERO, DVec2::new(70.0, 0.0)]
        );
        assert_eq!(
            copies(DVec2::new(68.0, 51.0), DVec2::new(71.0, 53.0), &t).len(),
            4
        );
    }
}
