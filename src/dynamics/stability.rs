//! Numerical stability: the limits of each integrator, the per-step guard that stops a run
//! whose numbers blow up, and automatic substeps.
//!
//! **Stability numbers.** For a segment of stiffness k_s between masses m_a and m_b, an
//! undamped spring on its own oscillates at ω = √(k_s/μ), μ = m_a m_b/(m_a + m_b) the reduced
//! mass; an explicit method is stable while h·ω stays below its limit
//! ([`Integrator::spring_limit`]: 2 for the Euler kick and Verlet, 2√2 for RK4), h the time step
//! or substep. A point joined to several segments oscillates faster: the body's bound is
//! ω_max² ≤ maxᵢ 2 Σ_{k at i} k_s / mᵢ (Gershgorin). Damping gives rates λ = (c + k_f)/mᵢ and
//! 2 Σ k_d / mᵢ, which explicit methods need below their damping limit
//! ([`Integrator::damping_limit`]); [`Integrator::SplitExactDamping`] solves damping exactly and
//! has none. Modified Euler (the original's) is given the kick's limit of 2, but without damping
//! it gains a factor √(1 + h²ω²/2) of amplitude per step at any h.
//!
//! **The guard.** The integrators check every point after every step ([`Fault::check`]): a
//! non-finite position or velocity, or a move of more than a quarter of the world's shorter side
//! in one step ([`crate::base::torus::Torus::runaway_distance`]). The first fault is kept in
//! [`Instability`]; the step runner stops there ([`crate::sim::schedule::run_steps`]), and
//! `stickyfeet run` exits with [`Unstable`]'s message: the step, the creature and segment, the
//! parameters, the stability numbers against the limit, and what to change.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::bounds::MAX_SUBSTEPS;
use crate::base::physics::{Integrator, Physics};
use crate::base::text::{fixed, short};
use crate::body::{PointState, Spring};

/// Margin kept below an integrator's limit when substeps are chosen automatically (the body
/// bound already over-estimates ω).
pub const AUTO_SUBSTEP_MARGIN: f64 = 0.5;

/// What went wrong with a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// Its position or velocity is NaN or infinite.
    NonFinite,
    /// It moved more than a quarter of the world in one step.
    Runaway,
}

/// The first bad point of a body after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// Local index of the point.
    pub point: u16,
    pub kind: FaultKind,
}

impl Fault {
    /// The fault of point `index` that moved from `start` to `position` with `velocity`, if any.
    #[inline]
    pub fn check(
        index: usize,
        start: DVec2,
        position: DVec2,
        velocity: DVec2,
        runaway: f64,
    ) -> Option<Fault> {
        let moved = (position - start).length_squared();
        // Written so that NaN fails the first test.
        if !(position.is_finite() && velocity.is_finite()) {
            Some(Fault {
                point: index as u16,
                kind: FaultKind::NonFinite,
            })
        } else if moved > runaway * runaway {
            Some(Fault {
                point: index as u16,
                kind: FaultKind::Runaway,
            })
        } else {
            None
        }
    }
}

/// The stability numbers of one body under some physics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numbers {
    /// Index of the segment with the largest h·√(k_s/μ), and that number.
    pub worst_segment: Option<(usize, f64)>,
    /// h·ω_max by the body's bound.
    pub body_spring: f64,
    /// h·λ of the strongest damping (point friction at full stickiness, or spring damping).
    pub damping: f64,
    /// The substep h the numbers are for.
    pub h: f64,
}

impl Numbers {
    /// The numbers of a body with `points` and `segments` under `physics` with `substeps`.
    pub fn of(
        physics: &Physics,
        points: &[PointState],
        segments: &[Spring],
        substeps: u32,
    ) -> Numbers {
        let h = physics.dt / f64::from(substeps.max(1));
        let n = points.len();
        let mut worst: Option<(usize, f64)> = None;
        for (k, s) in segments.iter().enumerate() {
            let (a, b) = (s.a as usize, s.b as usize);
            if a >= n || b >= n {
                continue;
            }
            let inverse = 1.0 / points[a].mass + 1.0 / points[b].mass;
            let number = h * (s.stiffness * inverse).sqrt();
            if worst.is_none_or(|(_, w)| number > w || number.is_nan()) {
                worst = Some((k, number));
            }
        }
        let (spring, damping) = body_rates(physics, points, segments, &mut Vec::new());
        Numbers {
            worst_segment: worst,
            body_spring: h * spring.sqrt(),
            damping: h * damping,
            h,
        }
    }
}

