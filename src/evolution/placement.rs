//! Where creatures go when they are put into the world.
//!
//! A randomly placed creature gets a random orientation U[0, 2π) and a random position
//! (U[0, width), U[0, height)) for the centre of its bounding box, and is accepted only where its
//! axis-aligned box overlaps no other creature's box, measured on the torus. After `tries`
//! rejected positions it is not placed at all and the failure is counted.

use bevy_ecs::entity::Entity;
use glam::DVec2;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::evolution::spawn::Pose;

/// Placement tries of the original program's initial population.
pub const INITIAL_TRIES: u32 = 10;

/// How the copies of one population entry are placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Placement {
    /// Random position and orientation, clear of every creature placed before; at most `tries`
    /// positions are tried.
    Random {
        #[serde(default = "default_tries")]
        tries: u32,
    },
    /// The bounding-box centre at (x, y), the body rotated by `angle_degrees` about it. Not
    /// checked for overlap (as the original placed its ancestor). Only for `count: 1`.
    At {
        x: f64,
        y: f64,
        #[serde(default)]
        angle_degrees: f64,
    },
    /// Every point exactly where the creature file puts it. Only for `count: 1`.
    AsAuthored,
}

fn default_tries() -> u32 {
    INITIAL_TRIES
}

impl Default for Placement {
    fn default() -> Self {
        Placement::Random {
            tries: INITIAL_TRIES,
        }
    }
}

/// An axis-aligned box on the torus: its centre and half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorusBox {
    pub centre: DVec2,
    pub half: DVec2,
}

impl TorusBox {
    /// The box of `desc`'s points moved by `pose`, its centre wrapped into the torus.
    pub fn of(desc: &CreatureDesc, pose: Pose, torus: &Torus) -> TorusBox {
        let (lo, hi) = desc.points.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| {
                let q = pose.apply(DVec2::new(p.x, p.y));
                (lo.min(q), hi.max(q))
            },
        );
        TorusBox {
            centre: torus.wrap((lo + hi) * 0.5),
            half: (hi - lo) * 0.5,
        }
    }

    /// Whether two boxes overlap anywhere on the torus (touching does not count).
    pub fn overlaps(&self, other: &TorusBox, torus: &Torus) -> bool {
        let d = torus.minimum_image(other.centre - self.centre).abs();
        let reach = self.half + other.half;
        d.x < reach.x && d.y < reach.y
    }
}

/// Boxes of the creatures placed so far, to keep new ones clear of them. Each box is listed in
/// every cell of a coarse grid over the torus that it covers, so a new box is compared only with
/// the boxes that share a cell with it.
#[derive(Debug, Default, Clone)]
pub struct Occupancy {
    boxes: Vec<TorusBox>,
    /// The creature each box belongs to (`Entity::PLACEHOLDER`: none recorded).
    owners: Vec<Entity>,
    /// For each box, the box its owner held before it (`NONE` for none): with `latest`, every
    /// owner's boxes form a chain, so forgetting an owner's boxes costs O(its boxes).
    earlier: Vec<u32>,
    /// The latest box of each owner, by entity index (`NONE` for none).
    latest: Vec<u32>,
    /// Boxes of creatures that have gone or moved since.
    dead: Vec<bool>,
    /// Scratch for the cells of one box.
    scratch: Vec<usize>,
    /// The boxes of each cell inserted one by one ([`Occupancy::insert_owned`]), and the cells
    /// that hold any (to empty them without visiting every cell).
    cells: Vec<Vec<u32>>,
    touched: Vec<u32>,
    /// The boxes filled at once ([`Occupancy::fill`]) with their owners, each listed in the
    /// one cell of its centre, as one counting sort: those of cell `c` are `base[base_items[i]]`
    /// for `i` in `base_start[c]..base_start[c + 1]`. A query looks as far around it as
    /// `base_reach`: the largest half extent of any of them, plus two cells.
    base: Vec<(TorusBox, Entity)>,
    base_reach: DVec2,
    base_start: Vec<u32>,
    base_items: Vec<u32>,
    base_pairs: Vec<(u32, u32)>,
    base_cursors: Vec<u32>,
    /// Owners whose boxes filled at once are gone ([`Occupancy::remove_owner`]).
    base_dead: Vec<Entity>,
    nx: usize,
    ny: usize,
    cell: DVec2,
}

