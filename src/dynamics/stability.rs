//! Numerical stability: the limits of each integrator, the per-step guard that stops a run
//! whose numbers blow up, and automatic substeps.
//!
//! **Stability numbers.** For a segment of stiffness k_s between masses m_a and m_b, an
//! undamped spring on its own oscillates at ω = √(k_s/μ), μ = m_a m_b/(m_a + m_b) the reduced
//! mass; an explicit method is stable while h·ω stays below its limit
//! ([`Integrator::spring_limit`]: 2 for the Euler kick and Verlet, 2√2 for RK4), h the time step
//! or substep. A point joined to several segments oscillates faster: the body's bound is
//! ω_max² ≤ maxᵢ 2 Σ_{k at i} k_s / mᵢ (Gershgorin). Damping gives a rate λ, the point
//! damping's (c + k_f)/m over the lightest point plus the springs' (at most D_a/m_a + D_b/m_b
//! over the segments a–b, D the k_d summed at a point: [`Rates`]), which explicit methods need
//! strictly below their damping limit ([`Integrator::damping_limit`]);
//! [`Integrator::SplitExactDamping`] solves damping exactly and has none, but counts it for
//! accuracy ([`Integrator::damping_use`], [`stiff_damping_note`]). Modified Euler (the
//! original's) is given the kick's limit of 2 and, since it gains a factor √(1 + h²ω²/2) of
//! amplitude per step on an undamped vibration, a growth number too ([`euler_gain`]): h·ω²/2
//! below the damping rate the stiffest vibration is sure of.
//!
//! **The guard.** The integrators check every point after every step ([`Fault::check`]): a
//! non-finite position or velocity, or a move of more than a quarter of the world's shorter side
//! in one step ([`crate::base::torus::Torus::runaway_distance`]). Every [`SHAPE_CHECK_EVERY`]
//! steps the body pass adds [`shape_check`]: a segment past the stretch limit, or, in a scene
//! with no damping at all, an energy past its bound. The first fault is kept in
//! [`Instability`]; the step runner stops there ([`crate::sim::schedule::run_steps`]), and
//! `stickyfeet run` exits with [`Unstable`]'s message: the step, the creature and segment, the
//! parameters, the stability numbers against the limit, and what to change (every count and dt
//! it names holds the body within the limits).
//!
//! **The preflight.** Before a fresh run's first step, [`preflight`] computes the numbers of
//! every founding body at the substeps it would use and refuses the scene if one reaches the
//! integrator's limits, with the same message; its fixes ([`Unstable::hints`]) are each checked
//! against the body before they are printed.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::bounds::MAX_SUBSTEPS;
use crate::base::physics::{Integrator, Physics};
use crate::base::text::{fixed, short};
use crate::base::torus::Torus;
use crate::body::hinge::{Hinge, Hinges};
use crate::body::{PointState, Spring};
use crate::dynamics::oscillation::Swing;

/// Margin kept below an integrator's limit when substeps are chosen automatically (the body
/// bound already over-estimates ω).
pub const AUTO_SUBSTEP_MARGIN: f64 = 0.5;

/// What went wrong with a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Its position or velocity is NaN or infinite.
    NonFinite,
    /// It moved more than a quarter of the world in one step.
    Runaway,
    /// One of its segments is longer than the stretch limit ([`shape_check`]): `length`
    /// against `limit`, which is [`STRETCH_LIMIT`] × the body's longest rest length, or a
    /// quarter of the world's shorter side when that is less (`world`).
    Stretched {
        segment: u16,
        length: f64,
        limit: f64,
        world: bool,
    },
    /// In a scene with no damping at all, the body's internal energy (kinetic about its centre
    /// of mass, plus its springs') passed `limit`, the energy its springs would hold each
    /// stretched by [`ENERGY_REACH`] × the body's longest rest length ([`shape_check`]).
    Energy { energy: f64, limit: f64 },
    /// Found before the first step ([`preflight`]): the body's stability numbers exceed the
    /// integrator's limits at the substeps it would use.
    BeyondLimits,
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

/// The guard's stretch limit: a segment longer than this many times its body's longest rest
/// length (L·(1 + |a|) of its longest segment, the sensor's addition to a included) stops the
/// run. Measured (docs/numerics.md, "The guard"): in the main job (2,000,000 steps of the lone-ancestor
/// world) no segment passes 2.44 times it (seeds 1 to 3: 2.44, 1.77, 2.04; a newborn's new
/// segment may start stretched, a connection's rest length being clamped to 1.5), and on the
/// bundled bodies alone under every integrator none passes 1.22 times it.
pub const STRETCH_LIMIT: f64 = 6.0;

/// The energy test's reach ([`shape_check`]): in a scene with no damping, a body with more
/// internal energy than its springs would hold each stretched by this many times its longest
/// rest length is stopped.
pub const ENERGY_REACH: f64 = 2.0;

/// The guard's shape test ([`shape_check`]) runs after every step whose count is a multiple of
/// this (it costs a pass over the segments).
pub const SHAPE_CHECK_EVERY: u64 = 8;

/// Whether a scene has no damping at all for a body with `springs`: no base damping, no
/// friction, no spring damping. Only there is the energy test of [`shape_check`] run.
#[inline]
pub fn undamped(physics: &Physics, springs: &[Spring]) -> bool {
    physics.base_damping == 0.0
        && physics.friction == 0.0
        && springs.iter().all(|s| s.damping == 0.0)
}

/// What the guard's shape test found of one body ([`shape_check`]): its fault, if any, and
/// its longest segment against the body's longest rest length and the stretch limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    pub fault: Option<Fault>,
    /// The longest segment's length (up to the first stretched one, when one is).
    pub longest: f64,
    /// The body's longest rest length: L·(1 + |a|) of its longest segment (0 for a body whose
    /// segments all have length 0).
    pub rest: f64,
    /// The stretch limit: [`STRETCH_LIMIT`] × `rest`, or a quarter of the world's shorter side
    /// when that is less.
    pub limit: f64,
}

