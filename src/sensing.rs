//! Stage 5, sensing: which sensors see another creature's heart or mouth.
//!
//! A sensor sits at the midpoint of its segment plus `distance` along the segment's direction
//! (from point `b` to point `a`) turned anticlockwise by `angle_degrees`. It fires when a heart
//! (or mouth) of another creature lies within `radius` of that centre, distances taken on the
//! torus. The reading is 1 or 0 ([`SensorResponse::AllOrNothing`], the paper's) or the number of
//! parts inside ([`SensorResponse::Count`], the original program's); the next oscillation stage
//! adds `strength × reading` to the sensor's target. Sensors of strength 0 (the ancestor's, and
//! its descendants' until a mutation gives them one) are not read: they read 0.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::body::{SensedPart, Sensor, SensorReading};
use crate::dense::{DenseWorld, Parallelism, SensorProbe};
use crate::grid::{GridNeeds, GridPlugin, OrganGrids};
use crate::schedule::{SimulationStep, StickyFeetSystems};
use crate::torus::Torus;

/// How a sensor's reading depends on what is inside it.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensorResponse {
    /// 1 if any sensed part is inside, else 0 (the paper).
    #[default]
    AllOrNothing,
    /// The number of sensed parts inside (the original program).
    Count,
}

/// Whether sensors see across the world's seam: yes on the paper's torus; no in the original
/// program, whose sensor centres and distances are plain (unwrapped) coordinates.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensingWraps(pub bool);

impl Default for SensingWraps {
    fn default() -> Self {
        SensingWraps(true)
    }
}

/// Fills [`StickyFeetSystems::Sensing`] with [`sense`] (and adds the [`GridPlugin`] it needs).
pub struct SensingPlugin;

impl Plugin for SensingPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<GridPlugin>() {
            app.add_plugins(GridPlugin);
        }
        app.init_resource::<SensorResponse>()
            .init_resource::<SensingWraps>();
        app.world_mut().resource_mut::<GridNeeds>().sensing = true;
        app.add_systems(SimulationStep, sense.in_set(StickyFeetSystems::Sensing));
    }
}

/// Where a sensor's centre is, given its segment's end points `pa` and `pb` (minimum image),
/// wrapped into the torus.
#[inline]
pub fn sensor_centre(sensor: &Sensor, pa: DVec2, pb: DVec2, torus: &Torus) -> Option<DVec2> {
    sensor_centre_unwrapped(sensor, pa, pb, torus).map(|c| torus.wrap(c))
}

/// As [`sensor_centre`], before wrapping: may lie outside the world near the seam.
#[inline]
pub fn sensor_centre_unwrapped(
    sensor: &Sensor,
    pa: DVec2,
    pb: DVec2,
    torus: &Torus,
) -> Option<DVec2> {
    sensor_centre_turned(SensorTurn::of(sensor), sensor.distance, pa, pb, torus)
}

/// sin and cos of a sensor's angle, worked out once per sensor rather than once per reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorTurn {
    pub sin: f64,
    pub cos: f64,
}

impl SensorTurn {
    /// No turn (for a segment without a sensor).
    pub const NONE: SensorTurn = SensorTurn { sin: 0.0, cos: 1.0 };

    /// The turn of `sensor`, or [`SensorTurn::NONE`].
    pub fn of_optional(sensor: Option<&Sensor>) -> SensorTurn {
        sensor.map_or(SensorTurn::NONE, SensorTurn::of)
    }

    pub fn of(sensor: &Sensor) -> SensorTurn {
        let (sin, cos) = libm::sincos(sensor.angle_degrees.to_radians());
        SensorTurn { sin, cos }
    }
}

