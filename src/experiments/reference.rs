//! A reference implementation of the physics — oscillation, friction accumulation, integration —
//! on plain flat arrays, with no ECS: what the step would cost written as one would write it in
//! C. The benchmarks (`cargo bench`, see docs/benchmarks.md) report the ECS step as a ratio to it, and
//! a test checks that both give the same bits.
//!
//! It takes a world's state once ([`FlatWorld::from_world`]) and steps on its own; it knows no
//! sensors (they read 0), no capture and no reproduction, and only the two Euler integrators
//! (any other is stepped as semi-implicit Euler, without substeps): it is the kernel of the
//! original's physics that the benchmarks compare against. [`FlatWorld::guarded`] adds the
//! stability guard's periodic shape test, as the ECS step runs it (`physics/kernel_guarded`):
//! the same work on both sides, so that their ratio is the layout's cost alone.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::clock::{SimClock, cycles_per_step, phase_cycles};
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::{Frictions, Points, Segments};
use crate::dynamics::integration::{advance, spring_force};
use crate::dynamics::oscillation::RESYNC_STEPS;
use crate::dynamics::stability::{GuardMemo, SHAPE_CHECK_EVERY, numbers_of_rates, stretch_limit};

/// Every point and segment of a world in structure-of-arrays form, creature after creature.
#[derive(Debug, Clone, Default)]
pub struct FlatWorld {
    pub torus: Torus,
    pub physics: Physics,
    pub step: u64,
    pub position: Vec<DVec2>,
    pub velocity: Vec<DVec2>,
    pub mass: Vec<f64>,
    pub friction: Vec<f64>,
    force: Vec<DVec2>,
    /// End points of each segment (indices into the point arrays).
    pub a: Vec<u32>,
    pub b: Vec<u32>,
    pub length: Vec<f64>,
    pub amplitude: Vec<f64>,
    pub frequency: Vec<f64>,
    pub phase: Vec<f64>,
    pub friction_magnitude: Vec<f64>,
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    rest_length: Vec<f64>,
    friction_term: Vec<f64>,
    sin: Vec<f64>,
    cos: Vec<f64>,
    step_sin: Vec<f64>,
    step_cos: Vec<f64>,
    /// Whether `sin`/`cos` hold the previous step's values.
    rolling: bool,
    /// Each creature's segments and what the guard keeps of it, for [`FlatWorld::guarded`].
    bodies: Vec<FlatBody>,
    /// Run the guard's shape test every [`SHAPE_CHECK_EVERY`] steps.
    guarded: bool,
    /// What the shape tests met ([`FlatWorld::guarded`]).
    pub guard: GuardMet,
}

/// One creature of a [`FlatWorld`]: its segments' range and what the guard's test reads of it.
#[derive(Debug, Clone, Default)]
struct FlatBody {
    segments: std::ops::Range<usize>,
    /// The longest rest length its swings reach ([`GuardMemo::swing_rest`]).
    swing_rest: f64,
    /// Its bound on ω² and its strongest damping rate ([`GuardMemo::rates`]).
    rates: (f64, f64),
}

/// What the shape tests of a guarded [`FlatWorld`] met: the largest stretch against its limit,
/// the largest h·ω_max and h·λ, and how many bodies failed a test.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GuardMet {
    pub of_limit: f64,
    pub h_omega: f64,
    pub h_lambda: f64,
    pub faults: u64,
}

