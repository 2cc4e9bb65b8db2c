//! Stage 4, grid rebuild: uniform grids over the torus, so that capture and sensing look only at
//! nearby cells (no O(n²) pass anywhere in a step).
//!
//! - [`OrganGrids::hearts`]: every heart, in cells at least the heart radius and
//!   [`SENSOR_CELLS`] times the largest heart-sensor radius wide. A mouth looks at the 3 × 3
//!   cells around it (more rings only if something moved further than a cell in one step); so
//!   does a sensor around its centre, as far as a quarter of its radius past its edge.
//! - [`OrganGrids::mouths`]: every mouth, in cells [`SENSOR_CELLS`] times the largest
//!   mouth-sensor radius wide, while some live sensor senses mouths.
//!
//! See [`PointGrid`] for how cells are sized in sparse worlds.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::parallel::Parallelism;
use crate::base::torus::Torus;
use crate::body::{BodyCount, Creature, OrganPaths, Organs, SensedPart};

const PLACEHOLDER: GridEntry = GridEntry {
    position: DVec2::ZERO,
    owner: Entity::PLACEHOLDER,
};

/// One organ (heart or mouth) in a grid: where it is and its creature (whose [`OrganPaths`]
/// have the rest). Kept small, 24 bytes: a grid is rebuilt every step, and sensing scans its
/// cells (docs/benchmarks.md measured what larger entries cost).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridEntry {
    pub position: DVec2,
    pub owner: Entity,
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

    /// How far past a radius `r` a query can look and still take only the 3 × 3 cells around
    /// its point (at least `r` / 4, which may take more): what sensing and capture look at to
    /// know how far the nearest organ is.
    pub fn one_ring_beyond(&self, r: f64) -> f64 {
        (self.cell.min_element() - r).max(0.25 * r)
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
        sort_into_cells(
            cells,
            &staging,
            &mut self.starts,
            &mut self.cursors,
            &mut self.entries,
            PLACEHOLDER,
        );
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
        self.any_near(p, radius, |e| {
            f(e);
            false
        });
    }

    /// Whether `f` returns true for some entry that may lie within `radius` of `p`, calling it
    /// on the entries of [`PointGrid::for_each_near`] in the same order and stopping at the
    /// first true.
    pub fn any_near(&self, p: DVec2, radius: f64, mut f: impl FnMut(&GridEntry) -> bool) -> bool {
        self.any_run_near(p, radius, |a, b| self.entries[a..b].iter().any(&mut f))
    }

    /// As [`PointGrid::any_near`], with each entry's position and creature.
    #[inline(always)]
    pub fn any_position_near(
        &self,
        p: DVec2,
        radius: f64,
        mut f: impl FnMut(DVec2, Entity) -> bool,
    ) -> bool {
        self.any_run_near(p, radius, |a, b| {
            self.entries[a..b].iter().any(|e| f(e.position, e.owner))
        })
    }

    /// Whether `f` returns true for one of the runs of entries `a..b` (consecutive cells of one
    /// row) that cover the cells within `radius` of `p`, in row order, stopping at the first.
    /// Always inlined: so that `f`'s loop over the entries keeps what it gathers in registers
    /// (out of line, a sensor's full reading cost a fifth more instructions).
    #[inline(always)]
    fn any_run_near(&self, p: DVec2, radius: f64, mut f: impl FnMut(usize, usize) -> bool) -> bool {
        if self.entries.is_empty() {
            return false;
        }
        let (cx, cy) = self.cell_coords(p);
        let (wx, kx) = rings(radius, self.cell.x, self.nx);
        let (wy, ky) = rings(radius, self.cell.y, self.ny);
        // The window's first column and row, wrapped (no integer division: kx < nx, ky < ny).
        let first = if wx == self.nx {
            0
        } else if cx >= kx {
            cx - kx
        } else {
            cx + self.nx - kx
        };
        let end = first + wx;
        // The window's cells of a row form at most two runs of consecutive cells (two when the
        // window wraps round the seam); each run is one contiguous range of entries.
        let runs = if end <= self.nx {
            [(first, end), (0, 0)]
        } else {
            [(first, self.nx), (0, end - self.nx)]
        };
        let mut y = if wy == self.ny {
            0
        } else if cy >= ky {
            cy - ky
        } else {
            cy + self.ny - ky
        };
        for _ in 0..wy {
            let row = y * self.nx;
            for (x0, x1) in runs {
                if x0 < x1 {
                    let (a, b) = self.cells_range(row + x0, row + x1);
                    if a < b && f(a, b) {
                        return true;
                    }
                }
            }
            y += 1;
            if y == self.ny {
                y = 0;
            }
        }
        false
    }

    /// Every entry, in cell order.
    pub fn entries(&self) -> &[GridEntry] {
        &self.entries
    }

    /// How many cells a query of `radius` looks at (for the benchmarks' counts).
    pub fn window_cells(&self, radius: f64) -> usize {
        if self.entries.is_empty() {
            return 0;
        }
        rings(radius, self.cell.x, self.nx).0 * rings(radius, self.cell.y, self.ny).0
    }
}

