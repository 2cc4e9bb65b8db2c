//! The energy model: the paper's "more realistic energy model" (its future work), a rule a
//! scenario switches on with `evolution.energy` (off by default: the paper's world, bit for bit).
//!
//! Every creature holds energy ([`Energy`]). A hunter (a creature with a mouth) pays for living
//! and for moving; a capture gives the predator a share of its prey's energy, and the child it
//! makes takes a share of the predator's; a hunter whose energy runs out dies and becomes food;
//! food may regrow. So the number of hunters, and of creatures, is no longer fixed by the
//! lone-ancestor rule's one-for-one swap.
//!
//! ## The rules, in step order ([`EnergySystems`])
//!
//! With E a creature's energy and the constants of [`EnergyModel`]:
//!
//! 1. **Meals** (after capture, before reproduction; [`eat`]): for each capture of the step, in
//!    the capture stage's order, the predator gains `efficiency · E_prey` (the rest,
//!    `(1 − efficiency) · E_prey`, is lost). It then sets aside `child_share · E_predator` for
//!    its child.
//! 2. Reproduction places the child (or fails to) as the lone-ancestor rule always has, and
//!    says so in a [`Birth`] message.
//! 3. **Births** ([`endow_births`]): the child starts with the share set aside; if it found no
//!    place, the share goes back to its parent (or is lost if the parent was eaten since).
//! 4. **Metabolism** ([`metabolise`]): every hunter pays
//!    `basal · points · dt + work · Σ_k |T_k · ΔL_k|` (or what it has left, if that is less), where for each segment k, T_k =
//!    k_s (|x_b − x_a| − L_rest) is the spring's tension at the end of the step and ΔL_k the
//!    change of its rest length over the step: the work the segment's "muscle" did changing
//!    its rest length against the spring's pull, counted whichever way it went (a muscle spends
//!    energy shortening and lengthening). This is a proxy, evaluated once per step with the
//!    end-of-step tension, not the integral of power over the step. Food (no mouth) pays nothing.
//! 5. **Starvation** ([`starve`]): every hunter left with E = 0, in id order, dies; in its place, its
//!    heart where the hunter's heart was and its orientation random, comes a creature of the
//!    world's food type (the founding type of lowest index without a mouth) with energy `food`.
//!    A world without a food type just loses the starved.
//! 6. **Regrowth** ([`regrow`]): `regrowth · dt` food creatures are due per step (the fraction
//!    carried over); each due one is placed at a random free place (up to the reproduction
//!    rule's placement tries) while fewer than `capacity` creatures are alive.
//!
//! Founding hunters start with `initial`, founding food with `food`. A creature a host adds
//! later (the viewer's `r`) starts the same way; its energy is outside the books below.
//!
//! ## What is kept
//! Energy enters the state hash (only for worlds that have the rule), checkpoints carry each
//! creature's energy and the [`EnergyCounters`], and the run writes `energy.csv` (at each census
//! row), `energy_events.csv` (each starvation and each food creature placed) and the summary's
//! `energy` block. [`EnergyCounters`] keep the books: at any step, the
//! energy alive equals what was there at step 0, plus `created` (food placed), minus `spent`
//! (metabolism) and `lost` (the part of meals not gained); `tests/energy.rs` checks it.

use bevy_ecs::lifecycle::HookContext;
use bevy_ecs::prelude::*;
use bevy_ecs::world::DeferredWorld;
use glam::DVec2;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::base::clock::SimClock;
use crate::base::labels::StickyFeetSystems;
use crate::base::physics::Physics;
use crate::base::rng::SimRng;
use crate::base::torus::Torus;
use crate::body::creature::CreatureDesc;
use crate::body::{Creature, Organs, PerSegment, Points, Springs};
use crate::evolution::capture::Capture;
use crate::evolution::reproduction::{Birth, ReproductionSettings, StepOccupancy, free_pose};
use crate::evolution::spawn::{Pose, spawn_creature};
use crate::evolution::species::TypeRegistry;