impl Shape {
    /// The longest segment in the body's longest rest lengths (the measure the guard stops at
    /// [`STRETCH_LIMIT`]); 0 for a body with no rest length.
    pub fn stretch(&self) -> f64 {
        if self.rest > 0.0 {
            self.longest / self.rest
        } else {
            0.0
        }
    }

    /// The longest segment over the stretch limit (1 is where the guard stops the run).
    pub fn of_limit(&self) -> f64 {
        if self.limit > 0.0 {
            self.longest / self.limit
        } else {
            0.0
        }
    }
}

/// The guard's shape test of one body after a step: a segment longer than the stretch limit
/// (the smaller of [`STRETCH_LIMIT`] × the body's longest rest length and a quarter of the
/// world's shorter side, past which minimum-image distances stop meaning anything), or, when
/// `energy_test` (a scene with no damping, [`undamped`]), more internal energy than its springs
/// would hold each stretched by [`ENERGY_REACH`] × that rest length. `swings` gives the
/// rest lengths' bases and amplitudes (may be empty: then the springs' current rest lengths).
/// With the fault, the longest segment met ([`Shape`]).
pub fn shape_check(
    torus: &Torus,
    points: &[PointState],
    springs: &[Spring],
    swings: &[Swing],
    energy_test: bool,
) -> Shape {
    let swing_rest = swing_rest(springs.len(), swings);
    shape_check_with(torus, points, springs, swing_rest, energy_test)
}

/// The longest rest length the swings of a body's first `segments` segments can reach:
/// the largest L·(1 + |a|), 0 for none. What [`shape_check`] takes the body's longest rest length
/// from, with the springs' current ones; kept per body in [`GuardMemo`].
pub fn swing_rest(segments: usize, swings: &[Swing]) -> f64 {
    swings.iter().take(segments).fold(0.0, |rest: f64, w| {
        rest.max(w.length * (1.0 + w.amplitude.abs()))
    })
}

/// [`shape_check`] with the swings' part of the longest rest length given ([`swing_rest`]).
/// The same result: the longest rest length is a maximum (NaN left out), whatever the order its
/// terms are taken in.
pub fn shape_check_with(
    torus: &Torus,
    points: &[PointState],
    springs: &[Spring],
    swing_rest: f64,
    energy_test: bool,
) -> Shape {
    let n = points.len();
    let mut rest: f64 = swing_rest;
    for s in springs {
        rest = rest.max(s.drive.rest_length);
    }
    let (limit, world) = stretch_limit(torus, rest);
    let limit_squared = limit * limit;
    let mut longest_squared: f64 = 0.0;
    let shape = |fault: Option<Fault>, longest_squared: f64| Shape {
        fault,
        longest: longest_squared.sqrt(),
        rest,
        limit,
    };
    for (k, s) in springs.iter().enumerate() {
        let (a, b) = (s.a as usize, s.b as usize);
        if a >= n || b >= n {
            continue;
        }
        let d = torus.minimum_image(points[a].position - points[b].position);
        let squared = d.length_squared();
        // Written so that NaN fails too (the per-step check names a NaN first).
        if squared > limit_squared || squared.is_nan() {
            return shape(
                Some(Fault {
                    point: s.a,
                    kind: FaultKind::Stretched {
                        segment: k as u16,
                        length: squared.sqrt(),
                        limit,
                        world,
                    },
                }),
                longest_squared.max(squared),
            );
        }
        longest_squared = longest_squared.max(squared);
    }
    if !energy_test || rest == 0.0 {
        return shape(None, longest_squared);
    }
    let (mut mass, mut momentum, mut kinetic) = (0.0, DVec2::ZERO, 0.0);
    for p in points {
        mass += p.mass;
        momentum += p.velocity * p.mass;
        kinetic += 0.5 * p.mass * p.velocity.length_squared();
    }
    if mass > 0.0 {
        kinetic -= 0.5 * momentum.length_squared() / mass;
    }
    let reach = ENERGY_REACH * rest;
    let (mut potential, mut bound) = (0.0, 0.0);
    for s in springs {
        let (a, b) = (s.a as usize, s.b as usize);
        if a >= n || b >= n {
            continue;
        }
        let d = torus.minimum_image(points[a].position - points[b].position);
        let extension = d.length() - s.drive.rest_length;
        potential += 0.5 * s.stiffness * extension * extension;
        bound += 0.5 * s.stiffness * reach * reach;
    }
    let energy = kinetic + potential;
    let fault = (energy > bound && bound > 0.0).then_some(Fault {
        point: 0,
        kind: FaultKind::Energy {
            energy,
            limit: bound,
        },
    });
    shape(fault, longest_squared)
}

/// The guard's stretch limit for a body whose longest rest length is `rest`: [`STRETCH_LIMIT`]
/// times it, or a quarter of the world's shorter side where that is less or `rest` is 0 (true:
/// the world's limit).
#[inline]
pub fn stretch_limit(torus: &Torus, rest: f64) -> (f64, bool) {
    let quarter = torus.runaway_distance();
    let stretch = STRETCH_LIMIT * rest;
    if rest > 0.0 && stretch < quarter {
        (stretch, false)
    } else {
        (quarter, true)
    }
}

/// The stability numbers of one body under some physics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numbers {
    /// Index of the segment with the largest h·√(k_s/μ), and that number.
    pub worst_segment: Option<(usize, f64)>,
    /// h·ω_max by the body's bound.
    pub body_spring: f64,
    /// h·λ of the body's damping by its bound: `point_damping` + `spring_damping`.
    pub damping: f64,
    /// h·λ of its point damping (base damping and point friction at full stickiness, over the
    /// lightest mass) and of its springs' damping (by the bound of [`Rates`]).
    pub point_damping: f64,
    pub spring_damping: f64,
    /// Modified Euler's growth number ([`euler_gain`]): that method is stable below 1.
    pub gain: f64,
    /// The substep h the numbers are for.
    pub h: f64,
}