/// A body's bound ω_max² ≤ maxᵢ 2 Σ_{k at i} k_s / mᵢ (Gershgorin) and its strongest damping
/// rate, maxᵢ of 2 Σ k_d / mᵢ and (c + k_f) / mᵢ (`load` is scratch). What both the guard's
/// numbers and the automatic substeps are computed from.
fn body_rates(
    physics: &Physics,
    points: &[PointState],
    segments: &[Spring],
    load: &mut Vec<[f64; 2]>,
) -> (f64, f64) {
    let n = points.len();
    load.clear();
    load.resize(n, [0.0; 2]);
    for s in segments {
        let (a, b) = (s.a as usize, s.b as usize);
        if a < n && b < n {
            for i in [a, b] {
                load[i][0] += s.stiffness;
                load[i][1] += s.damping;
            }
        }
    }
    let mut spring: f64 = 0.0;
    let mut damping: f64 = 0.0;
    for (p, [k, d]) in points.iter().zip(load.iter()) {
        spring = spring.max(2.0 * k / p.mass);
        damping = damping.max((2.0 * d).max(physics.base_damping + physics.friction) / p.mass);
    }
    (spring, damping)
}

/// The substeps a body needs each step to keep its stability numbers below the integrator's
/// limits (with [`AUTO_SUBSTEP_MARGIN`]), from 1 to [`MAX_SUBSTEPS`] (`load` is scratch).
pub fn substeps_needed(
    physics: &Physics,
    points: &[PointState],
    segments: &[Spring],
    load: &mut Vec<[f64; 2]>,
) -> u32 {
    let (spring, damping) = body_rates(physics, points, segments, load);
    let integrator = physics.integrator;
    let dt = physics.dt;
    let need_spring = dt * spring.sqrt() / (AUTO_SUBSTEP_MARGIN * integrator.spring_limit());
    let need_damping = dt * damping / (AUTO_SUBSTEP_MARGIN * integrator.damping_limit());
    let need = need_spring.max(need_damping).ceil();
    if need.is_nan() || need >= f64::from(MAX_SUBSTEPS) {
        MAX_SUBSTEPS
    } else {
        (need as u32).max(1)
    }
}

/// A run stopped by the guard: where, what, and what to change.
#[derive(Debug, Clone, PartialEq)]
pub struct Unstable {
    /// The step whose integration went wrong (its state is the one after that step).
    pub step: u64,
    /// The creature's id and entity.
    pub creature: u64,
    pub entity: Entity,
    pub fault: Fault,
    pub physics: Physics,
    /// Substeps the step used.
    pub substeps: u32,
    pub numbers: Numbers,
    /// The worst segment's end points and parameters (k_s, k_d, masses of its ends).
    pub segment: Option<(u16, u16, f64, f64, f64, f64)>,
}

impl Unstable {
    /// The fault of creature `creature` (`entity`) found after `step`, with its body's numbers.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        step: u64,
        creature: u64,
        entity: Entity,
        fault: Fault,
        physics: &Physics,
        substeps: u32,
        points: &[PointState],
        segments: &[Spring],
    ) -> Unstable {
        let numbers = Numbers::of(physics, points, segments, substeps);
        let segment = numbers.worst_segment.and_then(|(k, _)| {
            let s = segments.get(k)?;
            let ma = points.get(s.a as usize)?.mass;
            let mb = points.get(s.b as usize)?.mass;
            Some((s.a, s.b, s.stiffness, s.damping, ma, mb))
        });
        Unstable {
            step,
            creature,
            entity,
            fault,
            physics: *physics,
            substeps,
            numbers,
            segment,
        }
    }
}

