//! What evolution adds to an app: one plugin per stage (4–7) and the two contest rules that
//! stand in for reproduction.
//!
//! | plugin | set | adds |
//! |---|---|---|
//! | [`GridPlugin`] (added by sensing or capture, whichever comes first) | [`StickyFeetSystems::GridRebuild`] | [`rebuild_grids`]; the observers that note hearts and mouths coming and going ([`OrganChanges`]); [`OrganGrids`], [`GridNeeds`], [`HeartRadius`], [`SensorReach`] |
//! | [`SensingPlugin`] | [`StickyFeetSystems::Sensing`] | [`sense`]; [`SensorProbes`] on every creature; [`SensorResponse`], [`SensingWraps`] |
//! | [`CapturePlugin`] | [`StickyFeetSystems::Capture`], [`StickyFeetSystems::Clock`] | [`detect_captures`]; [`MouthMemo`] on every creature; the [`Capture`] messages, aged in the clock set (with the host's messages when a host drives the steps: [`HostDriven`]) |
//! | [`ReproductionPlugin`] | [`StickyFeetSystems::Reproduction`], [`StickyFeetSystems::Clock`] | [`reproduce`] (the lone-ancestor rules); [`ReproductionSettings`], [`EvolutionCounters`], [`EventLog`]; the [`Birth`] messages, aged as the [`Capture`] messages are |
//! | [`ContestPlugin`] | [`StickyFeetSystems::Reproduction`] | [`move_the_captured`] in place of reproduction; [`ContestScores`] |
//! | [`TournamentPlugin`] | [`StickyFeetSystems::Reproduction`] | [`copy_the_winner`] in place of reproduction; [`ContestScores`] |
//! | [`TorsionPlugin`] (a scenario's `evolution.torsion`) | (none: [`reproduce`]'s mutations read [`MutationRules`]) | hinge mutations switched on in [`MutationRules`] |
//! | [`MatingPlugin`] (a scenario's `evolution.mating`) | (none: [`reproduce`] calls its [`Breeder`]) | [`SexualBreeder`] as the [`Breeder`]; [`MatingRule`], [`MatingCounters`] |
//! | [`EnergyPlugin`] (a scenario's `evolution.energy`) | [`EnergySystems`]: `Meals` between capture and reproduction, the rest between reproduction and the clock | [`eat`], [`endow_births`], [`metabolise`], [`starve`], [`regrow`]; [`Energy`] on every creature; [`EnergyModel`], [`EnergyCounters`], [`EnergyLog`] |

use bevy_app::{App, Plugin};
use bevy_ecs::message::{Message, Messages};
use bevy_ecs::prelude::*;
use bevy_ecs::system::ScheduleSystem;

use crate::base::labels::{HostDriven, SimulationStep, StickyFeetSystems};
use crate::body::Creature;
use crate::evolution::capture::{Capture, MouthMemo, detect_captures, update_capture_messages};
use crate::evolution::contest::{ContestScores, copy_the_winner, move_the_captured};
use crate::evolution::energy::{
    ChildShares, Energy, EnergyCounters, EnergyLog, EnergyModel, EnergySystems, eat, endow_births,
    metabolise, regrow, starve,
};
use crate::evolution::grid::{
    GridNeeds, HeartRadius, OrganChanges, OrganGrids, SensorReach, note_arrival, note_departure,
    rebuild_grids,
};
use crate::evolution::mating::{MatingCounters, MatingRule, SexualBreeder};
use crate::evolution::mutation::MutationRules;
use crate::evolution::reproduction::{
    Birth, Breeder, EventLog, EvolutionCounters, ReproductionSettings, reproduce,
    update_birth_messages,
};
use crate::evolution::sensing::{SensingWraps, SensorProbes, SensorResponse, sense, widen_reach};

/// Fills [`StickyFeetSystems::GridRebuild`] with [`rebuild_grids`].
pub struct GridPlugin;

impl Plugin for GridPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<HeartRadius>()
            .init_resource::<OrganGrids>()
            .init_resource::<GridNeeds>()
            .init_resource::<OrganChanges>()
            .init_resource::<SensorReach>()
            .add_observer(note_arrival)
            .add_observer(note_departure)
            .add_systems(
                SimulationStep,
                rebuild_grids.in_set(StickyFeetSystems::GridRebuild),
            );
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
        app.register_required_components::<Creature, SensorProbes>()
            .add_observer(widen_reach)
            .add_systems(SimulationStep, sense.in_set(StickyFeetSystems::Sensing));
    }
}