impl Numbers {
    /// The numbers of a body with `points` and `segments` under `physics` with `substeps`.
    pub fn of(
        physics: &Physics,
        points: &[PointState],
        segments: &[Spring],
        hinges: &[Hinge],
        substeps: u32,
    ) -> Numbers {
        Numbers::with_friction(
            physics,
            points,
            segments,
            hinges,
            substeps,
            physics.friction,
        )
    }

    /// As [`Numbers::of`], with point friction `friction` in place of `physics.friction` (0 for
    /// a body none of whose points can ever stick).
    pub fn with_friction(
        physics: &Physics,
        points: &[PointState],
        segments: &[Spring],
        hinges: &[Hinge],
        substeps: u32,
        friction: f64,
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
        let rates = Rates::of(
            physics.base_damping + friction,
            points,
            segments,
            hinges,
            &mut Vec::new(),
        );
        Numbers {
            worst_segment: worst,
            body_spring: h * rates.spring.sqrt(),
            damping: h * rates.damping(),
            point_damping: h * rates.point,
            spring_damping: h * rates.spring_damping,
            gain: euler_gain(
                physics.base_damping,
                points,
                segments,
                hinges,
                h,
                rates.spring,
            ),
            h,
        }
    }

    /// Whether these numbers are below `integrator`'s limits (NaN is not; a number at its limit
    /// is not below it): h·ω_max below its limit at this h·λ
    /// ([`Integrator::spring_limit_at`]), h·λ below its limit, and for modified Euler its growth
    /// number below 1.
    pub fn within(&self, integrator: Integrator) -> bool {
        self.body_spring < integrator.spring_limit_at(self.damping)
            && self.damping < integrator.damping_limit()
            && (integrator != Integrator::ModifiedEuler || self.gain < 1.0)
    }

    /// The largest of the numbers over their limits under `integrator` (1: at a limit).
    pub fn of_limits(&self, integrator: Integrator) -> f64 {
        let spring = self.body_spring / integrator.spring_limit_at(self.damping);
        let damping = self.damping / integrator.damping_limit();
        let gain = if integrator == Integrator::ModifiedEuler {
            self.gain
        } else {
            0.0
        };
        if spring.is_nan() || damping.is_nan() || gain.is_nan() {
            return f64::NAN;
        }
        spring.max(damping).max(gain)
    }
}

/// Modified Euler's growth number of a body at substep `h`, with `omega_squared` the bound on
/// its ω² ([`Rates::spring`]): h·ω²/2 over the damping rate its stiffest vibration is sure of.
/// The method is stable on a vibration of frequency ω damped at rate λ while h·ω²/2 < λ
/// (docs/numerics.md), so below 1. The damping a vibration of frequency ω is sure of is the base
/// damping over the heaviest mass (friction damps only a sticking point) plus ρ·ω², ρ the
/// smallest k_d/k_s of the body's segments and c_t/k_t of its hinges: a segment damps its
/// stretching at k_d/k_s times the rate its stiffness restores it. Since
/// h·ω²/2 < c/M + ρ·ω² holds for every ω up to the bound once it holds at the bound, the bound
/// is used. 0 for a body without stiffness; infinite when nothing damps its vibrations.
pub fn euler_gain(
    base_damping: f64,
    points: &[PointState],
    segments: &[Spring],
    hinges: &[Hinge],
    h: f64,
    omega_squared: f64,
) -> f64 {
    if omega_squared == 0.0 {
        return 0.0;
    }
    let heaviest = points.iter().map(|p| p.mass).fold(0.0, f64::max);
    let ratio = segments
        .iter()
        .filter(|s| s.stiffness > 0.0)
        .map(|s| s.damping / s.stiffness)
        .chain(
            hinges
                .iter()
                .filter(|h| h.stiffness > 0.0)
                .map(|h| h.damping / h.stiffness),
        )
        .fold(f64::INFINITY, f64::min);
    let ratio = if ratio.is_finite() { ratio } else { 0.0 };
    let sure = base_damping / heaviest + ratio * omega_squared;
    0.5 * h * omega_squared / sure
}

/// A body's h·ω_max by its bound and the h·λ of its strongest damping, with h = dt/`substeps`
/// and point friction `friction` (`physics.friction`, or 0 for a body none of whose points can
/// stick; `load` is scratch): [`Numbers`]'s `body_spring` and `damping`, without the pass for its
/// worst segment. What the run's record of the numbers met keeps
/// ([`crate::dynamics::numerics::NumericsRecord`]).
pub fn body_numbers(
    physics: &Physics,
    points: &[PointState],
    segments: &[Spring],
    hinges: &[Hinge],
    substeps: u32,
    friction: f64,
    load: &mut Vec<[f64; 2]>,
) -> (f64, f64) {
    let rates = body_rates(
        physics.base_damping + friction,
        points,
        segments,
        hinges,
        load,
    );
    numbers_of_rates(physics, substeps, rates)
}

/// h·ω_max and h·λ from a body's rates (the bound on ω² and the strongest damping rate, as
/// [`GuardMemo::rates`] keeps them), with h = dt/`substeps`.
#[inline]
pub fn numbers_of_rates(
    physics: &Physics,
    substeps: u32,
    (spring, damping): (f64, f64),
) -> (f64, f64) {
    let h = physics.dt / f64::from(substeps.max(1));
    (h * spring.sqrt(), h * damping)
}

