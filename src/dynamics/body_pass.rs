//! The body pass: the three physics stages — oscillation, friction accumulation, integration —
//! run body by body, in one system, after one that brings what it derives up to date.
//!
//! Each stage works on one body at a time ([`crate::dynamics::oscillation::oscillate_body`],
//! [`crate::dynamics::friction::accumulate_body`], [`crate::dynamics::integrators::step_body`]),
//! and no body's stage reads another body. So [`step_bodies`], in
//! [`crate::base::labels::StickyFeetSystems::StepBodies`], visits each creature once and runs, while its components
//! are in cache, the stages whose plugins are in the app ([`BodyStages`]: each physics plugin
//! switches its stage on), in stage order: one pass through memory instead of three (what that
//! saves is measured in docs/benchmarks.md). It writes [`Points`], [`Frictions`], [`Springs`], the
//! oscillation stage's [`Oscillation`], [`OrganPaths`] and [`Travel`], and reads [`Organs`] and
//! the guard's [`GuardMemo`]. Its writes leave no change mark, so that a mark means someone else
//! wrote.
//!
//! Before it, [`refresh_bodies`] visits the creatures whose [`Points`], [`Segments`],
//! [`Sensors`] or [`SensorReadings`] someone changed since it last ran (the newborn too), brings
//! what the pass derives from them (springs, swings, list lengths, the guard's [`GuardMemo`]) up
//! to date, and notes in [`PartsMoved`] whether something other than the pass moved points, which
//! voids what sensing and capture keep from step to step.

use std::sync::atomic::{AtomicBool, Ordering};

use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;

use crate::base::clock::SimClock;
use crate::base::labels::BodyStages;
use crate::base::parallel::{Parallelism, prefetch, prefetch_bytes};
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::hinge::{Hinge, Hinges};
use crate::body::{
    BodyCount, Creature, Frictions, OrganPaths, Organs, PartsMoved, PointState, Points,
    SegmentDrive, Segments, SensorReadings, Sensors, Spring, Springs, Travel,
};
use crate::dynamics::friction::accumulate_body;
use crate::dynamics::integrators::{Scratch, Stepped, step_body};
use crate::dynamics::numerics::{Met, NumericsRecord};
use crate::dynamics::oscillation::{Oscillation, Oscillator, Oscillators, Swing, oscillate_body};
use crate::dynamics::stability::{Fault, GuardMemo, Instability, SHAPE_CHECK_EVERY, Unstable};

/// What the body pass touches of one creature.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct Body {
    pub entity: Entity,
    pub creature: &'static Creature,
    pub points: &'static mut Points,
    pub frictions: &'static mut Frictions,
    pub springs: &'static mut Springs,
    pub oscillation: &'static mut Oscillation,
    pub paths: &'static mut OrganPaths,
    pub travel: &'static mut Travel,
    pub organs: &'static Organs,
    pub guard: &'static GuardMemo,
    /// Only on bodies with torsional springs ([`crate::body::hinge`]).
    pub hinges: Option<&'static Hinges>,
}

/// Points from which the body pass asks for the next body's components ahead
/// ([`crate::base::parallel::prefetch`]): below it the world's bodies stay in cache.
pub const PREFETCH_POINTS: usize = 4_096;

/// What one run of bodies needs of its own.
#[derive(Debug, Default)]
pub struct BodyScratch {
    pub(crate) integrator: Scratch,
    /// Friction sums.
    pub(crate) sums: Vec<f64>,
    /// The bodies of this run that faulted in this step: id, entity, fault, substeps used.
    pub(crate) faults: Vec<(u64, Entity, Fault, u32)>,
    /// What this run of bodies met at this step's shape test.
    pub(crate) met: Met,
}

