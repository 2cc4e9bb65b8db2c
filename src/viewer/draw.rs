//! The world drawn in the window as `render` draws it ([`crate::pictures::render`]: the same
//! sizes, colours and order), on the tiled torus so that panning wraps at the seams: each
//! segment a line, each point a disc that grows with its stickiness, the mouth an open circle,
//! the heart a red disc, one colour per type; sensors and trails on a toggle. The hearts are
//! drawn last, over every body, so that every heart shows.
//!
//! Bodies go into one triangle mesh (10,000 creatures are about a million triangles): far
//! cheaper per frame than one egui shape per line and disc.

use std::collections::HashSet;

use eframe::egui::{self, Color32, Mesh, Pos2, Shape, Stroke};
use glam::DVec2;

use crate::base::torus::Torus;
use crate::evolution::sensing::sensor_centre_unwrapped;
use crate::pictures::canvas::Colour;
use crate::pictures::palette::type_colour;
use crate::pictures::render::{
    HEART_RADIUS, MOUTH_RADIUS, POINT_SLIPPERY, POINT_STICKY, SEGMENT_WIDTH,
};
use crate::pictures::scene::Scene;
use crate::viewer::camera::{Camera, Screen, tile_offsets};
use crate::viewer::session::Trails;

/// What to draw besides the bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Layers {
    pub sensors: bool,
    pub trails: bool,
}

pub fn colour32(c: Colour) -> Color32 {
    Color32::from_rgb(c.0, c.1, c.2)
}

pub const BACKGROUND: Color32 = Color32::WHITE;
pub const HEART: Color32 = Color32::from_rgb(Colour::RED.0, Colour::RED.1, Colour::RED.2);
const SEAM: Color32 = Color32::from_rgb(200, 200, 200);

/// Triangles, in screen points.
struct Painter {
    mesh: Mesh,
}

impl Painter {
    fn vertex(&mut self, p: DVec2, c: Color32) -> u32 {
        let i = self.mesh.vertices.len() as u32;
        self.mesh
            .colored_vertex(Pos2::new(p.x as f32, p.y as f32), c);
        i
    }

    fn line(&mut self, a: DVec2, b: DVec2, width: f64, c: Color32) {
        let d = b - a;
        let len = d.length();
        if len == 0.0 {
            return;
        }
        let n = DVec2::new(-d.y, d.x) * (0.5 * width / len);
        let i = self.vertex(a + n, c);
        self.vertex(b + n, c);
        self.vertex(b - n, c);
        self.vertex(a - n, c);
        self.mesh.add_triangle(i, i + 1, i + 2);
        self.mesh.add_triangle(i, i + 2, i + 3);
    }

    fn disc(&mut self, centre: DVec2, r: f64, c: Color32) {
        let sides = (r * 1.5).clamp(6.0, 24.0) as u32;
        let i = self.vertex(centre, c);
        for k in 0..sides {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
            self.vertex(centre + DVec2::new(a.cos(), a.sin()) * r, c);
        }
        for k in 0..sides {
            self.mesh
                .add_triangle(i, i + 1 + k, i + 1 + (k + 1) % sides);
        }
    }

    fn ring(&mut self, centre: DVec2, r: f64, width: f64, c: Color32) {
        let sides = (r * 1.5).clamp(8.0, 48.0) as u32;
        let at = |k: u32, rr: f64| {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
            centre + DVec2::new(a.cos(), a.sin()) * rr
        };
        let (inner, outer) = ((r - width * 0.5).max(0.0), r + width * 0.5);
        let i = self.mesh.vertices.len() as u32;
        for k in 0..sides {
            self.vertex(at(k, inner), c);
            self.vertex(at(k, outer), c);
        }
        for k in 0..sides {
            let (a, b) = (i + 2 * k, i + 2 * ((k + 1) % sides));
            self.mesh.add_triangle(a, a + 1, b + 1);
            self.mesh.add_triangle(a, b + 1, b);
        }
    }
}

