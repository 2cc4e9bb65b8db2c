//! The work-precision study behind `stickyfeet accuracy`: every integrator at a sweep of time
//! steps, on four one-body problems, against a converged reference, with its run time.
//!
//! Problems (one body alone in a world too large to wrap, sensors silent):
//!
//! | problem | body | physics | smooth? |
//! |---|---|---|---|
//! | `ancestor` | the ancestor | the original's | no: friction switches |
//! | `evolved` | `assets/creatures/evolved.ron` (10 points, 13 segments) | the original's | no |
//! | `smooth` | the evolved body | the original's with k_f = 0 (driven, damped, no switches) | yes |
//! | `undamped` | the evolved body, unactuated, kicked | no damping, no friction | yes: energy is conserved |
//!
//! Each run steps the body exactly as the schedule does (the oscillation and friction stages'
//! per-body functions, then [`crate::dynamics::integrators::step_body`]) and samples it every
//! [`SAMPLE_EVERY`] time units. Errors are against [`Integrator::RungeKutta4`] (which steps onto
//! the switch times) at dt / [`REFERENCE_DIVISIONS`] of the finest swept dt; its own error is
//! estimated from a second reference at twice its step and reported. Measures:
//!
//! * position error: the largest distance of any point from the reference at any sample, in units
//!   of the body's mean segment length;
//! * centre-of-mass error: the distance between the two centres of mass at the horizon, in the
//!   same unit;
//! * energy drift (undamped problem): the largest |E(t) − E(0)| / E(0) at the samples;
//! * run time: wall-clock µs per unit of simulated time (repeated to at least
//!   [`AccuracyOptions::min_seconds`]).
//!
//! A run is marked unstable when the stability guard stops it ([`crate::dynamics::stability`]) or its
//! position error reaches one segment length. Orders are fitted by least squares to log error
//! against log dt over the stable runs between 10⁻¹⁰ (or 30× the reference's error) and 10⁻¹.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec2;
use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::base::physics::{Integrator, Physics};
use crate::base::torus::Torus;
use crate::body::Segments;
use crate::body::creature::CreatureDesc;
use crate::body::{PointState, Spring};
use crate::dynamics::integrators::{Scratch, step_body};
use crate::dynamics::oscillation::{Oscillators, Swing, oscillate_body};
use crate::evolution::spawn::Pose;
use crate::io::output::write_atomic;
#[cfg(feature = "pictures")]
use crate::pictures::canvas::{Colour, ImageFormat};
#[cfg(feature = "pictures")]
use crate::pictures::plots::{Axes, Chart, LinePlot, Series};
use crate::sim::headless::{Simulation, Stages};

/// Simulated time between samples.
pub const SAMPLE_EVERY: f64 = 1.6;
/// The reference's step is the finest swept dt divided by this.
pub const REFERENCE_DIVISIONS: u32 = 16;

/// What the study sweeps.
#[derive(Debug, Clone, PartialEq)]
pub struct AccuracyOptions {
    /// Simulated time of each run: a multiple of [`SAMPLE_EVERY`] and of every dt.
    pub horizon: f64,
    /// Time steps, largest first.
    pub dts: Vec<f64>,
    /// Each timing is repeated until it has taken at least this long.
    pub min_seconds: f64,
    /// Problems to run (names from [`PROBLEMS`]); empty for all.
    pub problems: Vec<String>,
}

impl Default for AccuracyOptions {
    /// Horizon 25.6 (256 steps of the original's dt = 0.1); dt from 1.6 (past every method's
    /// limit on these bodies) down to 0.1/64 by factors of 2.
    fn default() -> Self {
        AccuracyOptions {
            horizon: 25.6,
            dts: (0..11).map(|k| 1.6 / f64::from(1u32 << k)).collect(),
            min_seconds: 0.03,
            problems: Vec::new(),
        }
    }
}

/// The problems' names, in report order.
pub const PROBLEMS: [&str; 5] = ["ancestor", "evolved", "smooth", "undamped", "hinged"];

/// One body and its physics.
#[derive(Debug, Clone)]
pub struct Problem {
    pub name: &'static str,
    pub about: &'static str,
    pub desc: CreatureDesc,
    pub physics: Physics,
    /// Initial velocity of each point (the undamped problem is kicked).
    pub kicks: Vec<DVec2>,
    /// Whether the problem is smooth (its orders are the methods' nominal ones).
    pub smooth: bool,
    /// Whether energy is conserved (and its drift measured).
    pub conservative: bool,
}

/// The body of a bundled creature file.
fn bundled(name: &str) -> CreatureDesc {
    let text = match name {
        "ancestor" => include_str!("../../assets/creatures/ancestor.ron"),
        _ => include_str!("../../assets/creatures/evolved.ron"),
    };
    crate::body::creature::ron_options()
        .from_str(text)
        .expect("the bundled creature files parse")
}