/// Steps every creature by one time step: for each body, the oscillation, the friction
/// accumulation and the integration whose plugins are in the app ([`BodyStages`]), then its
/// organs' paths and its travel. Keeps the first [`Unstable`] fault in [`Instability`] (of the
/// lowest creature id, when several creatures fault at one step), and what the guard met in
/// [`NumericsRecord`].
#[allow(clippy::too_many_arguments)]
pub fn step_bodies(
    stages: Res<BodyStages>,
    physics: Res<Physics>,
    torus: Res<Torus>,
    clock: Res<SimClock>,
    parallelism: Res<Parallelism>,
    count: Res<BodyCount>,
    mut instability: ResMut<Instability>,
    mut record: ResMut<NumericsRecord>,
    mut bodies: Query<Body>,
    mut scratch: Local<Vec<BodyScratch>>,
) {
    let step = clock.step;
    let stages = *stages;
    let pass = Pass::new(stages, &physics, &torus, step, physics.is_changed());
    let check = pass.check;
    // In a world too large for the caches, each body's components are asked for while the one
    // before is computed on; in a small one they are in cache already.
    let far = count.points >= PREFETCH_POINTS;
    parallelism.for_each_item_ahead(
        count.points,
        bodies.iter_mut(),
        &mut scratch,
        far.then_some(|this: &BodyItem<'_, '_>, next: &BodyItem<'_, '_>| {
            // As much of the next body's lists as this one's fill (bodies of a world are much
            // alike; a guess that is off costs a miss, not a wrong result): reading the next
            // one's lengths would wait for the very memory this asks for.
            let (n, m) = (this.points.0.len(), this.springs.0.len());
            let oscillators = size_of::<u64>() + m * size_of::<Oscillator>();
            prefetch_bytes(&*next.points, n * size_of::<PointState>());
            prefetch_bytes(&*next.frictions, n * size_of::<f64>());
            prefetch_bytes(&*next.springs, m * size_of::<Spring>());
            prefetch_bytes(&next.oscillation.swings, m * size_of::<Swing>());
            prefetch_bytes(&next.oscillation.oscillators, oscillators);
            prefetch(std::slice::from_ref(&*next.travel));
            prefetch(std::slice::from_ref(&*next.paths));
        }),
        // Inlined into the loops over the items, so that only the references `step_one` reads
        // are worked out. The pass's own writes leave no change mark, so that a mark means
        // someone else wrote (and so that a step does not store a tick per component per
        // creature).
        #[inline(always)]
        |mut body, scratch: &mut BodyScratch| {
            let body = BodyRefs {
                id: body.creature.id,
                entity: body.entity,
                points: body.points.bypass_change_detection(),
                frictions: body.frictions.bypass_change_detection(),
                springs: body.springs.bypass_change_detection(),
                oscillation: body.oscillation.bypass_change_detection(),
                paths: body.paths.bypass_change_detection(),
                travel: body.travel.bypass_change_detection(),
                organs: body.organs,
                guard: body.guard,
                hinges: Hinges::of(body.hinges),
            };
            step_one(&pass, body, scratch)
        },
    );
    if stages.integration {
        record_guard(&mut record, check, &mut scratch);
    }
    if pass.faulty.into_inner() {
        report_fault(&mut scratch, &mut instability, step, &physics, |entity| {
            bodies
                .get(entity)
                .ok()
                .map(|b| (b.points, b.springs, b.hinges))
        });
    }
}

/// Adds a step of the integration stage to `record`, with what each run of bodies met at the
/// shape test when the step ended with one (`check`).
pub(crate) fn record_guard(record: &mut NumericsRecord, check: bool, scratch: &mut [BodyScratch]) {
    record.guard_steps += 1;
    if check {
        record.shape_checks += 1;
        for s in scratch.iter_mut() {
            let met = std::mem::take(&mut s.met);
            record.check(&met);
        }
    }
}

/// Keeps in `instability` (unless it holds one already) the fault of lowest creature id among
/// those the runs of bodies met this step (not the first met: the order of the tables is no
/// part of the result), with the faulty body's state (`body` looks it up); forgets the rest.
pub(crate) fn report_fault<'w>(
    scratch: &mut [BodyScratch],
    instability: &mut Instability,
    step: u64,
    physics: &Physics,
    body: impl FnOnce(Entity) -> Option<(&'w Points, &'w Springs, Option<&'w Hinges>)>,
) {
    let first = scratch
        .iter()
        .flat_map(|s| s.faults.iter())
        .min_by_key(|f| f.0)
        .copied();
    for s in scratch.iter_mut() {
        s.faults.clear();
    }
    if let Some((id, entity, fault, substeps)) = first
        && instability.0.is_none()
        && let Some((points, springs, hinges)) = body(entity)
    {
        instability.0 = Some(Box::new(Unstable::new(
            step,
            id,
            entity,
            fault,
            physics,
            substeps,
            &points.0,
            &springs.0,
            Hinges::of(hinges),
        )));
    }
}

/// What [`step_bodies`] hands each body's step ([`step_one`]): the same for every body of a step.
pub(crate) struct Pass<'a> {
    pub stages: BodyStages,
    pub physics: &'a Physics,
    pub torus: &'a Torus,
    pub step: u64,
    /// Forget the rolling sin/cos (the physics changed).
    pub restart: bool,
    /// This step ends with the guard's shape test.
    pub check: bool,
    /// Set when some body faulted (its fault is in its run's [`BodyScratch`]).
    pub faulty: AtomicBool,
}

impl<'a> Pass<'a> {
    /// The pass of step `step` under `physics` (`restart`: it changed since the last step).
    pub fn new(
        stages: BodyStages,
        physics: &'a Physics,
        torus: &'a Torus,
        step: u64,
        restart: bool,
    ) -> Pass<'a> {
        Pass {
            stages,
            physics,
            torus,
            step,
            restart,
            check: (step + 1).is_multiple_of(SHAPE_CHECK_EVERY),
            faulty: AtomicBool::new(false),
        }
    }
}

