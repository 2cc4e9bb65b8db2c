//! The integrators: how one body's points advance over one step (the integration stage,
//! [`crate::dynamics::integration`], calls [`step_body`] for every creature).
//!
//! The continuous model they approximate: for segment k from point a to point b, with
//! θ_k(t) = f_k t + 2π p_k,
//!
//! * rest length L_k(t) = L_seg (1 + a_k sin θ_k(t)),
//! * friction term g_k(t) = +m_k while cos θ_k(t) > 0, else −m_k (plus what a firing sensor adds;
//!   sensor readings are held over a step),
//! * point friction f_i(t) = clamp(Σ_{k starts at i} g_k − Σ_{k ends at i} g_k, 0, 1): piecewise
//!   constant in time, jumping at the *switch times* where some cos θ_k crosses zero,
//! * m_i ẍ_i = Σ spring forces (stiffness and damping) − (c + k_f f_i(t)) ẋ_i.
//!
//! | method | forces per step | order | friction switches |
//! |---|---|---|---|
//! | [`Integrator::ModifiedEuler`] (the original) | 1 | 1 | at the first step start after them |
//! | [`Integrator::SemiImplicitEuler`] | 1 | 1 | the same |
//! | [`Integrator::VelocityVerlet`] | 2 | 2 | evaluated at the step's ends |
//! | [`Integrator::SplitExactDamping`] | 2 (springs only) | 2 | integrated exactly |
//! | [`Integrator::RungeKutta4`] | 4 per piece | 4 | stepped onto |
//!
//! Every method works on the body's own unwrapped coordinates (segment vectors by the
//! minimum-image rule) and wraps positions into the torus once, at the end of the step.

use std::f64::consts::TAU;

use glam::DVec2;

use crate::base::clock::{cycles_per_step, phase_cycles};
use crate::base::physics::{Integrator, Physics};
use crate::base::torus::Torus;
use crate::body::hinge::Hinge;
use crate::body::{PointState, Spring};
use crate::dynamics::integration::{advance, spring_force};
use crate::dynamics::oscillation::{Oscillator, Oscillators, Swing};
use crate::dynamics::stability::{Fault, substeps_needed};
use crate::dynamics::torsion::{HingeTime, add_hinge_forces, damp_hinges};

/// Reusable buffers for one thread's bodies (kept from step to step, so steady-state steps do
/// not allocate).
#[derive(Debug, Default)]
pub struct Scratch {
    force: Vec<DVec2>,
    x: Vec<DVec2>,
    v: Vec<DVec2>,
    xs: Vec<DVec2>,
    vs: Vec<DVec2>,
    dx: Vec<DVec2>,
    dv: Vec<DVec2>,
    acc: Vec<DVec2>,
    acc2: Vec<DVec2>,
    rest: Vec<f64>,
    coefficient: Vec<f64>,
    integral: Vec<f64>,
    terms: Vec<f64>,
    switches: Vec<f64>,
    clocks: Vec<SegmentClock>,
    segment_decay: Vec<f64>,
    /// Per point, for [`substeps_needed`].
    pub(crate) load: Vec<[f64; 2]>,
    /// Force evaluations made with this scratch (one per pass over the springs): the
    /// deterministic cost the work-precision report counts.
    evaluations: u64,
}

impl Scratch {
    /// How many times the forces have been evaluated with this scratch (one pass over a body's
    /// springs each).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

/// What one step of one body produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepped {
    /// Mass-weighted displacement of the body over the step; `None` if it has no mass.
    pub moved: Option<DVec2>,
    /// The first point that went non-finite or ran away, if any.
    pub fault: Option<Fault>,
    /// Substeps used.
    pub substeps: u32,
}

/// A segment's oscillation over one step, as a function of the time τ since the step's start:
/// sin θ and cos θ at the current substep's start, advanced by rotation from substep to substep
/// (no `sin` per evaluation), and exactly at any other τ.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SegmentClock {
    /// Phase in cycles at the step's start.
    start: f64,
    /// Cycles per unit time, f / 2π.
    rate: f64,
    length: f64,
    /// Amplitude with the sensor's addition.
    amplitude: f64,
    /// Friction magnitude with the sensor's addition.
    magnitude: f64,
    /// What the sensor adds after the sign.
    term: f64,
    /// sin θ, cos θ at the current substep's start.
    sin: f64,
    cos: f64,
    /// sin, cos of the angle turned in a substep and in half of one.
    full: (f64, f64),
    half: (f64, f64),
}