impl Problem {
    /// The problem called `name` (see [`PROBLEMS`]).
    pub fn named(name: &str) -> Option<Problem> {
        let original = Physics::default();
        Some(match name {
            "ancestor" => Problem {
                name: "ancestor",
                about: "the ancestor crawling, the original's physics",
                desc: bundled("ancestor"),
                physics: original,
                kicks: Vec::new(),
                smooth: false,
                conservative: false,
            },
            "evolved" => Problem {
                name: "evolved",
                about: "an evolved 10-point, 13-segment body crawling, the original's physics",
                desc: bundled("evolved"),
                physics: original,
                kicks: Vec::new(),
                smooth: false,
                conservative: false,
            },
            "smooth" => Problem {
                name: "smooth",
                about: "the evolved body driven and damped but frictionless (k_f = 0): no switches",
                desc: bundled("evolved"),
                physics: Physics {
                    friction: 0.0,
                    ..original
                },
                kicks: Vec::new(),
                smooth: true,
                conservative: false,
            },
            "undamped" => {
                let mut desc = bundled("evolved");
                let corners = desc.points.clone();
                for (k, s) in desc.segments.iter_mut().enumerate() {
                    // Rest lengths within 5 % of the file's shape, so that the body starts off
                    // its rest shape (from rest shape, the semi-implicit Euler's first-order
                    // error term vanishes and it looks second order) and the kicks add small
                    // oscillations.
                    let (a, b) = (&corners[s.a as usize], &corners[s.b as usize]);
                    s.length =
                        (a.x - b.x).hypot(a.y - b.y) * (1.0 + 0.05 * libm::sin(1.3 * k as f64));
                    s.amplitude = 0.0;
                    s.friction = 0.0;
                    s.damping = Some(0.0);
                }
                let kicks = (0..desc.points.len())
                    .map(|i| {
                        let a = 1.7 * i as f64;
                        DVec2::new(libm::cos(a), libm::sin(2.3 * a)) * 0.05
                    })
                    .collect();
                Problem {
                    name: "undamped",
                    about: "the evolved body unactuated, kicked, with no damping or friction: \
                            energy is conserved",
                    desc,
                    physics: Physics {
                        friction: 0.0,
                        base_damping: 0.0,
                        damping: 0.0,
                        ..original
                    },
                    kicks,
                    smooth: true,
                    conservative: true,
                }
            }
            "hinged" => Problem {
                name: "hinged",
                about: "the smooth problem with a driven torsional spring at each of four joints",
                desc: hinged(bundled("evolved")),
                physics: Physics {
                    friction: 0.0,
                    ..original
                },
                kicks: Vec::new(),
                smooth: true,
                conservative: false,
            },
            _ => return None,
        })
    }
}

/// `desc` with a hinge at each of its first four joints of two segments: at rest as written,
/// swinging ±20° at its first arm's frequency, stiffness 1 and damping 0.1.
fn hinged(mut desc: CreatureDesc) -> CreatureDesc {
    let mut hinges = Vec::new();
    for joint in 0..desc.points.len() as u16 {
        let arms: Vec<&crate::body::creature::SegmentDesc> = desc
            .segments
            .iter()
            .filter(|s| s.a == joint || s.b == joint)
            .collect();
        if let [first, second, ..] = arms[..] {
            let other =
                |s: &crate::body::creature::SegmentDesc| if s.a == joint { s.b } else { s.a };
            let (a, b) = (other(first), other(second));
            hinges.push(crate::body::creature::HingeDesc {
                joint,
                a,
                b,
                angle_degrees: desc.angle_degrees_at(joint, a, b),
                amplitude_degrees: 20.0,
                frequency: first.frequency,
                phase: 0.25,
                stiffness: 1.0,
                damping: 0.1,
                sensed_degrees: 0.0,
                mark: None,
            });
        }
        if hinges.len() == 4 {
            break;
        }
    }
    desc.hinges = hinges;
    desc
}

impl Problem {
    /// Whether the body crawls (friction grips it), so that its crawl speed is measured.
    pub fn crawls(&self) -> bool {
        self.physics.friction > 0.0
    }
}

/// A run of the conservative problem whose energy moved by this fraction of its start is
/// unstable, whatever its position error.
pub const ENERGY_LIMIT: f64 = 1.0;

/// A body on its own, in the form the per-body stages compute on.
#[derive(Debug, Clone)]
pub struct Body {
    pub points: Vec<PointState>,
    pub frictions: Vec<f64>,
    pub segments: Vec<Spring>,
    pub swings: Vec<Swing>,
    pub oscillators: Oscillators,
    pub hinges: Vec<crate::body::hinge::Hinge>,
}

/// The world the problems run in: large enough that a body never wraps.
pub const WORLD: Torus = Torus {
    width: 1000.0,
    height: 1000.0,
};