/// What [`step_one`] is given of one creature: its components, without their change ticks.
struct BodyRefs<'a> {
    id: u64,
    entity: Entity,
    points: &'a mut Points,
    frictions: &'a mut Frictions,
    springs: &'a mut Springs,
    oscillation: &'a mut Oscillation,
    paths: &'a mut OrganPaths,
    travel: &'a mut Travel,
    organs: &'a Organs,
    guard: &'a GuardMemo,
    hinges: &'a [Hinge],
}

/// One body's step: the stages [`BodyStages`] switches on, then its organs' paths and travel.
///
/// Called with plain references ([`BodyRefs`]), each list made a slice once, here: given the
/// query's item, the loop built it in memory for the call (a pointer and the change ticks of
/// each changeable component), and each use of a list asked again whether it had left its
/// inline room; with the oscillation stage a call of its own, that was about 110 of a small
/// body's 1,550 instructions a step (docs/benchmarks.md, fourteenth session). Out of line, so
/// that the loop over the tables stays small: inlined into it, it cost more than the call.
#[inline(never)]
fn step_one(
    pass: &Pass<'_>,
    body: BodyRefs<'_>,
    BodyScratch {
        integrator,
        sums,
        faults,
        met,
    }: &mut BodyScratch,
) {
    let Pass {
        stages,
        physics,
        step,
        restart,
        ..
    } = *pass;
    let points: &mut [PointState] = &mut body.points.0;
    let frictions: &mut [f64] = &mut body.frictions.0;
    let springs: &mut [Spring] = &mut body.springs.0;
    let Oscillation {
        swings,
        oscillators,
    } = body.oscillation;
    let (swings, oscillators): (&[Swing], &mut Oscillators) = (swings, oscillators);
    if stages.oscillation {
        oscillate_body(step, physics.dt, restart, swings, oscillators, springs);
    }
    if stages.friction {
        accumulate_body(frictions, springs, sums);
    }
    let travel = body.travel;
    if stages.integration {
        let body = Integrand {
            id: body.id,
            entity: body.entity,
            points: &mut *points,
            frictions: &*frictions,
            springs: &*springs,
            swings,
            oscillators: &*oscillators,
            hinges: body.hinges,
            guard: body.guard,
            travel: &mut *travel,
        };
        integrate_one(pass, body, integrator, faults, met);
    }
    travel.steps += 1;
    *body.paths = OrganPaths::of(body.organs, points);
}

/// What the integration stage reads and writes of one body ([`integrate_one`]).
pub(crate) struct Integrand<'a> {
    pub id: u64,
    pub entity: Entity,
    pub points: &'a mut [PointState],
    pub frictions: &'a [f64],
    pub springs: &'a [Spring],
    pub swings: &'a [Swing],
    pub oscillators: &'a Oscillators,
    pub hinges: &'a [Hinge],
    pub guard: &'a GuardMemo,
    pub travel: &'a mut Travel,
}

/// The integration stage of one body ([`step_body`]), its travel's displacement, and the
/// guard's shape test when the step ends with one; a fault goes into `faults` (and marks the
/// pass faulty). Shared by the fused pass and the staged [`crate::dynamics::stages::integrate`].
#[inline(always)]
pub(crate) fn integrate_one(
    pass: &Pass<'_>,
    body: Integrand<'_>,
    integrator: &mut Scratch,
    faults: &mut Vec<(u64, Entity, Fault, u32)>,
    met: &mut Met,
) {
    let Pass {
        physics,
        torus,
        step,
        check,
        ..
    } = *pass;
    let points = body.points;
    let springs = body.springs;
    let stepped = step_body(
        physics,
        torus,
        step,
        points,
        body.frictions,
        springs,
        body.hinges,
        (body.swings, body.oscillators),
        integrator,
    );
    if let Some(moved) = stepped.moved {
        body.travel.displacement += moved;
    }
    // The guard's shape test, every few steps (unless the step itself faulted).
    let fault = match stepped.fault {
        None if check => guard_check(
            physics,
            torus,
            points,
            springs,
            body.hinges,
            body.guard,
            &stepped,
            integrator,
            met,
        ),
        fault => fault,
    };
    if let Some(fault) = fault {
        faults.push((body.id, body.entity, fault, stepped.substeps));
        pass.faulty.store(true, Ordering::Relaxed);
    }
}

