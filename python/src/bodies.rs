//! Creature descriptions (`CreatureDesc`) as RON text, the creature files' own format: read
//! back from a living creature or a type, checked, and spawned into a world; creatures removed.

use std::path::Path;

use pyo3::prelude::*;
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::evolution::spawn::{Pose, describe_creature};
use sticky_feet::evolution::species::TypeRegistry;
use sticky_feet::glam::DVec2;
use sticky_feet::io::scenario::{Preset, Scenario, check_fits};
use sticky_feet::sim::headless::{Simulation, Stages};

use crate::errors::{to_py, usage};

/// The name a text without a file is given in error messages.
const TEXT: &str = "<creature text>";

/// Parses and checks creature RON text as a creature file is checked; the same error (with
/// `<creature text>` for the file) if it is not one. A mouth on the heart is let be only where
/// the original program's rules are (`mouth_on_heart`).
pub fn parse(text: &str, mouth_on_heart: bool) -> PyResult<CreatureDesc> {
    CreatureDesc::from_ron_with(text, Path::new(TEXT), mouth_on_heart).map_err(to_py)
}

/// Checks creature RON text as a creature file is checked and returns it as the library writes
/// creature files; raises StickyFeetError (the same one-line message) if it is not one.
#[pyfunction]
pub fn check_creature(text: &str) -> PyResult<String> {
    Ok(parse(text, false)?.to_ron())
}

/// The RON text of living creature `id` (its current shape, unwrapped across the seam), named
/// after its type.
pub fn body_of(sim: &mut Simulation, id: u64) -> PyResult<String> {
    let entity = crate::arrays::entity_of(sim, id)
        .ok_or_else(|| usage(format!("no creature {id} is alive in this world")))?;
    let world = sim.world();
    let species = world
        .get::<sticky_feet::body::Creature>(entity)
        .map_or(0, |c| c.species);
    let name = world.resource::<TypeRegistry>().name(species).to_string();
    describe_creature(world, entity, &name)
        .map(|d| d.to_ron())
        .ok_or_else(|| usage(format!("creature {id} has no body to describe")))
}

/// The RON text of the body type `t` is born with, if the world still keeps it.
pub fn type_body(sim: &Simulation, t: u32) -> PyResult<String> {
    let types = sim.world().resource::<TypeRegistry>();
    let info = types
        .types
        .get(&t)
        .ok_or_else(|| usage(format!("type {t} is not kept by this world (it died out with no living descendants, or never was)")))?;
    let mut desc = info.description.clone().ok_or_else(|| {
        usage(format!(
            "type {t} died out: the world let its body go (it keeps the bodies of types alive and of founders)"
        ))
    })?;
    desc.name = info.name.clone();
    Ok(desc.to_ron())
}

/// Spawns the body of `text` centred at (`x`, `y`), turned by `angle_degrees`, of type
/// `species` (a new founding type when `None`), with no overlap check; returns its id.
pub fn spawn(
    sim: &mut Simulation,
    scenario: &Scenario,
    text: &str,
    at: (f64, f64, f64),
    species: Option<u32>,
) -> PyResult<u64> {
    let desc = parse(text, scenario.preset == Preset::Original)?;
    let (x, y, angle_degrees) = at;
    if !(x.is_finite() && y.is_finite() && angle_degrees.is_finite()) {
        return Err(usage(
            "spawn: x, y and angle_degrees must be finite numbers",
        ));
    }
    check_fits(&desc, &scenario.world).map_err(|m| {
        to_py(sticky_feet::base::error::Error::input(
            Path::new(TEXT),
            None,
            m,
        ))
    })?;
    check_stages(sim.stages(), scenario, &desc)?;
    let species = match species {
        Some(t) => {
            if !sim
                .world()
                .resource::<TypeRegistry>()
                .types
                .contains_key(&t)
            {
                return Err(usage(format!(
                    "spawn: type {t} is not kept by this world: give a type alive in it, or None to found a new one"
                )));
            }
            t
        }
        None => sim.found_type(&desc),
    };
    let pose = Pose::centred(&desc, DVec2::new(x, y), angle_degrees.to_radians());
    let entity = sim.spawn(&desc, pose, species);
    sim.prime_sensors();
    Ok(sim
        .world()
        .get::<sticky_feet::body::Creature>(entity)
        .map_or(0, |c| c.id))
}

/// Refuses a body that needs a stage the world was built without (the stages are chosen once,
/// from the scenario's founding bodies): in such a world it would not do what it does elsewhere.
fn check_stages(have: Stages, scenario: &Scenario, desc: &CreatureDesc) -> PyResult<()> {
    let need = Stages::needed_by(&scenario.physics, scenario.evolution.as_ref(), [desc]);
    let missing: Vec<&str> = [
        ("oscillation", need.oscillation && !have.oscillation),
        ("friction", need.friction && !have.friction),
        ("sensing", need.sensing && !have.sensing),
        ("capture", need.capture && !have.capture),
    ]
    .into_iter()
    .filter(|&(_, m)| m)
    .map(|(name, _)| name)
    .collect();
    if missing.is_empty() {
        return Ok(());
    }
    Err(usage(format!(
        "spawn: this body needs the {} stage, which this world runs without (a world runs the stages its scenario's bodies need): put a creature that needs it in the scenario",
        missing.join(" and ")
    )))
}

/// Removes living creature `id` (as a capture removes its prey, without counting a capture).
pub fn remove(sim: &mut Simulation, id: u64) -> PyResult<()> {
    let entity = crate::arrays::entity_of(sim, id)
        .ok_or_else(|| usage(format!("remove: no creature {id} is alive in this world")))?;
    let step = sim.steps_done();
    let world = sim.world_mut();
    let species = world
        .get::<sticky_feet::body::Creature>(entity)
        .map_or(0, |c| c.species);
    world.despawn(entity);
    world.resource_mut::<TypeRegistry>().died(species, step);
    // What the others sense no longer includes it.
    sim.prime_sensors();
    Ok(())
}