/// What the guard's shape test and numbers need of a body that changes only with the body
/// itself (its springs' ends and constants, its points' masses, its swings) and the physics,
/// kept per creature so that the test at every [`SHAPE_CHECK_EVERY`]th step does not work it
/// out again: the body pass's own component, brought up to date by
/// [`crate::dynamics::body_pass::refresh_bodies`] whenever the body's [`crate::body::Points`],
/// [`crate::body::Segments`], [`crate::body::Sensors`] or [`crate::body::SensorReadings`]
/// changed (the newborn too), and read by the test ([`GuardMemo::numbers`],
/// [`GuardMemo::shape_check`]), which gives the same bits as working everything out afresh
/// ([`body_numbers`], [`shape_check`]).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq)]
pub struct GuardMemo {
    /// Whether a segment's swing (its sensor's addition included) can make a point stick now:
    /// then the body's numbers count full point friction, otherwise none.
    pub sticks: bool,
    /// The largest rest length the swings can reach ([`swing_rest`]).
    pub swing_rest: f64,
    /// No spring of the body is damped (for [`undamped`]).
    pub springs_undamped: bool,
    /// The point damping c + k_f, and the body's rates worked out with it (`body_rates`: the
    /// bound on ω², the strongest damping rate); `None` before the first refresh. Under physics
    /// that give another c + k_f the numbers are worked out afresh.
    pub rates: Option<(f64, f64, f64)>,
}

impl GuardMemo {
    /// Brings what derives from the body's swings up to date ([`Self::sticks`],
    /// [`Self::swing_rest`]), for `segments` segments.
    pub fn refresh_swings(&mut self, segments: usize, swings: &[Swing]) {
        self.sticks = swings.iter().any(|w| w.magnitude != 0.0 || w.term != 0.0);
        self.swing_rest = swing_rest(segments, swings);
    }

    /// Brings what derives from the springs and points up to date ([`Self::springs_undamped`],
    /// [`Self::rates`]), under `physics` (`load` is scratch); after [`Self::refresh_swings`].
    pub fn refresh_rates(
        &mut self,
        physics: &Physics,
        points: &[PointState],
        springs: &[Spring],
        hinges: &[Hinge],
        load: &mut Vec<[f64; 2]>,
    ) {
        // The energy test counts springs' energy only: a body with hinges has the stretch test
        // alone.
        self.springs_undamped = springs.iter().all(|s| s.damping == 0.0) && hinges.is_empty();
        let point_damping = self.point_damping(physics);
        // A hinge's rows follow its arms' rest lengths, which change every step: a body with
        // hinges has its rates worked out afresh at each test.
        self.rates = hinges.is_empty().then(|| {
            let (spring, damping) = body_rates(point_damping, points, springs, hinges, load);
            (point_damping, spring, damping)
        });
    }

    /// The point damping c + k_f of the body's numbers: base damping, and full point friction
    /// when a swing can make a point stick.
    #[inline]
    pub fn point_damping(&self, physics: &Physics) -> f64 {
        physics.base_damping + self.friction(physics)
    }

    /// The point friction the body's numbers count: full, or none for a body none of whose
    /// swings can make a point stick.
    #[inline]
    pub fn friction(&self, physics: &Physics) -> f64 {
        if self.sticks { physics.friction } else { 0.0 }
    }

    /// Whether the scene has no damping at all for this body ([`undamped`]).
    #[inline]
    pub fn undamped(&self, physics: &Physics) -> bool {
        physics.base_damping == 0.0 && physics.friction == 0.0 && self.springs_undamped
    }

    /// [`shape_check`] of the body (the energy test where it is [`Self::undamped`]).
    #[inline]
    pub fn shape_check(
        &self,
        physics: &Physics,
        torus: &Torus,
        points: &[PointState],
        springs: &[Spring],
    ) -> Shape {
        let energy_test = self.undamped(physics);
        shape_check_with(torus, points, springs, self.swing_rest, energy_test)
    }

    /// The body's h·ω_max and h·λ at `substeps` ([`body_numbers`] with [`Self::friction`]), from
    /// the kept rates, or afresh under physics other than theirs (`load` is scratch).
    pub fn numbers(
        &self,
        physics: &Physics,
        points: &[PointState],
        springs: &[Spring],
        hinges: &[Hinge],
        substeps: u32,
        load: &mut Vec<[f64; 2]>,
    ) -> (f64, f64) {
        let point_damping = self.point_damping(physics);
        match self.rates {
            Some((kept, spring, damping)) if kept.to_bits() == point_damping.to_bits() => {
                numbers_of_rates(physics, substeps, (spring, damping))
            }
            _ => numbers_of_rates(
                physics,
                substeps,
                body_rates(point_damping, points, springs, hinges, load),
            ),
        }
    }
}

/// A body's bound on ω² and on its damping rate: what both the guard's numbers and the
/// automatic substeps are computed from ([`Rates::of`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rates {
    /// ω_max² ≤ maxᵢ 2 Σ_{k at i} k_s / mᵢ (Gershgorin), a hinge's rows included.
    pub spring: f64,
    /// The point damping's rate: c + k_f over the lightest mass.
    pub point: f64,
    /// The springs' damping rate: at most the largest D_a/m_a + D_b/m_b over the segments a–b,
    /// D the k_d summed at a point (Gershgorin on the segments' damping taken segment by segment,
    /// exact for one segment); for a body with hinges, maxᵢ 2 Σ k_d / mᵢ with their rows.
    pub spring_damping: f64,
}

impl Rates {
    /// The body's damping rate: the point damping's and the springs' added (the largest rate of
    /// the sum of two dampings is at most the sum of their largest).
    pub fn damping(&self) -> f64 {
        self.point + self.spring_damping
    }

    /// The rates of a body with point damping `point_damping` (c + k_f: base damping and full
    /// friction, or base damping alone; `load` is scratch).
    pub fn of(
        point_damping: f64,
        points: &[PointState],
        segments: &[Spring],
        hinges: &[Hinge],
        load: &mut Vec<[f64; 2]>,
    ) -> Rates {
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
        if !hinges.is_empty() {
            crate::dynamics::torsion::load(hinges, segments, load);
        }
        let mut rates = Rates::default();
        for (p, [k, d]) in points.iter().zip(load.iter()) {
            rates.spring = rates.spring.max(2.0 * k / p.mass);
            rates.point = rates.point.max(point_damping / p.mass);
            if !hinges.is_empty() {
                rates.spring_damping = rates.spring_damping.max(2.0 * d / p.mass);
            }
        }
        if hinges.is_empty() {
            for s in segments {
                let (a, b) = (s.a as usize, s.b as usize);
                if a < n && b < n {
                    let rate = load[a][1] / points[a].mass + load[b][1] / points[b].mass;
                    rates.spring_damping = rates.spring_damping.max(rate);
                }
            }
        }
        rates
    }
}

