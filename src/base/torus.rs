//! The world: a rectangle with toroidal wrap, no gravity, no ground.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::base::bounds::positive;

/// World size. Every point is kept in `[0, width) × [0, height)`; every vector between two points
/// is taken by the minimum-image rule, so the world has no edges for anything.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Torus {
    /// Width; the original program's is 70.
    #[serde(deserialize_with = "positive")]
    pub width: f64,
    /// Height; the original program's is 70 · 960/1280 = 52.5.
    #[serde(deserialize_with = "positive")]
    pub height: f64,
}

impl Default for Torus {
    fn default() -> Self {
        Self {
            width: 70.0,
            height: 52.5,
        }
    }
}

impl Torus {
    /// The shortest vector equivalent to `d` on the torus (each component in `[-size/2, size/2]`).
    /// Assumes `|d|` is less than 1.5 world sizes, which holds for any vector between two points
    /// that are each inside the world.
    #[inline]
    pub fn minimum_image(&self, d: DVec2) -> DVec2 {
        DVec2::new(
            min_image_1d(d.x, self.width),
            min_image_1d(d.y, self.height),
        )
    }

    /// `p` wrapped into `[0, width) × [0, height)`.
    #[inline]
    pub fn wrap(&self, p: DVec2) -> DVec2 {
        DVec2::new(wrap_1d(p.x, self.width), wrap_1d(p.y, self.height))
    }

    /// How far a point may move in one step before the stability guard calls it a runaway: a
    /// quarter of the shorter side (beyond it the minimum-image rule no longer holds for its
    /// segments).
    #[inline]
    pub fn runaway_distance(&self) -> f64 {
        0.25 * self.width.min(self.height)
    }

    /// The area, for densities.
    pub fn area(&self) -> f64 {
        self.width * self.height
    }
}

#[inline]
fn min_image_1d(d: f64, size: f64) -> f64 {
    let half = 0.5 * size;
    if d > half {
        d - size
    } else if d < -half {
        d + size
    } else {
        d
    }
}

#[inline]
fn wrap_1d(x: f64, size: f64) -> f64 {
    if (0.0..size).contains(&x) {
        return x;
    }
    let r = x.rem_euclid(size);
    // rem_euclid of a tiny negative number rounds up to `size` itself.
    if r >= size { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_points_inside() {
        let t = Torus::default();
        assert_eq!(t.wrap(DVec2::new(-1e-18, 52.5)), DVec2::new(0.0, 0.0));
        assert_eq!(t.wrap(DVec2::new(70.5, -0.5)), DVec2::new(0.5, 52.0));
        assert_eq!(t.wrap(DVec2::new(-140.25, 105.25)).x, 69.75);
    }

    #[test]
    fn minimum_image_crosses_the_seam() {
        let t = Torus::default();
        let d = t.minimum_image(DVec2::new(69.5, -52.0) - DVec2::new(0.5, 0.0));
        assert!(
            (d.x + 1.0).abs() < 1e-12 && (d.y - 0.5).abs() < 1e-12,
            "{d}"
        );
    }
}
