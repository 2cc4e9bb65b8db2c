//! The body pass: the three physics stages — oscillation, friction accumulation, integration —
//! run body by body, in one system.
//!
//! Each stage works on one body at a time ([`crate::dynamics::oscillation::oscillate_body`],
//! [`crate::dynamics::friction::accumulate_body`], [`crate::dynamics::integrators::step_body`]), and no body's stage
//! reads another body. So [`step_bodies`], the one system of
//! [`StickyFeetSystems::StepBodies`], visits each creature once and runs, while its components
//! are in cache, the stages whose plugins are in the app ([`BodyStages`]: each physics plugin
//! switches its stage on), in stage order: one pass through memory instead of three (what that
//! saves is measured in BENCHMARKS.md).
//!
//! The pass queries exactly what it reads and writes: [`Points`], [`Frictions`], [`Springs`],
//! the oscillation stage's [`Swings`] and [`Oscillators`], [`OrganPaths`], [`Travel`] and
//! [`Stepping`]; it reads [`Segments`], [`Sensors`] and [`SensorReadings`] and refreshes what it
//! derives from them (springs, swings) when they changed since it last ran. It also notes when
//! something other than itself moved points since its last run ([`PartsMoved`]), which voids
//! what sensing and capture keep from step to step.

use std::sync::atomic::{AtomicBool, Ordering};

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;

use crate::base::clock::SimClock;
use crate::base::labels::{BodyStages, SimulationStep, StickyFeetSystems};
use crate::base::parallel::Parallelism;
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::{
    BodyCount, Creature, Frictions, OrganPaths, Organs, PartsMoved, Points, Segments,
    SensorReadings, Sensors, Springs, Travel, modulation_of,
};
use crate::dynamics::friction::accumulate_body;
use crate::dynamics::integrators::{Scratch, step_body};
use crate::dynamics::oscillation::{Oscillator, Oscillators, Swing, Swings, oscillate_body};
use crate::dynamics::stability::{Fault, Instability, Unstable};

/// Fills [`StickyFeetSystems::StepBodies`] with [`step_bodies`]. Part of
/// [`crate::sim::schedule::SimulationCorePlugin`]; the stages it runs are those whose plugins switched
/// them on in [`BodyStages`].
pub struct BodyPassPlugin;

impl Plugin for BodyPassPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<BodyStages>()
            .init_resource::<Instability>()
            .init_resource::<PartsMoved>()
            .register_required_components::<Creature, Swings>()
            .register_required_components::<Creature, Oscillators>()
            .register_required_components::<Creature, Stepping>()
            .add_systems(
                SimulationStep,
                step_bodies.in_set(StickyFeetSystems::StepBodies),
            );
    }
}

/// What the integration stage's last step of a creature found: a point that went non-finite or
/// ran away (see [`crate::dynamics::stability`]), and the substeps it used.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct Stepping {
    pub fault: Option<Fault>,
    pub substeps: u32,
}

impl Default for Stepping {
    fn default() -> Self {
        Stepping {
            fault: None,
            substeps: 1,
        }
    }
}

/// What the body pass touches of one creature.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct Body {
    pub entity: Entity,
    pub creature: &'static Creature,
    pub points: &'static mut Points,
    pub frictions: &'static mut Frictions,
    pub springs: &'static mut Springs,
    pub swings: &'static mut Swings,
    pub oscillators: &'static mut Oscillators,
    pub paths: &'static mut OrganPaths,
    pub travel: &'static mut Travel,
    pub stepping: &'static mut Stepping,
    pub organs: &'static Organs,
    pub segments: Ref<'static, Segments>,
    pub sensors: Ref<'static, Sensors>,
    pub readings: Ref<'static, SensorReadings>,
}

/// What one run of bodies needs of its own.
#[derive(Debug, Default)]
pub struct BodyScratch {
    integrator: Scratch,
    /// Friction sums.
    sums: Vec<f64>,
}