impl Body {
    /// `problem`'s body at the world's centre (rotated 0.3 rad, as the original places the
    /// ancestor), with its kicks.
    pub fn of(problem: &Problem) -> Body {
        let mut sim = Simulation::new(WORLD, problem.physics, 0, Stages::PHYSICS);
        let species = sim.found_type(&problem.desc);
        let pose = Pose::centred(&problem.desc, DVec2::new(500.0, 500.0), 0.3);
        let e = sim.spawn(&problem.desc, pose, species);
        let mut points: Vec<PointState> = sim
            .points_of(e)
            .iter()
            .map(|p| p.state())
            .collect::<Vec<_>>();
        let frictions = sim.points_of(e).iter().map(|p| p.friction).collect();
        for (p, k) in points.iter_mut().zip(&problem.kicks) {
            p.velocity = *k;
        }
        let world = sim.world();
        let mut segments = Vec::new();
        let mut swings = Vec::new();
        if let Some(list) = world.get::<Segments>(e) {
            for segment in &list.0 {
                segments.push(Spring::of(segment, Default::default()));
                swings.push(Swing::of(segment, [0.0; 3]));
            }
        }
        let hinges = world
            .get::<crate::body::hinge::Hinges>(e)
            .map_or_else(Vec::new, |h| h.0.clone());
        Body {
            points,
            frictions,
            oscillators: Oscillators::unset(segments.len()),
            segments,
            swings,
            hinges,
        }
    }

    /// Mean rest length of its segments (the error unit).
    pub fn mean_length(&self) -> f64 {
        let n = self.swings.len().max(1) as f64;
        self.swings.iter().map(|s| s.length).sum::<f64>() / n
    }

    /// Kinetic plus spring energy (rest lengths at their base: for unactuated bodies).
    pub fn energy(&self, torus: &Torus) -> f64 {
        let kinetic: f64 = self
            .points
            .iter()
            .map(|p| 0.5 * p.mass * p.velocity.length_squared())
            .sum();
        let spring: f64 = self
            .segments
            .iter()
            .zip(&self.swings)
            .map(|(s, w)| {
                let d = torus.minimum_image(
                    self.points[s.a as usize].position - self.points[s.b as usize].position,
                );
                0.5 * s.stiffness * (d.length() - w.length).powi(2)
            })
            .sum();
        kinetic + spring
    }
}

/// The samples of one run.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Point positions at each sample.
    pub positions: Vec<Vec<DVec2>>,
    /// Centre-of-mass displacement from the start at each sample.
    pub centre: Vec<DVec2>,
    pub energy: Vec<f64>,
    /// Largest point speed seen at a sample.
    pub top_speed: f64,
    /// The step at which the guard stopped it, if it did.
    pub stopped_at: Option<u64>,
    /// Force evaluations made (one pass over the springs each).
    pub evaluations: u64,
}

impl Trajectory {
    /// The crawl speed: the centre of mass's distance from its start at the last sample, per
    /// unit of time.
    pub fn speed(&self, horizon: f64) -> Option<f64> {
        self.centre.last().map(|c| c.length() / horizon)
    }
}

/// Runs `body` under `physics` for `horizon`, sampling every [`SAMPLE_EVERY`].
pub fn simulate(body: &Body, physics: &Physics, horizon: f64) -> Trajectory {
    let mut body = body.clone();
    let dt = physics.dt;
    let steps = (horizon / dt).round() as u64;
    let every = ((SAMPLE_EVERY / dt).round() as u64).max(1);
    let mut scratch = Scratch::default();
    let mut sums = Vec::new();
    let mut centre = DVec2::ZERO;
    let mut out = Trajectory::default();
    for step in 0..steps {
        oscillate_body(
            step,
            dt,
            false,
            &body.swings,
            &mut body.oscillators,
            &mut body.segments,
        );
        crate::dynamics::friction::accumulate_body(&mut body.frictions, &body.segments, &mut sums);
        let stepped = step_body(
            physics,
            &WORLD,
            step,
            &mut body.points,
            &body.frictions,
            &body.segments,
            &body.hinges,
            (&body.swings, &body.oscillators),
            &mut scratch,
        );
        centre += stepped.moved.unwrap_or(DVec2::ZERO);
        out.evaluations = scratch.evaluations();
        if stepped.fault.is_some() {
            out.stopped_at = Some(step);
            break;
        }
        if (step + 1) % every == 0 {
            out.positions
                .push(body.points.iter().map(|p| p.position).collect());
            out.centre.push(centre);
            out.energy.push(body.energy(&WORLD));
            out.top_speed = body
                .points
                .iter()
                .map(|p| p.velocity.length())
                .fold(out.top_speed, f64::max);
        }
    }
    out
}