/// The energy model's constants: the scenario's `evolution.energy` (every field has a default).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnergyModel {
    /// Energy of each founding hunter (a creature with a mouth).
    #[serde(deserialize_with = "crate::base::bounds::positive")]
    pub initial: f64,
    /// Energy of a food creature: a founding one, one that a starved hunter became, a regrown one.
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub food: f64,
    /// What a hunter pays per point per unit of simulated time, moving or not.
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub basal: f64,
    /// What a hunter pays per unit of its segments' work (see the module's rule 4).
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub work: f64,
    /// Fraction of the prey's energy the predator gains.
    #[serde(deserialize_with = "crate::base::bounds::probability")]
    pub efficiency: f64,
    /// Fraction of the predator's energy (after its meal) that its child takes.
    #[serde(deserialize_with = "crate::base::bounds::probability")]
    pub child_share: f64,
    /// Food creatures placed per unit of simulated time (0: food does not regrow).
    #[serde(deserialize_with = "crate::base::bounds::non_negative")]
    pub regrowth: f64,
    /// No food regrows while this many creatures are alive.
    pub capacity: u64,
}

impl Default for EnergyModel {
    fn default() -> Self {
        EnergyModel {
            initial: 100.0,
            food: 100.0,
            basal: 0.02,
            work: 1.0,
            efficiency: 0.8,
            child_share: 0.5,
            regrowth: 0.0,
            capacity: 100,
        }
    }
}

/// The energy model's stages, run in this order. `Meals` sits between
/// [`StickyFeetSystems::Capture`] and [`StickyFeetSystems::Reproduction`]; the others between
/// reproduction and [`StickyFeetSystems::Clock`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EnergySystems {
    /// [`eat`]: predators gain from their prey and set aside their children's shares.
    Meals,
    /// [`endow_births`]: children take their shares.
    Births,
    /// [`metabolise`]: hunters pay for the step.
    Metabolism,
    /// [`starve`]: hunters at zero energy become food.
    Starvation,
    /// [`regrow`]: food is placed.
    Regrowth,
}

impl EnergySystems {
    /// Orders the sets within the step schedule.
    pub fn configure(app: &mut bevy_app::App) {
        use crate::base::labels::SimulationStep;
        app.configure_sets(
            SimulationStep,
            EnergySystems::Meals
                .after(StickyFeetSystems::Capture)
                .before(StickyFeetSystems::Reproduction),
        );
        app.configure_sets(
            SimulationStep,
            (
                EnergySystems::Births,
                EnergySystems::Metabolism,
                EnergySystems::Starvation,
                EnergySystems::Regrowth,
            )
                .chain()
                .after(StickyFeetSystems::Reproduction)
                .before(StickyFeetSystems::Clock),
        );
    }
}

/// A creature's energy. Added to every creature while the model is on (a required component
/// of [`Creature`]); a newcomer starts with [`EnergyModel::initial`] if it has a mouth, else
/// [`EnergyModel::food`] (a child's is then set by [`endow_births`]).
#[derive(Component, Debug, Clone, Default, PartialEq)]
#[component(on_add = energy_arrives)]
pub struct Energy {
    pub value: f64,
    /// A hunter's segments' rest lengths at the last metabolism (for ΔL): the metabolism
    /// stage's own. Food pays nothing, so keeps none.
    rest: PerSegment<f64>,
}

/// Each spring's rest length this step.
fn rest_lengths(springs: &Springs) -> impl Iterator<Item = f64> + '_ {
    springs.0.iter().map(|s| s.drive.rest_length)
}

