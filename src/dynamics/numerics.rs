//! What a run's numerics met: the largest stability numbers, substeps and stretch the guard saw
//! ([`NumericsRecord`], kept by the body pass, saved in checkpoints, reported in `summary.json`
//! and, per census interval, in `census.csv`), a warning for a run that came close to a limit
//! ([`NumericsSummary::warnings`], from [`NEAR_LIMIT`] of it), and an optional step-doubling
//! estimate of one body's error per step ([`step_doubling`]).
//!
//! The numbers are those of [`crate::dynamics::stability`], met at the guard's shape tests
//! (every [`crate::dynamics::stability::SHAPE_CHECK_EVERY`] steps) for every body alive then:
//! h·ω_max by the body's bound and h·λ of its strongest damping
//! ([`crate::dynamics::stability::body_numbers`], with h = dt/substeps the step actually used,
//! and full point friction k_f for a body one of whose segments (with its sensor's addition)
//! can make a point stick, none otherwise, as the preflight counts a body that cannot stick),
//! and the longest segment against its body's longest rest length and
//! against the guard's stretch limit ([`Shape`]). Each is a maximum over bodies and checks, so
//! it depends neither on the order of the ECS tables nor on the threads; a checkpoint holds the
//! record, so a resumed run reports what an uninterrupted one does.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::base::clock::SimClock;
use crate::base::labels::BodyStages;
use crate::base::physics::{Integrator, Physics};
use crate::base::text::short;
use crate::base::torus::Torus;
use crate::body::hinge::Hinges;
use crate::body::{
    Creature, Frictions, Organs, Points, Segments, SensorReadings, Sensors, Springs,
};
use crate::dynamics::friction::accumulate_body;
use crate::dynamics::integrators::{Scratch, step_body};
use crate::dynamics::oscillation::{Oscillators, Swing, oscillate_body};
use crate::dynamics::stability::{STRETCH_LIMIT, Shape};

/// A run that met a stability limit or the stretch limit this closely (its largest h·ω, h·λ or
/// stretch at least this fraction of the limit) says so at its end.
pub const NEAR_LIMIT: f64 = 0.8;

/// The largest numbers one or more bodies met at the guard's shape tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Met {
    /// Fewest and most substeps used (0: no body checked).
    pub substeps_min: u32,
    pub substeps_max: u32,
    /// Largest h·ω_max (body bound) and h·λ (strongest damping).
    pub h_omega: f64,
    pub h_lambda: f64,
    /// Longest segment in its body's longest rest lengths, and over the guard's stretch limit.
    pub stretch: f64,
    pub stretch_of_limit: f64,
}

impl Met {
    /// One body's numbers at a check.
    pub fn body(&mut self, substeps: u32, h_omega: f64, h_lambda: f64, shape: &Shape) {
        self.absorb(&Met {
            substeps_min: substeps,
            substeps_max: substeps,
            h_omega,
            h_lambda,
            stretch: shape.stretch(),
            stretch_of_limit: shape.of_limit(),
        });
    }

    /// The larger of both (the fewer substeps): the same whatever the order.
    pub fn absorb(&mut self, other: &Met) {
        self.substeps_min = match (self.substeps_min, other.substeps_min) {
            (0, b) => b,
            (a, 0) => a,
            (a, b) => a.min(b),
        };
        self.substeps_max = self.substeps_max.max(other.substeps_max);
        self.h_omega = self.h_omega.max(other.h_omega);
        self.h_lambda = self.h_lambda.max(other.h_lambda);
        self.stretch = self.stretch.max(other.stretch);
        self.stretch_of_limit = self.stretch_of_limit.max(other.stretch_of_limit);
    }
}

/// The step-doubling estimates made over some steps ([`step_doubling`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Estimates {
    pub count: u64,
    /// Largest point-position difference between one step of h and two of h/2, and the largest
    /// of it over the body's mean segment length.
    pub difference: f64,
    pub ratio: f64,
}

impl Estimates {
    fn add(&mut self, e: &StepDoubling) {
        self.count += 1;
        self.difference = self.difference.max(e.difference);
        self.ratio = self.ratio.max(e.ratio());
    }
}

/// What a run's numerics met, from step `since` on. A resource of the world, kept by the body
/// pass; in checkpoints from format 3 on.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NumericsRecord {
    /// The step the record starts at: 0, or the step of a checkpoint written before records
    /// were kept (format 1 or 2) that the run was resumed from.
    pub since: u64,
    /// Steps whose every point the guard checked (steps integrated).
    pub guard_steps: u64,
    /// Steps on which the guard's shape test (and this record) looked at every body.
    pub shape_checks: u64,
    /// Over the whole run.
    pub met: Met,
    pub estimates: Estimates,
    /// Since the last census row ([`NumericsRecord::take_interval`]).
    pub interval: Met,
    pub interval_estimates: Estimates,
}

impl NumericsRecord {
    /// Adds what one shape check found.
    pub fn check(&mut self, met: &Met) {
        self.met.absorb(met);
        self.interval.absorb(met);
    }

