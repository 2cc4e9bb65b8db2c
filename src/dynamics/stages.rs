//! The staged pass ([`crate::base::labels::PhysicsPass::Staged`], the default): each physics
//! stage is its own system in its own set, so that a host can run a system between two stages
//! or put its own in place of one.
//!
//! | system | set | reads | writes |
//! |---|---|---|---|
//! | [`oscillate`] ([`crate::dynamics::plugin::OscillationPlugin`]) | [`StickyFeetSystems::Oscillation`] | [`Oscillation`]'s swings, [`SimClock`], [`Physics`] | [`Springs`]' drives, [`Oscillation`]'s oscillators |
//! | [`accumulate_frictions`] ([`crate::dynamics::plugin::FrictionPlugin`]) | [`StickyFeetSystems::Friction`] | [`Springs`] | [`Frictions`] |
//! | [`integrate`] ([`crate::dynamics::plugin::IntegrationPlugin`]) | [`StickyFeetSystems::Integration`] | [`Frictions`], [`Springs`], [`Oscillation`], [`GuardMemo`], [`Hinges`] | [`Points`], [`Travel`]'s displacement; [`Instability`], [`NumericsRecord`] |
//! | [`trace_bodies`] ([`crate::dynamics::plugin::BodyPassPlugin`]) | [`StickyFeetSystems::StepBodies`], after [`StickyFeetSystems::Integration`] | [`Points`], [`Organs`] | [`OrganPaths`], [`Travel`]'s steps; [`PartsMoved`] |
//!
//! Each runs the same per-body function as the fused body pass ([`crate::dynamics::body_pass`]),
//! so the two passes give the same bits. Like the fused pass, the stages' own writes leave no
//! change mark, so that a mark means someone else (a host) wrote.

use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;

use crate::base::clock::SimClock;
use crate::base::labels::BodyStages;
#[cfg(doc)]
use crate::base::labels::StickyFeetSystems;
use crate::base::parallel::Parallelism;
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::hinge::Hinges;
use crate::body::{
    BodyCount, Creature, Frictions, OrganPaths, Organs, PartsMoved, Points, Springs, Travel,
};
use crate::dynamics::body_pass::{
    BodyScratch, Integrand, Pass, integrate_one, record_guard, report_fault,
};
use crate::dynamics::friction::accumulate_body;
use crate::dynamics::numerics::NumericsRecord;
use crate::dynamics::oscillation::{Oscillation, oscillate_body};
use crate::dynamics::stability::{GuardMemo, Instability};

/// Stage 1: every body's segment drives for this step ([`oscillate_body`]).
pub fn oscillate(
    physics: Res<Physics>,
    clock: Res<SimClock>,
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    mut bodies: Query<(&mut Oscillation, &mut Springs)>,
    mut runs: Local<Vec<()>>,
) {
    let (step, dt, restart) = (clock.step, physics.dt, physics.is_changed());
    parallelism.for_each_item(
        count.points,
        bodies.iter_mut(),
        &mut runs,
        |(mut oscillation, mut springs), _| {
            let Oscillation {
                swings,
                oscillators,
            } = oscillation.bypass_change_detection();
            let springs = &mut springs.bypass_change_detection().0;
            oscillate_body(step, dt, restart, swings, oscillators, springs);
        },
    );
}

/// Stage 2: every body's point frictions from its segments' friction terms
/// ([`accumulate_body`]).
pub fn accumulate_frictions(
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    mut bodies: Query<(&mut Frictions, &Springs)>,
    mut sums: Local<Vec<Vec<f64>>>,
) {
    parallelism.for_each_item(
        count.points,
        bodies.iter_mut(),
        &mut sums,
        |(mut frictions, springs), sums| {
            accumulate_body(&mut frictions.bypass_change_detection().0, &springs.0, sums);
        },
    );
}

/// What [`integrate`] touches of one creature.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct Integrated {
    pub entity: Entity,
    pub creature: &'static Creature,
    pub points: &'static mut Points,
    pub frictions: &'static Frictions,
    pub springs: &'static Springs,
    pub oscillation: &'static Oscillation,
    pub travel: &'static mut Travel,
    pub guard: &'static GuardMemo,
    pub hinges: Option<&'static Hinges>,
}

/// Stage 3: every body integrated over the step, with the stability guard; the first fault (of
/// the lowest creature id) into [`Instability`], what the guard met into [`NumericsRecord`].
#[allow(clippy::too_many_arguments)]
pub fn integrate(
    physics: Res<Physics>,
    torus: Res<Torus>,
    clock: Res<SimClock>,
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    mut instability: ResMut<Instability>,
    mut record: ResMut<NumericsRecord>,
    mut bodies: Query<Integrated>,
    mut scratch: Local<Vec<BodyScratch>>,
) {
    let stages = BodyStages {
        integration: true,
        ..BodyStages::default()
    };
    let pass = Pass::new(stages, &physics, &torus, clock.step, false);
    parallelism.for_each_item(
        count.points,
        bodies.iter_mut(),
        &mut scratch,
        |mut body, scratch: &mut BodyScratch| {
            let hinges = Hinges::of(body.hinges);
            let body = Integrand {
                id: body.creature.id,
                entity: body.entity,
                points: &mut body.points.bypass_change_detection().0,
                frictions: &body.frictions.0,
                springs: &body.springs.0,
                swings: &body.oscillation.swings,
                oscillators: &body.oscillation.oscillators,
                hinges,
                guard: body.guard,
                travel: body.travel.bypass_change_detection(),
            };
            let BodyScratch {
                integrator,
                faults,
                met,
                ..
            } = scratch;
            integrate_one(&pass, body, integrator, faults, met);
        },
    );
    record_guard(&mut record, pass.check, &mut scratch);
    if pass.faulty.into_inner() {
        report_fault(
            &mut scratch,
            &mut instability,
            clock.step,
            &physics,
            |entity| {
                bodies
                    .get(entity)
                    .ok()
                    .map(|b| (b.points, b.springs, b.hinges))
            },
        );
    }
}

/// After the stages: each body's organs' paths over the step and one more step in its travel;
/// and whether someone other than the stages moved points since the last step's trace (a host
/// system between two stages, say), which voids what sensing and capture keep
/// ([`PartsMoved`], set before the stages by [`crate::dynamics::body_pass::refresh_bodies`]).
pub fn trace_bodies(
    mut moved: ResMut<PartsMoved>,
    mut bodies: Query<(Ref<Points>, &Organs, &mut OrganPaths, &mut Travel)>,
) {
    let mut others_moved = false;
    for (points, organs, mut paths, mut travel) in &mut bodies {
        others_moved |= points.is_changed() && !points.is_added();
        travel.bypass_change_detection().steps += 1;
        *paths.bypass_change_detection() = OrganPaths::of(organs, &points.0);
    }
    if others_moved {
        moved.0 = true;
    }
}
