//! Stage 4, grid rebuild: uniform grids over the torus, so that capture and sensing look only at
//! nearby cells (no O(n²) pass anywhere in a step).
//!
//! - [`CaptureGrid`]: every heart, in cells at least the heart radius wide. A mouth looks at the
//!   3 × 3 cells around it (more rings only if something moved further than a cell in one step).
//! - [`SensingGrids`]: every heart and every mouth, in cells at least the largest sensor radius
//!   wide; a sensor looks at the 3 × 3 cells around its centre.
//!
//! See [`PointGrid`] for how cells are sized in sparse worlds.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::body::{Creature, Heart, Mouth, PointMass, PointOf, Sensor};
use crate::schedule::{SimulationStep, StickyFeetSystems};
use crate::torus::Torus;

const PLACEHOLDER: GridEntry = GridEntry {
    creature: Entity::PLACEHOLDER,
    id: 0,
    position: DVec2::ZERO,
    previous: DVec2::ZERO,
};

/// One organ (heart or mouth) in a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridEntry {
    pub creature: Entity,
    /// [`Creature::id`] of its creature.
    pub id: u64,
    pub position: DVec2,
    pub previous: DVec2,
}

/// A uniform grid over the torus holding points, rebuilt by a counting sort into buffers that
/// keep their capacity.
///
/// Cells are at least the query radius wide, so a query looks at the 3 × 3 cells around its
/// point. In a sparse world they are coarsened to about four cells per entry (with heart-radius
/// cells the original's 70 × 52.5 world would have 14,700 cells for 100 hearts, and clearing
/// them would cost more than the lookups save); in a dense one they stay at the radius.
#[derive(Debug, Clone, Default)]
pub struct PointGrid {
    cell: DVec2,
    nx: usize,
    ny: usize,
    /// The first entry of every cell, and one past the last.
    starts: Vec<u32>,
    cursors: Vec<u32>,
    entries: Vec<GridEntry>,
    staging: Vec<(u32, GridEntry)>,
}

impl PointGrid {
    /// Cells at least `radius` wide in both directions, and no more than about four per
    /// `expected` entry.
    pub fn configure(&mut self, torus: &Torus, radius: f64, expected: usize) {
        let spacing = (torus.area() / (4 * expected.max(1)) as f64).sqrt();
        let min_cell = if radius.is_finite() && radius > 0.0 {
            radius.max(spacing)
        } else {
            spacing
        };
        self.nx = ((torus.width / min_cell).floor() as usize).clamp(1, 1 << 14);
        self.ny = ((torus.height / min_cell).floor() as usize).clamp(1, 1 << 14);
        self.cell = DVec2::new(torus.width / self.nx as f64, torus.height / self.ny as f64);
    }

    /// Cell width and height.
    pub fn cell_size(&self) -> DVec2 {
        self.cell
    }