/// Side of the occupancy grid's cells: about one body.
const OCCUPANCY_CELL: f64 = 4.0;

/// No box.
const NONE: u32 = u32::MAX;

impl Occupancy {
    /// Empties it for a world of this size (keeping its buffers).
    pub fn clear(&mut self, torus: &Torus) {
        let nx = ((torus.width / OCCUPANCY_CELL) as usize).clamp(1, 4096);
        let ny = ((torus.height / OCCUPANCY_CELL) as usize).clamp(1, 4096);
        if (nx, ny) != (self.nx, self.ny) {
            self.nx = nx;
            self.ny = ny;
            self.cells = vec![Vec::new(); nx * ny];
        } else {
            for &c in &self.touched {
                self.cells[c as usize].clear();
            }
        }
        self.touched.clear();
        self.base.clear();
        self.base_reach = DVec2::ZERO;
        self.base_start.clear();
        self.base_items.clear();
        self.base_dead.clear();
        self.cell = DVec2::new(torus.width / nx as f64, torus.height / ny as f64);
        for o in &self.owners {
            if let Some(l) = self.latest.get_mut(o.index_u32() as usize) {
                *l = NONE;
            }
        }
        self.boxes.clear();
        self.owners.clear();
        self.earlier.clear();
        self.dead.clear();
    }

