//! A host Bevy app adds the plugins and steps the simulation from its own schedules.

mod common;

/// The host app of `examples/host_app.rs`, built the same way.
#[path = "../examples/host_app.rs"]
#[allow(dead_code)]
mod host_app;

use common::*;
use sticky_feet::bevy_app::{App, PluginGroup, Update};
use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::bevy_time::{TimePlugin, TimeUpdateStrategy};
use sticky_feet::glam::DVec2;
use sticky_feet::prelude::*;

fn host(plugins: impl PluginGroup) -> (App, Entity) {
    let mut app = App::new();
    app.add_plugins((TimePlugin, plugins))
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    let desc = creature("ancestor");
    let pose = original_ancestor_pose(&desc);
    let species = app
        .world_mut()
        .resource_mut::<TypeRegistry>()
        .found(&desc, 0);
    let e = spawn_creature(app.world_mut(), &desc, pose, species);
    (app, e)
}

/// [`host`] with every stage's plugin but `P`.
fn host_without<P: sticky_feet::bevy_app::Plugin>() -> (App, Entity) {
    host(
        StickyFeetPlugins::default()
            .in_schedule(Update)
            .build()
            .disable::<P>(),
    )
}

/// `e`'s travel after `steps` more updates of `app`.
fn travel_after(app: &mut App, e: Entity, steps: u32) -> Travel {
    for _ in 0..steps {
        app.update();
    }
    *app.world().get::<Travel>(e).expect("travel")
}

fn heart(app: &mut App) -> DVec2 {
    let world = app.world_mut();
    let mut q = world.query::<(&Points, &Organs)>();
    let (points, organs) = q.single(world).expect("one creature");
    points.0[usize::from(organs.heart.expect("a heart"))].position
}

/// Counts the host's own view of the world each frame, beside the simulation.
#[derive(Resource, Default)]
struct Seen {
    frames: u32,
    last_step: u64,
}

fn watch(clock: Res<SimClock>, mut seen: ResMut<Seen>) {
    seen.frames += 1;
    seen.last_step = clock.step;
}

#[test]
fn steps_once_per_fixed_update_and_matches_the_headless_runner() {
    let (mut app, _) = host(StickyFeetPlugins::default());
    app.init_resource::<Seen>().add_systems(Update, watch);
    // The first update only starts Bevy's clock; each later one runs one fixed update.
    for _ in 0..301 {
        app.update();
    }
    let step = app.world().resource::<SimClock>().step;
    assert_eq!(step, 300, "one simulation step per fixed update");
    assert_eq!(app.world().resource::<Seen>().frames, 301);
    assert_eq!(app.world().resource::<Seen>().last_step, 300);

    let desc = creature("ancestor");
    let (mut sim, e) = alone(&desc, original_ancestor_pose(&desc), Physics::default());
    sim.step(300);
    assert_eq!(heart(&mut app), sim.points_of(e)[0].position);
}

#[test]
fn steps_in_a_schedule_the_host_names_and_can_pause_and_speed_up() {
    let (mut app, _) = host(StickyFeetPlugins::default().in_schedule(Update));
    app.update();
    assert_eq!(app.world().resource::<SimClock>().step, 1);
    app.world_mut().resource_mut::<SimulationDriver>().paused = true;
    let before = heart(&mut app);
    for _ in 0..10 {
        app.update();
    }
    assert_eq!(app.world().resource::<SimClock>().step, 1);
    assert_eq!(heart(&mut app), before);
    *app.world_mut().resource_mut::<SimulationDriver>() = SimulationDriver {
        paused: false,
        steps_per_run: 5,
    };
    app.update();
    assert_eq!(app.world().resource::<SimClock>().step, 6);
}

#[test]
fn travel_counts_each_step_once_with_or_without_the_integration_stage() {
    // The integration stage's pass counts a step in each body's travel; without that stage the
    // step is still counted (by the body pass), and nothing moves.
    let (mut app, e) = host_without::<IntegrationPlugin>();
    let before = heart(&mut app);
    let travel = travel_after(&mut app, e, 50);
    assert_eq!(travel.steps, 50);
    assert_eq!(travel.displacement, DVec2::ZERO);
    assert_eq!(heart(&mut app), before);
    let (mut app, e) = host(StickyFeetPlugins::default().in_schedule(Update));
    let travel = travel_after(&mut app, e, 50);
    assert_eq!(travel.steps, 50);
    assert!(travel.displacement.length() > 0.0);
}

#[test]
fn a_disabled_stage_is_left_out() {
    // Without friction accumulation no point is ever sticky, so the ancestor cannot crawl: its
    // centre of mass stays put while the segment oscillates.
    let (mut app, e) = host_without::<FrictionPlugin>();
    let travel = travel_after(&mut app, e, 2000);
    assert_eq!(travel.steps, 2000);
    assert!(
        travel.displacement.length() < 1e-12,
        "{}",
        travel.displacement
    );
}