fn energy_arrives(mut world: DeferredWorld, context: HookContext) {
    let model = world
        .get_resource::<EnergyModel>()
        .copied()
        .unwrap_or_default();
    let hunter = world
        .get::<Organs>(context.entity)
        .is_some_and(|o| o.mouth.is_some());
    let rest: PerSegment<f64> = match world.get::<Springs>(context.entity) {
        Some(springs) if hunter => rest_lengths(springs).collect(),
        _ => PerSegment::new(),
    };
    if let Some(mut energy) = world.get_mut::<Energy>(context.entity) {
        energy.value = if hunter { model.initial } else { model.food };
        energy.rest = rest;
    }
}

/// The energy model's books (checkpointed): running totals since step 0.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EnergyCounters {
    /// Hunters that starved.
    pub starved: u64,
    /// Food creatures placed by regrowth.
    pub regrown: u64,
    /// Regrowth due but not placed: the world was at capacity or no free place was found.
    pub regrowth_failures: u64,
    /// Energy paid for metabolism.
    pub spent: f64,
    /// The part of meals not gained, and children's shares lost with their parents.
    pub lost: f64,
    /// Energy of the food placed after step 0 (for starved hunters and by regrowth).
    pub created: f64,
    /// Food creatures due and not yet placed (a fraction below 1).
    pub regrowth_due: f64,
}

impl EnergyCounters {
    /// The world's counters, if the model is on.
    pub fn of(world: &World) -> Option<EnergyCounters> {
        world.get_resource::<EnergyCounters>().copied()
    }
}

/// A hunter that starved, or a food creature placed (in a starved hunter's place or by
/// regrowth): what a run writes to `energy_events.csv`, so that every type's count can be
/// rebuilt from the events (with `events.csv`'s captures and births).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnergyEvent {
    pub step: u64,
    /// `true`: the creature starved (it leaves); `false`: it is food, placed (it arrives).
    pub starved: bool,
    pub creature: u64,
    pub species: u32,
}

/// Energy events since the log was last drained. Off by default (a host that never drains it
/// would only accumulate); the headless runner turns it on.
#[derive(Resource, Debug, Clone, Default)]
pub struct EnergyLog {
    pub enabled: bool,
    pub events: Vec<EnergyEvent>,
}

impl EnergyLog {
    fn note(world: &mut World, starved: bool, entity: Entity) {
        let step = world.resource::<SimClock>().step;
        let Some(&Creature { id, species }) = world.get::<Creature>(entity) else {
            return;
        };
        if let Some(mut log) = world.get_resource_mut::<EnergyLog>()
            && log.enabled
        {
            log.events.push(EnergyEvent {
                step,
                starved,
                creature: id,
                species,
            });
        }
    }
}

/// What a run reports of the energy model (summary and `energy.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyCensus {
    pub hunters: u64,
    pub food: u64,
    /// Energy of every creature alive.
    pub total: f64,
    /// Mean energy of a hunter (0 with none).
    pub mean_hunter: f64,
    #[serde(flatten)]
    pub counters: EnergyCounters,
}

impl EnergyCensus {
    /// The census of `world`, if the model is on.
    pub fn of(world: &mut World) -> Option<EnergyCensus> {
        let counters = EnergyCounters::of(world)?;
        let mut census = EnergyCensus {
            counters,
            ..Default::default()
        };
        let mut hunter_energy = 0.0;
        let mut creatures = world.query::<(&Creature, &Organs, &Energy)>();
        let mut all: Vec<(u64, bool, f64)> = creatures
            .iter(world)
            .map(|(c, o, e)| (c.id, o.mouth.is_some(), e.value))
            .collect();
        // Summed in id order, so the figures do not depend on the ECS's table order.
        all.sort_by_key(|c| c.0);
        for (_, hunter, e) in all {
            census.total += e;
            if hunter {
                census.hunters += 1;
                hunter_energy += e;
            } else {
                census.food += 1;
            }
        }
        if census.hunters > 0 {
            census.mean_hunter = hunter_energy / census.hunters as f64;
        }
        Some(census)
    }
}

/// The children's shares set aside this step, by prey (each prey is eaten at most once a step).
#[derive(Resource, Debug, Default)]
pub struct ChildShares(Vec<(Entity, Entity, f64)>);