/// Draws `scene` into `rect` as `camera` sees it; `selected` gets a ring.
pub fn draw_world(
    painter: &egui::Painter,
    rect: egui::Rect,
    scene: &Scene,
    camera: &Camera,
    layers: Layers,
    trails: &Trails,
    selected: Option<u64>,
) {
    let torus: Torus = scene.torus;
    let screen = Screen {
        min: DVec2::new(f64::from(rect.min.x), f64::from(rect.min.y)),
        size: DVec2::new(f64::from(rect.width()), f64::from(rect.height())),
    };
    painter.rect_filled(rect, 0.0, BACKGROUND);
    let s = camera.scale(&torus, &screen);
    let view = camera.visible(&torus, &screen);
    let px = |p: DVec2| camera.to_screen(p, &torus, &screen);

    // The seams: where the world repeats.
    for off in tile_offsets(DVec2::ZERO, DVec2::ZERO, view, &torus) {
        let a = px(off);
        let stroke = Stroke::new(1.0, SEAM);
        painter.line_segment(
            [
                Pos2::new(a.x as f32, view_top(&screen)),
                Pos2::new(a.x as f32, view_bottom(&screen)),
            ],
            stroke,
        );
        painter.line_segment(
            [
                Pos2::new(screen.min.x as f32, a.y as f32),
                Pos2::new((screen.min.x + screen.size.x) as f32, a.y as f32),
            ],
            stroke,
        );
    }

    // Marks stay visible when zoomed out: a heart is at least 1.5 points across.
    let marks = (1.5 / (HEART_RADIUS * s)).max(1.0);
    let m = s * marks;
    let line_width = (SEGMENT_WIDTH * s).max(1.0);
    let food: HashSet<u32> = scene
        .types
        .keys()
        .copied()
        .filter(|&t| scene.is_food(t))
        .collect();

    let mut p = Painter {
        mesh: Mesh::default(),
    };
    let mut hearts: Vec<DVec2> = Vec::new();
    let mut mouths: Vec<DVec2> = Vec::new();
    let mut chosen: Vec<DVec2> = Vec::new();
    for c in &scene.creatures {
        let points = c.unwrapped(&torus);
        if points.is_empty() {
            continue;
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for &q in &points {
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let reach = if layers.sensors {
            c.sensors
                .iter()
                .map(|x| x.sensor.distance.abs() + x.sensor.radius)
                .fold(1.0, f64::max)
        } else {
            1.0
        };
        let pad = DVec2::splat(reach);
        let colour = colour32(type_colour(c.species, food.contains(&c.species)));
        let trail: Vec<DVec2> = if layers.trails {
            unwrapped_trail(trails, c.id, points[c.heart.min(points.len() - 1)], &torus)
        } else {
            Vec::new()
        };
        for off in tile_offsets(lo - pad, hi + pad, view, &torus) {
            let at = |q: DVec2| px(q + off);
            if layers.trails {
                let faint = colour.gamma_multiply(0.45);
                for w in trail.windows(2) {
                    p.line(at(w[0]), at(w[1]), (0.08 * s).max(1.0), faint);
                }
            }
            if layers.sensors {
                for x in c.sensors.iter().filter(|x| x.live()) {
                    let Some(&(a, b)) = c.segments.get(x.segment) else {
                        continue;
                    };
                    let (Some(&pa), Some(&pb)) = (points.get(a), points.get(b)) else {
                        continue;
                    };
                    let Some(centre) = sensor_centre_unwrapped(&x.sensor, pa, pb, &torus) else {
                        continue;
                    };
                    let faint = colour.gamma_multiply(0.6);
                    p.line(at((pa + pb) * 0.5), at(centre), (0.04 * s).max(1.0), faint);
                    p.ring(at(centre), x.sensor.radius * s, (0.05 * s).max(1.0), faint);
                }
            }
            for &(a, b) in &c.segments {
                if let (Some(&pa), Some(&pb)) = (points.get(a), points.get(b)) {
                    p.line(at(pa), at(pb), line_width, colour);
                }
            }
            for (i, &q) in points.iter().enumerate() {
                if i == c.heart || Some(i) == c.mouth {
                    continue;
                }
                let f = c.friction.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
                let r = (POINT_SLIPPERY + (POINT_STICKY - POINT_SLIPPERY) * f) * m;
                if r >= 0.5 {
                    p.disc(at(q), r, colour);
                }
            }
            if let Some(&q) = c.mouth.and_then(|k| points.get(k)) {
                mouths.push(at(q));
            }
            if let Some(&q) = points.get(c.heart) {
                hearts.push(at(q));
                if selected == Some(c.id) {
                    chosen.push(at(q));
                }
            }
        }
    }
    for &q in &mouths {
        p.disc(q, MOUTH_RADIUS * m, Color32::BLACK);
        p.disc(q, (MOUTH_RADIUS - 0.09) * m, Color32::WHITE);
    }
    for &q in &hearts {
        p.disc(q, HEART_RADIUS * m, HEART);
    }
    for &q in &chosen {
        p.ring(q, (1.6 * m).max(10.0), 2.5, Color32::from_rgb(255, 170, 0));
    }
    painter.add(Shape::mesh(p.mesh));
}

fn view_top(screen: &Screen) -> f32 {
    screen.min.y as f32
}

fn view_bottom(screen: &Screen) -> f32 {
    (screen.min.y + screen.size.y) as f32
}

/// Creature `id`'s trail unwrapped backwards from its heart `now` (unwrapped as the body is), so
/// that it joins the body on the same side of the seam.
fn unwrapped_trail(trails: &Trails, id: u64, now: DVec2, torus: &Torus) -> Vec<DVec2> {
    let Some(path) = trails.paths.get(&id) else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(path.len() + 1);
    let mut last = now;
    out.push(now);
    for &q in path.iter().rev() {
        let next = last + torus.minimum_image(q - last);
        out.push(next);
        last = next;
    }
    out
}