/// One (problem, integrator, dt) of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub problem: String,
    pub integrator: String,
    pub dt: f64,
    pub steps: u64,
    pub stable: bool,
    /// Largest point distance from the reference over the samples / mean segment length.
    pub position_error: Option<f64>,
    /// Centre-of-mass distance from the reference at the horizon / mean segment length.
    pub centre_error: Option<f64>,
    /// Largest |E − E₀| / E₀ at the samples (conservative problem only).
    pub energy_drift: Option<f64>,
    /// The crawl speed's error relative to the reference's, signed (crawling problems only).
    pub speed_error: Option<f64>,
    /// Force evaluations per unit of simulated time: the deterministic cost.
    pub evaluations_per_time: f64,
    /// Wall-clock µs per unit of simulated time: the fastest of the timed batches.
    pub micros_per_time: f64,
    /// The slowest of the timed batches (the spread of the timing).
    pub micros_slowest: f64,
    /// The original's (modified Euler's) error at this run's cost in force evaluations ÷ this
    /// run's error, from the line fitted to the original's sweep; above 1 is better.
    pub error_advantage: Option<f64>,
    /// The same at equal wall-clock time: the lowest and highest ratio that the timings'
    /// spread allows (lines fitted to the original's fastest and slowest timings).
    pub error_advantage_wall: Option<(f64, f64)>,
    /// The original's cost in force evaluations to reach this run's error (its fitted line) ÷
    /// this run's; above 1 is better.
    pub speedup: Option<f64>,
    /// True when this run's error lies outside the range of the original's swept errors, so
    /// that `speedup` extrapolates the original's fitted line.
    pub extrapolated: bool,
}

/// An integrator's fitted order on one problem.
#[derive(Debug, Clone, Serialize)]
pub struct Order {
    pub problem: String,
    pub integrator: String,
    pub nominal: u32,
    /// None when fewer than 3 runs fall in the fitting range.
    pub fitted: Option<f64>,
    pub points: usize,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub horizon: f64,
    pub rows: Vec<Row>,
    pub orders: Vec<Order>,
    /// Per problem: the reference's dt and its estimated position error.
    pub references: Vec<(String, f64, f64)>,
    /// The recommended integrator and dt, and why.
    pub choice: Choice,
}

/// The recommendation the report makes.
#[derive(Debug, Clone, Serialize)]
pub struct Choice {
    pub integrator: String,
    pub dt: f64,
    pub reason: String,
}

/// The report's two errors of `a` against `reference`: the largest distance of any point from
/// the reference at any sample, and the centres of mass's distance at the last sample, both in
/// units of `unit` (the body's mean segment length).
pub fn distance_error(a: &Trajectory, reference: &Trajectory, unit: f64) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    for (x, r) in a.positions.iter().zip(&reference.positions) {
        for (p, q) in x.iter().zip(r) {
            worst = worst.max(WORLD.minimum_image(*p - *q).length());
        }
    }
    let centre = match (a.centre.last(), reference.centre.last()) {
        (Some(c), Some(r)) => (*c - *r).length(),
        _ => f64::NAN,
    };
    (worst / unit, centre / unit)
}

fn drift(t: &Trajectory, e0: f64) -> f64 {
    t.energy
        .iter()
        .map(|e| (e - e0).abs() / e0)
        .fold(0.0, f64::max)
}

/// Wall-clock µs per simulated time unit of `simulate(body, physics, horizon)`: the fastest and
/// the slowest of five batches, each repeated to a fifth of `min_seconds` (the fastest is robust
/// to other load on the machine; the two show the spread).
fn time_it(body: &Body, physics: &Physics, horizon: f64, min_seconds: f64) -> (f64, f64) {
    let (mut best, mut worst) = (f64::INFINITY, 0.0f64);
    for _ in 0..5 {
        let start = Instant::now();
        let mut runs = 0u32;
        loop {
            std::hint::black_box(simulate(body, physics, horizon));
            runs += 1;
            if start.elapsed().as_secs_f64() >= min_seconds / 5.0 || runs >= 1000 {
                break;
            }
        }
        let t = start.elapsed().as_secs_f64() * 1e6 / (f64::from(runs) * horizon);
        best = best.min(t);
        worst = worst.max(t);
    }
    (best, worst)
}

/// Least-squares slope of log y against log x.
/// `None` for fewer than three points.
pub fn fitted_slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 3 {
        return None;
    }
    LogLine::fit(points).map(|line| line.slope)
}