/// [`Rates::of`] as (the bound on ω², the damping rate): what [`GuardMemo`] keeps.
fn body_rates(
    point_damping: f64,
    points: &[PointState],
    segments: &[Spring],
    hinges: &[Hinge],
    load: &mut Vec<[f64; 2]>,
) -> (f64, f64) {
    let rates = Rates::of(point_damping, points, segments, hinges, load);
    (rates.spring, rates.damping())
}

/// The substeps a body needs each step to keep its stability numbers below the integrator's
/// limits, and the splitting's damping within its accuracy limits ([`Integrator::damping_use`]),
/// with [`AUTO_SUBSTEP_MARGIN`], from 1 to [`MAX_SUBSTEPS`] (`load` is scratch). Modified
/// Euler's growth number ([`euler_gain`]) is not counted: the preflight refuses a body that
/// needs more for it, naming the count.
pub fn substeps_needed(
    physics: &Physics,
    points: &[PointState],
    segments: &[Spring],
    hinges: &[Hinge],
    load: &mut Vec<[f64; 2]>,
) -> u32 {
    let rates = Rates::of(
        physics.base_damping + physics.friction,
        points,
        segments,
        hinges,
        load,
    );
    let need = substeps_for(physics, &rates).ceil();
    if need.is_nan() || need >= f64::from(MAX_SUBSTEPS) {
        MAX_SUBSTEPS
    } else {
        (need as u32).max(1)
    }
}

/// The substeps (uncounted, not rounded) that keep a body of `rates` within
/// [`AUTO_SUBSTEP_MARGIN`] of `physics.integrator`'s spring limit and of its damping limits
/// ([`Integrator::damping_use`]) at `physics.dt`. The point damping in `rates` is the whole of
/// it; the springs' is told apart for the splitting's accuracy.
fn substeps_for(physics: &Physics, rates: &Rates) -> f64 {
    let integrator = physics.integrator;
    let dt = physics.dt;
    let need_spring = dt * rates.spring.sqrt() / (AUTO_SUBSTEP_MARGIN * integrator.spring_limit());
    let need_damping =
        integrator.damping_use(dt * rates.point, dt * rates.spring_damping) / AUTO_SUBSTEP_MARGIN;
    need_spring.max(need_damping)
}