    #[inline]
    fn cell_coords(&self, p: DVec2) -> (usize, usize) {
        let cx = ((p.x / self.cell.x) as usize).min(self.nx - 1);
        let cy = ((p.y / self.cell.y) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// Replaces the contents with `items` (positions inside the torus). Entries of one cell keep
    /// their order in `items`.
    pub fn rebuild(&mut self, items: impl IntoIterator<Item = GridEntry>) {
        let cells = self.nx * self.ny;
        let mut staging = std::mem::take(&mut self.staging);
        staging.clear();
        staging.extend(items.into_iter().map(|e| {
            let (cx, cy) = self.cell_coords(e.position);
            ((cy * self.nx + cx) as u32, e)
        }));
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        for &(c, _) in &staging {
            self.starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.cursors.clear();
        self.cursors.extend_from_slice(&self.starts[..cells]);
        self.entries.clear();
        self.entries.resize(staging.len(), PLACEHOLDER);
        for &(c, e) in &staging {
            let slot = &mut self.cursors[c as usize];
            self.entries[*slot as usize] = e;
            *slot += 1;
        }
        self.staging = staging;
    }

    /// The entries of cells `c0..c1` (consecutive cells of one row).
    #[inline]
    fn cells_range(&self, c0: usize, c1: usize) -> (usize, usize) {
        (self.starts[c0] as usize, self.starts[c1] as usize)
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Calls `f` for every entry that may lie within `radius` of `p` (a superset: every entry in
    /// the cells within `radius`), each at most once. Callers test the exact distance.
    pub fn for_each_near(&self, p: DVec2, radius: f64, mut f: impl FnMut(&GridEntry)) {
        if self.entries.is_empty() {
            return;
        }
        let (cx, cy) = self.cell_coords(p);
        let rings = |r: f64, cell: f64, n: usize| -> (usize, usize) {
            let k = (r / cell).ceil().max(1.0);
            if !k.is_finite() || 2.0 * k + 1.0 >= n as f64 {
                (n, 0)
            } else {
                (2 * k as usize + 1, k as usize)
            }
        };
        let (wx, kx) = rings(radius, self.cell.x, self.nx);
        let (wy, ky) = rings(radius, self.cell.y, self.ny);
        for j in 0..wy {
            let y = if wy == self.ny {
                j
            } else {
                (cy + self.ny + j - ky) % self.ny
            };
            let row = y * self.nx;
            // The row's cells form at most two runs of consecutive cells (two when the window
            // wraps round the seam); each run is one contiguous range of entries.
            let first = if wx == self.nx {
                0
            } else {
                (cx + self.nx - kx) % self.nx
            };
            let end = first + wx;
            let runs = if end <= self.nx {
                [(first, end), (0, 0)]
            } else {
                [(first, self.nx), (0, end - self.nx)]
            };
            for (x0, x1) in runs {
                if x0 < x1 {
                    let (a, b) = self.cells_range(row + x0, row + x1);
                    for e in &self.entries[a..b] {
                        f(e);
                    }
                }
            }
        }
    }

    /// Every entry, in cell order.
    pub fn entries(&self) -> &[GridEntry] {
        &self.entries
    }
}

/// Heart radius: a mouth that comes within it of another creature's heart captures it.
/// Original: 0.5.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct HeartRadius(pub f64);

impl Default for HeartRadius {
    fn default() -> Self {
        HeartRadius(0.5)
    }
}

/// Every heart, in cells of at least the heart radius.
#[derive(Resource, Debug, Clone, Default)]
pub struct CaptureGrid {
    pub hearts: PointGrid,
    /// The largest distance any heart moved in the last step (minimum image).
    pub max_heart_motion: f64,
}

/// Every heart and every mouth, in cells of at least the largest sensor radius.
#[derive(Resource, Debug, Clone, Default)]
pub struct SensingGrids {
    pub hearts: PointGrid,
    pub mouths: PointGrid,
    /// The largest sensor radius in the world this step.
    pub max_radius: f64,
}

/// Which grids the world needs (set by the plugins that read them).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GridNeeds {
    pub capture: bool,
    pub sensing: bool,
}

/// Fills [`StickyFeetSystems::GridRebuild`] with [`rebuild_grids`].
pub struct GridPlugin;

impl Plugin for GridPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<HeartRadius>()
            .init_resource::<CaptureGrid>()
            .init_resource::<SensingGrids>()
            .init_resource::<GridNeeds>()
            .add_systems(
                SimulationStep,
                rebuild_grids.in_set(StickyFeetSystems::GridRebuild),
            );
    }
}

fn entry(torus: &Torus, creature: Entity, id: u64, p: &PointMass) -> (GridEntry, f64) {
    let motion = torus.minimum_image(p.position - p.previous).length();
    (
        GridEntry {
            creature,
            id,
            position: p.position,
            previous: p.previous,
        },
        motion,
    )
}

/// Rebuilds the grids the world needs from the positions after integration.
#[allow(clippy::too_many_arguments)]
pub fn rebuild_grids(
    torus: Res<Torus>,
    needs: Res<GridNeeds>,
    radius: Res<HeartRadius>,
    mut capture: ResMut<CaptureGrid>,
    mut sensing: ResMut<SensingGrids>,
    creatures: Query<&Creature>,
    hearts: Query<(&PointMass, &PointOf), With<Heart>>,
    mouths: Query<(&PointMass, &PointOf), With<Mouth>>,
    sensors: Query<&Sensor>,
) {
    let id_of = |e: Entity| creatures.get(e).map_or(u64::MAX, |c| c.id);
    if needs.capture {
        let capture = &mut *capture;
        capture
            .hearts
            .configure(&torus, radius.0, hearts.iter().len());
        let mut max_motion: f64 = 0.0;
        capture.hearts.rebuild(hearts.iter().map(|(p, of)| {
            let (e, m) = entry(&torus, of.0, id_of(of.0), p);
            max_motion = max_motion.max(m);
            e
        }));
        capture.max_heart_motion = max_motion;
    }
    if needs.sensing {
        let sensing = &mut *sensing;
        let max_radius = sensors.iter().map(|s| s.radius).fold(0.0, f64::max);
        sensing.max_radius = max_radius;
        sensing
            .hearts
            .configure(&torus, max_radius, hearts.iter().len());
        sensing
            .mouths
            .configure(&torus, max_radius, mouths.iter().len());
        sensing.hearts.rebuild(
            hearts
                .iter()
                .map(|(p, of)| entry(&torus, of.0, id_of(of.0), p).0),
        );
        sensing.mouths.rebuild(
            mouths
                .iter()
                .map(|(p, of)| entry(&torus, of.0, id_of(of.0), p).0),
        );
    }
}