/// Fills [`StickyFeetSystems::Capture`] with [`detect_captures`] (and adds the [`GridPlugin`] it
/// needs). `Capture` messages are aged as [`add_step_messages`] says: a host that reads them
/// once a frame sees every one.
pub struct CapturePlugin;

impl Plugin for CapturePlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<GridPlugin>() {
            app.add_plugins(GridPlugin);
        }
        app.world_mut().resource_mut::<GridNeeds>().capture = true;
        app.register_required_components::<Creature, MouthMemo>();
        add_step_messages::<Capture, _>(app, update_capture_messages);
        app.add_systems(
            SimulationStep,
            detect_captures.in_set(StickyFeetSystems::Capture),
        );
    }
}

/// Adds the messages `M` a stage writes. When a host's schedule drives the steps
/// ([`HostDriven`]) they are the host's messages (`App::add_message`), aged once per frame as
/// Bevy ages its own, so a host reading them once a frame misses none whatever its
/// `steps_per_run`; headless, `aging` ages them once per step in [`StickyFeetSystems::Clock`]
/// (they then live for two steps).
fn add_step_messages<M: Message, Marker>(
    app: &mut App,
    aging: impl IntoScheduleConfigs<ScheduleSystem, Marker>,
) {
    if app.world().contains_resource::<HostDriven>() {
        app.add_message::<M>();
    } else {
        app.init_resource::<Messages<M>>()
            .add_systems(SimulationStep, aging.in_set(StickyFeetSystems::Clock));
    }
}

/// Fills [`StickyFeetSystems::Reproduction`] with [`reproduce`] (lone-ancestor rules).
pub struct ReproductionPlugin;

impl Plugin for ReproductionPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ReproductionSettings>()
            .init_resource::<EvolutionCounters>()
            .init_resource::<EventLog>();
        add_step_messages::<Birth, _>(app, update_birth_messages);
        app.add_systems(
            SimulationStep,
            reproduce.in_set(StickyFeetSystems::Reproduction),
        );
    }
}

/// The contest rule.
pub struct ContestPlugin;

impl Plugin for ContestPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ContestScores>()
            .init_resource::<ReproductionSettings>()
            .init_resource::<EvolutionCounters>()
            .add_systems(
                SimulationStep,
                move_the_captured.in_set(StickyFeetSystems::Reproduction),
            );
    }
}

/// The tournament rule.
pub struct TournamentPlugin;

impl Plugin for TournamentPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ContestScores>()
            .init_resource::<ReproductionSettings>()
            .init_resource::<EvolutionCounters>()
            .add_systems(
                SimulationStep,
                copy_the_winner.in_set(StickyFeetSystems::Reproduction),
            );
    }
}

/// The energy model ([`crate::evolution::energy`]), with these constants. Needs the
/// lone-ancestor rule's [`ReproductionPlugin`], whose [`crate::evolution::reproduction::Birth`]
/// messages say where each child went.
pub struct EnergyPlugin(pub EnergyModel);

impl Plugin for EnergyPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.0)
            .init_resource::<EnergyCounters>()
            .init_resource::<ChildShares>()
            .init_resource::<EnergyLog>()
            .register_required_components::<Creature, Energy>();
        EnergySystems::configure(app);
        app.add_systems(
            SimulationStep,
            (
                eat.in_set(EnergySystems::Meals),
                endow_births.in_set(EnergySystems::Births),
                metabolise.in_set(EnergySystems::Metabolism),
                starve.in_set(EnergySystems::Starvation),
                regrow.in_set(EnergySystems::Regrowth),
            ),
        );
    }
}

/// Torsion mutations ([`MutationRules::hinges`]): switches them on
/// in [`MutationRules`], so that the lone-ancestor rule's mutations may add, remove and change
/// torsional springs. It adds no system: the springs' physics is the body pass's, for any body
/// that has them ([`crate::body::hinge`]).
pub struct TorsionPlugin;

impl Plugin for TorsionPlugin {
    fn build(&self, app: &mut App) {
        app.world_mut()
            .get_resource_or_init::<MutationRules>()
            .hinges = true;
    }
}

/// Sexual reproduction ([`crate::evolution::mating`]), with these constants: puts a
/// [`SexualBreeder`] in the world as its [`Breeder`], so that the lone-ancestor rule's
/// [`reproduce`] (which it needs) crosses each predator with a mate. It adds no system.
pub struct MatingPlugin(pub MatingRule);

impl Plugin for MatingPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.0)
            .init_resource::<MatingCounters>()
            .insert_resource(Breeder(Box::new(SexualBreeder::new(self.0))));
    }
}