/// Runs the study.
pub fn study(options: &AccuracyOptions, mut progress: impl FnMut(&str)) -> Result<Report> {
    let names: Vec<&str> = if options.problems.is_empty() {
        PROBLEMS.to_vec()
    } else {
        options.problems.iter().map(String::as_str).collect()
    };
    let finest = options.dts.iter().copied().fold(f64::INFINITY, f64::min);
    if !(finest.is_finite() && finest > 0.0) {
        return Err(Error::Usage("accuracy: give at least one dt > 0".into()));
    }
    let mut rows = Vec::new();
    let mut orders = Vec::new();
    let mut references = Vec::new();
    for name in names {
        let problem = Problem::named(name).ok_or_else(|| {
            Error::Usage(format!(
                "accuracy: no problem called `{name}`; the problems are {}",
                PROBLEMS.join(", ")
            ))
        })?;
        progress(&format!("{name}: reference"));
        let body = Body::of(&problem);
        let unit = body.mean_length();
        let e0 = body.energy(&WORLD);
        let reference_dt = finest / f64::from(REFERENCE_DIVISIONS);
        let rk = |dt: f64| Physics {
            dt,
            integrator: Integrator::RungeKutta4,
            ..problem.physics
        };
        let reference = simulate(&body, &rk(reference_dt), options.horizon);
        let reference_speed = reference.speed(options.horizon).filter(|v| *v > 0.0);
        let coarser = simulate(&body, &rk(2.0 * reference_dt), options.horizon);
        let (self_error, _) = distance_error(&coarser, &reference, unit);
        // RK4: halving the step divides the error by 16, so the reference's own error is about
        // a fifteenth of the difference.
        let reference_error = self_error / 15.0;
        references.push((name.to_string(), reference_dt, reference_error));
        let floor = (30.0 * reference_error).max(1e-10);
        for integrator in Integrator::ALL {
            progress(&format!("{name}: {}", integrator.name()));
            let mut fit = Vec::new();
            for &dt in &options.dts {
                let physics = Physics {
                    dt,
                    integrator,
                    ..problem.physics
                };
                let run = simulate(&body, &physics, options.horizon);
                let finished = run.stopped_at.is_none();
                let (position, centre) = if finished {
                    distance_error(&run, &reference, unit)
                } else {
                    (f64::NAN, f64::NAN)
                };
                let energy = (finished && problem.conservative).then(|| drift(&run, e0));
                // Where energy is conserved, a run whose energy doubled (or halved) has
                // blown up, whatever its positions say so far.
                let stable = finished && position < 1.0 && energy.is_none_or(|d| d < ENERGY_LIMIT);
                let speed_error = (finished && problem.crawls())
                    .then(|| Some(run.speed(options.horizon)? / reference_speed? - 1.0))
                    .flatten();
                let (micros, slowest) =
                    time_it(&body, &physics, options.horizon, options.min_seconds);
                let steps = (options.horizon / dt).round() as u64;
                // A run the guard stopped would have gone on at its steps' pace.
                let evaluations_per_time = match run.stopped_at {
                    None => run.evaluations as f64 / options.horizon,
                    Some(at) => run.evaluations as f64 / ((at + 1) as f64 * dt),
                };
                if stable && position > floor && position <= 0.1 {
                    fit.push((dt, position));
                }
                rows.push(Row {
                    problem: name.to_string(),
                    integrator: integrator.name().to_string(),
                    dt,
                    steps,
                    stable,
                    position_error: finished.then_some(position),
                    centre_error: finished.then_some(centre),
                    energy_drift: energy,
                    speed_error,
                    evaluations_per_time,
                    micros_per_time: micros,
                    micros_slowest: slowest,
                    error_advantage: None,
                    error_advantage_wall: None,
                    speedup: None,
                    extrapolated: false,
                });
            }
            orders.push(Order {
                problem: name.to_string(),
                integrator: integrator.name().to_string(),
                nominal: integrator.nominal_order(),
                fitted: fitted_slope(&fit),
                points: fit.len(),
            });
        }
        compare(name, &mut rows);
    }
    let choice = choose(&rows);
    Ok(Report {
        horizon: options.horizon,
        rows,
        orders,
        references,
        choice,
    })
}

/// The (run time, error) curve of one method on one problem: stable runs, by run time.
#[cfg(feature = "pictures")]
fn curve(rows: &[Row], problem: &str, integrator: &str) -> Vec<(f64, f64)> {
    curve_by(rows, problem, integrator, |r| r.micros_per_time)
}

/// The (cost, error) curve of one method on one problem, the cost `cost` of each stable run,
/// by cost.
fn curve_by(
    rows: &[Row],
    problem: &str,
    integrator: &str,
    cost: impl Fn(&Row) -> f64,
) -> Vec<(f64, f64)> {
    let mut c: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.problem == problem && r.integrator == integrator && r.stable)
        .filter_map(|r| Some((cost(r), r.position_error?)))
        .filter(|(t, e)| *t > 0.0 && *e > 0.0)
        .collect();
    c.sort_by(|a, b| a.0.total_cmp(&b.0));
    c
}

/// A straight line in log-log: log y = intercept + slope · log x.
#[derive(Debug, Clone, Copy)]
struct LogLine {
    intercept: f64,
    slope: f64,
}

impl LogLine {
    /// The least-squares line through `points` (x, y > 0); `None` for fewer than two distinct x.
    fn fit(points: &[(f64, f64)]) -> Option<LogLine> {
        if points.len() < 2 {
            return None;
        }
        let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
        let n = logs.len() as f64;
        let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
        let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
        let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
        (sxx > 0.0).then(|| LogLine {
            slope: sxy / sxx,
            intercept: my - sxy / sxx * mx,
        })
    }

    fn y(&self, x: f64) -> f64 {
        (self.intercept + self.slope * x.ln()).exp()
    }

    /// x at which the line reaches `y` (none for a flat line).
    fn x(&self, y: f64) -> Option<f64> {
        (self.slope != 0.0).then(|| ((y.ln() - self.intercept) / self.slope).exp())
    }
}