    /// The cells a box covers (each once).
    fn covered(&self, b: &TorusBox) -> impl Iterator<Item = usize> + '_ {
        let span = |centre: f64, half: f64, cell: f64, n: usize| {
            let lo = ((centre - half) / cell).floor() as i64;
            let hi = ((centre + half) / cell).floor() as i64;
            let count = ((hi - lo + 1).max(1) as usize).min(n);
            (lo.rem_euclid(n as i64) as usize, count)
        };
        let (x0, wx) = span(b.centre.x, b.half.x, self.cell.x, self.nx);
        let (y0, wy) = span(b.centre.y, b.half.y, self.cell.y, self.ny);
        (0..wy).flat_map(move |j| {
            (0..wx).map(move |i| ((y0 + j) % self.ny) * self.nx + (x0 + i) % self.nx)
        })
    }

    /// Records a box that belongs to no creature in particular.
    pub fn insert(&mut self, b: TorusBox) {
        self.insert_owned(b, Entity::PLACEHOLDER);
    }

    /// Records the box of creature `owner`.
    pub fn insert_owned(&mut self, b: TorusBox, owner: Entity) {
        let index = self.boxes.len() as u32;
        let mut cells = std::mem::take(&mut self.scratch);
        cells.clear();
        cells.extend(self.covered(&b));
        for &c in &cells {
            if self.cells[c].is_empty() {
                self.touched.push(c as u32);
            }
            self.cells[c].push(index);
        }
        self.scratch = cells;
        self.push_box(b, owner);
    }

    /// Records box `b` (its cells aside) as the newest, owned by `owner`.
    fn push_box(&mut self, b: TorusBox, owner: Entity) {
        self.boxes.push(b);
        self.owners.push(Entity::PLACEHOLDER);
        self.earlier.push(NONE);
        self.dead.push(false);
        self.own_last(owner);
    }

    /// Adds every box of `boxes` with its owner at once, for a just cleared occupancy: what
    /// [`Occupancy::insert_owned`] on each would do for [`Occupancy::is_clear`] and
    /// [`Occupancy::remove_owner`]. Each box is listed in the cell of its centre only (a query
    /// looks around it as far as the largest box reaches), not in every cell it covers, and
    /// its owner gets no chain of boxes (see `base_dead`): one copy and one counting sort of
    /// indices. Boxes inserted later go in one by one beside them.
    pub fn fill(&mut self, boxes: impl IntoIterator<Item = (TorusBox, Entity)>) {
        let scale = DVec2::ONE / self.cell;
        let (nx, ny) = (self.nx, self.ny);
        let mut pairs = std::mem::take(&mut self.base_pairs);
        pairs.clear();
        let mut reach = DVec2::ZERO;
        for (b, owner) in boxes {
            // Centres are inside the torus; a cast saturates anything else into the grid. At
            // a cell's edge, rounding may put a centre one cell off from where `covered` would
            // (and an image across the seam another): the query's reach has two to spare.
            let cx = ((b.centre.x * scale.x) as usize).min(nx - 1);
            let cy = ((b.centre.y * scale.y) as usize).min(ny - 1);
            pairs.push(((cy * nx + cx) as u32, self.base.len() as u32));
            reach = reach.max(b.half);
            self.base.push((b, owner));
        }
        self.base_reach = reach + 2.0 * self.cell;
        crate::evolution::grid::sort_into_cells(
            nx * ny,
            &pairs,
            &mut self.base_start,
            &mut self.base_cursors,
            &mut self.base_items,
            0,
        );
        self.base_pairs = pairs;
    }

    /// The boxes inserted one by one into cell `c`.
    #[inline]
    fn boxes_in(&self, c: usize) -> impl Iterator<Item = u32> + '_ {
        self.cells[c].iter().copied()
    }

    /// Forgets the boxes of `owner` (it died or is about to move).
    pub fn remove_owner(&mut self, owner: Entity) {
        if owner != Entity::PLACEHOLDER && !self.base.is_empty() {
            self.base_dead.push(owner);
        }
        let mut k = self
            .latest
            .get(owner.index_u32() as usize)
            .copied()
            .unwrap_or(NONE);
        while k != NONE {
            let i = k as usize;
            if self.owners[i] == owner {
                self.dead[i] = true;
            }
            k = self.earlier[i];
        }
    }

    /// Records that the box placed last belongs to `owner` (a box without an owner, placed by
    /// [`Occupancy::insert`], gets one this way).
    pub fn own_last(&mut self, owner: Entity) {
        let Some(k) = self.owners.len().checked_sub(1) else {
            return;
        };
        if self.owners[k] != Entity::PLACEHOLDER || owner == Entity::PLACEHOLDER {
            return;
        }
        self.owners[k] = owner;
        let slot = owner.index_u32() as usize;
        if self.latest.len() <= slot {
            self.latest.resize(slot + 1, NONE);
        }
        // Boxes of an entity index held by an earlier generation stay in the chain; the owner
        // check in `remove_owner` passes over them.
        self.earlier[k] = self.latest[slot];
        self.latest[slot] = k as u32;
    }

    pub fn is_clear(&self, b: &TorusBox, torus: &Torus) -> bool {
        let inserted = self.covered(b).any(|c| {
            self.boxes_in(c)
                .any(|i| !self.dead[i as usize] && self.boxes[i as usize].overlaps(b, torus))
        });
        if inserted || self.base.is_empty() {
            return !inserted;
        }
        let overlaps = |(other, owner): &(TorusBox, Entity)| {
            other.overlaps(b, torus) && !self.base_dead.contains(owner)
        };
        let reach = self.base_reach;
        if !(reach.x.is_finite() && reach.y.is_finite()) {
            return !self.base.iter().any(overlaps);
        }
        // A filled box that overlaps `b` has its centre within `b`'s half extent plus its own
        // of `b`'s centre, so in a cell that `b` widened by `base_reach` covers.
        let wide = TorusBox {
            centre: b.centre,
            half: b.half + reach,
        };
        !self.covered(&wide).any(|c| {
            let (from, to) = (self.base_start[c] as usize, self.base_start[c + 1] as usize);
            self.base_items[from..to]
                .iter()
                .any(|&i| overlaps(&self.base[i as usize]))
        })
    }

    /// Tries up to `tries` random poses for `desc`; returns the first clear one (and records its
    /// box), or `None` if every try overlapped.
    pub fn place_randomly(
        &mut self,
        desc: &CreatureDesc,
        tries: u32,
        torus: &Torus,
        rng: &mut SimRng,
    ) -> Option<Pose> {
        let rotation = rng.0.random_range(0.0..std::f64::consts::TAU);
        for _ in 0..tries {
            let centre = DVec2::new(
                rng.0.random_range(0.0..torus.width),
                rng.0.random_range(0.0..torus.height),
            );
            let pose = Pose::centred(desc, centre, rotation);
            let b = TorusBox::of(desc, pose, torus);
            if self.is_clear(&b, torus) {
                self.insert(b);
                return Some(pose);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Boxes filled at once, then inserted one by one, some of their owners removed: every
    /// query answers as a test against every live box does. Some boxes and queries sit on the
    /// edges of the occupancy's cells and of the world, and one filled box is far larger than
    /// the rest.
    #[test]
    fn filled_and_inserted_boxes_answer_as_a_brute_force_test() {
        // The world of the original program: cells of 70/17 × 52.5/13, neither exact in binary.
        let torus = Torus::default();
        let mut probe = Occupancy::default();
        probe.clear(&torus);
        let cell = probe.cell;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        // On a cell's edge, or one or two units in the last place to either side.
        let edge = |rng: &mut rand_xoshiro::Xoshiro256PlusPlus, cell: f64, size: f64| {
            let x = f64::from(rng.random_range(0..(size / cell) as u32)) * cell;
            let x = f64::from_bits((x.to_bits() as i64 + rng.random_range(-2..=2i64)) as u64);
            x.rem_euclid(size).min(size - 1e-12)
        };
        let random_box = |rng: &mut rand_xoshiro::Xoshiro256PlusPlus| {
            let mut centre = DVec2::new(
                rng.random_range(0.0..torus.width),
                rng.random_range(0.0..torus.height),
            );
            if rng.random_bool(0.3) {
                centre.x = edge(rng, cell.x, torus.width);
            }
            if rng.random_bool(0.3) {
                centre.y = edge(rng, cell.y, torus.height);
            }
            TorusBox {
                centre,
                half: DVec2::new(rng.random_range(0.1..3.0), rng.random_range(0.1..3.0)),
            }
        };
        let owner = |k: u32| Entity::from_raw_u32(k + 1).expect("an entity index");
        let mut occupancy = Occupancy::default();
        let mut live: Vec<(TorusBox, Entity)> = Vec::new();
        for round in 0..4 {
            occupancy.clear(&torus);
            live.clear();
            let mut filled: Vec<(TorusBox, Entity)> =
                (0..150).map(|k| (random_box(&mut rng), owner(k))).collect();
            if round == 3 {
                filled[1].0.half = DVec2::new(20.0, 1.0);
            }
            occupancy.fill(filled.iter().copied());
            live.extend(filled.iter().copied());
            for k in 150..200 {
                let b = random_box(&mut rng);
                occupancy.insert_owned(b, owner(k));
                live.push((b, owner(k)));
            }
            for k in (0..200).step_by(3 + round) {
                occupancy.remove_owner(owner(k));
                live.retain(|(_, o)| *o != owner(k));
            }
            let queries: Vec<TorusBox> = (0..2000).map(|_| random_box(&mut rng)).collect();
            let want: Vec<bool> = queries
                .iter()
                .map(|q| !live.iter().any(|(b, _)| b.overlaps(q, &torus)))
                .collect();
            for (q, &want) in queries.iter().zip(&want) {
                assert_eq!(occupancy.is_clear(q, &torus), want, "{q:?}");
            }
            let clear = want.iter().filter(|&&w| w).count();
            assert!((100..1900).contains(&clear), "both answers occur: {clear}");
        }
    }
}