/// The cells a query of radius `r` takes across one side of `n` cells `cell` wide, and how many
/// of them lie each side of its own: ⌈r / cell⌉ rings, at least 1 (without a call to `ceil`);
/// every cell when that many rings would meet round the torus.
#[inline(always)]
fn rings(r: f64, cell: f64, n: usize) -> (usize, usize) {
    if r <= cell {
        // The common case (cells are at least the largest sensor's radius): one ring, as
        // below for q ≤ 1, without the division.
        return if 3 >= n { (n, 0) } else { (3, 1) };
    }
    let q = r / cell;
    if q.is_nan() || q >= n as f64 {
        return (n, 0);
    }
    let k = (q as usize + usize::from((q as usize as f64) < q)).max(1);
    if 2 * k + 1 >= n {
        (n, 0)
    } else {
        (2 * k + 1, k)
    }
}

/// Sorts `(cell, item)` pairs (cells below `cells`) by cell into `items`, keeping the pairs'
/// order within a cell; the items of cell `c` are then `items[starts[c]..starts[c + 1]]`. A
/// counting sort into buffers that keep their capacity (`cursors` is scratch; `fill` any item).
pub fn sort_into_cells<T: Copy>(
    cells: usize,
    pairs: &[(u32, T)],
    starts: &mut Vec<u32>,
    cursors: &mut Vec<u32>,
    items: &mut Vec<T>,
    fill: T,
) {
    starts.clear();
    starts.resize(cells + 1, 0);
    for &(c, _) in pairs {
        starts[c as usize + 1] += 1;
    }
    // The running sum in a register: summing in place (`starts[c + 1] += starts[c]`) makes each
    // cell wait for the store of the one before, which was most of the sort in a small world.
    let mut sum = 0;
    for start in starts.iter_mut() {
        sum += *start;
        *start = sum;
    }
    cursors.clear();
    cursors.extend_from_slice(&starts[..cells]);
    items.clear();
    items.resize(pairs.len(), fill);
    for &(c, item) in pairs {
        let slot = &mut cursors[c as usize];
        items[*slot as usize] = item;
        *slot += 1;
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

/// The grids of hearts and mouths that capture and sensing query.
///
/// One heart grid serves both: its cells are at least as wide as the heart radius (when capture
/// runs) and [`SENSOR_CELLS`] times the largest radius of a live heart sensor (when sensing
/// runs), so each query looks at the 3 × 3 cells around its point. The mouth grid is built only while some live
/// sensor senses mouths, the heart grid only while capture runs or a live sensor senses hearts.
#[derive(Resource, Debug, Clone, Default)]
pub struct OrganGrids {
    pub hearts: PointGrid,
    pub mouths: PointGrid,
    /// The largest distance any heart moved in the last step (minimum image).
    pub max_heart_motion: f64,
    /// The sums over all steps so far of the largest distance any heart, and any mouth, moved
    /// in the step: no heart moved further than `heart_travel` now less `heart_travel` then
    /// (while the grid is built). What lets sensing keep a reading ([`crate::evolution::sensing`]).
    pub heart_travel: f64,
    pub mouth_travel: f64,
    /// Hearts and mouths of the creatures that came (born or added) and went (died or
    /// removed) since the last rebuild, where they were then (taken from [`OrganChanges`] at
    /// each rebuild): sensing and capture check what they keep from step to step against them
    /// ([`crate::evolution::sensing::SensorMemo`], [`crate::evolution::capture::MouthMemo`]).
    pub arrivals: Vec<(SensedPart, DVec2)>,
    pub departures: Vec<(SensedPart, DVec2)>,
}

/// Hearts and mouths that came and went since the last grid rebuild, noted by the grid's
/// observers as creatures are spawned and despawned.
#[derive(Resource, Debug, Clone, Default)]
pub struct OrganChanges {
    pub arrivals: Vec<(SensedPart, DVec2)>,
    pub departures: Vec<(SensedPart, DVec2)>,
}

/// The widest radius of a sensor that can fire (radius > 0, strength ≠ 0) sensing hearts, and
/// sensing mouths (0 for none): what sizes the grids' cells. Raised as creatures with wider
/// sensors are spawned, and set afresh by the sensing stage from the sensors it read.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq)]
pub struct SensorReach {
    pub hearts: f64,
    pub mouths: f64,
}

impl SensorReach {
    /// This reach widened by a sensor of `senses` that reaches `reach` (0 for one that cannot
    /// fire).
    #[inline]
    pub fn widen(self, senses: SensedPart, reach: f64) -> SensorReach {
        match senses {
            SensedPart::Heart => SensorReach {
                hearts: self.hearts.max(reach),
                ..self
            },
            SensedPart::Mouth => SensorReach {
                mouths: self.mouths.max(reach),
                ..self
            },
            SensedPart::Plant => self,
        }
    }
}

/// Where the heart and mouth of a creature are (its [`OrganPaths`]), for the organs it has.
fn organs_at(organs: &Organs, paths: &OrganPaths) -> impl Iterator<Item = (SensedPart, DVec2)> {
    let heart = organs.heart.map(|_| (SensedPart::Heart, paths.heart[0]));
    let mouth = organs.mouth.map(|_| (SensedPart::Mouth, paths.mouth[0]));
    heart.into_iter().chain(mouth)
}

/// Notes the heart and mouth of a creature that arrives.
pub(crate) fn note_arrival(
    added: On<Add<Creature>>,
    bodies: Query<(&Organs, &OrganPaths)>,
    mut changes: ResMut<OrganChanges>,
) {
    if let Ok((organs, paths)) = bodies.get(added.entity) {
        changes.arrivals.extend(organs_at(organs, paths));
    }
}

/// Notes the heart and mouth of a creature that goes, where it was last.
pub(crate) fn note_departure(
    removed: On<Remove<Creature>>,
    bodies: Query<(&Organs, &OrganPaths)>,
    mut changes: ResMut<OrganChanges>,
) {
    if let Ok((organs, paths)) = bodies.get(removed.entity) {
        changes.departures.extend(organs_at(organs, paths));
    }
}

/// What a bound kept from step to step allows for rounding: in positions (up to the torus'
/// size) and in `travel`, a sum of motion ([`OrganGrids::heart_travel`]).
pub fn rounding_allowance(torus: &Torus, travel: f64) -> f64 {
    1e-9 + 1e-12 * (torus.width + torus.height + travel)
}

/// Which places lie near one of a few points (the hearts and mouths that came and went at a
/// step): a bitmap of cells at least `reach` wide, in which each point marks the 3 × 3 cells
/// around its own. Every place within `reach` of a marked point (on the torus) is in a marked
/// cell, so [`NearMarks::near`] is one bit: what lets each kept sensor reading and mouth memo
/// pass over the step's arrivals and departures unless one is near it, instead of checking
/// every one (which made the cost per creature grow with the world).
#[derive(Debug, Default)]
pub struct NearMarks {
    nx: usize,
    ny: usize,
    /// Cells per unit of length, across and up.
    scale: DVec2,
    words: Vec<u64>,
    /// Whether any point is marked.
    any: bool,
}

impl NearMarks {
    /// Unmarks everything and lays out cells at least `reach` wide over `torus`.
    pub fn reset(&mut self, torus: &Torus, reach: f64) {
        let across = |side: f64| {
            if reach > 0.0 && reach.is_finite() {
                ((side / reach).floor() as usize).clamp(1, 1 << 12)
            } else {
                1
            }
        };
        (self.nx, self.ny) = (across(torus.width), across(torus.height));
        self.scale = DVec2::new(self.nx as f64 / torus.width, self.ny as f64 / torus.height);
        self.words.clear();
        self.words.resize((self.nx * self.ny).div_ceil(64), 0);
        self.any = false;
    }

    #[inline]
    fn cell(&self, p: DVec2) -> (usize, usize) {
        let cx = ((p.x * self.scale.x).max(0.0) as usize).min(self.nx - 1);
        let cy = ((p.y * self.scale.y).max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// Marks the cells around `p` (inside the torus).
    pub fn mark(&mut self, p: DVec2) {
        let (cx, cy) = self.cell(p);
        for dy in [self.ny - 1, 0, 1] {
            let y = (cy + dy) % self.ny;
            for dx in [self.nx - 1, 0, 1] {
                let i = y * self.nx + (cx + dx) % self.nx;
                self.words[i / 64] |= 1 << (i % 64);
            }
        }
        self.any = true;
    }

    /// Whether `p` (inside the torus) may lie within `reach` of a marked point: false for
    /// every place farther.
    #[inline]
    pub fn near(&self, p: DVec2) -> bool {
        if !self.any {
            return false;
        }
        let (cx, cy) = self.cell(p);
        let i = cy * self.nx + cx;
        self.words[i / 64] & (1 << (i % 64)) != 0
    }
}

/// The places near this step's arrivals and departures of one kind of sensed part
/// ([`NearMarks`]), and how near a change must be to matter to any kept reading or memo.
///
/// A kept sensor reading (or mouth memo) changes with a part that came or went only if it is
/// within the radius plus the margin of its centre, and its margin is at most
/// [`PointGrid::one_ring_beyond`] the radius at its full reading: so within `reach`, the
/// largest radius plus that over every step since all were voided. Should this step's reach
/// be less than half of it, everything kept is voided and `reach` starts again (so that a grid
/// that was once coarse does not keep marking wide).
#[derive(Debug, Default)]
pub struct ChangeMarks {
    marks: NearMarks,
    reach: f64,
}

impl ChangeMarks {
    /// Marks the places near this step's `changes` (positions inside `torus`; none marked for
    /// none), taking in this step's `reach` (0: nothing of this kind is kept); `voided`:
    /// nothing is kept. Returns whether everything kept must be voided.
    pub fn follow(
        &mut self,
        torus: &Torus,
        reach: f64,
        voided: bool,
        changes: impl Iterator<Item = DVec2>,
    ) -> bool {
        let void = self.widen(reach, voided);
        let mut changes = changes.peekable();
        if self.reach == 0.0 || changes.peek().is_none() {
            // Nothing kept, or nothing changed: nothing to mark (and no bitmap of cells a
            // hair wide, millions of them, to clear).
            self.marks.any = false;
        } else {
            // A hair wider than the reach, for the rounding of the cell of a place.
            self.marks.reset(torus, self.reach * (1.0 + 1e-6) + 1e-9);
            changes.for_each(|q| self.marks.mark(q));
        }
        void
    }

    /// Takes in this step's `reach`; returns whether everything kept must be voided.
    fn widen(&mut self, reach: f64, voided: bool) -> bool {
        if reach == 0.0 {
            // Nothing of this kind can be kept: there is nothing to void.
            self.reach = 0.0;
            return false;
        }
        if voided || reach < 0.5 * self.reach {
            self.reach = reach;
            return !voided;
        }
        self.reach = self.reach.max(reach);
        false
    }

    /// Whether a change may lie within the reach of `p` (false when none was marked).
    #[inline]
    pub fn near(&self, p: DVec2) -> bool {
        self.marks.near(p)
    }
}

/// How wide a sensed part's cells are at least, in radii of the widest sensor that reads them:
/// a full reading looks a quarter of its radius past its edge at least
/// ([`PointGrid::one_ring_beyond`]), and in cells narrower than 1.25 radii that look takes the
/// 5 × 5 cells around the centre instead of the 3 × 3.
pub const SENSOR_CELLS: f64 = 1.25;

/// Which grids the world needs (set by the plugins that read them).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GridNeeds {
    pub capture: bool,
    pub sensing: bool,
}

/// Rebuilds the grids the world needs from the organs' paths after integration (the two side
/// by side in a large world), and takes in the hearts and mouths that came and went.
#[allow(clippy::too_many_arguments)]
pub fn rebuild_grids(
    torus: Res<Torus>,
    needs: Res<GridNeeds>,
    radius: Res<HeartRadius>,
    reach: Res<SensorReach>,
    count: Res<BodyCount>,
    parallelism: Res<Parallelism>,
    mut changes: ResMut<OrganChanges>,
    mut grids: ResMut<OrganGrids>,
    bodies: Query<(Entity, &Organs, &OrganPaths)>,
) {
    let grids = &mut *grids;
    let changes = &mut *changes;
    for (kept, new) in [
        (&mut grids.arrivals, &mut changes.arrivals),
        (&mut grids.departures, &mut changes.departures),
    ] {
        kept.clear();
        kept.append(new);
    }
    let (heart_sensors, mouth_sensors) = if needs.sensing {
        (SENSOR_CELLS * reach.hearts, SENSOR_CELLS * reach.mouths)
    } else {
        (0.0, 0.0)
    };
    let heart_cell = match (needs.capture, heart_sensors > 0.0) {
        (true, _) => Some(radius.0.max(heart_sensors)),
        (false, true) => Some(heart_sensors),
        (false, false) => None,
    };
    let mouth_cell = (mouth_sensors > 0.0).then_some(mouth_sensors);
    let torus = &*torus;
    let bodies = &bodies;
    let (heart_motion, mouth_motion) = parallelism.join(
        count.points,
        || {
            let hearts = bodies.iter().filter(|b| b.1.heart.is_some());
            let hearts = hearts.map(|(e, _, paths)| (e, paths.heart));
            organ_grid(
                &mut grids.hearts,
                torus,
                heart_cell,
                count.creatures,
                hearts,
            )
        },
        || {
            let mouths = bodies.iter().filter(|b| b.1.mouth.is_some());
            let mouths = mouths.map(|(e, _, paths)| (e, paths.mouth));
            organ_grid(
                &mut grids.mouths,
                torus,
                mouth_cell,
                count.creatures,
                mouths,
            )
        },
    );
    grids.max_heart_motion = heart_motion.unwrap_or(0.0);
    grids.heart_travel += grids.max_heart_motion;
    grids.mouth_travel += mouth_motion.unwrap_or(0.0);
}

/// Fills `grid` with `organs` (each creature's organ at `[position, previous]`), in cells at
/// least `cell` wide for about `expected` of them (empties it for `None`); returns the largest
/// distance one of them moved in the step (minimum image), if it was built.
fn organ_grid(
    grid: &mut PointGrid,
    torus: &Torus,
    cell: Option<f64>,
    expected: usize,
    organs: impl Iterator<Item = (Entity, [DVec2; 2])>,
) -> Option<f64> {
    let Some(cell) = cell else {
        grid.rebuild(std::iter::empty());
        return None;
    };
    grid.configure(torus, cell, expected);
    let mut max_motion_squared: f64 = 0.0;
    grid.rebuild(organs.map(|(owner, [position, previous])| {
        // The square root of the largest square is the largest length, bit for bit (the root
        // is correctly rounded and monotone): one root per step, not one per organ.
        let moved = torus.minimum_image(position - previous).length_squared();
        max_motion_squared = max_motion_squared.max(moved);
        GridEntry { position, owner }
    }));
    Some(max_motion_squared.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Every place within the reach of a marked point is near (across the seam too), and no
    /// place more than three reaches from every point is.
    #[test]
    fn near_marks_cover_every_place_within_reach() {
        let torus = Torus {
            width: 70.0,
            height: 52.5,
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let mut marks = NearMarks::default();
        let place = |rng: &mut Xoshiro256PlusPlus| {
            DVec2::new(rng.random_range(0.0..70.0), rng.random_range(0.0..52.5))
        };
        let (mut close, mut far, mut far_near) = (0, 0, 0);
        for round in 0..200 {
            let reach = rng.random_range(0.2..8.0);
            marks.reset(&torus, reach);
            let points: Vec<DVec2> = (0..(round % 4)).map(|_| place(&mut rng)).collect();
            for &q in &points {
                marks.mark(q);
            }
            for _ in 0..2_000 {
                // Places just inside the reach of a point (across the seam too), and anywhere.
                let p = match points.first() {
                    Some(&q) if rng.random_bool(0.5) => {
                        let turn = rng.random_range(0.0..std::f64::consts::TAU);
                        let d = reach * rng.random_range(0.9..1.0);
                        torus.wrap(q + DVec2::from_angle(turn) * d)
                    }
                    _ => place(&mut rng),
                };
                let nearest = points
                    .iter()
                    .map(|&q| torus.minimum_image(p - q).length())
                    .fold(f64::INFINITY, f64::min);
                if nearest < reach {
                    close += 1;
                    assert!(marks.near(p), "{p} is {nearest} < {reach} from a mark");
                } else if nearest > 3.0 * reach {
                    far += 1;
                    far_near += usize::from(marks.near(p));
                }
            }
        }
        assert!(close > 50_000 && far > 50_000, "{close} close, {far} far");
        assert_eq!(far_near, 0, "places far from every mark were near");
    }

    /// A reach that shrinks to less than half voids what is kept and starts again; one that
    /// grows is taken in; a reach of 0 (nothing of the kind kept) voids nothing. A step without
    /// changes marks nothing, whatever an earlier step marked.
    #[test]
    fn change_marks_void_when_the_reach_halves() {
        let torus = Torus::default();
        let mut marks = ChangeMarks::default();
        let none = || std::iter::empty::<DVec2>();
        assert!(!marks.follow(&torus, 2.0, true, none()));
        assert!(!marks.follow(&torus, 3.0, false, none()));
        assert!(
            !marks.follow(&torus, 1.6, false, none()),
            "1.6 is more than half of 3"
        );
        assert!(
            marks.follow(&torus, 1.4, false, none()),
            "1.4 is less than half of 3"
        );
        assert!(
            !marks.follow(&torus, 0.8, false, none()),
            "0.8 is more than half of 1.4"
        );
        assert!(
            !marks.follow(&torus, 0.0, false, none()),
            "nothing kept, nothing to void"
        );
        assert!(!marks.follow(&torus, 1.0, false, none()), "growing from 0");
        let q = DVec2::new(10.0, 10.0);
        marks.follow(&torus, 1.0, false, std::iter::once(q));
        assert!(marks.near(q + DVec2::new(0.9, 0.0)));
        assert!(!marks.near(q + DVec2::new(5.0, 0.0)));
        marks.follow(&torus, 1.0, false, none());
        assert!(!marks.near(q), "a step without changes marks nothing");
        // With nothing kept, a change marks nothing, and lays out no cells a hair wide (which
        // made every capture step clear a 2 MB bitmap in worlds without mouth sensors).
        let words = marks.marks.words.len();
        marks.follow(&torus, 0.0, false, std::iter::once(q));
        assert!(!marks.near(q), "nothing kept, nothing marked");
        assert_eq!(
            marks.marks.words.len(),
            words,
            "cells laid out for a reach of 0"
        );
    }
}
