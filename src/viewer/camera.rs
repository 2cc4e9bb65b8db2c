//! Where the window looks: a centre in world units (unbounded, so that panning across the seam
//! of the torus goes on smoothly) and a zoom relative to the whole world fitting the panel.
//! World y points up, as in the paper and in `render`.

use glam::DVec2;

use crate::base::torus::Torus;

/// A rectangle on screen, in the window's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screen {
    pub min: DVec2,
    pub size: DVec2,
}

impl Screen {
    pub fn centre(&self) -> DVec2 {
        self.min + self.size * 0.5
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub centre: DVec2,
    /// 1: the whole world fits the panel.
    pub zoom: f64,
}

impl Camera {
    /// The whole world, centred.
    pub fn fit(torus: &Torus) -> Camera {
        Camera {
            centre: DVec2::new(torus.width, torus.height) * 0.5,
            zoom: 1.0,
        }
    }

    /// Screen points per world unit.
    pub fn scale(&self, torus: &Torus, screen: &Screen) -> f64 {
        let fit = (screen.size.x / torus.width).min(screen.size.y / torus.height);
        fit * self.zoom
    }

    pub fn to_screen(&self, p: DVec2, torus: &Torus, screen: &Screen) -> DVec2 {
        let s = self.scale(torus, screen);
        let d = (p - self.centre) * s;
        screen.centre() + DVec2::new(d.x, -d.y)
    }

    /// The world point under a screen point, not wrapped.
    pub fn to_world(&self, q: DVec2, torus: &Torus, screen: &Screen) -> DVec2 {
        let s = self.scale(torus, screen);
        let d = q - screen.centre();
        self.centre + DVec2::new(d.x, -d.y) / s
    }

    /// The world rectangle the screen shows (lower-left, upper-right), not wrapped.
    pub fn visible(&self, torus: &Torus, screen: &Screen) -> (DVec2, DVec2) {
        let a = self.to_world(screen.min, torus, screen);
        let b = self.to_world(screen.min + screen.size, torus, screen);
        (a.min(b), a.max(b))
    }

    /// Moves by a drag of `delta` screen points.
    pub fn pan(&mut self, delta: DVec2, torus: &Torus, screen: &Screen) {
        let s = self.scale(torus, screen);
        self.centre -= DVec2::new(delta.x, -delta.y) / s;
    }

    /// Zooms by `factor` about the screen point `at` (the world point under it stays put).
    pub fn zoom_about(&mut self, factor: f64, at: DVec2, torus: &Torus, screen: &Screen) {
        let before = self.to_world(at, torus, screen);
        self.zoom = (self.zoom * factor).clamp(0.25, 200.0);
        let after = self.to_world(at, torus, screen);
        self.centre += before - after;
    }

    /// Centres on `p` (wrapped), choosing the copy of it nearest the current centre, so that
    /// following a creature across the seam does not jump.
    pub fn follow(&mut self, p: DVec2, torus: &Torus) {
        self.centre += torus.minimum_image(p - self.centre);
    }
}

/// The offsets (multiples of the world's size) at which a shape spanning `lo..hi` appears in the
/// visible rectangle `view` of the tiled torus.
pub fn tile_offsets(lo: DVec2, hi: DVec2, view: (DVec2, DVec2), torus: &Torus) -> Vec<DVec2> {
    let range = |lo: f64, hi: f64, vlo: f64, vhi: f64, size: f64| {
        let first = ((vlo - hi) / size).ceil() as i64;
        let last = ((vhi - lo) / size).floor() as i64;
        first..=last
    };
    let xs = range(lo.x, hi.x, view.0.x, view.1.x, torus.width);
    let ys = range(lo.y, hi.y, view.0.y, view.1.y, torus.height);
    let mut out = Vec::new();
    for i in xs {
        for j in ys.clone() {
            out.push(DVec2::new(i as f64 * torus.width, j as f64 * torus.height));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Torus, Screen) {
        (
            Torus {
                width: 70.0,
                height: 52.5,
            },
            Screen {
                min: DVec2::new(10.0, 20.0),
                size: DVec2::new(700.0, 600.0),
            },
        )
    }

    #[test]
    fn screen_and_world_are_inverse_and_y_points_up() {
        let (torus, screen) = setup();
        let mut cam = Camera::fit(&torus);
        cam.zoom_about(3.0, DVec2::new(100.0, 100.0), &torus, &screen);
        let p = DVec2::new(12.5, 40.0);
        let q = cam.to_screen(p, &torus, &screen);
        assert!((cam.to_world(q, &torus, &screen) - p).length() < 1e-9);
        let higher = cam.to_screen(p + DVec2::Y, &torus, &screen);
        assert!(higher.y < q.y);
        // Fitted, the world's corners are inside the screen and one side touches it.
        let fit = Camera::fit(&torus);
        let a = fit.to_screen(DVec2::ZERO, &torus, &screen);
        let b = fit.to_screen(DVec2::new(70.0, 52.5), &torus, &screen);
        assert!((b.x - a.x - 700.0).abs() < 1e-9, "{a} {b}");
        assert!(a.y <= 620.0 && b.y >= 20.0);
    }

    #[test]
    fn a_shape_across_the_seam_shows_on_both_sides() {
        let (torus, _) = setup();
        let view = (DVec2::new(0.0, 0.0), DVec2::new(70.0, 52.5));
        // A body from x = 68 to 72 (past the seam): drawn at offset 0 and at −70.
        let offsets = tile_offsets(DVec2::new(68.0, 10.0), DVec2::new(72.0, 12.0), view, &torus);
        assert_eq!(offsets.len(), 2, "{offsets:?}");
        assert!(offsets.contains(&DVec2::ZERO) && offsets.contains(&DVec2::new(-70.0, 0.0)));
        // Well inside: once.
        assert_eq!(
            tile_offsets(DVec2::new(30.0, 10.0), DVec2::new(32.0, 12.0), view, &torus).len(),
            1
        );
    }

    #[test]
    fn following_across_the_seam_does_not_jump() {
        let (torus, _) = setup();
        let mut cam = Camera::fit(&torus);
        cam.centre = DVec2::new(69.5, 10.0);
        cam.follow(DVec2::new(0.5, 10.0), &torus);
        assert!((cam.centre - DVec2::new(70.5, 10.0)).length() < 1e-9);
    }
}
