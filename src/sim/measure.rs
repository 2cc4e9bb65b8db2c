//! Measuring a body on its own: how fast and which way it crawls, and whether its sensors turn it
//! towards a heart they see. Used by `stickyfeet speed`.

use glam::DVec2;
use serde::Serialize;

use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::creature::{CreatureDesc, PointDesc, SegmentDesc};
use crate::body::{Organs, Points, Segments, Sensors, Travel};
use crate::evolution::sensing::sensor_centre;
use crate::evolution::spawn::Pose;
use crate::io::scenario::Evolution;
use crate::sim::headless::{Simulation, Stages, centre_of_mass};

/// How a body moves alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SoloMotion {
    /// Centre-of-mass displacement per 1,000 steps over the second half of the run.
    pub speed: f64,
    /// Path length of the centre of mass per 1,000 steps over the second half, measured in
    /// chords of 50 steps: equals `speed` for a straight crawler, exceeds it for one that turns
    /// or circles.
    pub pace: f64,
    /// Direction of that displacement minus the heart→mouth direction averaged over the same
    /// steps (the mean of its unit vectors, taken every step: an average on the circle, as the
    /// figures measured from the original are), degrees in (−180, 180]; 0 is mouth first, ±180
    /// tail first. `None` for a body without a mouth, or one that does not move.
    pub heading_degrees: Option<f64>,
}

fn axis(sim: &Simulation, creature: bevy_ecs::entity::Entity, torus: &Torus) -> Option<DVec2> {
    let world = sim.world();
    let points = &world.get::<Points>(creature)?.0;
    let organs = world.get::<Organs>(creature)?;
    let at = |i: Option<u16>| Some(points.get(i? as usize)?.position);
    Some(torus.minimum_image(at(organs.mouth)? - at(organs.heart)?))
}

fn signed_angle(from: DVec2, to: DVec2) -> f64 {
    from.perp_dot(to).atan2(from.dot(to)).to_degrees()
}

/// The world `desc` is measured in: the original's 70 × 52.5, or larger for big bodies.
fn solo_world(desc: &CreatureDesc) -> Torus {
    let t = Torus::default();
    let reach = desc
        .segments
        .iter()
        .map(|s| s.length * (1.0 + s.amplitude))
        .sum::<f64>();
    let scale = (4.0 * reach / t.height).max(1.0);
    Torus {
        width: t.width * scale,
        height: t.height * scale,
    }
}

/// Steps per chord of the path measured for [`SoloMotion::pace`].
pub const CHORD: u64 = 50;

/// What the preflight says of `desc` alone under `physics` (as [`solo_motion`] would step it):
/// `None` if its integrator can step it, else the refusal `run` would give.
pub fn solo_preflight(
    desc: &CreatureDesc,
    physics: Physics,
) -> Option<crate::dynamics::stability::Unstable> {
    let torus = solo_world(desc);
    let mut sim = Simulation::new(torus, physics, 0, Stages::PHYSICS);
    let species = sim.found_type(desc);
    let centre = DVec2::new(torus.width, torus.height) * 0.5;
    sim.spawn(desc, Pose::centred(desc, centre, 0.0), species);
    sim.preflight()
}

/// Simulates `desc` alone for `steps` steps (physics only) and reports its motion.
pub fn solo_motion(desc: &CreatureDesc, physics: Physics, steps: u64) -> SoloMotion {
    match solo_motion_checked(desc, physics, steps) {
        Ok(m) | Err((m, _)) => m,
    }
}