impl std::fmt::Display for Unstable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.physics;
        let integrator = p.integrator;
        let what = match self.fault.kind {
            FaultKind::NonFinite => "its position or velocity is not a finite number",
            FaultKind::Runaway => "it moved more than a quarter of the world in one step",
        };
        write!(
            f,
            "the simulation became unstable at step {}: creature {}, point {}: {what}.",
            self.step, self.creature, self.fault.point
        )?;
        if let (Some((k, number)), Some((a, b, ks, kd, ma, mb))) =
            (self.numbers.worst_segment, self.segment)
        {
            write!(
                f,
                " Its stiffest segment is segment {k} (points {a}–{b}, k_s = {}, k_d = {}, \
                 masses {} and {}): dt·√(k_s/μ) = {} with μ the reduced mass,",
                short(ks),
                short(kd),
                short(ma),
                short(mb),
                fixed(number, 3),
            )?;
        }
        let h = self.numbers.h;
        write!(
            f,
            " h·ω_max = {} for the whole body and h·λ = {} for its strongest damping, with \
             h = dt/substeps = {}/{} = {}; {} is stable below h·ω = {} and h·λ = {}.",
            fixed(self.numbers.body_spring, 3),
            fixed(self.numbers.damping, 3),
            short(p.dt),
            self.substeps,
            short(h),
            integrator.name(),
            fixed(integrator.spring_limit(), 3),
            fixed(integrator.damping_limit(), 3),
        )?;
        let spring_ratio = self.numbers.body_spring / integrator.spring_limit();
        let damping_ratio = self.numbers.damping / integrator.damping_limit();
        let ratio = spring_ratio.max(damping_ratio);
        if ratio.is_finite() && ratio >= 1.0 {
            let factor = (ratio / AUTO_SUBSTEP_MARGIN).ceil().max(2.0);
            let substeps = (f64::from(self.substeps) * factor) as u64;
            if substeps > u64::from(MAX_SUBSTEPS) {
                write!(
                    f,
                    " Fix: a smaller dt, dt ≤ {:.3e}: even {MAX_SUBSTEPS} substeps, the most, \
                     are too few.",
                    p.dt / factor,
                )
            } else if integrator == Integrator::ModifiedEuler {
                write!(
                    f,
                    " Fix: `integrator: SplitExactDamping` (or SemiImplicitEuler, VelocityVerlet) \
                     with `substeps: {substeps}` or `auto_substeps: true` in the scenario's \
                     physics; modified Euler gains a factor √(1 + (h·ω)²/2) of amplitude per \
                     substep on any vibration that damping does not outweigh, so substeps alone \
                     rarely save it."
                )
            } else {
                write!(
                    f,
                    " Fix: set `substeps: {substeps}` (or `auto_substeps: true`) in the \
                     scenario's physics, or dt ≤ {:.3e}",
                    p.dt / factor,
                )?;
                if damping_ratio >= spring_ratio && integrator != Integrator::SplitExactDamping {
                    write!(
                        f,
                        ", or `integrator: SplitExactDamping`, which is stable for any damping"
                    )?;
                }
                write!(f, ".")
            }
        } else if integrator == Integrator::ModifiedEuler && p.base_damping == 0.0 {
            write!(
                f,
                " The numbers are within the limits, but modified Euler gains energy at any dt \
                 when nothing damps a motion (here base_damping = 0): use `integrator: \
                 SemiImplicitEuler`, `VelocityVerlet` or `SplitExactDamping`, or give \
                 base_damping > 0."
            )
        } else {
            write!(
                f,
                " The numbers are within the limits, so the cause is elsewhere: a non-finite \
                 value in the creature or the scenario, or a body far from its rest shape. Try \
                 `auto_substeps: true` or a smaller dt to confirm."
            )
        }
    }
}

impl std::error::Error for Unstable {}

/// The first instability of the run, if any. While it is set the step runner does not step.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct Instability(pub Option<Box<Unstable>>);