/// Steps every creature by one time step: for each body, the oscillation, the friction
/// accumulation and the integration whose plugins are in the app ([`BodyStages`]), then its
/// organs' paths and its travel. Keeps the first [`Unstable`] fault in [`Instability`] (of the
/// lowest creature id, when several creatures fault at one step).
#[allow(clippy::too_many_arguments)]
pub fn step_bodies(
    stages: Res<BodyStages>,
    physics: Res<Physics>,
    torus: Res<Torus>,
    clock: Res<SimClock>,
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    mut instability: ResMut<Instability>,
    mut moved: ResMut<PartsMoved>,
    mut bodies: Query<Body>,
    mut scratch: Local<Vec<BodyScratch>>,
) {
    let (step, dt) = (clock.step, physics.dt);
    let restart = physics.is_changed();
    let stages = *stages;
    let (physics_ref, torus_ref) = (&*physics, &*torus);
    let faulty = AtomicBool::new(false);
    let others_moved = AtomicBool::new(false);
    parallelism.for_each_item(
        count.points,
        bodies.iter_mut(),
        &mut scratch,
        |mut body, BodyScratch { integrator, sums }: &mut BodyScratch| {
            // The pass's own writes leave no change mark, so that a mark means someone else
            // wrote (and so that a step does not store a tick per component per creature).
            if body.points.is_changed() && !body.points.is_added() {
                // Something other than this pass moved the points since it last ran.
                others_moved.store(true, Ordering::Relaxed);
            }
            refresh(&mut body);
            let points = &mut body.points.bypass_change_detection().0;
            let frictions = &mut body.frictions.bypass_change_detection().0;
            let springs = &mut body.springs.bypass_change_detection().0;
            let swings = &body.swings.0;
            let oscillators = &mut body.oscillators.bypass_change_detection().0;
            if stages.oscillation {
                oscillate_body(step, dt, restart, swings, oscillators, springs);
            }
            if stages.friction {
                accumulate_body(frictions, springs, sums);
            }
            let travel = body.travel.bypass_change_detection();
            if stages.integration {
                let stepped = step_body(
                    physics_ref,
                    torus_ref,
                    step,
                    points,
                    frictions,
                    springs,
                    (swings, oscillators),
                    integrator,
                );
                if let Some(moved) = stepped.moved {
                    travel.displacement += moved;
                }
                *body.stepping.bypass_change_detection() = Stepping {
                    fault: stepped.fault,
                    substeps: stepped.substeps,
                };
                if stepped.fault.is_some() {
                    faulty.store(true, Ordering::Relaxed);
                }
            }
            travel.steps += 1;
            *body.paths.bypass_change_detection() = OrganPaths::of(body.organs, points);
        },
    );
    moved.0 = others_moved.into_inner();
    if faulty.into_inner() && instability.0.is_none() {
        // The faulty creature of lowest id (not the first met: the order of the tables is no
        // part of the result).
        let first = bodies
            .iter()
            .filter_map(|b| b.stepping.fault.map(|f| (b, f)))
            .min_by_key(|(b, _)| b.creature.id);
        if let Some((b, fault)) = first {
            instability.0 = Some(Box::new(Unstable::new(
                step,
                b.creature.id,
                b.entity,
                fault,
                &physics,
                b.stepping.substeps,
                &b.points.0,
                &b.springs.0,
            )));
        }
    }
}

/// Brings what the pass derives from a body's description up to date: its springs' ends and
/// constants when its [`Segments`] changed, its swings when its segments, sensors or readings
/// did, and its lists to the lengths of its points and segments. Looks at the description's
/// change marks only, not at the description, unless it changed.
#[inline]
fn refresh(body: &mut BodyItem<'_, '_>) {
    let n_points = body.points.0.len();
    if body.frictions.0.len() != n_points {
        body.frictions.bypass_change_detection().0.resize(n_points, 0.0);
    }
    let described = body.segments.is_changed();
    if described {
        let segments = &body.segments.0;
        let springs = &mut body.springs.bypass_change_detection().0;
        if springs.len() != segments.len() || !body.segments.is_added() {
            springs.resize_with(segments.len(), || {
                crate::body::Spring::of(&segments[0], Default::default())
            });
            for (spring, segment) in springs.iter_mut().zip(segments) {
                *spring = crate::body::Spring::of(segment, spring.drive);
            }
            body.oscillators.bypass_change_detection().0.clear();
        }
    }
    let n_segments = body.springs.0.len();
    if body.oscillators.0.len() != n_segments {
        let oscillators = &mut body.oscillators.bypass_change_detection().0;
        oscillators.clear();
        oscillators.resize(n_segments, Oscillator::UNSET);
    }
    if described
        || body.swings.0.len() != n_segments
        || body.sensors.is_changed()
        || body.readings.is_changed()
    {
        let segments = &body.segments.0;
        let swings = &mut body.swings.bypass_change_detection().0;
        swings.clear();
        swings.extend(
            segments
                .iter()
                .enumerate()
                .map(|(k, s)| Swing::of(s, modulation_of(&body.sensors, &body.readings, k))),
        );
    }
}