/// The guard's shape test of one stepped body, every [`SHAPE_CHECK_EVERY`] steps: a stretch
/// past the limit, or (with no damping at all) an energy past it; and the numbers the body met,
/// into `met`. What of it depends on the body alone (its longest swing, its rates) is kept in
/// its [`GuardMemo`] by [`refresh_bodies`]. Out of line: it runs at one step in eight, and kept
/// in the loop it would crowd the registers of every step's.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn guard_check(
    physics: &Physics,
    torus: &Torus,
    points: &[PointState],
    springs: &[Spring],
    hinges: &[Hinge],
    guard: &GuardMemo,
    stepped: &Stepped,
    integrator: &mut Scratch,
    met: &mut Met,
) -> Option<Fault> {
    let shape = guard.shape_check(physics, torus, points, springs);
    // Point friction counts where a segment's swing (its sensor's addition included) can make a
    // point stick now ([`GuardMemo::sticks`]); the preflight, before any reading, counts every
    // segment with friction or a sensor.
    let (h_omega, h_lambda) = guard.numbers(
        physics,
        points,
        springs,
        hinges,
        stepped.substeps,
        &mut integrator.load,
    );
    met.body(stepped.substeps, h_omega, h_lambda, &shape);
    shape.fault
}

/// What [`refresh_bodies`] looks at of a creature whose description or points changed.
type Described<'a> = (
    Ref<'a, Points>,
    &'a mut Frictions,
    Ref<'a, Segments>,
    Ref<'a, Sensors>,
    Ref<'a, SensorReadings>,
    &'a mut Springs,
    &'a mut Oscillation,
    &'a mut GuardMemo,
    Option<&'a mut Hinges>,
);

/// Brings what the body pass derives from a body's description up to date, for the bodies
/// whose description changed since it last ran (the newborn too): its springs' ends and
/// constants when its [`Segments`] changed, its swings when its segments, sensors or readings
/// did, its lists to the lengths of its points and segments, and what the guard keeps of it
/// ([`GuardMemo`]). And notes in [`PartsMoved`] whether something other than the body pass
/// moved points (the body pass's writes leave no change mark).
#[allow(clippy::type_complexity)]
pub fn refresh_bodies(
    physics: Res<Physics>,
    mut moved: ResMut<PartsMoved>,
    mut load: Local<Vec<[f64; 2]>>,
    mut bodies: Query<
        Described<'_>,
        Or<(
            Changed<Points>,
            Changed<Segments>,
            Changed<Sensors>,
            Changed<SensorReadings>,
        )>,
    >,
) {
    let mut others_moved = false;
    for (
        points,
        mut frictions,
        segments,
        sensors,
        readings,
        mut springs,
        mut oscillation,
        mut guard,
        mut hinges,
    ) in &mut bodies
    {
        others_moved |= points.is_changed() && !points.is_added();
        let n_points = points.0.len();
        if frictions.0.len() != n_points {
            frictions.bypass_change_detection().0.resize(n_points, 0.0);
        }
        let oscillation = oscillation.bypass_change_detection();
        let springs = &mut springs.bypass_change_detection().0;
        if segments.is_changed() && (springs.len() != segments.0.len() || !segments.is_added()) {
            // Each spring from its segment, keeping the drives it had (a new one's is set by
            // the next oscillation).
            let drives = springs.iter().map(|s| s.drive).collect::<Vec<_>>();
            let drives = drives
                .into_iter()
                .chain(std::iter::repeat(SegmentDrive::default()));
            *springs = Springs::of(&segments.0, drives).0;
            oscillation.oscillators.reset(0);
        }
        let n_segments = springs.len();
        if oscillation.oscillators.len() != n_segments {
            oscillation.oscillators.reset(n_segments);
        }
        // The guard's memo: what derives from the swings whenever they are rebuilt; the rates,
        // which take a pass over the points and springs, when the masses, the springs, the
        // sticking or the physics they were worked out under changed.
        let guard = guard.bypass_change_detection();
        let sticks = guard.sticks;
        if segments.is_changed()
            || oscillation.swings.len() != n_segments
            || sensors.is_changed()
            || readings.is_changed()
        {
            oscillation.swings.clear();
            oscillation
                .swings
                .extend(Swing::all_of(&segments, &sensors, &readings));
            guard.refresh_swings(n_segments, &oscillation.swings);
            if let Some(hinges) = hinges.as_mut() {
                for h in &mut hinges.bypass_change_detection().0 {
                    h.follow(&readings);
                }
            }
        }
        let physics_changed = guard
            .rates
            .is_none_or(|(kept, ..)| kept.to_bits() != guard.point_damping(&physics).to_bits());
        if segments.is_changed() || points.is_changed() || guard.sticks != sticks || physics_changed
        {
            let hinges = Hinges::of(hinges.as_deref());
            guard.refresh_rates(&physics, &points.0, springs, hinges, &mut load);
        }
    }
    moved.0 = others_moved;
}