impl FlatWorld {
    /// The state of every creature of `world` (in id order, points by local index, segments in
    /// file order).
    pub fn from_world(world: &mut World) -> FlatWorld {
        let torus = world.get_resource::<Torus>().copied().unwrap_or_default();
        let physics = world.get_resource::<Physics>().copied().unwrap_or_default();
        let step = world.get_resource::<SimClock>().map_or(0, |c| c.step);
        let mut flat = FlatWorld {
            torus,
            physics,
            step,
            ..FlatWorld::default()
        };
        let mut query = world.query::<(
            &crate::body::Creature,
            &Points,
            &Frictions,
            &Segments,
            Option<&GuardMemo>,
        )>();
        let mut creatures: Vec<_> = query.iter(world).collect();
        creatures.sort_by_key(|c| c.0.id);
        for (_, points, frictions, segments, guard) in creatures {
            let first = flat.position.len();
            flat.bodies.push(FlatBody {
                segments: flat.a.len()..flat.a.len() + segments.0.len(),
                swing_rest: guard.map_or(0.0, |g| g.swing_rest),
                rates: guard
                    .and_then(|g| g.rates)
                    .map_or((0.0, 0.0), |(_, spring, damping)| (spring, damping)),
            });
            for (p, &f) in points.0.iter().zip(&frictions.0) {
                flat.position.push(p.position);
                flat.velocity.push(p.velocity);
                flat.mass.push(p.mass);
                flat.friction.push(f);
            }
            for s in &segments.0 {
                flat.a.push((first + s.a as usize) as u32);
                flat.b.push((first + s.b as usize) as u32);
                flat.length.push(s.length);
                flat.amplitude.push(s.amplitude);
                flat.frequency.push(s.frequency);
                flat.phase.push(s.phase);
                flat.friction_magnitude.push(s.friction);
                flat.stiffness.push(s.stiffness);
                flat.damping.push(s.damping);
            }
        }
        let (n, m) = (flat.position.len(), flat.a.len());
        flat.force = vec![DVec2::ZERO; n];
        for v in [
            &mut flat.rest_length,
            &mut flat.friction_term,
            &mut flat.sin,
            &mut flat.cos,
            &mut flat.step_sin,
            &mut flat.step_cos,
        ] {
            *v = vec![0.0; m];
        }
        flat
    }

    /// With the stability guard's shape test after every step whose count is a multiple of
    /// [`SHAPE_CHECK_EVERY`], as the ECS step runs it: each body's longest segment against
    /// [`crate::dynamics::stability::STRETCH_LIMIT`] times its longest rest length (or a quarter of the world), and its
    /// h·ω_max and h·λ from its kept rates (the energy test, for scenes with no damping at all,
    /// is left out: the benchmark's physics are damped).
    pub fn guarded(mut self) -> FlatWorld {
        self.guarded = true;
        self
    }

    /// Number of points.
    pub fn points(&self) -> usize {
        self.position.len()
    }

    /// One step: oscillation, friction accumulation, integration.
    pub fn step(&mut self) {
        let step = self.step;
        let dt = self.physics.dt;
        // Oscillation: sin θ and cos θ exact at every multiple of RESYNC_STEPS, rotated by one
        // step's angle in between.
        let exact = !self.rolling || step.is_multiple_of(RESYNC_STEPS);
        for k in 0..self.a.len() {
            if exact {
                let c = cycles_per_step(self.frequency[k], dt);
                let start = step - step % RESYNC_STEPS;
                let (s, co) =
                    libm::sincos(std::f64::consts::TAU * phase_cycles(start, c, self.phase[k]));
                let (ds, dc) = libm::sincos(std::f64::consts::TAU * c);
                let (mut s, mut co) = (s, co);
                for _ in start..step {
                    (s, co) = (s * dc + co * ds, co * dc - s * ds);
                }
                (self.sin[k], self.cos[k], self.step_sin[k], self.step_cos[k]) = (s, co, ds, dc);
            } else {
                let (s, co) = (self.sin[k], self.cos[k]);
                self.sin[k] = s * self.step_cos[k] + co * self.step_sin[k];
                self.cos[k] = co * self.step_cos[k] - s * self.step_sin[k];
            }
            // (The "+ 0.0"s are the sensor modulation, zero here, kept for identical bits.)
            self.rest_length[k] = self.length[k] * (1.0 + (self.amplitude[k] + 0.0) * self.sin[k]);
            let m = self.friction_magnitude[k] + 0.0;
            self.friction_term[k] = if self.cos[k] > 0.0 { m } else { -m } + 0.0;
        }
        self.rolling = true;
        // Friction accumulation.
        self.friction.iter_mut().for_each(|f| *f = 0.0);
        for k in 0..self.a.len() {
            self.friction[self.a[k] as usize] += self.friction_term[k];
            self.friction[self.b[k] as usize] -= self.friction_term[k];
        }
        for f in &mut self.friction {
            *f = f.clamp(0.0, 1.0);
        }
        // Springs.
        self.force.iter_mut().for_each(|f| *f = DVec2::ZERO);
        for k in 0..self.a.len() {
            let (i, j) = (self.a[k] as usize, self.b[k] as usize);
            let d = self
                .torus
                .minimum_image(self.position[i] - self.position[j]);
            let w = self.velocity[i] - self.velocity[j];
            let f = spring_force(
                d,
                w,
                self.rest_length[k],
                self.stiffness[k],
                self.damping[k],
            );
            self.force[i] += f;
            self.force[j] -= f;
        }
        // Integration and wrap.
        let p = self.physics;
        for i in 0..self.position.len() {
            let damping = p.base_damping + p.friction * self.friction[i];
            let acceleration = (self.force[i] - self.velocity[i] * damping) / self.mass[i];
            let (x, v) = advance(
                p.integrator,
                self.position[i],
                self.velocity[i],
                acceleration,
                dt,
            );
            self.position[i] = self.torus.wrap(x);
            self.velocity[i] = v;
        }
        if self.guarded && (step + 1).is_multiple_of(SHAPE_CHECK_EVERY) {
            self.shape_test();
        }
        self.step += 1;
    }

