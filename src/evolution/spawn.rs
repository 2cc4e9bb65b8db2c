//! Turning a [`CreatureDesc`] into entities, and reading one back from the world.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::base::clock::SimClock;
use crate::base::physics::Physics;
use crate::base::torus::Torus;
use crate::body::creature::{CreatureDesc, PointDesc, SegmentDesc, SensorDesc};
use crate::body::hinge::{Hinge, HingeDesc, Hinges};
use crate::body::{
    BodyBundle, Creature, Organs, PointState, Points, Segment, Segments, Sensor, Sensors, Travel,
};
use crate::dynamics::oscillation::drive_at;
use crate::evolution::species::TypeRegistry;

/// The next [`Creature::id`] to hand out.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CreatureIds {
    pub next: u64,
}

/// Where a body goes: each point p of the description ends at `translation + R(rotation)·p`
/// (then wrapped into the torus).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub translation: DVec2,
    /// Radians, anticlockwise.
    pub rotation: f64,
}

impl Pose {
    /// Leaves every point where the description puts it.
    pub const IDENTITY: Pose = Pose {
        translation: DVec2::ZERO,
        rotation: 0.0,
    };

    /// Rotates the body by `rotation` about its bounding-box centre, then moves that centre to
    /// `centre` (the original program's placement).
    pub fn centred(desc: &CreatureDesc, centre: DVec2, rotation: f64) -> Pose {
        let (sin, cos) = libm::sincos(rotation);
        let c = desc.box_centre();
        let rotated = DVec2::new(cos * c.x - sin * c.y, sin * c.x + cos * c.y);
        Pose {
            translation: centre - rotated,
            rotation,
        }
    }

    /// Where point `p` goes.
    #[inline]
    pub fn apply(&self, p: DVec2) -> DVec2 {
        if self.rotation == 0.0 {
            return p + self.translation;
        }
        let (sin, cos) = libm::sincos(self.rotation);
        DVec2::new(cos * p.x - sin * p.y, sin * p.x + cos * p.y) + self.translation
    }
}

/// Spawns a creature of type `species` in pose `pose`; returns its entity. The creature gets the
/// next [`CreatureIds`] id; its segments' drive is set for the current step, so a world whose
/// oscillation stage is left out still has the right rest lengths.
pub fn spawn_creature(world: &mut World, desc: &CreatureDesc, pose: Pose, species: u32) -> Entity {
    let physics = world.get_resource::<Physics>().copied().unwrap_or_default();
    let torus = world.get_resource::<Torus>().copied().unwrap_or_default();
    let step = world.get_resource::<SimClock>().map_or(0, |c| c.step);
    let id = {
        let mut ids = world.get_resource_or_init::<CreatureIds>();
        let id = ids.next;
        ids.next += 1;
        id
    };
    if let Some(mut types) = world.get_resource_mut::<TypeRegistry>() {
        types.born(species, step);
    }
    let points: Vec<PointState> = desc
        .points
        .iter()
        .map(|p| {
            let position = torus.wrap(pose.apply(DVec2::new(p.x, p.y)));
            PointState {
                position,
                previous: position,
                velocity: DVec2::ZERO,
                mass: p.mass.unwrap_or(physics.mass),
            }
        })
        .collect();
    let n_points = points.len();
    let segments: Vec<Segment> = desc
        .segments
        .iter()
        .map(|s| s.to_segment(&physics))
        .collect();
    let drives: Vec<_> = segments
        .iter()
        .map(|s| drive_at(s, step, physics.dt, [0.0; 3]))
        .collect();
    let sensors = desc
        .segments
        .iter()
        .map(|s| s.sensor.as_ref().map(Sensor::from))
        .collect();
    let n_segments = segments.len();
    let heart = ((desc.heart as usize) < n_points).then_some(desc.heart);
    let mouth = desc.mouth.filter(|&m| (m as usize) < n_points);
    let ends = desc.segment_ends();
    let hinges: Vec<Hinge> = desc
        .hinges
        .iter()
        .filter_map(|h| h.to_hinge(&ends))
        .collect();
    let mut entity = world.spawn(BodyBundle::new(
        Creature { id, species },
        Travel::default(),
        points,
        vec![0.0; n_points],
        segments,
        drives,
        sensors,
        vec![0.0; n_segments],
        Organs { heart, mouth },
    ));
    if !hinges.is_empty() {
        entity.insert(Hinges(hinges));
    }
    entity.id()
}