/// As [`sensor_centre_unwrapped`], with the angle's sine and cosine given.
#[inline]
pub fn sensor_centre_turned(
    turn: SensorTurn,
    distance: f64,
    pa: DVec2,
    pb: DVec2,
    torus: &Torus,
) -> Option<DVec2> {
    let d = torus.minimum_image(pa - pb);
    let length = d.length();
    if length == 0.0 {
        return None;
    }
    let u = d / length;
    let SensorTurn { sin, cos } = turn;
    let dir = DVec2::new(u.x * cos - u.y * sin, u.x * sin + u.y * cos);
    Some(pb + d * 0.5 + dir * distance)
}

/// Reads every live sensor from the positions after this step's integration, into the dense
/// arrays (read by the next oscillation stage) and into [`SensorReading`] where it changed.
#[allow(clippy::too_many_arguments)]
pub fn sense(
    torus: Res<Torus>,
    response: Res<SensorResponse>,
    wraps: Res<SensingWraps>,
    grids: Res<OrganGrids>,
    parallelism: Res<Parallelism>,
    mut dense: ResMut<DenseWorld>,
    mut readings: Query<&mut SensorReading>,
    mut values: Local<Vec<(f64, bool)>>,
) {
    let (torus, response, wraps) = (*torus, *response, wraps.0);
    {
        // Each reading, and whether it differs from the last (so that the pass below, on one
        // thread, touches only the sensors whose reading changed).
        let dense = &*dense;
        parallelism.map_into(dense.live_points(), dense.probes.len(), &mut values, |i| {
            let value = read_probe(dense, &dense.probes[i], &grids, &torus, wraps, response);
            let slot = dense.probes[i].slot as usize;
            (value, dense.sensors_of[slot].reading != value)
        });
    }
    let dense = &mut *dense;
    for (probe, &(value, changed)) in dense.probes.iter().zip(values.iter()) {
        let slot = probe.slot;
        if changed {
            let s = &mut dense.sensors_of[slot as usize];
            s.reading = value;
            dense.oscillations[slot as usize].modulation =
                s.sensor.map_or([0.0; 3], |x| x.modulation(value));
            if let Ok(mut reading) = readings.get_mut(dense.segment_entities[slot as usize]) {
                reading.value = value;
            }
        }
    }
}

/// What the sensor of `probe` reads now: 1 or 0, or the count, of other creatures' hearts (or
/// mouths) within its radius of its centre.
#[inline]
fn read_probe(
    dense: &DenseWorld,
    probe: &SensorProbe,
    grids: &OrganGrids,
    torus: &Torus,
    wraps: bool,
    response: SensorResponse,
) -> f64 {
    // A sensor of strength 0 changes nothing, whatever it reads: it is not read (its probe's
    // radius is 0; a read one's is positive).
    if probe.radius == 0.0 {
        return 0.0;
    }
    let grid = match probe.senses {
        SensedPart::Heart => &grids.hearts,
        SensedPart::Mouth => &grids.mouths,
        SensedPart::Plant => return 0.0,
    };
    let (mut pa, mut pb) = (
        dense.points[probe.a as usize].position,
        dense.points[probe.b as usize].position,
    );
    if !wraps {
        // Without wrapping, a body has one set of plain coordinates, as in the original: every
        // point unwrapped next to the first.
        let origin = dense.points[probe.first as usize].position;
        pa = origin + torus.minimum_image(pa - origin);
        pb = origin + torus.minimum_image(pb - origin);
    }
    let Some(c) = sensor_centre_turned(probe.turn, probe.distance, pa, pb, torus) else {
        return 0.0;
    };
    let centre = if wraps { torus.wrap(c) } else { c };
    let r2 = probe.radius * probe.radius;
    let inside = |q: DVec2, record: u32| {
        let d = if wraps {
            torus.minimum_image(q - centre)
        } else {
            q - centre
        };
        d.length_squared() < r2 && record != probe.record
    };
    match response {
        SensorResponse::AllOrNothing => {
            f64::from(grid.any_position_near(centre, probe.radius, inside))
        }
        SensorResponse::Count => {
            let mut count = 0.0;
            grid.any_position_near(centre, probe.radius, |q, record| {
                if inside(q, record) {
                    count += 1.0;
                }
                false
            });
            count
        }
    }
}
