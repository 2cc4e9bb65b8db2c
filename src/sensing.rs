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

use crate::body::{PointMass, Points, Segment, Segments, SensedPart, Sensor, SensorReading};
use crate::grid::{GridNeeds, GridPlugin, SensingGrids};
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
    let d = torus.minimum_image(pa - pb);
    let length = d.length();
    if length == 0.0 {
        return None;
    }
    let u = d / length;
    let (sin, cos) = libm::sincos(sensor.angle_degrees.to_radians());
    let dir = DVec2::new(u.x * cos - u.y * sin, u.x * sin + u.y * cos);
    Some(pb + d * 0.5 + dir * sensor.distance)
}

/// Reads every sensor from the positions after this step's integration.
#[allow(clippy::too_many_arguments)]
pub fn sense(
    torus: Res<Torus>,
    response: Res<SensorResponse>,
    wraps: Res<SensingWraps>,
    grids: Res<SensingGrids>,
    creatures: Query<(Entity, &Points, &Segments)>,
    points: Query<&PointMass>,
    mut sensors: Query<(&Segment, &Sensor, &mut SensorReading)>,
    mut positions: Local<Vec<DVec2>>,
) {
    for (creature, body_points, body_segments) in &creatures {
        positions.clear();
        positions.resize(body_points.entities().len(), DVec2::ZERO);
        let mut gathered = false;
        let mut iter = sensors.iter_many_mut(body_segments.entities());
        while let Some(fetched) = iter.fetch_next() {
            let Ok((segment, sensor, mut reading)) = fetched else {
                continue;
            };
            if !gathered {
                for p in points.iter_many(body_points.entities()).flatten() {
                    positions[p.index as usize] = p.position;
                }
                if !wraps.0 {
                    // Without wrapping, a body has one set of plain coordinates, as in the
                    // original: every point unwrapped next to the first.
                    let origin = positions[0];
                    for p in positions.iter_mut().skip(1) {
                        *p = origin + torus.minimum_image(*p - origin);
                    }
                }
                gathered = true;
            }
            // A sensor of strength 0 changes nothing, whatever it reads: it is not read.
            let value = if sensor.radius > 0.0 && sensor.strength != 0.0 {
                let (pa, pb) = (positions[segment.a as usize], positions[segment.b as usize]);
                let grid = match sensor.senses {
                    SensedPart::Heart => Some(&grids.hearts),
                    SensedPart::Mouth => Some(&grids.mouths),
                    SensedPart::Plant => None,
                };
                let centre = grid.and_then(|g| {
                    let c = sensor_centre_unwrapped(sensor, pa, pb, &torus)?;
                    Some((g, if wraps.0 { torus.wrap(c) } else { c }))
                });
                centre.map_or(0.0, |(grid, centre)| {
                    let r2 = sensor.radius * sensor.radius;
                    let mut count = 0.0;
                    grid.for_each_near(centre, sensor.radius, |e| {
                        let d = if wraps.0 {
                            torus.minimum_image(e.position - centre)
                        } else {
                            e.position - centre
                        };
                        if e.creature != creature && d.length_squared() < r2 {
                            count += 1.0;
                        }
                    });
                    match *response {
                        SensorResponse::AllOrNothing => f64::from(count > 0.0),
                        SensorResponse::Count => count,
                    }
                })
            } else {
                0.0
            };
            if reading.value != value {
                reading.value = value;
            }
        }
    }
}
