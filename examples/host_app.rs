//! A host Bevy app that embeds the simulation: it adds `StickyFeetPlugins` (which step the world
//! once per `FixedUpdate`), fills the world as the paper's lone-ancestor scenario does, runs its
//! own system beside the simulation that reacts to every `Capture` message, and exits after N
//! steps, writing a snapshot of the world it holds.
//!
//! ```sh
//! cargo run --example host_app -- 20000 host.png
//! ```
//!
//! `tests/embedding.rs` builds this same app (it includes this file) and checks the host's view.

use std::time::Duration;

use sticky_feet::bevy_app::{App, AppExit, FixedUpdate, ScheduleRunnerPlugin};
use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::bevy_time::{TimePlugin, TimeUpdateStrategy};
use sticky_feet::evolution::placement::{Occupancy, TorusBox};
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;
use sticky_feet::sim::schedule::drive_simulation;

/// What the host saw of the captures.
#[derive(Resource, Debug, Default, Clone, PartialEq)]
pub struct HostTally {
    /// Capture messages read.
    pub captures: u64,
    /// Of those, prey that were already gone from the world when the host looked.
    pub prey_gone: u64,
    /// Captures by predator type.
    pub by_type: std::collections::BTreeMap<u32, u64>,
    /// The step of the last capture seen.
    pub last_step: Option<u64>,
}

/// Stop after this many simulation steps.
#[derive(Resource, Debug, Clone, Copy)]
pub struct StopAfter(pub u64);

/// The host's own system, run in `FixedUpdate` right after the simulation steps: it reads each
/// capture once, and looks the prey up in the world.
pub fn react_to_captures(
    mut captures: MessageReader<Capture>,
    creatures: Query<&Creature>,
    mut tally: ResMut<HostTally>,
) {
    for c in captures.read() {
        tally.captures += 1;
        if creatures.get(c.prey).is_err() {
            tally.prey_gone += 1;
        }
        *tally.by_type.entry(c.predator_type).or_default() += 1;
        tally.last_step = Some(c.step);
    }
}

/// Asks the app to exit once the simulation has done [`StopAfter`] steps.
pub fn exit_after(clock: Res<SimClock>, stop: Res<StopAfter>, mut exit: MessageWriter<AppExit>) {
    if clock.step >= stop.0 {
        exit.write(AppExit::Success);
    }
}

/// The host app: the world of `scenarios/lone_ancestor.ron` (its physics, seed and population:
/// the ancestor at the centre, 99 food creatures placed at random without overlap).
pub fn build(steps: u64, scenario: &std::path::Path) -> Result<App, String> {
    let loaded = LoadedScenario::load(scenario).map_err(|e| e.to_string())?;
    let s = &loaded.scenario;
    let mut app = App::new();
    app.add_plugins((TimePlugin, StickyFeetPlugins::default()))
        // One fixed update (so one simulation step) per frame, however fast the frames come.
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1))
        .insert_resource(s.world)
        .insert_resource(s.physics)
        .insert_resource(SimRng::seeded(s.seed))
        .insert_resource(StopAfter(steps))
        .init_resource::<HostTally>()
        .add_systems(
            FixedUpdate,
            (react_to_captures, exit_after)
                .chain()
                .after(drive_simulation),
        );
    let torus = s.world;
    let mut occupancy = Occupancy::default();
    occupancy.clear(&torus);
    let world = app.world_mut();
    let mut types: Vec<(String, u32)> = Vec::new();
    for g in &loaded.groups {
        let species = match types.iter().find(|(k, _)| *k == g.type_key) {
            Some(&(_, t)) => t,
            None => {
                let t = world.resource_mut::<TypeRegistry>().found(&g.desc, 0);
                types.push((g.type_key.clone(), t));
                t
            }
        };
        for _ in 0..g.count {
            let pose = match g.placement {
                Placement::At {
                    x,
                    y,
                    angle_degrees,
                } => Pose::centred(&g.desc, DVec2::new(x, y), angle_degrees.to_radians()),
                Placement::AsAuthored => Pose::IDENTITY,
                Placement::Random { tries } => {
                    let mut rng = world.resource_mut::<SimRng>();
                    match occupancy.place_randomly(&g.desc, tries, &torus, &mut rng) {
                        Some(p) => p,
                        None => continue,
                    }
                }
            };
            if !matches!(g.placement, Placement::Random { .. }) {
                occupancy.insert(TorusBox::of(&g.desc, pose, &torus));
            }
            spawn_creature(world, &g.desc, pose, species);
        }
    }
    Ok(app)
}

#[allow(dead_code)]
fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let steps = args.next().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let snapshot = args.next();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/lone_ancestor.ron");
    let mut app = match build(steps, &scenario) {
        Ok(app) => app,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    // Report and draw the world from inside the app, on the way out.
    let snapshot_path = snapshot.clone();
    app.add_systems(
        sticky_feet::bevy_app::Last,
        move |world: &mut World| {
            let exiting = world
                .get_resource::<Messages<AppExit>>()
                .is_some_and(|m| !m.is_empty());
            if !exiting {
                return;
            }
            let tally = world.resource::<HostTally>().clone();
            let step = world.resource::<SimClock>().step;
            let alive = world.query::<&Creature>().iter(world).count();
            println!(
                "host: {step} steps, {} captures seen ({} prey already gone), {alive} creatures alive; captures by type {:?}",
                tally.captures, tally.prey_gone, tally.by_type
            );
            // Drawing needs the library's `pictures` feature (on by default).
            #[cfg(feature = "pictures")]
            if let Some(path) = &snapshot_path {
                let scene = sticky_feet::pictures::scene::Scene::from_world(world);
                let canvas = sticky_feet::pictures::render::draw_scene(&scene, &Default::default());
                match canvas.save(std::path::Path::new(path)) {
                    Ok(()) => println!("host: wrote {path}"),
                    Err(e) => eprintln!("error: {e}"),
                }
            }
            #[cfg(not(feature = "pictures"))]
            if let Some(path) = &snapshot_path {
                eprintln!("host: not drawing {path}: built without the `pictures` feature");
            }
        },
    );
    app.add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO));
    match app.run() {
        AppExit::Success => std::process::ExitCode::SUCCESS,
        AppExit::Error(_) => std::process::ExitCode::FAILURE,
    }
}