/// A run stopped by the guard, or refused by the [`preflight`]: where, what, and what to change.
#[derive(Debug, Clone, PartialEq)]
pub struct Unstable {
    /// The step whose integration went wrong (its state is the one after that step); for the
    /// preflight, the step the run would start from.
    pub step: u64,
    /// The creature's id and entity.
    pub creature: u64,
    pub entity: Entity,
    pub fault: Fault,
    pub physics: Physics,
    /// Substeps the step used (or would use).
    pub substeps: u32,
    pub numbers: Numbers,
    /// The worst segment's end points and parameters (k_s, k_d, masses of its ends).
    pub segment: Option<(u16, u16, f64, f64, f64, f64)>,
    /// The body's heaviest point mass (for the base damping that would hold modified Euler).
    pub heaviest: f64,
    /// Whether its numbers count point friction (a body none of whose points can stick is
    /// judged without it).
    pub sticks: bool,
    /// The body as judged: its points, springs and hinges (to check a hint against).
    pub body: Box<(Vec<PointState>, Vec<Spring>, Vec<Hinge>)>,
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
        hinges: &[Hinge],
    ) -> Unstable {
        let numbers = Numbers::of(physics, points, segments, hinges, substeps);
        Unstable::with_numbers(
            step,
            creature,
            entity,
            fault,
            physics,
            substeps,
            (points, segments, hinges),
            true,
            numbers,
        )
    }

    /// As [`Unstable::new`], with the body's `numbers` given (counting point friction if
    /// `sticks`).
    #[allow(clippy::too_many_arguments)]
    pub fn with_numbers(
        step: u64,
        creature: u64,
        entity: Entity,
        fault: Fault,
        physics: &Physics,
        substeps: u32,
        (points, segments, hinges): (&[PointState], &[Spring], &[Hinge]),
        sticks: bool,
        numbers: Numbers,
    ) -> Unstable {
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
            heaviest: points.iter().map(|p| p.mass).fold(0.0, f64::max),
            sticks,
            body: Box::new((points.to_vec(), segments.to_vec(), hinges.to_vec())),
        }
    }

    /// The substeps of a step of dt that `integrator` needs to keep this body's numbers within
    /// [`AUTO_SUBSTEP_MARGIN`] of its limits (for the splitting, of its accuracy limits; for
    /// modified Euler, its growth number too); uncapped, infinite or NaN for numbers that are.
    fn needed(&self, integrator: Integrator) -> f64 {
        let s = f64::from(self.substeps.max(1));
        let n = &self.numbers;
        let need_spring = n.body_spring * s / (AUTO_SUBSTEP_MARGIN * integrator.spring_limit());
        let need_damping =
            integrator.damping_use(n.point_damping * s, n.spring_damping * s) / AUTO_SUBSTEP_MARGIN;
        let need_gain = if integrator == Integrator::ModifiedEuler {
            n.gain * s / AUTO_SUBSTEP_MARGIN
        } else {
            0.0
        };
        if need_spring.is_nan() || need_damping.is_nan() || need_gain.is_nan() {
            return f64::NAN;
        }
        need_spring.max(need_damping).max(need_gain).ceil().max(1.0)
    }

    /// Whether the body, under `hinted`, is within its integrator's limits at the substeps it
    /// would be stepped with, as the [`preflight`] judges it, and, under the splitting, within
    /// its accuracy limits (no [`stiff_damping_note`]).
    pub fn holds(&self, hinted: &Physics) -> bool {
        let (points, springs, hinges) = (&self.body.0, &self.body.1, &self.body.2);
        let mut load = Vec::new();
        let substeps = if hinted.auto_substeps {
            hinted
                .substeps
                .max(1)
                .max(substeps_needed(hinted, points, springs, hinges, &mut load))
        } else {
            hinted.substeps.max(1)
        };
        let friction = if self.sticks { hinted.friction } else { 0.0 };
        let numbers = Numbers::with_friction(hinted, points, springs, hinges, substeps, friction);
        let integrator = hinted.integrator;
        numbers.within(integrator)
            && (integrator != Integrator::SplitExactDamping
                || integrator.damping_use(numbers.point_damping, numbers.spring_damping) <= 1.0)
    }

    /// The changes to the scene's physics that hold the body ([`Unstable::holds`]), each as the
    /// fields to write in the scenario's physics and the physics it gives: more substeps, a
    /// smaller dt (with at most [`MAX_SUBSTEPS`] substeps), another integrator (the splitting
    /// for stiff damping; for modified Euler, also the other Euler and Verlet), or for modified
    /// Euler more base damping. Every one printed is one [`Unstable::holds`] accepts.
    pub fn hints(&self) -> Vec<(String, Physics)> {
        let p = self.physics;
        let integrator = p.integrator;
        let most = f64::from(MAX_SUBSTEPS);
        let s = self.substeps.max(1);
        let mut candidates: Vec<(String, Physics)> = Vec::new();
        // At dt·`substeps`/`need`, `substeps` substeps hold `integrator` within the margin.
        let smaller_dt = |name: &str, j: Integrator, substeps: u32, need: f64| {
            let dt = round_down(p.dt * f64::from(substeps) / need);
            let mut text = format!("{name}dt: {}", short(dt));
            if substeps > 1 || p.auto_substeps {
                text += &format!(", substeps: {substeps}");
            }
            let physics = Physics {
                dt: short(dt).parse().unwrap_or(dt),
                integrator: j,
                substeps,
                ..p
            };
            (text, physics)
        };
        let mut alternatives = vec![integrator];
        if integrator == Integrator::ModifiedEuler {
            alternatives.extend([
                Integrator::SplitExactDamping,
                Integrator::SemiImplicitEuler,
                Integrator::VelocityVerlet,
            ]);
        } else if integrator != Integrator::SplitExactDamping {
            alternatives.push(Integrator::SplitExactDamping);
        }
        for j in alternatives {
            let need = self.needed(j);
            if !need.is_finite() {
                continue;
            }
            let name = if j == integrator {
                String::new()
            } else {
                format!("integrator: {}, ", j.name())
            };
            if need <= most {
                let n = need as u32;
                if n > p.substeps.max(1) {
                    candidates.push((
                        format!("{name}substeps: {n}"),
                        Physics {
                            integrator: j,
                            substeps: n,
                            ..p
                        },
                    ));
                } else {
                    candidates.push((
                        name.trim_end_matches(", ").to_string(),
                        Physics { integrator: j, ..p },
                    ));
                }
                if j != Integrator::ModifiedEuler && !p.auto_substeps && n > p.substeps.max(1) {
                    candidates.push((
                        format!("{name}auto_substeps: true"),
                        Physics {
                            integrator: j,
                            auto_substeps: true,
                            ..p
                        },
                    ));
                }
            } else {
                candidates.push(smaller_dt(&name, j, MAX_SUBSTEPS, need));
            }
            if j == integrator {
                candidates.push(smaller_dt("", j, s, need));
            }
        }
        if let Some(base) = self.euler_base_damping() {
            candidates.push((
                format!("base_damping: {}", short(base)),
                Physics {
                    base_damping: base,
                    ..p
                },
            ));
        }
        let mut hints: Vec<(String, Physics)> = Vec::new();
        for (text, physics) in candidates {
            if !text.is_empty() && !hints.iter().any(|(t, _)| *t == text) && self.holds(&physics) {
                hints.push((text, physics));
            }
        }
        hints
    }

    /// For modified Euler, the base damping that brings its growth number to half at the
    /// substeps used (rounded up to two digits), if it has a growth number to bring down.
    fn euler_base_damping(&self) -> Option<f64> {
        let n = &self.numbers;
        // (A NaN gain has nothing to bring down either.)
        if self.physics.integrator != Integrator::ModifiedEuler || n.gain.is_nan() || n.gain <= 0.0
        {
            return None;
        }
        let omega_squared = (n.body_spring / n.h).powi(2);
        // gain = h·ω²/2 over the sure damping; half of it needs a sure damping of h·ω².
        let sure = if n.gain.is_finite() {
            0.5 * n.h * omega_squared / n.gain
        } else {
            0.0
        };
        let more = self.heaviest * (n.h * omega_squared - sure);
        let base: f64 = short_up(self.physics.base_damping + more).parse().ok()?;
        base.is_finite().then_some(base)
    }

    /// What to change, for numbers beyond the limits: the [`Unstable::hints`], each one that
    /// holds the body.
    fn fix_beyond(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let hints = self.hints();
        if hints.is_empty() {
            write!(
                f,
                " No change of substeps (at most {MAX_SUBSTEPS}), dt or integrator found holds it: \
                 check the creature's masses, stiffness and damping."
            )?;
        } else {
            write!(f, " Fix, any one of these in the scenario's physics:")?;
            for (k, (text, _)) in hints.iter().enumerate() {
                let sep = match k {
                    0 => " ",
                    k if k + 1 == hints.len() => "; or ",
                    _ => "; ",
                };
                write!(f, "{sep}`{text}`")?;
            }
            write!(f, ".")?;
        }
        Ok(())
    }
}