/// Rule 1: predators gain from their prey, in capture order.
pub fn eat(
    mut captures: MessageReader<Capture>,
    mut energy: Query<&mut Energy>,
    mut shares: ResMut<ChildShares>,
    mut counters: ResMut<EnergyCounters>,
    model: Res<EnergyModel>,
) {
    shares.0.clear();
    for capture in captures.read() {
        let Ok(mut prey) = energy.get_mut(capture.prey) else {
            continue;
        };
        let eaten = prey.value.max(0.0);
        prey.value = 0.0;
        let gain = model.efficiency * eaten;
        counters.lost += eaten - gain;
        let Ok(mut predator) = energy.get_mut(capture.predator) else {
            counters.lost += gain;
            continue;
        };
        predator.value += gain;
        let share = model.child_share * predator.value.max(0.0);
        predator.value -= share;
        shares.0.push((capture.predator, capture.prey, share));
    }
}

/// Rule 3: each child takes the share its parent set aside.
pub fn endow_births(
    mut births: MessageReader<Birth>,
    mut energy: Query<&mut Energy>,
    mut shares: ResMut<ChildShares>,
    mut counters: ResMut<EnergyCounters>,
) {
    for birth in births.read() {
        let Some(k) = shares.0.iter().position(|s| s.1 == birth.prey) else {
            continue;
        };
        let (parent, _, share) = shares.0.swap_remove(k);
        let heir = birth.child.unwrap_or(parent);
        match energy.get_mut(heir) {
            Ok(mut e) => {
                e.value = if birth.child.is_some() {
                    share
                } else {
                    e.value + share
                }
            }
            Err(_) => counters.lost += share,
        }
    }
    // A share whose capture reproduction skipped (its prey already gone) goes back too.
    for (parent, _, share) in shares.0.drain(..) {
        match energy.get_mut(parent) {
            Ok(mut e) => e.value += share,
            Err(_) => counters.lost += share,
        }
    }
}

/// Rule 4: every hunter pays for its step.
pub fn metabolise(
    mut hunters: Query<(&Creature, &Organs, &Points, &Springs, &mut Energy)>,
    mut counters: ResMut<EnergyCounters>,
    mut costs: Local<Vec<(u64, f64)>>,
    model: Res<EnergyModel>,
    physics: Res<Physics>,
    torus: Res<Torus>,
) {
    costs.clear();
    for (creature, organs, points, springs, mut energy) in &mut hunters {
        if organs.mouth.is_none() {
            continue;
        }
        let mut work = 0.0;
        for (k, spring) in springs.0.iter().enumerate() {
            let (Some(a), Some(b)) = (
                points.0.get(spring.a as usize),
                points.0.get(spring.b as usize),
            ) else {
                continue;
            };
            let length = torus.minimum_image(b.position - a.position).length();
            let rest = spring.drive.rest_length;
            let before = energy.rest.get(k).copied().unwrap_or(rest);
            let tension = spring.stiffness * (length - rest);
            work += (tension * (rest - before)).abs();
        }
        let cost = model.basal * points.0.len() as f64 * physics.dt + model.work * work;
        // A hunter pays what it has, at most: it then starves at zero.
        let paid = cost.min(energy.value.max(0.0));
        energy.value -= paid;
        energy.rest.clear();
        energy.rest.extend(rest_lengths(springs));
        costs.push((creature.id, paid));
    }
    // The books are summed in id order: the same bits whatever the ECS's table order.
    costs.sort_unstable_by_key(|c| c.0);
    counters.spent += costs.iter().map(|c| c.1).sum::<f64>();
}

/// The world's food type: the founding type of lowest index whose body has no mouth.
fn food_type(world: &World) -> Option<(u32, CreatureDesc)> {
    world
        .resource::<TypeRegistry>()
        .types
        .iter()
        .find(|(_, t)| {
            t.parent.is_none() && t.description.as_ref().is_some_and(|d| d.mouth.is_none())
        })
        .and_then(|(&i, t)| t.description.clone().map(|d| (i, d)))
}