/// As [`solo_motion`], or, if the stability guard stopped the body (as it would stop `run`), its
/// report with the figures, which then mean nothing.
pub fn solo_motion_checked(
    desc: &CreatureDesc,
    physics: Physics,
    steps: u64,
) -> Result<SoloMotion, (SoloMotion, String)> {
    let torus = solo_world(desc);
    let mut sim = Simulation::new(torus, physics, 0, Stages::PHYSICS);
    let species = sim.found_type(desc);
    let centre = DVec2::new(torus.width, torus.height) * 0.5;
    let e = sim.spawn(desc, Pose::centred(desc, centre, 0.0), species);
    let half = steps / 2;
    sim.step(half);
    let start = sim
        .world()
        .get::<Travel>(e)
        .map_or(DVec2::ZERO, |t| t.displacement);
    let travel = |sim: &Simulation| {
        sim.world()
            .get::<Travel>(e)
            .map_or(DVec2::ZERO, |t| t.displacement)
    };
    // The heart→mouth direction, summed as unit vectors at every step of the window.
    let mut axes = DVec2::ZERO;
    let mut sample = |sim: &Simulation| {
        if let Some(a) = axis(sim, e, &torus).filter(|a| a.length() > 0.0) {
            axes += a.normalize();
        }
    };
    sample(&sim);
    let mut path = 0.0;
    let mut last = start;
    let mut done = half;
    while done < steps {
        let n = CHORD.min(steps - done);
        for _ in 0..n {
            sim.step(1);
            sample(&sim);
        }
        done += n;
        let now = travel(&sim);
        path += (now - last).length();
        last = now;
    }
    let end = last;
    let moved = end - start;
    let n = (steps - half).max(1) as f64;
    let motion = SoloMotion {
        speed: moved.length() * 1000.0 / n,
        pace: path * 1000.0 / n,
        heading_degrees: (axes.length() > 1e-9 && moved.length() > 1e-9)
            .then(|| signed_angle(axes, moved)),
    };
    match sim.instability() {
        Some(u) => Err((motion, u.to_string())),
        None => Ok(motion),
    }
}

/// How much a body's own sensors turn it towards a heart: the body is simulated twice from rest
/// for `steps` steps, once alone and once with a motionless heart placed at the centre of its
/// first sensor that can fire (radius > 0, strength ≠ 0); the result is how many degrees closer
/// to the heart's bearing its path ends in the second run (positive: it turned towards the heart).
/// `None` when it has no such sensor or does not move.
pub fn sensor_turn(desc: &CreatureDesc, physics: Physics, steps: u64) -> Option<f64> {
    let torus = solo_world(desc);
    let centre = DVec2::new(torus.width, torus.height) * 0.5;
    let run = |with_heart: bool| -> Option<(DVec2, DVec2)> {
        let mut sim = Simulation::with_evolution(
            torus,
            physics,
            &Evolution::default(),
            0,
            Stages {
                capture: false,
                reproduction: false,
                ..Stages::ALL
            },
        );
        let species = sim.found_type(desc);
        let e = sim.spawn(desc, Pose::centred(desc, centre, 0.0), species);
        let start = centre_of_mass(&sim.points_of(e), &torus);
        // The first sensor that can fire, and where it looks.
        let world = sim.world();
        let points = sim.points_of(e);
        let sensors = &world.get::<Sensors>(e)?.0;
        let target = world
            .get::<Segments>(e)?
            .0
            .iter()
            .zip(sensors)
            .filter_map(|(s, x)| Some((s, x.as_ref()?)))
            .filter(|(_, x)| x.can_fire())
            .find_map(|(s, x)| {
                sensor_centre(
                    x,
                    points[s.a as usize].position,
                    points[s.b as usize].position,
                    &torus,
                )
            })?;
        if with_heart {
            let food = CreatureDesc {
                name: "heart".into(),
                points: vec![PointDesc {
                    mark: None,
                    x: 0.0,
                    y: 0.0,
                    mass: None,
                }],
                segments: Vec::<SegmentDesc>::new(),
                heart: 0,
                mouth: None,
                hinges: Vec::new(),
            };
            let f = sim.found_type(&food);
            sim.spawn(
                &food,
                Pose {
                    translation: target,
                    rotation: 0.0,
                },
                f,
            );
        }
        sim.prime_sensors();
        sim.step(steps);
        let moved = sim.world().get::<Travel>(e)?.displacement;
        Some((moved, torus.minimum_image(target - start)))
    };
    let (alone, bearing) = run(false)?;
    let (sensed, _) = run(true)?;
    if alone.length() < 1e-6 || sensed.length() < 1e-6 {
        return None;
    }
    Some(signed_angle(alone, bearing).abs() - signed_angle(sensed, bearing).abs())
}