    /// The guard's shape test of every body (see [`FlatWorld::guarded`]).
    fn shape_test(&mut self) {
        let mut met = self.guard;
        for body in &self.bodies {
            let segments = body.segments.clone();
            let rest = self.rest_length[segments.clone()]
                .iter()
                .fold(body.swing_rest, |r, &l| r.max(l));
            let (limit, _) = stretch_limit(&self.torus, rest);
            let limit_squared = limit * limit;
            let mut longest_squared: f64 = 0.0;
            for k in segments {
                let (i, j) = (self.a[k] as usize, self.b[k] as usize);
                let d = self
                    .torus
                    .minimum_image(self.position[i] - self.position[j]);
                let squared = d.length_squared();
                if squared > limit_squared || squared.is_nan() {
                    met.faults += 1;
                    break;
                }
                longest_squared = longest_squared.max(squared);
            }
            met.of_limit = met.of_limit.max(longest_squared.sqrt() / limit);
            let (h_omega, h_lambda) = numbers_of_rates(&self.physics, 1, body.rates);
            met.h_omega = met.h_omega.max(h_omega);
            met.h_lambda = met.h_lambda.max(h_lambda);
        }
        self.guard = met;
    }
}

/// The benchmark body: `assets/creatures/ladder.ron` (10 points, 13 segments, 4 live sensors).
pub fn ladder() -> crate::body::creature::CreatureDesc {
    let text = include_str!("../../assets/creatures/ladder.ron");
    crate::body::creature::ron_options()
        .from_str(text)
        .expect("the bundled ladder body parses")
}

/// `n` ladders placed at random in a world as crowded as the paper's (100 creatures in 70 × 52.5,
/// both sides scaled by √(n/100)), with the original's physics. `full`: every stage, under the
/// lone-ancestor rules (sensing, capture, mutated copies); otherwise physics only.
pub fn ladder_world(n: usize, full: bool, seed: u64) -> crate::sim::headless::Simulation {
    ladder_world_with(n, full, seed, crate::base::labels::PhysicsPass::Fused)
}

/// [`ladder_world`] with its physics stages run as `pass` says.
pub fn ladder_world_with(
    n: usize,
    full: bool,
    seed: u64,
    pass: crate::base::labels::PhysicsPass,
) -> crate::sim::headless::Simulation {
    use crate::sim::headless::{Assembly, Simulation, Stages};
    let scale = (n as f64 / 100.0).sqrt();
    let torus = Torus {
        width: 70.0 * scale,
        height: 52.5 * scale,
    };
    let desc = ladder();
    let stages = if full { Stages::ALL } else { Stages::PHYSICS };
    let evolution = crate::io::scenario::Evolution::default();
    let assembly = Assembly::with_pass(pass);
    let mut sim = Simulation::assembled(
        torus,
        Physics::default(),
        &evolution,
        seed,
        stages,
        assembly,
    );
    let species = sim.found_type(&desc);
    for _ in 0..n {
        sim.place(
            &desc,
            crate::evolution::placement::Placement::Random { tries: 100 },
            species,
        );
    }
    sim.prime_sensors();
    sim
}