/// Rule 5: hunters at zero energy become food, in id order.
pub fn starve(world: &mut World, mut dead: Local<Vec<(u64, Entity, u32, DVec2)>>) {
    dead.clear();
    let mut hunters = world.query::<(Entity, &Creature, &Organs, &Points, &Energy)>();
    dead.extend(hunters.iter(world).filter_map(|(e, c, o, p, energy)| {
        let mouth = o.mouth?;
        (energy.value <= 0.0).then(|| {
            let heart = o.heart.unwrap_or(mouth) as usize;
            let at = p.0.get(heart).map_or(DVec2::ZERO, |p| p.position);
            (c.id, e, c.species, at)
        })
    }));
    if dead.is_empty() {
        return;
    }
    dead.sort_unstable_by_key(|d| d.0);
    let step = world.resource::<SimClock>().step;
    let food = food_type(world);
    for &(_, entity, species, heart) in dead.iter() {
        EnergyLog::note(world, true, entity);
        world.despawn(entity);
        world.resource_mut::<TypeRegistry>().died(species, step);
        world.resource_mut::<EnergyCounters>().starved += 1;
        if let Some((food_type, body)) = &food {
            let rotation = world.resource_mut::<SimRng>().0.random::<f64>() * std::f64::consts::TAU;
            place_food(world, body, heart_at(body, heart, rotation), *food_type);
        }
    }
}

/// Places a creature of the food type `food` (body `body`) in `pose`, logs it and books its
/// energy as created; returns it.
fn place_food(world: &mut World, body: &CreatureDesc, pose: Pose, food: u32) -> Entity {
    let placed = spawn_creature(world, body, pose, food);
    EnergyLog::note(world, false, placed);
    let energy = world.resource::<EnergyModel>().food;
    world.resource_mut::<EnergyCounters>().created += energy;
    placed
}

/// The pose that puts `body`'s heart at `heart`, turned by `rotation`.
fn heart_at(body: &CreatureDesc, heart: DVec2, rotation: f64) -> Pose {
    let turned = Pose {
        translation: DVec2::ZERO,
        rotation,
    };
    let local = body
        .points
        .get(body.heart as usize)
        .map_or(DVec2::ZERO, |p| DVec2::new(p.x, p.y));
    Pose {
        translation: heart - turned.apply(local),
        rotation,
    }
}

/// Rule 6: food regrows at random free places, up to the capacity.
pub fn regrow(world: &mut World, mut occupancy: Local<StepOccupancy>) {
    let model = *world.resource::<EnergyModel>();
    if model.regrowth == 0.0 {
        return;
    }
    let dt = world.resource::<Physics>().dt;
    let due = {
        let mut counters = world.resource_mut::<EnergyCounters>();
        counters.regrowth_due += model.regrowth * dt;
        let due = counters.regrowth_due.floor();
        counters.regrowth_due -= due;
        due as u64
    };
    if due == 0 {
        return;
    }
    let Some((food_type, body)) = food_type(world) else {
        world.resource_mut::<EnergyCounters>().regrowth_failures += due;
        return;
    };
    let tries = world
        .get_resource::<ReproductionSettings>()
        .map_or(40, |s| s.placement_tries);
    for _ in 0..due {
        let alive = world
            .get_resource::<crate::body::BodyCount>()
            .map_or(0, |c| c.creatures as u64);
        let pose = if alive < model.capacity {
            free_pose(world, &mut occupancy, &body, tries)
        } else {
            None
        };
        match pose {
            Some(pose) => {
                let entity = place_food(world, &body, pose, food_type);
                occupancy.boxes.own_last(entity);
                world.resource_mut::<EnergyCounters>().regrown += 1;
            }
            None => world.resource_mut::<EnergyCounters>().regrowth_failures += 1,
        }
    }
}