/// The original's runs a line is fitted to: stable, error in (0, 0.1] (past that its error
/// stops shrinking with cost the way it does below).
fn original_points(curve: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    curve.into_iter().filter(|(_, e)| *e <= 0.1).collect()
}

/// Fills in every run's comparison with the original on `problem`: lines fitted to the
/// original's error against its cost (in force evaluations, and in wall time at its fastest
/// and slowest timings), read at this run's cost and error.
fn compare(problem: &str, rows: &mut [Row]) {
    let me = Integrator::ModifiedEuler.name();
    let by_evaluations = original_points(curve_by(rows, problem, me, |r| r.evaluations_per_time));
    let line = LogLine::fit(&by_evaluations);
    let fast = LogLine::fit(&original_points(curve_by(rows, problem, me, |r| {
        r.micros_per_time
    })));
    let slow = LogLine::fit(&original_points(curve_by(rows, problem, me, |r| {
        r.micros_slowest
    })));
    let (lowest, highest) = by_evaluations
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), (_, e)| {
            (lo.min(*e), hi.max(*e))
        });
    for r in rows.iter_mut().filter(|r| r.problem == problem && r.stable) {
        let Some(error) = r.position_error.filter(|e| *e > 0.0) else {
            continue;
        };
        if let Some(line) = line {
            r.error_advantage = Some(line.y(r.evaluations_per_time) / error);
            r.speedup = line.x(error).map(|c| c / r.evaluations_per_time);
            r.extrapolated = !(lowest..=highest).contains(&error);
        }
        if let (Some(fast), Some(slow)) = (fast, slow) {
            // Every pairing of the original's timings with this run's.
            let ratios = [
                fast.y(r.micros_per_time),
                fast.y(r.micros_slowest),
                slow.y(r.micros_per_time),
                slow.y(r.micros_slowest),
            ]
            .map(|e| e / error);
            let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = ratios.iter().copied().fold(0.0, f64::max);
            r.error_advantage_wall = Some((lo, hi));
        }
    }
}

/// The accuracy the recommendation asks for: the largest point error over the horizon, in
/// segment lengths, on both crawling problems.
pub const TOLERANCE: f64 = 1e-3;

/// The recommendation: the cheapest run (summed run time on the two crawling problems) of any
/// integrator but the original's that keeps the position error within [`TOLERANCE`] on both.
fn choose(rows: &[Row]) -> Choice {
    let crawling = ["ancestor", "evolved"];
    let find = |i: &str, p: &str, dt: f64| {
        rows.iter()
            .find(|r| r.problem == p && r.integrator == i && (r.dt - dt).abs() < 1e-12 && r.stable)
    };
    let mut best: Option<(f64, &Row, Vec<&Row>)> = None;
    for r in rows
        .iter()
        .filter(|r| r.problem == crawling[0] && r.integrator != Integrator::ModifiedEuler.name())
    {
        let runs: Vec<&Row> = crawling
            .iter()
            .filter_map(|p| find(&r.integrator, p, r.dt))
            .filter(|r| r.position_error.is_some_and(|e| e <= TOLERANCE))
            .collect();
        if runs.len() < crawling.len() {
            continue;
        }
        let cost: f64 = runs.iter().map(|r| r.micros_per_time).sum();
        if best.as_ref().is_none_or(|(c, _, _)| cost < *c) {
            best = Some((cost, r, runs));
        }
    }
    let Some((_, r, runs)) = best else {
        return Choice {
            integrator: Integrator::ModifiedEuler.name().into(),
            dt: 0.1,
            reason: format!(
                "no swept run met the tolerance {TOLERANCE:e} on both crawling problems"
            ),
        };
    };
    let figures: Vec<String> = runs
        .iter()
        .map(|x| {
            format!(
                "{}: error {:.1e}, {} lower than the original's at equal cost in force \
                 evaluations ({} at equal wall-clock time); the original needs {} its force \
                 evaluations to reach it",
                x.problem,
                x.position_error.unwrap_or(f64::NAN),
                advantage_text(x),
                wall_text(x),
                speedup_text(x),
            )
        })
        .collect();
    Choice {
        integrator: r.integrator.clone(),
        dt: r.dt,
        reason: format!(
            "the cheapest run that keeps every point within {TOLERANCE:e} segment lengths of the \
             reference over the horizon on both crawling problems ({})",
            figures.join("; ")
        ),
    }
}

impl Row {
    /// Whether this run is at the original program's dt (the default physics' step).
    fn at_original_dt(&self) -> bool {
        (self.dt - Physics::default().dt).abs() < 1e-12
    }
}

fn advantage_text(r: &Row) -> String {
    r.error_advantage
        .map_or("–".into(), |x| format!("{}×", figure(x)))
}

fn wall_text(r: &Row) -> String {
    r.error_advantage_wall.map_or("–".into(), |(lo, hi)| {
        format!("{}–{}×", figure(lo), figure(hi))
    })
}