/// `x` rounded down to three significant digits (a bound stays a bound).
fn round_down(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x;
    }
    let scale = 10f64.powf(x.log10().floor() - 2.0);
    let down = (x / scale).floor() * scale;
    // The printed form must not exceed x.
    let printed: f64 = short(down).parse().unwrap_or(down);
    if printed > x { down - scale } else { down }
}

impl std::fmt::Display for Unstable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.physics;
        let integrator = p.integrator;
        let point = self.fault.point;
        match self.fault.kind {
            FaultKind::BeyondLimits => write!(
                f,
                "the simulation would be unstable from step {}: creature {}'s stability numbers \
                 exceed the limits of {} (found before the first step; nothing was run or \
                 written).",
                self.step,
                self.creature,
                integrator.name()
            )?,
            kind => {
                write!(
                    f,
                    "the simulation became unstable at step {}: creature {}, point {point}: ",
                    self.step, self.creature
                )?;
                match kind {
                    FaultKind::NonFinite => {
                        write!(f, "its position or velocity is not a finite number.")?
                    }
                    FaultKind::Runaway => {
                        write!(f, "it moved more than a quarter of the world in one step.")?
                    }
                    FaultKind::Stretched {
                        segment,
                        length,
                        limit,
                        world,
                    } => {
                        write!(
                            f,
                            "its segment {segment} is {} long, beyond the guard's stretch limit \
                             of {} (",
                            fixed(length, 3),
                            fixed(limit, 3)
                        )?;
                        if world {
                            write!(f, "a quarter of the world's shorter side).")?
                        } else {
                            write!(
                                f,
                                "{} times the body's longest rest length).",
                                short(STRETCH_LIMIT)
                            )?
                        }
                    }
                    FaultKind::Energy { energy, limit } => write!(
                        f,
                        "the body's energy is {}, more than the {} its springs would hold each \
                         stretched by {} times its longest rest length, in a scene with no \
                         damping at all.",
                        fixed(energy, 3),
                        fixed(limit, 3),
                        short(ENERGY_REACH),
                    )?,
                    FaultKind::BeyondLimits => {}
                }
            }
        }
        if let Some((a, b, ks, kd, ma, mb)) = self.segment
            && let Some((k, _)) = self.numbers.worst_segment
        {
            let at_dt = p.dt * (ks * (1.0 / ma + 1.0 / mb)).sqrt();
            write!(
                f,
                " Its stiffest segment is segment {k} (points {a}–{b}, k_s = {}, k_d = {}, \
                 masses {} and {}): dt·√(k_s/μ) = {} with μ the reduced mass,",
                short(ks),
                short(kd),
                short(ma),
                short(mb),
                fixed(at_dt, 3),
            )?;
        }
        let h = self.numbers.h;
        write!(
            f,
            " h·ω_max = {} for the whole body (by its bound) and h·λ = {} for its damping \
             (points {} + springs {}), with h = dt/substeps = {}/{} = {}",
            fixed(self.numbers.body_spring, 3),
            fixed(self.numbers.damping, 3),
            fixed(self.numbers.point_damping, 3),
            fixed(self.numbers.spring_damping, 3),
            short(p.dt),
            self.substeps,
            short(h),
        )?;
        if integrator == Integrator::ModifiedEuler {
            write!(
                f,
                ", and modified Euler's growth number h·ω_max²/2 over the damping its stiffest \
                 vibration is sure of = {}",
                fixed(self.numbers.gain, 3)
            )?;
        }
        let at = integrator.spring_limit_at(self.numbers.damping);
        write!(
            f,
            "; {} is stable below h·ω = {}{} and h·λ = {}{}.",
            integrator.name(),
            fixed(at, 3),
            if at == integrator.spring_limit() {
                String::new()
            } else {
                format!(
                    " at this h·λ ({} undamped)",
                    fixed(integrator.spring_limit(), 3)
                )
            },
            fixed(integrator.damping_limit(), 3),
            if integrator == Integrator::ModifiedEuler {
                " with a growth number below 1"
            } else {
                ""
            }
        )?;
        let ratio = self.numbers.of_limits(integrator);
        if ratio >= 1.0 {
            self.fix_beyond(f)
        } else if integrator == Integrator::ModifiedEuler && p.base_damping == 0.0 {
            // Modified Euler on a vibration of frequency ω damped at rate λ is stable while
            // h·ω²/2 < λ; twice that base damping on the heaviest point, by the body's bound.
            let base = self.heaviest * self.numbers.body_spring * self.numbers.body_spring / h;
            write!(
                f,
                " The numbers are within the limits, but modified Euler gains energy at any dt \
                 when nothing damps a motion (here base_damping = 0): use `integrator: \
                 SemiImplicitEuler`, `VelocityVerlet` or `SplitExactDamping`"
            )?;
            if base.is_finite() && base > 0.0 {
                write!(f, ", or give base_damping ≥ {}", short_up(base))?;
            }
            write!(f, ".")
        } else {
            write!(
                f,
                " The numbers are within the limits, so the cause is elsewhere: a non-finite \
                 value in the creature or the scenario, or a body far from its rest shape. Try \
                 {}a smaller dt to confirm.",
                if p.auto_substeps {
                    ""
                } else {
                    "`auto_substeps: true` or "
                }
            )
        }
    }
}

/// `x` rounded up to two significant digits, in short form (a bound stays a bound).
fn short_up(x: f64) -> String {
    let scale = 10f64.powf(x.log10().floor() - 1.0);
    short((x / scale).ceil() * scale)
}

impl std::error::Error for Unstable {}

/// The first instability of the run, if any. While it is set the step runner does not step.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct Instability(pub Option<Box<Unstable>>);

