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

use crate::creature::CreatureDesc;
use crate::rng::SimRng;
use crate::spawn::Pose;
use crate::torus::Torus;

/// Placement tries of the original program's initial population.
pub const INITIAL_TRIES: u32 = 10;

/// How the copies of one population entry are placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// The boxes of each cell filled at once ([`Occupancy::fill`]), as one counting sort: the
    /// boxes of cell `c` are `base_items[base_start[c]..base_start[c + 1]]` (empty: none).
    base_start: Vec<u32>,
    base_items: Vec<u32>,
    base_pairs: Vec<(u32, u32)>,
    base_cursors: Vec<u32>,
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
        self.base_start.clear();
        self.base_items.clear();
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

    /// Adds every box of `boxes` with its owner at once (one counting sort into cells rather
    /// than a push per cell): what [`Occupancy::insert_owned`] on each would do, for a just
    /// cleared occupancy. Boxes inserted later go in one by one beside them.
    pub fn fill(&mut self, boxes: impl IntoIterator<Item = (TorusBox, Entity)>) {
        let mut pairs = std::mem::take(&mut self.base_pairs);
        pairs.clear();
        for (b, owner) in boxes {
            let index = self.boxes.len() as u32;
            pairs.extend(self.covered(&b).map(|c| (c as u32, index)));
            self.push_box(b, owner);
        }
        crate::grid::sort_into_cells(
            self.nx * self.ny,
            &pairs,
            &mut self.base_start,
            &mut self.base_cursors,
            &mut self.base_items,
            0,
        );
        self.base_pairs = pairs;
    }

    /// The boxes of cell `c`: those filled at once, then those inserted one by one.
    #[inline]
    fn boxes_in(&self, c: usize) -> impl Iterator<Item = u32> + '_ {
        let base = if self.base_start.is_empty() {
            &[][..]
        } else {
            &self.base_items[self.base_start[c] as usize..self.base_start[c + 1] as usize]
        };
        base.iter().chain(self.cells[c].iter()).copied()
    }

    /// Forgets the boxes of `owner` (it died or is about to move).
    pub fn remove_owner(&mut self, owner: Entity) {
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
        !self.covered(b).any(|c| {
            self.boxes_in(c)
                .any(|i| !self.dead[i as usize] && self.boxes[i as usize].overlaps(b, torus))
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
    /// query answers as a test against every live box does.
    #[test]
    fn filled_and_inserted_boxes_answer_as_a_brute_force_test() {
        let torus = Torus {
            width: 60.0,
            height: 44.0,
        };
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let random_box = |rng: &mut rand_xoshiro::Xoshiro256PlusPlus| TorusBox {
            centre: DVec2::new(
                rng.random_range(0.0..torus.width),
                rng.random_range(0.0..torus.height),
            ),
            half: DVec2::new(rng.random_range(0.1..3.0), rng.random_range(0.1..3.0)),
        };
        let owner = |k: u32| Entity::from_raw_u32(k + 1).expect("an entity index");
        let mut occupancy = Occupancy::default();
        let mut live: Vec<(TorusBox, Entity)> = Vec::new();
        for round in 0..3 {
            occupancy.clear(&torus);
            live.clear();
            let filled: Vec<(TorusBox, Entity)> =
                (0..150).map(|k| (random_box(&mut rng), owner(k))).collect();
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
            let mut clear = 0;
            for _ in 0..2000 {
                let q = random_box(&mut rng);
                let want = !live.iter().any(|(b, _)| b.overlaps(&q, &torus));
                assert_eq!(occupancy.is_clear(&q, &torus), want, "{q:?}");
                clear += usize::from(want);
            }
            assert!((100..1900).contains(&clear), "both answers occur: {clear}");
        }
    }
}