fn speedup_text(r: &Row) -> String {
    match r.speedup {
        Some(x) if r.extrapolated => format!("{}× (extrapolated)", figure(x)),
        Some(x) => format!("{}×", figure(x)),
        None => "–".into(),
    }
}

fn percent(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{:+.3} %", 100.0 * x))
}

/// A ratio with sense: two significant digits below 100, whole numbers above.
fn figure(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.3e}"))
}

/// The report as Markdown.
pub fn markdown(report: &Report) -> String {
    let mut s = String::new();
    s.push_str("# Accuracy: error against run time\n\n");
    s.push_str(&format!(
        "Written by `stickyfeet accuracy`. Horizon {} time units; errors against RK4 with switch \
         times at a much finer step (see `sticky_feet::experiments::accuracy`). Position error: the largest \
         distance of any point from the reference at any sample, in mean segment lengths. Speed \
         error: the crawl speed (the centre of mass's distance at the horizon ÷ the horizon) \
         against the reference's. Cost: force evaluations (passes over the springs) per unit of \
         simulated time, which is deterministic, and µs of one core per unit of simulated time, \
         the fastest and slowest of five timed batches. On the undamped problem a run whose \
         energy moved by {ENERGY_LIMIT} of its start or more is unstable.\n\n",
        report.horizon
    ));
    s.push_str(&format!(
        "**Recommended: `{}` at dt = {}** — {}.\n\n",
        report.choice.integrator, report.choice.dt, report.choice.reason
    ));
    s.push_str("## Fitted orders\n\n| problem | integrator | nominal | fitted | runs fitted |\n|---|---|---|---|---|\n");
    for o in &report.orders {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            o.problem,
            o.integrator,
            o.nominal,
            o.fitted.map_or("–".into(), |f| format!("{f:.2}")),
            o.points
        ));
    }
    s.push_str("\n## Against the original at equal cost and equal error (dt = 0.1 runs)\n\nA least-squares line is fitted to the original's log error against its log cost (its stable runs with errors up to 0.1). Error advantage: that line's error at this run's cost ÷ this run's error, at equal force evaluations and, as the range the timings' spread allows, at equal wall-clock time. Speed-up: the line's cost at this run's error ÷ this run's cost, in force evaluations (extrapolated where this error lies outside the original's swept errors).\n\n| problem | integrator | error advantage, equal evaluations | equal wall time | speed-up at equal error |\n|---|---|---|---|---|\n");
    for r in report.rows.iter().filter(|r| r.at_original_dt()) {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r.problem,
            r.integrator,
            advantage_text(r),
            wall_text(r),
            speedup_text(r)
        ));
    }
    s.push_str("\n## Error at the original's dt = 0.1\n\n| problem | integrator | position error | speed error | centre-of-mass error | energy drift | evaluations per time unit | µs per time unit |\n|---|---|---|---|---|---|---|---|\n");
    for r in report.rows.iter().filter(|r| r.at_original_dt()) {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.0} | {:.2}–{:.2} |\n",
            r.problem,
            r.integrator,
            if r.stable {
                fmt_opt(r.position_error)
            } else {
                "unstable".into()
            },
            percent(r.speed_error),
            fmt_opt(r.centre_error),
            fmt_opt(r.energy_drift),
            r.evaluations_per_time,
            r.micros_per_time,
            r.micros_slowest
        ));
    }
    s.push_str("\n## References\n\n| problem | reference dt | its estimated position error |\n|---|---|---|\n");
    for (p, dt, e) in &report.references {
        s.push_str(&format!("| {p} | {dt:.3e} | {e:.1e} |\n"));
    }
    s.push_str("\n## Every run\n\n| problem | integrator | dt | steps | stable | position error | speed error | centre-of-mass error | energy drift | evaluations per time unit | µs per time unit | error advantage (evaluations; wall time) | speed-up |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &report.rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {:.2}–{:.2} | {}; {} | {} |\n",
            r.problem,
            r.integrator,
            r.dt,
            r.steps,
            if r.stable { "yes" } else { "**no**" },
            fmt_opt(r.position_error),
            percent(r.speed_error),
            fmt_opt(r.centre_error),
            fmt_opt(r.energy_drift),
            r.evaluations_per_time,
            r.micros_per_time,
            r.micros_slowest,
            advantage_text(r),
            wall_text(r),
            speedup_text(r)
        ));
    }
    s
}

/// The report's rows as CSV.
pub fn csv(report: &Report) -> String {
    let mut s = String::from(
        "problem,integrator,dt,steps,stable,position_error,centre_error,energy_drift,micros_per_time,error_advantage,speedup,speed_error,evaluations_per_time,micros_slowest,error_advantage_wall_low,error_advantage_wall_high,extrapolated\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for r in &report.rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{:.4},{},{},{},{},{:.4},{},{},{}\n",
            r.problem,
            r.integrator,
            r.dt,
            r.steps,
            r.stable,
            opt(r.position_error),
            opt(r.centre_error),
            opt(r.energy_drift),
            r.micros_per_time,
            opt(r.error_advantage),
            opt(r.speedup),
            opt(r.speed_error),
            r.evaluations_per_time,
            r.micros_slowest,
            opt(r.error_advantage_wall.map(|w| w.0)),
            opt(r.error_advantage_wall.map(|w| w.1)),
            r.extrapolated
        ));
    }
    s
}