/// Reads a creature back from the world as a description: its current point positions (unwrapped
/// across the seam relative to point 0), its segments and sensors, mouth and heart. Masses and
/// spring constants equal to the world's defaults are left out, as in a file that relies on them.
/// `None` if `entity` is not a creature.
pub fn describe_creature(world: &World, entity: Entity, name: &str) -> Option<CreatureDesc> {
    let physics = world.get_resource::<Physics>().copied().unwrap_or_default();
    let torus = world.get_resource::<Torus>().copied().unwrap_or_default();
    let creature = world.get_entity(entity).ok()?;
    creature.get::<Creature>()?;
    let body = &creature.get::<Points>()?.0;
    let organs = creature.get::<Organs>().copied().unwrap_or_default();
    let origin = body.first()?.position;
    let half = DVec2::new(torus.width, torus.height) * 0.5;
    let unwrap = |p: DVec2| {
        let d = p - origin;
        let mut q = p;
        if d.x > half.x {
            q.x -= torus.width;
        } else if d.x < -half.x {
            q.x += torus.width;
        }
        if d.y > half.y {
            q.y -= torus.height;
        } else if d.y < -half.y {
            q.y += torus.height;
        }
        q
    };
    let heart = organs.heart?;
    let mouth = organs.mouth;
    let point_descs = body
        .iter()
        .map(|p| {
            let q = unwrap(p.position);
            PointDesc {
                mark: None,
                x: q.x,
                y: q.y,
                mass: (p.mass != physics.mass).then_some(p.mass),
            }
        })
        .collect();
    let sensors = creature.get::<Sensors>();
    let segments = creature
        .get::<Segments>()
        .map_or(&[][..], |s| &s.0)
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let sensor = sensors.and_then(|x| x.0.get(k).copied().flatten());
            SegmentDesc::from_segment(s, sensor.as_ref(), &physics)
        })
        .collect();
    let hinges = Hinges::of(creature.get::<Hinges>())
        .iter()
        .map(HingeDesc::from_hinge)
        .collect();
    Some(CreatureDesc {
        name: name.to_string(),
        points: point_descs,
        segments,
        heart,
        mouth,
        hinges,
    })
}

impl SegmentDesc {
    /// The segment component this description spawns, spring constants it leaves out taken from
    /// `physics`.
    pub fn to_segment(&self, physics: &Physics) -> Segment {
        Segment {
            a: self.a,
            b: self.b,
            length: self.length,
            amplitude: self.amplitude,
            frequency: self.frequency,
            phase: self.phase,
            friction: self.friction,
            stiffness: self.stiffness.unwrap_or(physics.stiffness),
            damping: self.damping.unwrap_or(physics.damping),
        }
    }

    /// The description of a spawned segment; spring constants equal to `physics`' are left out.
    pub fn from_segment(s: &Segment, sensor: Option<&Sensor>, physics: &Physics) -> SegmentDesc {
        SegmentDesc {
            mark: None,
            a: s.a,
            b: s.b,
            length: s.length,
            amplitude: s.amplitude,
            frequency: s.frequency,
            phase: s.phase,
            friction: s.friction,
            stiffness: (s.stiffness != physics.stiffness).then_some(s.stiffness),
            damping: (s.damping != physics.damping).then_some(s.damping),
            sensor: sensor.map(SensorDesc::from),
        }
    }
}

impl From<&SensorDesc> for Sensor {
    fn from(d: &SensorDesc) -> Sensor {
        Sensor {
            angle_degrees: d.angle_degrees,
            distance: d.distance,
            radius: d.radius,
            senses: d.senses,
            strength: d.strength,
            target: d.target,
            also: d.also,
        }
    }
}

impl From<&Sensor> for SensorDesc {
    fn from(x: &Sensor) -> SensorDesc {
        SensorDesc {
            mark: None,
            angle_degrees: x.angle_degrees,
            distance: x.distance,
            radius: x.radius,
            senses: x.senses,
            strength: x.strength,
            target: x.target,
            also: x.also,
        }
    }
}
