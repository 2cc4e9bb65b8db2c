//! The smallest whole host app: the ancestor among 20 food creatures, stepped 2,000 times.
use sticky_feet::bevy_app::App;
use sticky_feet::bevy_ecs::prelude::*;
use sticky_feet::bevy_time::{TimePlugin, TimeUpdateStrategy};
use sticky_feet::evolution::placement::{Occupancy, TorusBox};
use sticky_feet::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut app = App::new();
    // FixedUpdate runs only as bevy_time's fixed clock advances: without TimePlugin it never
    // runs; with it, at 64 Hz of real time. FixedTimesteps(1): one simulation step per update.
    app.add_plugins((TimePlugin, StickyFeetPlugins::default())) // steps once per FixedUpdate
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1))
        .insert_resource(SimRng::seeded(1));

    // The repository's creature files (run from its folder, or give your own paths).
    let ancestor = CreatureDesc::load("assets/creatures/ancestor.ron".as_ref())?;
    let food = CreatureDesc::load("assets/creatures/food.ron".as_ref())?;
    let mut types = app.world_mut().resource_mut::<TypeRegistry>();
    let hunter = types.found(&ancestor, 0);
    let prey = types.found(&food, 0);
    let pose = Pose::centred(&ancestor, [35.0, 26.25].into(), 0.3);
    let me = spawn_creature(app.world_mut(), &ancestor, pose, hunter);

    // Food at free places (up to 10 tries each), so that no two creatures overlap.
    let world = app.world_mut();
    let torus = *world.resource::<Torus>();
    let mut occupied = Occupancy::default();
    occupied.clear(&torus);
    occupied.insert(TorusBox::of(&ancestor, pose, &torus));
    for _ in 0..20 {
        let mut rng = world.resource_mut::<SimRng>();
        if let Some(pose) = occupied.place_randomly(&food, 10, &torus, &mut rng) {
            spawn_creature(world, &food, pose, prey);
        }
    }

    for _ in 0..2_000 {
        app.update();
    }
    let step = app.world().resource::<SimClock>().step;
    let world = app.world_mut();
    let (points, organs) = world.query::<(&Points, &Organs)>().get(world, me)?;
    let heart = points.0[usize::from(organs.heart.ok_or("the ancestor has a heart")?)].position;
    let alive = world.query::<&Creature>().iter(world).count();
    println!(
        "step {step}: the ancestor's heart at ({:.3}, {:.3}), {alive} creatures",
        heart.x, heart.y
    );
    Ok(())
}