/// When in the current substep a rest length is wanted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum When {
    Start,
    Middle,
    End,
    /// At this τ since the step's start.
    At(f64),
}

impl SegmentClock {
    /// The clock of the segment with swing `s` and oscillator `o` (if it holds the values for
    /// `step`) for the step that starts at `step`, in substeps of `h`; `half`: also prepare mid-substep values (for RK4).
    pub fn new(
        s: &Swing,
        o: Option<&Oscillator>,
        step: u64,
        dt: f64,
        h: f64,
        half: bool,
    ) -> SegmentClock {
        let start = phase_cycles(step, cycles_per_step(s.frequency, dt), s.phase);
        let (sin, cos) = o.map_or_else(|| libm::sincos(TAU * start), Oscillator::sin_cos);
        let full = match o {
            Some(o) if h == dt => o.step_rotation(),
            _ => libm::sincos(s.frequency * h),
        };
        let half = if half {
            libm::sincos(s.frequency * h * 0.5)
        } else {
            (0.0, 1.0)
        };
        SegmentClock {
            start,
            rate: s.frequency / TAU,
            length: s.length,
            amplitude: s.amplitude,
            magnitude: s.magnitude,
            term: s.term,
            sin,
            cos,
            full,
            half,
        }
    }

    #[inline]
    fn cycles(&self, tau: f64) -> f64 {
        let u = self.start + self.rate * tau;
        u - u.floor()
    }

    /// Rest length at `when`.
    #[inline]
    pub fn rest_length(&self, when: When) -> f64 {
        if self.amplitude == 0.0 {
            return self.length;
        }
        let rotated = |(s, c): (f64, f64)| self.sin * c + self.cos * s;
        let sin = match when {
            When::Start => self.sin,
            When::Middle => rotated(self.half),
            When::End => rotated(self.full),
            When::At(tau) => libm::sin(TAU * self.cycles(tau)),
        };
        self.length * (1.0 + self.amplitude * sin)
    }

    /// Moves the substep start on by one substep.
    #[inline]
    pub fn next_substep(&mut self) {
        let (s, c) = self.full;
        (self.sin, self.cos) = (self.sin * c + self.cos * s, self.cos * c - self.sin * s);
    }

    /// Friction term at τ: +m while cos θ > 0, else −m, plus the sensor's term.
    #[inline]
    pub fn friction_term(&self, tau: f64) -> f64 {
        let u = self.cycles(tau);
        let sign_positive = !(0.25..=0.75).contains(&u);
        (if sign_positive {
            self.magnitude
        } else {
            -self.magnitude
        }) + self.term
    }

    /// Appends the switch times in (from, to): where cos θ crosses zero.
    #[inline]
    pub fn push_switches(&self, from: f64, to: f64, out: &mut Vec<f64>) {
        if self.magnitude == 0.0 || self.rate <= 0.0 {
            return;
        }
        let u = self.start + self.rate * from;
        // Crossings at u = 1/4 + k/2.
        let mut k = ((u - 0.25) * 2.0).floor() + 1.0;
        loop {
            let tau = (0.25 + k * 0.5 - self.start) / self.rate;
            if tau >= to {
                break;
            }
            if tau > from {
                out.push(tau);
            }
            k += 1.0;
        }
    }
}