/// The substeps a founding body is stepped with (`substeps`, or what `auto_substeps` would
/// choose), with its springs (at rest drive) put into `springs` for the caller's numbers.
fn founding_substeps(
    physics: &Physics,
    points: &[PointState],
    segments: &crate::body::Segments,
    hinges: &[Hinge],
    springs: &mut Vec<Spring>,
    load: &mut Vec<[f64; 2]>,
) -> u32 {
    springs.clear();
    // At their base rest lengths (what a hinge's rows are worked out with).
    springs.extend(segments.0.iter().map(|s| {
        Spring::of(
            s,
            crate::body::SegmentDrive {
                rest_length: s.length,
                friction_term: 0.0,
            },
        )
    }));
    let substeps = physics.substeps.max(1);
    if physics.auto_substeps {
        substeps.max(substeps_needed(physics, points, springs, hinges, load))
    } else {
        substeps
    }
}

/// A note for a world whose founding bodies the splitting runs stable but inaccurate: under
/// [`Integrator::SplitExactDamping`], the body that uses most of the method's damping accuracy
/// limits ([`Integrator::damping_use`], past 1: about 4 % too slow a crawl or worse), with its
/// creature, its h·λ of point and of spring damping, and a change that holds it within half of
/// them: the substeps, or where even [`MAX_SUBSTEPS`] are too few, a smaller dt; `None` if none is
/// past its limits.
pub fn stiff_damping_note(world: &mut World) -> Option<String> {
    use crate::body::{Creature, Points, Segments};
    let physics = *world.get_resource::<Physics>()?;
    let integrator = physics.integrator;
    if integrator != Integrator::SplitExactDamping {
        return None;
    }
    let mut query = world.query::<(&Creature, &Points, &Segments, Option<&Hinges>)>();
    let (mut springs, mut load) = (Vec::new(), Vec::new());
    let mut worst: Option<(f64, u64, Numbers, f64)> = None;
    for (creature, points, segments, hinges) in query.iter(world) {
        let hinges = Hinges::of(hinges);
        let substeps = founding_substeps(
            &physics,
            &points.0,
            segments,
            hinges,
            &mut springs,
            &mut load,
        );
        let numbers = Numbers::of(&physics, &points.0, &springs, hinges, substeps);
        let used = integrator.damping_use(numbers.point_damping, numbers.spring_damping);
        if used > 1.0 && worst.is_none_or(|w| used > w.0) {
            let rates = Rates::of(
                physics.base_damping + physics.friction,
                &points.0,
                &springs,
                hinges,
                &mut load,
            );
            worst = Some((used, creature.id, numbers, substeps_for(&physics, &rates)));
        }
    }
    let (_, creature, numbers, need) = worst?;
    let fix = if need.ceil() <= f64::from(MAX_SUBSTEPS) {
        let need = need.ceil().max(1.0) as u32;
        if physics.auto_substeps {
            format!("`substeps: {need}`")
        } else {
            format!("`auto_substeps: true`, which would use {need} substeps, or `substeps: {need}`")
        }
    } else {
        let dt = short(round_down(physics.dt * f64::from(MAX_SUBSTEPS) / need));
        format!(
            "even {MAX_SUBSTEPS} substeps, the most, are too few at dt = {}: `dt: {dt}, auto_substeps: true`",
            short(physics.dt)
        )
    };
    Some(format!(
        "SplitExactDamping at h·λ = {} for point damping and {} for spring damping (creature {creature}) is stable but inaccurate: damping this stiff for the step wipes the velocity every step (point damping) or slows a spring's relaxation (spring damping), so bodies crawl too slowly (keep h·λ of point damping over {} plus h·λ of spring damping over {} within 1, as automatic substeps do: {fix})",
        short(numbers.point_damping),
        short(numbers.spring_damping),
        short(integrator.damping_accuracy_limit() * AUTO_SUBSTEP_MARGIN),
        short(integrator.spring_damping_accuracy_limit() * AUTO_SUBSTEP_MARGIN),
    ))
}

/// The check before the first step: the stability numbers of every creature in `world`, at the
/// substeps it would be stepped with (`substeps`, or what `auto_substeps` would choose), against
/// the integrator's limits. The creature of lowest id whose numbers exceed them, if any, as the
/// guard would report it ([`FaultKind::BeyondLimits`]). A body none of whose points can stick
/// (no segment with friction, no sensor) is judged without point friction.
pub fn preflight(world: &mut World) -> Option<Unstable> {
    use crate::base::clock::SimClock;
    use crate::body::{Creature, Points, Segments, Sensors};
    let physics = *world.get_resource::<Physics>()?;
    let step = world.get_resource::<SimClock>().map_or(0, |c| c.step);
    let integrator = physics.integrator;
    let mut query = world.query::<(
        Entity,
        &Creature,
        &Points,
        &Segments,
        Option<&Sensors>,
        Option<&Hinges>,
    )>();
    let mut found: Option<Unstable> = None;
    let (mut springs, mut load) = (Vec::new(), Vec::new());
    for (entity, creature, points, segments, sensors, hinges) in query.iter(world) {
        if found.as_ref().is_some_and(|f| f.creature < creature.id) {
            continue;
        }
        let hinges = Hinges::of(hinges);
        let substeps = founding_substeps(
            &physics,
            &points.0,
            segments,
            hinges,
            &mut springs,
            &mut load,
        );
        let sticks = segments.0.iter().any(|s| s.friction != 0.0)
            || sensors.is_some_and(|s| s.0.iter().any(Option::is_some));
        let friction = if sticks { physics.friction } else { 0.0 };
        let numbers =
            Numbers::with_friction(&physics, &points.0, &springs, hinges, substeps, friction);
        if !numbers.within(integrator) {
            found = Some(Unstable::with_numbers(
                step,
                creature.id,
                entity,
                Fault {
                    point: 0,
                    kind: FaultKind::BeyondLimits,
                },
                &physics,
                substeps,
                (&points.0, &springs, hinges),
                sticks,
                numbers,
            ));
        }
    }
    found
}