#[test]
fn the_example_host_app_sees_every_capture_and_exits_after_its_steps() {
    use sticky_feet::bevy_app::AppExit;
    use sticky_feet::evolution::reproduction::EvolutionCounters;
    let steps = 6000;
    let mut app =
        host_app::build(steps, &repo().join("scenarios/lone_ancestor.ron")).expect("host app");
    let mut frames = 0;
    while app.should_exit().is_none() {
        app.update();
        frames += 1;
        assert!(frames < 2 * steps, "the host app never asked to exit");
    }
    assert_eq!(app.should_exit(), Some(AppExit::Success));
    // The first update only starts Bevy's clock; every later one runs one step.
    assert_eq!(app.world().resource::<SimClock>().step, steps);
    assert_eq!(frames, steps + 1);

    let tally = app.world().resource::<host_app::HostTally>().clone();
    let counters = EvolutionCounters::of(app.world());
    assert!(
        tally.captures >= 1,
        "the ancestor caught nothing in {steps} steps"
    );
    assert_eq!(
        tally.captures, counters.captures,
        "one message per capture, each read once"
    );
    assert_eq!(
        tally.prey_gone, tally.captures,
        "every prey was removed before the host looked"
    );
    assert_eq!(tally.by_type.values().sum::<u64>(), tally.captures);
    let world = app.world_mut();
    let alive = world.query::<&Creature>().iter(world).count() as u64;
    assert_eq!(alive, 100 - counters.captures + counters.births);

    // The same world as the headless runner's, step for step.
    let mut sim = Simulation::from_scenario(&{
        let mut s = scenario("lone_ancestor");
        s.scenario.steps = steps;
        s
    });
    sim.step(steps);
    let headless = EvolutionCounters::of(sim.world());
    assert_eq!(
        (headless.captures, headless.births),
        (counters.captures, counters.births)
    );
    assert_eq!(sim.creatures().len() as u64, alive);

    // A snapshot of the host's world draws every creature it holds.
    let scene = sticky_feet::pictures::scene::Scene::from_world(app.world_mut());
    assert_eq!(scene.creatures.len() as u64, alive);
    let svg = sticky_feet::pictures::render::draw_scene(&scene, &Default::default()).to_svg();
    assert_eq!(svg.matches(r#"class="creature""#).count() as u64, alive);
}

/// A host system that moves points, placed in the body pass's set without an order.
fn nudge_points(mut bodies: Query<&mut Points>) {
    for mut points in &mut bodies {
        if let Some(p) = points.0.first_mut() {
            p.velocity.x += 1e-9;
        }
    }
}

/// A host system that reads points after the body pass.
fn read_points(bodies: Query<&Points>, mut seen: ResMut<Seen>) {
    seen.frames += bodies.iter().count() as u32;
}

/// The first of the rules in docs/architecture.md, enforced: a system that writes a component a
/// stage writes, with no declared order, stops the step schedule from building (ambiguity
/// detection is an error); ordered after the stage's set, the same system runs.
#[test]
fn an_unordered_writer_of_a_stages_component_is_refused() {
    let (mut app, _) = host(StickyFeetPlugins::default().in_schedule(Update));
    app.add_systems(
        SimulationStep,
        nudge_points.in_set(StickyFeetSystems::StepBodies),
    );
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| app.update()));
    let message = outcome
        .err()
        .and_then(|e| {
            e.downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        })
        .unwrap_or_default();
    assert!(
        message.contains("nudge_points") && message.contains("integrate"),
        "the schedule should refuse the unordered pair: {message:?}"
    );

    let (mut app, _) = host(StickyFeetPlugins::default().in_schedule(Update));
    app.init_resource::<Seen>().add_systems(
        SimulationStep,
        (
            nudge_points
                .after(StickyFeetSystems::StepBodies)
                .before(StickyFeetSystems::GridRebuild),
            read_points
                .in_set(StickyFeetSystems::Clock)
                .before(sticky_feet::sim::schedule::advance_clock),
        ),
    );
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(app.world().resource::<SimClock>().step, 3);
    assert_eq!(
        app.world().resource::<Seen>().frames,
        3,
        "one creature seen per step"
    );
}