/// One step of one body (`points` with its `segments` and their `swings` and `oscillators`)
/// from the step that starts at `step`, by `physics.integrator`, with the segments' drives and
/// the points' friction as the oscillation and friction stages left them.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn step_body(
    physics: &Physics,
    torus: &Torus,
    step: u64,
    points: &mut [PointState],
    frictions: &[f64],
    segments: &[Spring],
    hinges: &[Hinge],
    (swings, oscillators): (&[Swing], &Oscillators),
    scratch: &mut Scratch,
) -> Stepped {
    let mut substeps = physics.substeps.max(1);
    if physics.auto_substeps {
        substeps = substeps.max(substeps_needed(
            physics,
            points,
            segments,
            hinges,
            &mut scratch.load,
        ));
    }
    let method = physics.integrator;
    let hinges = HingeTime {
        hinges,
        step,
        dt: physics.dt,
    };
    if !method.follows_switches() && substeps == 1 {
        return euler_step(physics, torus, points, frictions, segments, hinges, scratch);
    }
    let n = points.len();
    let Scratch { x, v, .. } = scratch;
    x.clear();
    v.clear();
    x.extend(points.iter().map(|p| p.position));
    v.extend(points.iter().map(|p| p.velocity));
    let h = physics.dt / f64::from(substeps);
    if method.follows_switches() {
        let half = method == Integrator::RungeKutta4;
        scratch.clocks.clear();
        let held = oscillators.at_step(step).is_some();
        scratch.clocks.extend(
            swings
                .iter()
                .zip(oscillators.values())
                .map(|(s, o)| SegmentClock::new(s, held.then_some(o), step, physics.dt, h, half)),
        );
    }
    if method == Integrator::SplitExactDamping {
        // exp(−k_d (1/m_a + 1/m_b) h/2) of every segment, once per step.
        let decay = &mut scratch.segment_decay;
        decay.clear();
        decay.extend(segments.iter().map(|s| {
            let (a, b) = (s.a as usize, s.b as usize);
            if a < n && b < n && s.damping != 0.0 {
                let inverse = 1.0 / points[a].mass + 1.0 / points[b].mass;
                (-s.damping * inverse * 0.5 * h).exp()
            } else {
                1.0
            }
        }));
    }
    for j in 0..substeps {
        let (from, to) = (f64::from(j) * h, f64::from(j + 1) * h);
        match method {
            Integrator::ModifiedEuler | Integrator::SemiImplicitEuler => held_euler_substep(
                physics, torus, points, frictions, segments, hinges, scratch, h,
            ),
            Integrator::VelocityVerlet => {
                verlet_substep(physics, torus, points, segments, hinges, scratch, from, to)
            }
            Integrator::SplitExactDamping => {
                split_substep(physics, torus, points, segments, hinges, scratch, from, to)
            }
            Integrator::RungeKutta4 => {
                rk4_substep(physics, torus, points, segments, hinges, scratch, from, to)
            }
        }
        if method.follows_switches() {
            scratch
                .clocks
                .iter_mut()
                .for_each(SegmentClock::next_substep);
        }
    }
    let mut out = WriteBack::new(torus);
    for (i, p) in points.iter_mut().enumerate().take(n) {
        out.point(torus, i, p, scratch.x[i], scratch.v[i]);
    }
    out.finish(substeps)
}

/// Writes stepped points back into the arrays (previous position, wrapped position, velocity),
/// checks each with the stability guard, and sums the body's mass-weighted displacement.
struct WriteBack {
    runaway: f64,
    runaway_squared: f64,
    fault: Option<Fault>,
    moved: DVec2,
    total_mass: f64,
}

impl WriteBack {
    #[inline]
    fn new(torus: &Torus) -> WriteBack {
        let runaway = torus.runaway_distance();
        WriteBack {
            runaway,
            runaway_squared: runaway * runaway,
            fault: None,
            moved: DVec2::ZERO,
            total_mass: 0.0,
        }
    }

    /// Point `i` moved to the unwrapped `position` with `velocity`.
    #[inline]
    fn point(
        &mut self,
        torus: &Torus,
        i: usize,
        p: &mut PointState,
        position: DVec2,
        velocity: DVec2,
    ) {
        let delta = position - p.position;
        // The guard's cheap test: `probe` is NaN or infinite when the position or the velocity
        // is not finite (0 × ∞ is NaN), and above the bound for a runaway, so the test holds
        // exactly when `Fault::check` finds a fault; only then is the full check run.
        let probe = delta.length_squared() + 0.0 * (velocity.x + velocity.y);
        if (probe > self.runaway_squared || probe.is_nan()) && self.fault.is_none() {
            self.fault = Fault::check(i, p.position, position, velocity, self.runaway);
        }
        self.moved += delta * p.mass;
        self.total_mass += p.mass;
        p.previous = p.position;
        p.position = torus.wrap(position);
        p.velocity = velocity;
    }

    #[inline]
    fn finish(self, substeps: u32) -> Stepped {
        Stepped {
            moved: (self.total_mass > 0.0).then(|| self.moved / self.total_mass),
            fault: self.fault,
            substeps,
        }
    }
}