    /// Adds a step-doubling estimate.
    pub fn estimate(&mut self, e: &StepDoubling) {
        self.estimates.add(e);
        self.interval_estimates.add(e);
    }

    /// What was met since the last call (for a census row), and starts a new interval.
    pub fn take_interval(&mut self) -> (Met, Estimates) {
        (
            std::mem::take(&mut self.interval),
            std::mem::take(&mut self.interval_estimates),
        )
    }
}

/// `summary.json`'s `numerics`: the record against the limits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NumericsSummary {
    /// Step the numbers were kept from (0; later for a run resumed from a checkpoint of an
    /// earlier version).
    pub since_step: u64,
    /// Steps whose every point the guard checked, and steps with its shape test, which the
    /// numbers below are the largest over.
    pub steps_checked: u64,
    pub shape_checks: u64,
    /// Fewest and most substeps a body was stepped with (h = dt/substeps).
    pub substeps_min: u32,
    pub substeps_max: u32,
    /// Largest h·ω_max (body bound) met, the integrator's limit, and their ratio.
    pub h_omega_max: f64,
    pub h_omega_limit: f64,
    pub h_omega_of_limit: f64,
    /// Largest h·λ met (point and spring damping added), the integrator's limit and their
    /// ratio. The limit is the stability limit of the explicit methods, and for
    /// `SplitExactDamping`, which is stable at any damping, its accuracy limit
    /// ([`Integrator::damping_accuracy_limit`]: past it bodies crawl too slowly); which of the
    /// two, in `h_lambda_limit_is` (`"stability"` or `"accuracy"`). `None` only for a method with
    /// neither.
    pub h_lambda_max: f64,
    pub h_lambda_limit: Option<f64>,
    pub h_lambda_limit_is: &'static str,
    pub h_lambda_of_limit: f64,
    /// Longest segment met in its body's longest rest lengths, the guard's limit in that unit
    /// ([`STRETCH_LIMIT`]), and the longest over the limit the guard applied (which is a
    /// quarter of the world's shorter side where that is less).
    pub stretch_max: f64,
    pub stretch_limit: f64,
    pub stretch_of_limit: f64,
    /// Step-doubling estimates made, and the largest difference (and its ratio to the body's
    /// mean segment length) met; none without estimates.
    pub step_error_estimates: u64,
    pub step_error_max: Option<f64>,
    pub step_error_ratio_max: Option<f64>,
    /// The fraction of a limit from which a run warns ([`NEAR_LIMIT`]).
    pub warn_from: f64,
}

impl NumericsSummary {
    /// The record of a run by `integrator`.
    pub fn of(record: &NumericsRecord, integrator: Integrator) -> NumericsSummary {
        let m = &record.met;
        let damping_limit = integrator.damping_accuracy_limit();
        let limit_is = if integrator.damping_limit().is_finite() {
            "stability"
        } else {
            "accuracy"
        };
        let e = &record.estimates;
        NumericsSummary {
            since_step: record.since,
            steps_checked: record.guard_steps,
            shape_checks: record.shape_checks,
            substeps_min: m.substeps_min,
            substeps_max: m.substeps_max,
            h_omega_max: m.h_omega,
            h_omega_limit: integrator.spring_limit(),
            h_omega_of_limit: m.h_omega / integrator.spring_limit(),
            h_lambda_max: m.h_lambda,
            h_lambda_limit: damping_limit.is_finite().then_some(damping_limit),
            h_lambda_limit_is: limit_is,
            h_lambda_of_limit: m.h_lambda / damping_limit,
            stretch_max: m.stretch,
            stretch_limit: STRETCH_LIMIT,
            stretch_of_limit: m.stretch_of_limit,
            step_error_estimates: e.count,
            step_error_max: (e.count > 0).then_some(e.difference),
            step_error_ratio_max: (e.count > 0).then_some(e.ratio),
            warn_from: NEAR_LIMIT,
        }
    }

    /// What came within [`NEAR_LIMIT`] of a limit, one phrase each (none: nothing did).
    pub fn warnings(&self) -> Vec<String> {
        let percent = |x: f64| format!("{:.0} %", 100.0 * x);
        let mut out = Vec::new();
        if self.h_omega_of_limit >= NEAR_LIMIT {
            out.push(format!(
                "h·ω_max reached {} ({} of the stability limit {})",
                short(self.h_omega_max),
                percent(self.h_omega_of_limit),
                short(self.h_omega_limit)
            ));
        }
        if let Some(limit) = self.h_lambda_limit
            && self.h_lambda_of_limit >= NEAR_LIMIT
        {
            out.push(format!(
                "h·λ reached {} ({} of the {} limit {}{})",
                short(self.h_lambda_max),
                percent(self.h_lambda_of_limit),
                self.h_lambda_limit_is,
                short(limit),
                if self.h_lambda_limit_is == "accuracy" {
                    ": stable, but damping this stiff for the step makes bodies crawl too slowly"
                } else {
                    ""
                }
            ));
        }
        if self.stretch_of_limit >= NEAR_LIMIT {
            out.push(format!(
                "a segment stretched to {} times its body's longest rest length ({} of the \
                 guard's stretch limit)",
                short(self.stretch_max),
                percent(self.stretch_of_limit)
            ));
        }
        out
    }