/// A host that steps 10 times per run of its schedule and reads the capture messages once per
/// run still sees every capture, each once: the messages are aged with the host's own, once per
/// frame, not once per step.
#[test]
fn a_host_stepping_ten_times_a_frame_sees_every_capture() {
    use sticky_feet::evolution::reproduction::EvolutionCounters;
    let steps = 6000;
    let mut app =
        host_app::build(steps, &repo().join("scenarios/lone_ancestor.ron")).expect("host app");
    app.world_mut()
        .resource_mut::<SimulationDriver>()
        .steps_per_run = 10;
    let mut frames = 0;
    while app.should_exit().is_none() {
        app.update();
        frames += 1;
        assert!(frames < steps, "the host app never asked to exit");
    }
    assert_eq!(app.world().resource::<SimClock>().step, steps);
    assert_eq!(frames, steps / 10 + 1);
    let tally = app.world().resource::<host_app::HostTally>().clone();
    let counters = EvolutionCounters::of(app.world());
    assert!(counters.captures >= 3, "{} captures", counters.captures);
    assert_eq!(tally.captures, counters.captures, "every capture seen once");
}

/// The ` ```rust ` blocks of a Markdown file, in order.
fn rust_blocks(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("markdown");
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match &mut current {
            None if line == "```rust" => current = Some(String::new()),
            Some(block) if line == "```" => {
                blocks.push(std::mem::take(block));
                current = None;
            }
            Some(block) => {
                block.push_str(line);
                block.push('\n');
            }
            None => {}
        }
    }
    blocks
}

#[test]
fn the_docs_whole_host_is_the_example_and_the_readme_s_lines_are_its_lines() {
    let example =
        std::fs::read_to_string(repo().join("examples/minimal_host.rs")).expect("example");
    let docs = rust_blocks(&repo().join("docs/embedding.md"));
    assert!(
        docs.contains(&example),
        "docs/embedding.md's whole host is not examples/minimal_host.rs as it is"
    );
    let lines: Vec<&str> = example.lines().map(str::trim).collect();
    let readme = rust_blocks(&repo().join("README.md"));
    assert_eq!(readme.len(), 1, "the README has one Rust snippet");
    for line in readme[0].lines().map(str::trim) {
        if line.is_empty() || line.starts_with("//") {
            continue;
        }
        assert!(
            lines.contains(&line),
            "the README's line {line:?} is not a line of examples/minimal_host.rs"
        );
    }
}

#[test]
fn the_whole_host_steps_and_reads_the_heart() {
    let exe = std::env::current_exe().expect("test binary");
    let bin = exe
        .parent()
        .and_then(std::path::Path::parent)
        .expect("profile folder")
        .join("examples/minimal_host");
    assert!(
        bin.exists(),
        "{} is missing: `cargo test` builds it; with `--test embedding` alone, build it first \
         (`cargo build --example minimal_host`, in the same profile)",
        bin.display()
    );
    let out = std::process::Command::new(&bin)
        .current_dir(repo())
        .output()
        .expect("run the host");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 2,000 updates: the first starts Bevy's clock, each later one steps once.
    assert!(
        stdout.starts_with("step 1999: the ancestor's heart at ("),
        "{stdout}"
    );
    let desc = creature("ancestor");
    let start = Pose::centred(&desc, [35.0, 26.25].into(), 0.3);
    let (sim, e) = alone(&desc, start, Physics::default());
    let at_start = sim.points_of(e)[desc.heart as usize].position;
    assert!(
        !stdout.contains(&format!("({:.3}, {:.3})", at_start.x, at_start.y)),
        "the heart has not moved: {stdout}"
    );
    // Nothing stalled, so no warning.
    assert!(!String::from_utf8_lossy(&out.stderr).contains("has not stepped"));
}

#[test]
fn a_plain_app_that_never_runs_fixed_update_is_warned_about_once() {
    use sticky_feet::sim::stall::{STALL_UPDATES, StallWatch};
    // No TimePlugin: FixedUpdate never runs.
    let mut app = App::new();
    app.add_plugins(StickyFeetPlugins::default());
    for _ in 0..STALL_UPDATES - 1 {
        app.update();
    }
    assert!(!app.world().resource::<StallWatch>().warned);
    app.update();
    let watch = *app.world().resource::<StallWatch>();
    assert!(watch.warned && !watch.moved, "{watch:?}");
    assert_eq!(app.world().resource::<SimClock>().step, 0);

    // One step per update: the clock moves, and nothing is said.
    let (mut app, _) = host(StickyFeetPlugins::default());
    for _ in 0..2 * STALL_UPDATES {
        app.update();
    }
    let watch = *app.world().resource::<StallWatch>();
    assert!(watch.moved && !watch.warned, "{watch:?}");

    // Paused on purpose: no warning either.
    let mut app = App::new();
    app.add_plugins(StickyFeetPlugins::default().in_schedule(Update))
        .insert_resource(SimulationDriver {
            paused: true,
            steps_per_run: 1,
        });
    for _ in 0..2 * STALL_UPDATES {
        app.update();
    }
    assert!(!app.world().resource::<StallWatch>().warned);
}