/// The original program's step (and semi-implicit Euler's): forces from the step's start, the
/// stage's rest lengths and friction held; bit for bit the original's arithmetic. (Inlined into
/// the stage's per-body loop: this is the hot path of every default world.)
#[inline(always)]
fn euler_step(
    physics: &Physics,
    torus: &Torus,
    points: &mut [PointState],
    frictions: &[f64],
    segments: &[Spring],
    hinges: HingeTime<'_>,
    scratch: &mut Scratch,
) -> Stepped {
    let n = points.len();
    scratch.evaluations += 1;
    let force = &mut scratch.force;
    force.clear();
    force.resize(n, DVec2::ZERO);
    for s in segments {
        let (a, b) = (s.a as usize, s.b as usize);
        if a >= n || b >= n {
            continue;
        }
        let d = torus.minimum_image(points[a].position - points[b].position);
        let w = points[a].velocity - points[b].velocity;
        let f = spring_force(d, w, s.drive.rest_length, s.stiffness, s.damping);
        force[a] += f;
        force[b] -= f;
    }
    if !hinges.hinges.is_empty() {
        add_hinge_forces(
            torus,
            hinges,
            0.0,
            n,
            |i| points[i].position,
            |i| points[i].velocity,
            true,
            force,
        );
    }
    let dt = physics.dt;
    let mut out = WriteBack::new(torus);
    for (i, ((p, f), friction)) in points
        .iter_mut()
        .zip(force.iter())
        .zip(frictions)
        .enumerate()
    {
        let damping = physics.base_damping + physics.friction * friction;
        let acceleration = (*f - p.velocity * damping) / p.mass;
        let (position, velocity) =
            advance(physics.integrator, p.position, p.velocity, acceleration, dt);
        out.point(torus, i, p, position, velocity);
    }
    out.finish(1)
}

/// Spring forces (with spring damping when `damped`) at positions `x`, velocities `v` and rest
/// lengths `rest`, and the hinges' forces (their damping too when `damped`) at τ = `tau`, into
/// `force`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn spring_forces(
    torus: &Torus,
    segments: &[Spring],
    hinges: HingeTime<'_>,
    tau: f64,
    x: &[DVec2],
    v: &[DVec2],
    rest: &[f64],
    damped: bool,
    force: &mut Vec<DVec2>,
) {
    let n = x.len();
    force.clear();
    force.resize(n, DVec2::ZERO);
    for (s, &r) in segments.iter().zip(rest) {
        let (a, b) = (s.a as usize, s.b as usize);
        if a >= n || b >= n {
            continue;
        }
        let d = torus.minimum_image(x[a] - x[b]);
        let f = if damped {
            spring_force(d, v[a] - v[b], r, s.stiffness, s.damping)
        } else {
            spring_force(d, DVec2::ZERO, r, s.stiffness, 0.0)
        };
        force[a] += f;
        force[b] -= f;
    }
    if !hinges.hinges.is_empty() {
        add_hinge_forces(torus, hinges, tau, n, |i| x[i], |i| v[i], damped, force);
    }
}