    /// The line a run that came close to a limit ends with (after `warning: FILE: `), if any.
    pub fn warning(&self) -> Option<String> {
        let near = self.warnings();
        (!near.is_empty()).then(|| {
            format!(
                "the run came within {:.0} % of a limit: {}; its results may be inaccurate, and \
                 past a stability limit the guard stops a run (a smaller dt, more substeps or \
                 `auto_substeps: true` keep it further off)",
                100.0 * NEAR_LIMIT,
                near.join("; ")
            )
        })
    }
}

/// One step-doubling estimate: one body's next step taken from its present state once with the
/// step h the run uses and once as two steps of h/2, on copies.
#[derive(Debug, Clone, PartialEq)]
pub struct StepDoubling {
    /// The body (the live creature with a mouth of lowest id) and the step estimated (from `step` to
    /// `step + 1`).
    pub creature: u64,
    pub step: u64,
    /// The substeps of the step at h (h = dt/substeps; the other takes twice as many).
    pub substeps: u32,
    /// The largest distance between a point's two results.
    pub difference: f64,
    /// The body's mean segment length (base lengths).
    pub size: f64,
    /// The point positions after the step at h: what the run's own next step gives.
    pub once: Vec<DVec2>,
}

impl StepDoubling {
    /// The difference in mean segment lengths (the difference itself for a body whose segments
    /// all have length 0).
    pub fn ratio(&self) -> f64 {
        if self.size > 0.0 {
            self.difference / self.size
        } else {
            self.difference
        }
    }
}

/// The step-doubling estimate of the next step of the live creature with a mouth of lowest id
/// (of lowest id, if none has a mouth: food never moves), if there is one and the world
/// integrates: its state copied (the drives and frictions its next step will
/// have worked out as the body pass does), stepped once at h = dt/substeps and twice at h/2,
/// and the two compared point by point. Nothing of the world is changed: the run's result
/// does not depend on whether estimates are made.
pub fn step_doubling(world: &mut World) -> Option<StepDoubling> {
    let physics = *world.get_resource::<Physics>()?;
    let torus = *world.get_resource::<Torus>()?;
    let step = world.get_resource::<SimClock>()?.step;
    let stages = world
        .get_resource::<BodyStages>()
        .copied()
        .unwrap_or_default();
    if !stages.integration {
        return None;
    }
    let mut query = world.query::<(
        &Creature,
        &Points,
        &Frictions,
        &Segments,
        &Springs,
        &Sensors,
        &SensorReadings,
        &Organs,
        Option<&Hinges>,
    )>();
    let (creature, points, frictions, segments, springs, sensors, readings, _, hinges) = query
        .iter(world)
        .min_by_key(|b| (b.7.mouth.is_none(), b.0.id))?;
    let hinges = Hinges::of(hinges);
    let swings: Vec<Swing> = Swing::all_of(segments, sensors, readings).collect();
    // The rolling sin/cos are a function of (segment, step, dt) alone: starting them afresh
    // gives the stage's bits.
    let mut oscillators = Oscillators::unset(swings.len());
    let mut springs = springs.0.to_vec();
    let mut frictions = frictions.0.to_vec();
    frictions.resize(points.0.len(), 0.0);
    if stages.oscillation && springs.len() == swings.len() {
        oscillate_body(
            step,
            physics.dt,
            false,
            &swings,
            &mut oscillators,
            &mut springs,
        );
    }
    if stages.friction {
        accumulate_body(&mut frictions, &springs, &mut Vec::new());
    }
    let mut scratch = Scratch::default();
    let mut once = points.0.to_vec();
    let stepped = step_body(
        &physics,
        &torus,
        step,
        &mut once,
        &frictions,
        &springs,
        hinges,
        (&swings, &oscillators),
        &mut scratch,
    );
    let halves = Physics {
        substeps: stepped.substeps.saturating_mul(2),
        auto_substeps: false,
        ..physics
    };
    let mut twice = points.0.to_vec();
    step_body(
        &halves,
        &torus,
        step,
        &mut twice,
        &frictions,
        &springs,
        hinges,
        (&swings, &oscillators),
        &mut scratch,
    );
    let difference = once
        .iter()
        .zip(&twice)
        .map(|(a, b)| torus.minimum_image(a.position - b.position).length())
        .fold(0.0, f64::max);
    let lengths = &segments.0;
    let size = if lengths.is_empty() {
        0.0
    } else {
        lengths.iter().map(|s| s.length).sum::<f64>() / lengths.len() as f64
    };
    Some(StepDoubling {
        creature: creature.id,
        step,
        substeps: stepped.substeps,
        difference,
        size,
        once: once.iter().map(|p| p.position).collect(),
    })
}