/// The colour of each integrator in the plots.
#[cfg(feature = "pictures")]
fn colour(i: Integrator) -> Colour {
    match i {
        Integrator::ModifiedEuler => Colour(0, 0, 0),
        Integrator::SemiImplicitEuler => Colour(120, 120, 120),
        Integrator::VelocityVerlet => Colour(30, 100, 220),
        Integrator::SplitExactDamping => Colour(220, 60, 30),
        Integrator::RungeKutta4 => Colour(40, 160, 60),
    }
}

/// The log-log plot of position error against run time for one problem.
#[cfg(feature = "pictures")]
pub fn plot(report: &Report, problem: &str) -> LinePlot {
    let mut plot = LinePlot::new(Axes::new(
        &format!("{problem}: error against run time (○ dt = 0.1; × unstable, at its steps' cost)"),
        "log₁₀ µs per unit of simulated time",
        "log₁₀ position error / segment length",
    ));
    // Room for the legend's names and orders.
    plot.axes.width = 840.0;
    for i in Integrator::ALL {
        let order = report
            .orders
            .iter()
            .find(|o| o.problem == problem && o.integrator == i.name())
            .and_then(|o| o.fitted);
        let short = match i {
            Integrator::ModifiedEuler => "ME",
            Integrator::SemiImplicitEuler => "SIE",
            Integrator::VelocityVerlet => "VV",
            Integrator::SplitExactDamping => "Split",
            Integrator::RungeKutta4 => "RK4",
        };
        let name = match order {
            Some(o) => format!("{short}, order {o:.2}"),
            None => short.to_string(),
        };
        let points: Vec<(f64, f64)> = curve(&report.rows, problem, i.name())
            .iter()
            .map(|(t, e)| (t.log10(), e.log10()))
            .collect();
        let mut series = Series::new(&name, colour(i), points);
        series.dashed = i == Integrator::SemiImplicitEuler;
        plot.series.push(series);
        let top = report
            .rows
            .iter()
            .filter(|r| r.problem == problem && r.stable)
            .filter_map(|r| r.position_error)
            .fold(1e-12, f64::max)
            .log10();
        // The method's µs per step on its stable runs (their median): where an unstable run
        // would sit had it run its steps.
        let mut per_step: Vec<f64> = report
            .rows
            .iter()
            .filter(|r| r.problem == problem && r.integrator == i.name() && r.stable)
            .map(|r| r.micros_per_time * r.dt)
            .collect();
        per_step.sort_by(f64::total_cmp);
        let per_step = per_step.get(per_step.len() / 2).copied();
        // One row per method in a strip above the stable runs.
        let row = Integrator::ALL.iter().position(|&m| m == i).unwrap_or(0) as f64;
        let mut labelled = false;
        for r in report
            .rows
            .iter()
            .filter(|r| r.problem == problem && r.integrator == i.name())
        {
            if !r.stable {
                // The row's first (its largest dt, leftmost) names the method.
                let x = per_step.map_or(r.micros_per_time, |m| m / r.dt).log10();
                let text = if labelled {
                    "×".to_string()
                } else {
                    format!("× {short}")
                };
                labelled = true;
                plot.notes.push((x, top + 1.0 + 0.9 * row, text));
            } else if r.at_original_dt()
                && let Some(e) = r.position_error
            {
                plot.notes
                    .push((r.micros_per_time.log10(), e.log10(), "○".into()));
            }
        }
    }
    plot
}

/// Writes `accuracy.md`, `accuracy.csv`, `accuracy.json` and one plot per problem
/// (`accuracy-<problem>.svg` and `.png`, with the `pictures` feature) into `out`; returns the
/// files written.
pub fn write_report(report: &Report, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create the folder", e))?;
    let mut written = Vec::new();
    let md = out.join("accuracy.md");
    write_atomic(&md, markdown(report).as_bytes())?;
    written.push(md);
    let c = out.join("accuracy.csv");
    write_atomic(&c, csv(report).as_bytes())?;
    written.push(c);
    let j = out.join("accuracy.json");
    let json = serde_json::to_vec_pretty(report)
        .map_err(|e| Error::Usage(format!("cannot encode the report: {e}")))?;
    write_atomic(&j, &json)?;
    written.push(j);
    #[cfg(feature = "pictures")]
    let mut problems: Vec<&str> = report.rows.iter().map(|r| r.problem.as_str()).collect();
    #[cfg(feature = "pictures")]
    problems.dedup();
    #[cfg(feature = "pictures")]
    for p in problems {
        let canvas = plot(report, p).draw();
        for format in [ImageFormat::Svg, ImageFormat::Png] {
            let path = out.join(format!("accuracy-{p}.{}", format.extension()));
            canvas.save(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}