/// Accelerations with every force: springs with damping, and −(c + k_f f_i) v_i with the
/// point friction coefficients `coefficient` (c + k_f f_i already summed).
#[allow(clippy::too_many_arguments)]
#[inline]
fn accelerations(
    torus: &Torus,
    points: &[PointState],
    segments: &[Spring],
    (hinges, tau): (HingeTime<'_>, f64),
    x: &[DVec2],
    v: &[DVec2],
    rest: &[f64],
    coefficient: &[f64],
    out: &mut Vec<DVec2>,
) {
    spring_forces(torus, segments, hinges, tau, x, v, rest, true, out);
    for (i, a) in out.iter_mut().enumerate() {
        *a = (*a - v[i] * coefficient[i]) / points[i].mass;
    }
}

/// Rest lengths of every segment at `when`, into `rest`.
#[inline]
fn rest_lengths(clocks: &[SegmentClock], when: When, rest: &mut Vec<f64>) {
    rest.clear();
    rest.extend(clocks.iter().map(|c| c.rest_length(when)));
}

/// Each point's unclamped friction sum at τ, Σ g_k over the segments that start at it minus
/// those that end at it (as the friction stage sums the step's terms), into `terms`.
#[inline]
fn friction_sums_at(
    segments: &[Spring],
    clocks: &[SegmentClock],
    n: usize,
    tau: f64,
    terms: &mut Vec<f64>,
) {
    terms.clear();
    terms.resize(n, 0.0);
    for (s, c) in segments.iter().zip(clocks) {
        let (a, b) = (s.a as usize, s.b as usize);
        if a < n && b < n {
            let g = c.friction_term(tau);
            terms[a] += g;
            terms[b] -= g;
        }
    }
}

/// The damping coefficient c + k_f f_i(τ) of every point, into `coefficient` (`terms` is
/// scratch).
fn coefficients_at(
    physics: &Physics,
    segments: &[Spring],
    clocks: &[SegmentClock],
    n: usize,
    tau: f64,
    terms: &mut Vec<f64>,
    coefficient: &mut Vec<f64>,
) {
    friction_sums_at(segments, clocks, n, tau, terms);
    coefficient.clear();
    coefficient.extend(
        terms
            .iter()
            .map(|f| physics.base_damping + physics.friction * f.clamp(0.0, 1.0)),
    );
}

/// The sorted switch times of the body in (from, to), into `out`.
fn switch_times(clocks: &[SegmentClock], from: f64, to: f64, out: &mut Vec<f64>) {
    out.clear();
    for c in clocks {
        c.push_switches(from, to, out);
    }
    out.sort_by(f64::total_cmp);
}

/// A substep of an Euler method with the stage's rest lengths and friction held (and the
/// hinges' rest angles, at the step's start).
#[allow(clippy::too_many_arguments)]
fn held_euler_substep(
    physics: &Physics,
    torus: &Torus,
    points: &[PointState],
    frictions: &[f64],
    segments: &[Spring],
    hinges: HingeTime<'_>,
    scratch: &mut Scratch,
    h: f64,
) {
    let Scratch {
        x,
        v,
        force,
        rest,
        evaluations,
        ..
    } = scratch;
    rest.clear();
    rest.extend(segments.iter().map(|s| s.drive.rest_length));
    *evaluations += 1;
    spring_forces(torus, segments, hinges, 0.0, x, v, rest, true, force);
    for (i, (p, friction)) in points.iter().zip(frictions).enumerate() {
        let damping = physics.base_damping + physics.friction * friction;
        let a = (force[i] - v[i] * damping) / p.mass;
        (x[i], v[i]) = advance(physics.integrator, x[i], v[i], a, h);
    }
}

/// Velocity Verlet over (from, to), friction and rest lengths evaluated at both ends.
#[allow(clippy::too_many_arguments)]
fn verlet_substep(
    physics: &Physics,
    torus: &Torus,
    points: &[PointState],
    segments: &[Spring],
    hinges: HingeTime<'_>,
    scratch: &mut Scratch,
    from: f64,
    to: f64,
) {
    let h = to - from;
    let n = points.len();
    let Scratch {
        x,
        v,
        vs,
        acc,
        acc2,
        rest,
        coefficient,
        terms,
        clocks,
        evaluations,
        ..
    } = scratch;
    rest_lengths(clocks, When::Start, rest);
    coefficients_at(physics, segments, clocks, n, from, terms, coefficient);
    *evaluations += 1;
    accelerations(
        torus,
        points,
        segments,
        (hinges, from),
        x,
        v,
        rest,
        coefficient,
        acc,
    );
    vs.clear();
    for i in 0..n {
        x[i] += v[i] * h + acc[i] * (0.5 * h * h);
        vs.push(v[i] + acc[i] * h);
    }
    rest_lengths(clocks, When::End, rest);
    coefficients_at(physics, segments, clocks, n, to, terms, coefficient);
    *evaluations += 1;
    accelerations(
        torus,
        points,
        segments,
        (hinges, to),
        x,
        vs,
        rest,
        coefficient,
        acc2,
    );
    for i in 0..n {
        v[i] += (acc[i] + acc2[i]) * (0.5 * h);
    }
}

/// ∫ f_i(τ) dτ over (from, to) for every point, exactly (the friction is constant between
/// switches), into `integral`.
#[allow(clippy::too_many_arguments)]
fn friction_integrals(
    segments: &[Spring],
    clocks: &[SegmentClock],
    n: usize,
    from: f64,
    to: f64,
    switches: &mut Vec<f64>,
    terms: &mut Vec<f64>,
    integral: &mut Vec<f64>,
) {
    integral.clear();
    integral.resize(n, 0.0);
    switch_times(clocks, from, to, switches);
    let mut start = from;
    for k in 0..=switches.len() {
        let end = switches.get(k).copied().unwrap_or(to);
        if end > start {
            friction_sums_at(segments, clocks, n, 0.5 * (start + end), terms);
            for (sum, f) in integral.iter_mut().zip(terms.iter()) {
                *sum += f.clamp(0.0, 1.0) * (end - start);
            }
        }
        start = end;
    }
}

/// The exact flow of the point damping over (from, to): v_i ← v_i exp(−(c h + k_f ∫f_i)/m_i).
#[allow(clippy::too_many_arguments)]
fn damp_points(
    physics: &Physics,
    points: &[PointState],
    segments: &[Spring],
    clocks: &[SegmentClock],
    v: &mut [DVec2],
    from: f64,
    to: f64,
    switches: &mut Vec<f64>,
    terms: &mut Vec<f64>,
    integral: &mut Vec<f64>,
) {
    let n = points.len();
    if physics.friction != 0.0 {
        friction_integrals(segments, clocks, n, from, to, switches, terms, integral);
    } else {
        integral.clear();
        integral.resize(n, 0.0);
    }
    let h = to - from;
    for (i, p) in points.iter().enumerate() {
        let exponent = (physics.base_damping * h + physics.friction * integral[i]) / p.mass;
        if exponent != 0.0 {
            v[i] *= (-exponent).exp();
        }
    }
}

/// The exact flow of one segment's damping over half a substep with its direction fixed: the
/// relative velocity along the segment decays by `decay` = exp(−k_d (1/m_a + 1/m_b) h/2);
/// momentum is kept.
#[inline]
fn damp_segment(
    torus: &Torus,
    s: &Spring,
    decay: f64,
    points: &[PointState],
    x: &[DVec2],
    v: &mut [DVec2],
) {
    let (a, b) = (s.a as usize, s.b as usize);
    if decay == 1.0 || a >= x.len() || b >= x.len() || a == b {
        return;
    }
    let d = torus.minimum_image(x[a] - x[b]);
    let length = d.length();
    if length == 0.0 {
        return;
    }
    let u = d / length;
    let (ia, ib) = (1.0 / points[a].mass, 1.0 / points[b].mass);
    let along = (v[a] - v[b]).dot(u);
    let share = along * (1.0 - decay) / (ia + ib);
    v[a] -= u * (share * ia);
    v[b] += u * (share * ib);
}

/// The symmetric splitting over (from, to): point damping and segment damping (forward) for
/// half the substep, a Verlet step of the springs, segment damping (backward) and point damping
/// for the other half; hinges' damping is split off with the segments' ([`damp_hinges`]).
#[allow(clippy::too_many_arguments)]
fn split_substep(
    physics: &Physics,
    torus: &Torus,
    points: &[PointState],
    segments: &[Spring],
    hinges: HingeTime<'_>,
    scratch: &mut Scratch,
    from: f64,
    to: f64,
) {
    let h = to - from;
    let middle = from + 0.5 * h;
    let n = points.len();
    let Scratch {
        x,
        v,
        force,
        rest,
        integral,
        coefficient,
        terms,
        switches,
        clocks,
        segment_decay,
        evaluations,
        ..
    } = scratch;
    switch_times(clocks, from, to, switches);
    // Without a switch in the substep the friction is constant on it, and both halves decay by
    // the same factor.
    let constant = switches.is_empty() || physics.friction == 0.0;
    if constant {
        coefficients_at(physics, segments, clocks, n, middle, terms, coefficient);
        integral.clear();
        integral.extend(
            coefficient
                .iter()
                .zip(points)
                .map(|(c, p)| (-c * 0.5 * h / p.mass).exp()),
        );
        for (v, decay) in v.iter_mut().zip(integral.iter()) {
            *v *= *decay;
        }
    } else {
        damp_points(
            physics, points, segments, clocks, v, from, middle, switches, terms, integral,
        );
    }
    for (s, &decay) in segments.iter().zip(segment_decay.iter()) {
        damp_segment(torus, s, decay, points, x, v);
    }
    let mass = |i: usize| points[i].mass;
    if !hinges.hinges.is_empty() {
        damp_hinges(torus, hinges.hinges, mass, x, v, 0.5 * h, false);
    }
    rest_lengths(clocks, When::Start, rest);
    *evaluations += 1;
    spring_forces(torus, segments, hinges, from, x, v, rest, false, force);
    for i in 0..n {
        v[i] += force[i] * (0.5 * h / points[i].mass);
        x[i] += v[i] * h;
    }
    rest_lengths(clocks, When::End, rest);
    *evaluations += 1;
    spring_forces(torus, segments, hinges, to, x, v, rest, false, force);
    for i in 0..n {
        v[i] += force[i] * (0.5 * h / points[i].mass);
    }
    if !hinges.hinges.is_empty() {
        damp_hinges(torus, hinges.hinges, mass, x, v, 0.5 * h, true);
    }
    for (s, &decay) in segments.iter().zip(segment_decay.iter()).rev() {
        damp_segment(torus, s, decay, points, x, v);
    }
    if constant {
        for (v, decay) in v.iter_mut().zip(integral.iter()) {
            *v *= *decay;
        }
    } else {
        damp_points(
            physics, points, segments, clocks, v, middle, to, switches, terms, integral,
        );
    }
}

/// Classical RK4 over (from, to), cut at every friction switch inside it; on each piece the
/// friction is that of the piece's middle.
#[allow(clippy::too_many_arguments)]
fn rk4_substep(
    physics: &Physics,
    torus: &Torus,
    points: &[PointState],
    segments: &[Spring],
    hinges: HingeTime<'_>,
    scratch: &mut Scratch,
    from: f64,
    to: f64,
) {
    let n = points.len();
    let Scratch {
        x,
        v,
        xs,
        vs,
        dx,
        dv,
        acc,
        rest,
        coefficient,
        terms,
        switches,
        clocks,
        evaluations,
        ..
    } = scratch;
    switch_times(clocks, from, to, switches);
    let mut start = from;
    for k in 0..=switches.len() {
        let end = switches.get(k).copied().unwrap_or(to);
        let h = end - start;
        if h <= 0.0 {
            continue;
        }
        coefficients_at(
            physics,
            segments,
            clocks,
            n,
            0.5 * (start + end),
            terms,
            coefficient,
        );
        // Rest lengths by rotation when the piece is the whole substep.
        let whole = start == from && end == to;
        let at = |when: When, tau: f64| if whole { when } else { When::At(tau) };
        // k1 at (x, v).
        rest_lengths(clocks, at(When::Start, start), rest);
        *evaluations += 1;
        accelerations(
            torus,
            points,
            segments,
            (hinges, start),
            x,
            v,
            rest,
            coefficient,
            acc,
        );
        dx.clear();
        dv.clear();
        dx.extend_from_slice(v);
        dv.extend_from_slice(acc);
        xs.clear();
        vs.clear();
        for i in 0..n {
            xs.push(x[i] + v[i] * (0.5 * h));
            vs.push(v[i] + acc[i] * (0.5 * h));
        }
        // k2 and k3 at the middle, k4 at the end.
        rest_lengths(clocks, at(When::Middle, start + 0.5 * h), rest);
        for stage in 2..=4 {
            if stage == 4 {
                rest_lengths(clocks, at(When::End, end), rest);
            }
            let tau = if stage == 4 { end } else { start + 0.5 * h };
            *evaluations += 1;
            accelerations(
                torus,
                points,
                segments,
                (hinges, tau),
                xs,
                vs,
                rest,
                coefficient,
                acc,
            );
            let weight = if stage == 4 { 1.0 } else { 2.0 };
            for i in 0..n {
                dx[i] += vs[i] * weight;
                dv[i] += acc[i] * weight;
            }
            if stage < 4 {
                let reach = if stage == 2 { 0.5 * h } else { h };
                for i in 0..n {
                    xs[i] = x[i] + vs[i] * reach;
                    vs[i] = v[i] + acc[i] * reach;
                }
            }
        }
        for i in 0..n {
            x[i] += dx[i] * (h / 6.0);
            v[i] += dv[i] * (h / 6.0);
        }
        start = end;
    }
}
