//! The creatures and their points gathered into flat columns, in creature id order and, within
//! a creature, in point order (the order of its file). Everything here is a copy: the ECS may
//! move a body's memory at any step (a birth, a death), so no view of it could stay valid.

use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::body::{Creature, Frictions, Organs, Points};
use sticky_feet::sim::headless::Simulation;

/// What a point column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointField {
    Position,
    Velocity,
    Previous,
}

/// One pass over the creatures: their ids and types, in id order, each with its entity.
pub fn creatures(sim: &mut Simulation) -> Vec<(u64, u32, Entity)> {
    let world = sim.world_mut();
    let mut list: Vec<(u64, u32, Entity)> = world
        .query::<(Entity, &Creature)>()
        .iter(world)
        .map(|(e, c)| (c.id, c.species, e))
        .collect();
    list.sort_unstable_by_key(|&(id, _, _)| id);
    list
}

/// A pair per point of every creature (in `order`), of `field`.
pub fn point_pairs(
    sim: &Simulation,
    order: &[(u64, u32, Entity)],
    field: PointField,
) -> Vec<[f64; 2]> {
    let world = sim.world();
    let mut out = Vec::new();
    for &(_, _, e) in order {
        for p in world.get::<Points>(e).map_or(&[][..], |p| &p.0) {
            let v = match field {
                PointField::Position => p.position,
                PointField::Velocity => p.velocity,
                PointField::Previous => p.previous,
            };
            out.push([v.x, v.y]);
        }
    }
    out
}

/// Each point's mass.
pub fn masses(sim: &Simulation, order: &[(u64, u32, Entity)]) -> Vec<f64> {
    let world = sim.world();
    let mut out = Vec::new();
    for &(_, _, e) in order {
        out.extend(
            world
                .get::<Points>(e)
                .map_or(&[][..], |p| &p.0)
                .iter()
                .map(|p| p.mass),
        );
    }
    out
}

/// Each point's friction accumulation f_i ∈ [0, 1] (0 for a point the friction stage has not
/// written).
pub fn frictions(sim: &Simulation, order: &[(u64, u32, Entity)]) -> Vec<f64> {
    let world = sim.world();
    let mut out = Vec::new();
    for &(_, _, e) in order {
        let n = points_in(world, e);
        let f = world.get::<Frictions>(e).map_or(&[][..], |f| &f.0);
        out.extend((0..n).map(|i| f.get(i).copied().unwrap_or(0.0)));
    }
    out
}

/// For each point, the row of its creature in `order` and its index in the creature.
pub fn point_owners(sim: &Simulation, order: &[(u64, u32, Entity)]) -> (Vec<i64>, Vec<i64>) {
    let world = sim.world();
    let (mut rows, mut index) = (Vec::new(), Vec::new());
    for (row, &(_, _, e)) in order.iter().enumerate() {
        let n = points_in(world, e);
        rows.extend(std::iter::repeat_n(row as i64, n));
        index.extend((0..n).map(|i| i as i64));
    }
    (rows, index)
}

/// Each creature's point count.
pub fn point_counts(sim: &Simulation, order: &[(u64, u32, Entity)]) -> Vec<i64> {
    let world = sim.world();
    order
        .iter()
        .map(|&(_, _, e)| points_in(world, e) as i64)
        .collect()
}

/// Where each creature's heart (`mouth: false`) or mouth is: NaN for an organ it lacks.
pub fn organs(sim: &Simulation, order: &[(u64, u32, Entity)], mouth: bool) -> Vec<[f64; 2]> {
    let world = sim.world();
    order
        .iter()
        .map(|&(_, _, e)| {
            let organs = world.get::<Organs>(e).copied().unwrap_or_default();
            let which = if mouth { organs.mouth } else { organs.heart };
            let points = world.get::<Points>(e).map_or(&[][..], |p| &p.0);
            which
                .and_then(|i| points.get(i as usize))
                .map_or([f64::NAN; 2], |p| [p.position.x, p.position.y])
        })
        .collect()
}

fn points_in(world: &World, e: Entity) -> usize {
    world.get::<Points>(e).map_or(0, |p| p.0.len())
}

/// The entity of the creature with id `id`, if it is alive.
pub fn entity_of(sim: &mut Simulation, id: u64) -> Option<Entity> {
    let world = sim.world_mut();
    world
        .query::<(Entity, &Creature)>()
        .iter(world)
        .find(|(_, c)| c.id == id)
        .map(|(e, _)| e)
}
