//! A whole run: a world stepped to its end while its outputs are written, fresh from a
//! scenario or resumed from a checkpoint. This is what `stickyfeet run` does.
//!
//! Files in the output folder (each written under a temporary name and renamed when complete):
//!
//! | file | when | what |
//! |---|---|---|
//! | `summary.json` | always | see [`Summary`] |
//! | `energy.csv` | the world is under the energy model | with each `census.csv` row ([`ENERGY_HEADER`]) |
//! | `energy_events.csv` | the world is under the energy model | each starvation and each food creature placed ([`ENERGY_EVENTS_HEADER`]) |
//! | `mating.csv` | the world is under the mating rule | with each `census.csv` row ([`MATING_HEADER`]) |
//! | `census.csv` | the world evolves | every `census_every` steps (and step 0); its last three columns are the numerics of the interval since the row before ([`CENSUS_HEADER`]) |
//! | `events.csv` | the world evolves | one row per capture |
//! | `types.csv` | the world evolves | every type that ever lived, one row each, written as it leaves the world's registry and at the end ([`crate::io::history`]) |
//! | `bodies.jsonl.gz` | the world evolves | the bodies of the types that mattered ([`crate::io::history`]) |
//! | `positions.csv` | `record_every` | every point every `record_every` steps |
//! | `checkpoints/step_NNNNNNNNNN.json` | at the end, and every `checkpoint_every` | the whole state |
//! | `world.png`, `lineage.png`, `captures.png`, `speed.png`, `energy.png` (energy model), `gallery.png`, `report.html` | at the end, with [`RunOptions::pictures`] | `pictures::run_report` |
//!
//! A resumed run writing into the folder of the run it resumes keeps the rows of its tables up
//! to the checkpoint and continues them, so the folder ends as an uninterrupted run's would.
//! What a run holds in memory and in its checkpoints follows the living world, not its
//! history: types leave the registry as their lines die out, and are written to `types.csv`
//! as they go.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::base::faults;
use crate::dynamics::numerics::{NumericsRecord, NumericsSummary};
use crate::evolution::energy::EnergyLog;
use crate::evolution::reproduction::{EventLog, EvolutionCounters};
use crate::evolution::species::TypeRegistry;
use crate::io::checkpoint::Checkpoint;
use crate::io::history::{self, KeepBodies};
use crate::io::lock::FolderLock;
use crate::io::output::{Marker, RunFolder, write_atomic};
use crate::io::population::LoadedScenario;
use crate::io::scenario::Scenario;
use crate::io::table::{Continue, Table, csv_step};
use crate::sim::headless::{CreatureReport, Simulation};

/// Where a run starts. (Made once a run: the size of its variants does not matter.)
#[allow(clippy::large_enum_variant)]
pub enum Start {
    Fresh(LoadedScenario),
    Resume {
        checkpoint: Box<Checkpoint>,
        path: PathBuf,
    },
}

/// What a run writes and how it reports progress.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Replace a run already in `out`.
    pub overwrite: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Threads the stages of this world may use (0: one per core). The results do not depend
    /// on it.
    pub threads: usize,
    /// Draws the run's pictures into its folder at the end ([`crate::io::output::RUN_PICTURES`]):
    /// `stickyfeet run` and `contest` pass `pictures::run_report::draw_run_pictures`, unless
    /// `--no-pictures`; the runs of a batch, a tournament and a replication pass none. (A
    /// function passed in, so that this layer does not import the pictures above it.) Either
    /// way, pictures of an earlier state of the run (a resume) do not stay.
    pub pictures: Option<DrawPictures>,
}

/// Draws a finished run's pictures into its folder (`dir`; its tables complete, the last
/// checkpoint, what its `summary.json` will say).
pub type DrawPictures = fn(&Path, &Summary, &Checkpoint) -> DrawnPictures;

/// What a [`DrawPictures`] wrote, and what it could not draw (picture, why).
#[derive(Debug, Default)]
pub struct DrawnPictures {
    pub written: Vec<PathBuf>,
    pub skipped: Vec<(String, String)>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub version: &'static str,
    pub scenario: String,
    pub scenario_file: String,
    pub seed: u64,
    /// The run's identity ([`run_identity`]).
    pub run_id: String,
    /// Steps the world has run (all of them, for a resumed run).
    pub steps: u64,
    /// Step this invocation started from (0, or the checkpoint's).
    pub resumed_from: u64,
    /// The world's size.
    pub world: crate::base::torus::Torus,
    pub dt: f64,
    pub integrator: &'static str,
    /// The physical constants the world ran with.
    pub physics: crate::base::physics::Physics,
    /// Stages that ran, in step order.
    pub stages: Vec<&'static str>,
    /// Time spent stepping in this invocation, and its rate.
    pub wall_seconds: f64,
    pub steps_per_second: f64,
    /// Creatures alive at the end.
    pub population: usize,
    pub captures: u64,
    /// Children placed (the initial population not counted).
    pub births: u64,
    /// Creatures that could not be placed: initial population and children.
    pub placement_failures: u64,
    /// Types that ever lived, and those alive at the end.
    pub types_ever: usize,
    pub live_types: usize,
    /// The most numerous type at the end: index, name, count, body size.
    pub most_numerous: Option<TopType>,
    /// [`Simulation::state_hash`] of the final state, as 16 hex digits.
    pub state_hash: String,
    /// Under the contest or tournament rule: captures by type, the winner and how it was decided.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contest: Option<crate::evolution::contest::ContestResult>,
    /// What the numerics met: the largest stability numbers, substeps and stretch, against
    /// their limits ([`crate::dynamics::numerics`]).
    pub numerics: NumericsSummary,
    /// Under the energy model: hunters and food alive at the end, their energy, the model's
    /// totals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<crate::evolution::energy::EnergyCensus>,
    /// Under the mating rule: its totals (children crossed, of the same type, alone, repaired).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mating: Option<crate::evolution::mating::MatingCounters>,
    pub creatures: Vec<CreatureReport>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TopType {
    pub r#type: u32,
    pub name: String,
    pub count: u64,
    pub parent: Option<u32>,
    pub points: usize,
    pub segments: usize,
}

/// `census.csv`'s columns. The last three are of the interval since the row before: the
/// longest segment met at the guard's shape tests, in its body's longest rest lengths (0 when
/// no test ran), and the largest step-doubling difference and its ratio to the body's mean
/// segment length (empty when no estimate was made: `error_estimate_every`).
pub const CENSUS_HEADER: &str = "step,population,live_types,births,captures,placement_failures,top_type,top_count,max_stretch,step_error,step_error_ratio";

/// The columns of `census.csv` before the numerics: a run of an earlier version resumed in
/// its folder keeps its rows as they were.
const CENSUS_HEADER_BEFORE: &str =
    "step,population,live_types,births,captures,placement_failures,top_type,top_count";
/// The energy model's census (a world under `evolution.energy`), at each `census.csv` row:
/// hunters (creatures with a mouth) and food alive, their energy, and the model's running
/// totals ([`crate::evolution::energy::EnergyCounters`]).
pub const ENERGY_CSV: &str = "energy.csv";
pub const ENERGY_HEADER: &str = "step,hunters,food,energy,mean_hunter_energy,starved,regrown,regrowth_failures,spent,lost,created";

fn energy_row(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    let Some(e) = crate::evolution::energy::EnergyCensus::of(sim.world_mut()) else {
        return Ok(());
    };
    let c = e.counters;
    table.row(format_args!(
        "{step},{},{},{},{},{},{},{},{},{},{}",
        e.hunters,
        e.food,
        e.total,
        e.mean_hunter,
        c.starved,
        c.regrown,
        c.regrowth_failures,
        c.spent,
        c.lost,
        c.created
    ))
}

/// The mating rule's census (a world under `evolution.mating`), at each `census.csv` row: its
/// running totals ([`crate::evolution::mating::MatingCounters`]): children of a cross with a
/// mate of another type, of a mate of the predator's own type, of a predator with no mate in
/// reach, and the crosses that needed a repair.
pub const MATING_CSV: &str = "mating.csv";
pub const MATING_HEADER: &str = "step,crossed,same_type,alone,repaired,next_mark";

fn mating_row(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    let Some(m) = crate::evolution::mating::MatingCounters::of(sim.world()) else {
        return Ok(());
    };
    table.row(format_args!(
        "{step},{},{},{},{},{}",
        m.crossed, m.same_type, m.alone, m.repaired, m.next_mark
    ))
}

/// Each hunter that starved and each food creature placed (`starved` or `food`), by step: with
/// `events.csv`, what rebuilds every type's count ([`crate::evolution::energy::EnergyEvent`]).
pub const ENERGY_EVENTS_CSV: &str = "energy_events.csv";
pub const ENERGY_EVENTS_HEADER: &str = "step,event,creature,type";

fn drain_energy_events(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let Some(mut log) = sim.world_mut().get_resource_mut::<EnergyLog>() else {
        return Ok(());
    };
    let events = std::mem::take(&mut log.events);
    for e in &events {
        let kind = if e.starved { "starved" } else { "food" };
        table.row(format_args!(
            "{},{kind},{},{}",
            e.step, e.creature, e.species
        ))?;
    }
    Ok(())
}

/// The tables a run streams into its folder (each `None` when the run does not write it). Every
/// flush and finish goes through [`RunTables::all`], and every census flush through
/// [`RunTables::census_tables`], so that no table is left out of one.
struct RunTables {
    census: Option<Table>,
    energy: Option<Table>,
    energy_events: Option<Table>,
    mating: Option<Table>,
    events: Option<Table>,
    positions: Option<Table>,
    types: Option<Table>,
    bodies: Option<Table>,
}

impl RunTables {
    fn all(&mut self) -> [&mut Option<Table>; 8] {
        [
            &mut self.census,
            &mut self.energy,
            &mut self.energy_events,
            &mut self.mating,
            &mut self.events,
            &mut self.positions,
            &mut self.types,
            &mut self.bodies,
        ]
    }

    /// The tables written with each census row.
    fn census_tables(&mut self) -> [&mut Option<Table>; 3] {
        [&mut self.census, &mut self.energy, &mut self.mating]
    }

    /// Writes what every table holds so far to disk.
    fn flush(&mut self) -> Result<()> {
        for t in self.all().into_iter().flatten() {
            t.flush()?;
        }
        Ok(())
    }

    /// Writes what the census tables hold so far to disk.
    fn flush_census(&mut self) -> Result<()> {
        for t in self.census_tables().into_iter().flatten() {
            t.flush()?;
        }
        Ok(())
    }

    /// Rows each table holds so far, by file name: what a checkpoint records, so that a resume
    /// can tell that no row was lost ([`crate::io::table`]).
    fn counts(&mut self) -> std::collections::BTreeMap<String, u64> {
        self.all()
            .into_iter()
            .flatten()
            .map(|t| (t.name(), t.rows()))
            .collect()
    }

    /// Puts every table in place.
    fn finish(mut self) -> Result<()> {
        for t in self.all().into_iter().filter_map(Option::take) {
            t.finish()?;
        }
        Ok(())
    }

    /// The census rows of this step: `census.csv`'s and, under the energy model and the mating
    /// rule, `energy.csv`'s and `mating.csv`'s.
    fn census_rows(&mut self, sim: &mut Simulation) -> Result<()> {
        if let Some(t) = self.census.as_mut() {
            census_row(t, sim)?;
        }
        if let Some(t) = self.energy.as_mut() {
            energy_row(t, sim)?;
        }
        if let Some(t) = self.mating.as_mut() {
            mating_row(t, sim)?;
        }
        Ok(())
    }

    /// The events logged since the last call: captures, and under the energy model starvations
    /// and food placed.
    fn drain_logs(&mut self, sim: &mut Simulation) -> Result<()> {
        if let Some(t) = self.events.as_mut() {
            drain_events(t, sim)?;
        }
        if let Some(t) = self.energy_events.as_mut() {
            drain_energy_events(t, sim)?;
        }
        Ok(())
    }
}

const EVENTS_HEADER: &str =
    "step,time,predator,predator_type,prey,prey_type,child,child_type,mutations";
const POSITIONS_HEADER: &str = "step,creature,type,point,x,y,friction";

fn census_row(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    let population = sim.creatures().len();
    let world = sim.world();
    let types = world.resource::<TypeRegistry>();
    let counters = EvolutionCounters::of(world);
    let (top, count) = types.most_numerous().unwrap_or((0, 0));
    let row = format!(
        "{step},{population},{},{},{},{},{},{count}",
        types.live_types(),
        counters.births,
        counters.captures,
        counters.placement_failures + sim.placement_failures,
        top
    );
    let (met, estimates) = sim
        .world_mut()
        .get_resource_mut::<NumericsRecord>()
        .map(|mut r| r.take_interval())
        .unwrap_or_default();
    let (error, ratio) = if estimates.count > 0 {
        (
            estimates.difference.to_string(),
            estimates.ratio.to_string(),
        )
    } else {
        (String::new(), String::new())
    };
    table.row(format_args!("{row},{},{error},{ratio}", met.stretch))
}

fn positions_rows(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    for (e, c) in sim.creatures() {
        for p in sim.points_of(e) {
            table.row(format_args!(
                "{step},{},{},{},{},{},{}",
                c.id, c.species, p.index, p.position.x, p.position.y, p.friction
            ))?;
        }
    }
    Ok(())
}

fn drain_events(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let Some(mut log) = sim.world_mut().get_resource_mut::<EventLog>() else {
        return Ok(());
    };
    let events = std::mem::take(&mut log.events);
    for e in &events {
        let (child, child_type) = e.child.map_or((String::new(), String::new()), |(i, t)| {
            (i.to_string(), t.to_string())
        });
        table.row(format_args!(
            "{},{},{},{},{},{},{child},{child_type},{}",
            e.step,
            e.time,
            e.predator,
            e.predator_type,
            e.prey,
            e.prey_type,
            e.mutations.join(" ")
        ))?;
    }
    Ok(())
}

/// Writes the types that left the registry since the last call: a `types.csv` row each, and
/// the body of those that mattered ([`KeepBodies`]); and the bodies that ancestors of living
/// types let go as they died out.
fn drain_departed(
    types: &mut Table,
    bodies: &mut Table,
    sim: &mut Simulation,
    keep: KeepBodies,
) -> Result<()> {
    let (let_go, departed) = {
        let mut registry = sim.world_mut().resource_mut::<TypeRegistry>();
        (registry.take_bodies(), registry.take_departed())
    };
    // An ancestor's body, let go as it died out (it is an ancestor of living types).
    for b in &let_go {
        bodies.row(format_args!(
            "{}",
            history::body_line(b.step, b.index, &b.body)?
        ))?;
    }
    for d in &departed {
        let body = d.info.description.as_ref().filter(|_| keep.keeps(&d.info));
        // No body left: it was written when the type died out, as an ancestor.
        let written = body.is_some() || d.info.description.is_none();
        types.row(format_args!(
            "{}",
            history::type_row(d.step, d.index, &d.info, written)
        ))?;
        if let Some(body) = body {
            bodies.row(format_args!(
                "{}",
                history::body_line(d.step, d.index, body)?
            ))?;
        }
    }
    Ok(())
}

/// At the end: a row and the body of every type still kept (founders, the living, their
/// ancestors), at the last step.
fn write_kept_types(types: &mut Table, bodies: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    let registry = sim.world().resource::<TypeRegistry>();
    for (&index, info) in &registry.types {
        // A kept type without a body let it go as it died out, and it was written then.
        types.row(format_args!(
            "{}",
            history::type_row(step, index, info, true)
        ))?;
        if let Some(body) = &info.description {
            bodies.row(format_args!("{}", history::body_line(step, index, body)?))?;
        }
    }
    Ok(())
}

/// Path of the checkpoint at `step` in output folder `out`.
pub fn checkpoint_path(out: &Path, step: u64) -> PathBuf {
    out.join("checkpoints")
        .join(format!("step_{step:010}.json"))
}

/// The identity of a run: its scenario as run (command-line overrides applied), with its steps
/// and output options left out (a run resumed to more steps, or with other sampling, is the same
/// run), seed included; FNV-1a of its JSON form, as 16 hex digits. A run folder's
/// [`Marker`] and `summary.json` carry it, so that a resume can check that a folder holds the
/// checkpoint's run.
pub fn run_identity(scenario: &Scenario) -> String {
    let mut s = scenario.clone();
    s.steps = 0;
    s.output = crate::io::scenario::OutputOptions::default();
    let json = serde_json::to_vec(&s).unwrap_or_default();
    let hash = json.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{hash:016x}")
}

fn run_marker(scenario: &Scenario) -> Marker {
    Marker {
        run: Some(run_identity(scenario)),
        scenario: Some(scenario.name.clone()),
        seed: Some(scenario.seed),
        ..Marker::new("run")
    }
}

/// What a run folder says of the run it holds, from its [`Marker`] and its `summary.json`: its
/// identity (none from versions before the marker), name and seed, whether it finished, and
/// its steps. Resume and batch both ask it whether a folder holds their run.
pub struct HeldRun {
    pub identity: Option<String>,
    pub name: Option<String>,
    pub seed: Option<u64>,
    /// The folder holds a `summary.json`.
    pub finished: bool,
    pub steps: Option<u64>,
}

impl HeldRun {
    /// Reads `dir`'s marker and summary; a summary that is there but is not one is an error.
    pub fn read(dir: &Path) -> Result<HeldRun> {
        #[derive(serde::Deserialize)]
        struct SummaryHead {
            scenario: Option<String>,
            seed: Option<u64>,
            steps: Option<u64>,
            run_id: Option<String>,
        }
        let path = dir.join(crate::io::output::SUMMARY);
        let summary: Option<SummaryHead> =
            match std::fs::read_to_string(&path) {
                Ok(text) => Some(serde_json::from_str(&text).map_err(|e| {
                    Error::input(&path, Some((e.line(), e.column())), e.to_string())
                })?),
                Err(_) => None,
            };
        let marker = Marker::read(dir);
        let m = marker.as_ref();
        let s = summary.as_ref();
        Ok(HeldRun {
            identity: m
                .and_then(|m| m.run.clone())
                .or_else(|| s.and_then(|s| s.run_id.clone())),
            name: m
                .and_then(|m| m.scenario.clone())
                .or_else(|| s.and_then(|s| s.scenario.clone())),
            seed: m.and_then(|m| m.seed).or_else(|| s.and_then(|s| s.seed)),
            finished: s.is_some(),
            steps: s.and_then(|s| s.steps),
        })
    }

    /// Whether the folder holds the run of `scenario` ([`run_identity`]; for a run of a version
    /// before the marker, its summary's name and seed); `None` if it cannot tell.
    pub fn is_run_of(&self, scenario: &Scenario) -> Option<bool> {
        match (&self.identity, &self.name, self.seed) {
            (Some(id), _, _) => Some(*id == run_identity(scenario)),
            (None, Some(name), Some(seed)) => Some(*name == scenario.name && seed == scenario.seed),
            _ => None,
        }
    }

    /// The run's name and seed, for people: `` `name`, seed S ``.
    pub fn label(&self) -> String {
        format!(
            "`{}`, seed {}",
            self.name.as_deref().unwrap_or("?"),
            self.seed.map_or("?".into(), |s| s.to_string())
        )
    }
}

/// Checks that a resume may go on in `dir`, the folder that holds the checkpoint: the folder's
/// run must be the checkpoint's, and a finished run there must not be cut back.
fn check_resume_in_place(cp_path: &Path, scenario: &Scenario, from: u64, dir: &Path) -> Result<()> {
    let held = HeldRun::read(dir)?;
    match held.is_run_of(scenario) {
        None => {
            return Err(Error::Usage(format!(
                "{}: cannot tell which run this folder holds (no {} or {}); resume into a new folder with --out NEW",
                dir.display(),
                crate::io::output::MARKER,
                crate::io::output::SUMMARY
            )));
        }
        Some(false) => {
            return Err(Error::Usage(format!(
                "{}: this checkpoint is of run `{}` (seed {}), but {} holds another run ({}): resuming here would mix the two; resume into a new folder with --out NEW",
                cp_path.display(),
                scenario.name,
                scenario.seed,
                dir.display(),
                held.label(),
            )));
        }
        Some(true) => {}
    }
    if held.steps == Some(scenario.steps) && from < scenario.steps {
        // Allowed (it gives the same rows and state: tests/history.rs goes back into a finished
        // run this way), but said, since it is more often a finished command run twice.
        eprintln!(
            "note: {}: its run is already at step {}; steps {from} to {} are run again, giving the same rows and state (give a larger --steps to extend it)",
            dir.display(),
            scenario.steps,
            scenario.steps
        );
    }
    if let Some(done) = held.steps
        && done > scenario.steps
    {
        return Err(Error::Usage(format!(
            "{}: its run already reached step {done}; resuming from step {from} to step {} would cut it back: give --steps {done} or more to extend it, or resume into a new folder with --out NEW",
            dir.display(),
            scenario.steps
        )));
    }
    Ok(())
}

/// Runs to the end and writes every output; returns the summary (also written).
///
/// A fresh run (or a resume into another folder) goes into a folder without a run, or, with
/// `overwrite`, replaces the run there once it is complete ([`RunFolder`]). A resume into the
/// folder of its checkpoint continues that run's files, if the folder holds that very run.
pub fn execute(start: Start, options: &RunOptions) -> Result<Summary> {
    let staging = options.out.join(RunFolder::STAGING);
    // An error in the staging folder of a run that replaces another names the run's folder.
    execute_in(start, options).map_err(|e| e.moved(&staging, &options.out))
}

fn execute_in(start: Start, options: &RunOptions) -> Result<Summary> {
    // Held until the run is written: a second command on this folder is refused meanwhile.
    let mut lock: Option<FolderLock> = None;
    let mut resumed_tables = None;
    let mut resumed_path = PathBuf::new();
    let (scenario, scenario_file, mut sim, resumed_from, resuming_in_place) = match start {
        Start::Fresh(loaded) => {
            let mut sim = Simulation::from_scenario(&loaded);
            // Refused before any output: a founding body beyond the integrator's limits.
            if let Some(unstable) = sim.preflight() {
                return Err(Error::Unstable {
                    file: loaded.path.clone(),
                    report: unstable.to_string(),
                });
            }
            // Stable but inaccurate: said, not refused.
            if let Some(note) = sim.stiff_damping_note() {
                eprintln!("warning: {}: {note}", loaded.path.display());
            }
            let file = loaded.path.display().to_string();
            (loaded.scenario, file, sim, 0, false)
        }
        Start::Resume { checkpoint, path } => {
            let in_place = path
                .parent()
                .and_then(Path::parent)
                .is_some_and(|run| same_dir(run, &options.out));
            // The folder is locked before it is read: what it holds cannot change under us.
            lock = Some(take_folder(&options.out, options.overwrite && !in_place)?);
            if in_place {
                check_resume_in_place(&path, &checkpoint.scenario, checkpoint.step, &options.out)?;
            }
            // A run killed after its last step, before its summary (while its pictures were
            // drawn), is finished by a resume from its last checkpoint: no step to run, its
            // end done again.
            let unfinished_end = in_place
                && checkpoint.scenario.steps <= checkpoint.step
                && !options.out.join(crate::io::output::SUMMARY).is_file();
            if checkpoint.scenario.steps <= checkpoint.step && !unfinished_end {
                return Err(Error::Usage(format!(
                    "{}: the checkpoint is at step {}, so --steps {} leaves nothing to run: give a total above {}",
                    path.display(),
                    checkpoint.step,
                    checkpoint.scenario.steps,
                    checkpoint.step
                )));
            }
            resumed_tables = checkpoint.tables.clone();
            resumed_path = path.clone();
            let sim = checkpoint.restore();
            (
                checkpoint.scenario,
                checkpoint.scenario_file,
                sim,
                checkpoint.step,
                in_place,
            )
        }
    };
    sim.set_threads(options.threads);
    if lock.is_none() {
        lock = Some(take_folder(&options.out, options.overwrite)?);
    }
    let folder = if resuming_in_place {
        RunFolder::in_place(&options.out)
    } else {
        RunFolder::new_run(&options.out, options.overwrite, &run_marker(&scenario))?
    };
    let out = folder.path();
    let total = scenario.steps.max(resumed_from);
    let output = &scenario.output;
    let evolves = sim.stages().capture;
    if evolves && let Some(mut log) = sim.world_mut().get_resource_mut::<EventLog>() {
        log.enabled = true;
    }
    if evolves && let Some(mut log) = sim.world_mut().get_resource_mut::<EnergyLog>() {
        log.enabled = true;
    }

    // A run resumed in its own folder keeps the rows up to its checkpoint: samples taken at
    // steps ≤ the checkpoint's, events of steps before it.
    let resumed = resumed_from > 0 && resuming_in_place;
    let upto = move |s: u64| s <= resumed_from;
    let before = move |s: u64| s < resumed_from;
    let table = |wanted: bool,
                 name: &str,
                 header: &str,
                 step_of: &dyn Fn(&str) -> Option<u64>,
                 keep: &dyn Fn(u64) -> bool| {
        let resume = resumed.then(|| Continue {
            keep,
            rows: resumed_tables
                .as_ref()
                .map(|t| t.get(name).copied().unwrap_or(0)),
            checkpoint: &resumed_path,
            step: resumed_from,
        });
        wanted
            .then(|| Table::create(out.join(name), header, step_of, resume))
            .transpose()
    };
    let (now, before_numerics) = (csv_step(CENSUS_HEADER), csv_step(CENSUS_HEADER_BEFORE));
    let census = table(
        evolves,
        "census.csv",
        CENSUS_HEADER,
        &|line: &str| now(line).or_else(|| before_numerics(line)),
        &upto,
    )?;
    let under_energy = sim
        .world()
        .contains_resource::<crate::evolution::energy::EnergyCounters>();
    let energy = table(
        evolves && under_energy,
        ENERGY_CSV,
        ENERGY_HEADER,
        &csv_step(ENERGY_HEADER),
        &upto,
    )?;
    let energy_events = table(
        evolves && under_energy,
        ENERGY_EVENTS_CSV,
        ENERGY_EVENTS_HEADER,
        &csv_step(ENERGY_EVENTS_HEADER),
        &before,
    )?;
    let under_mating = sim
        .world()
        .contains_resource::<crate::evolution::mating::MatingCounters>();
    let mating = table(
        evolves && under_mating,
        MATING_CSV,
        MATING_HEADER,
        &csv_step(MATING_HEADER),
        &upto,
    )?;
    let events = table(
        evolves,
        "events.csv",
        EVENTS_HEADER,
        &csv_step(EVENTS_HEADER),
        &before,
    )?;
    let positions = table(
        output.record_every.is_some(),
        "positions.csv",
        POSITIONS_HEADER,
        &csv_step(POSITIONS_HEADER),
        &upto,
    )?;
    // Types leave the registry during a step, so their rows are of the steps before the
    // checkpoint's; those still kept at the end are written at the last step, and are in the
    // checkpoint again.
    let types = table(
        evolves,
        history::TYPES_CSV,
        history::TYPES_HEADER,
        &history::type_row_step,
        &before,
    )?;
    let bodies = table(
        evolves,
        history::BODIES,
        "",
        &history::body_line_step,
        &before,
    )?;
    let mut tables = RunTables {
        census,
        energy,
        energy_events,
        mating,
        events,
        positions,
        types,
        bodies,
    };
    // A run that records positions keeps every body, so that its replay draws every creature.
    let keep_bodies = KeepBodies {
        from_peak: output
            .bodies_from_peak
            .unwrap_or(if output.record_every.is_some() {
                0
            } else {
                history::BODIES_FROM_PEAK
            }),
    };
    if evolves {
        sim.world_mut()
            .resource_mut::<TypeRegistry>()
            .record_departures = true;
    }
    if resumed_from == 0 || !resuming_in_place {
        tables.census_rows(&mut sim)?;
        if let Some(t) = tables.positions.as_mut() {
            positions_rows(t, &mut sim)?;
        }
    }

    let census_every = output.census_every.unwrap_or(10_000).max(1);
    // A tournament stops when one type is left (checked every 100 steps).
    let tournament = scenario
        .evolution
        .is_some_and(|e| e.rule == crate::io::scenario::Rule::Tournament);
    let estimate_every = output.error_estimate_every;
    let cadences = [
        Some(census_every).filter(|_| evolves),
        output.record_every,
        output.checkpoint_every,
        estimate_every,
    ];
    let bar = crate::io::progress::bar(total - resumed_from, options.quiet);
    let started = Instant::now();
    let mut done = resumed_from;
    while done < total {
        // Step to the next multiple of any cadence, at most 10,000 steps at a time.
        let next = cadences
            .iter()
            .flatten()
            .map(|&k| (done / k + 1) * k)
            .fold(done + 10_000, u64::min)
            .min(total);
        let next = if tournament {
            next.min(done + 100)
        } else {
            next
        };
        sim.step(next - done);
        faults::abort_point("stretch");
        if let Some(fault) = sim.instability().cloned() {
            // Keep every row written so far, the captures of this last stretch included; write
            // no checkpoint of the broken state. (A run replacing another is dropped whole.)
            bar.finish_and_clear();
            tables.drain_logs(&mut sim)?;
            if let (Some(t), Some(b)) = (tables.types.as_mut(), tables.bodies.as_mut()) {
                drain_departed(t, b, &mut sim, keep_bodies)?;
                write_kept_types(t, b, &mut sim)?;
            }
            tables.finish()?;
            // A resumed run names its checkpoint: the scenario path inside it may be long gone.
            let file = if resumed_path.as_os_str().is_empty() {
                PathBuf::from(&scenario_file)
            } else {
                resumed_path.clone()
            };
            return Err(Error::Unstable {
                file,
                report: fault.to_string(),
            });
        }
        done = next;
        tables.drain_logs(&mut sim)?;
        if let (Some(t), Some(b)) = (tables.types.as_mut(), tables.bodies.as_mut()) {
            drain_departed(t, b, &mut sim, keep_bodies)?;
        }
        if let Some(k) = estimate_every
            && done % k == 0
        {
            sim.estimate_step_error();
        }
        if done % census_every == 0 {
            tables.census_rows(&mut sim)?;
            tables.flush_census()?;
        }
        if let (Some(t), Some(k)) = (tables.positions.as_mut(), output.record_every)
            && done % k == 0
        {
            positions_rows(t, &mut sim)?;
        }
        if let Some(k) = output.checkpoint_every
            && done % k == 0
        {
            // What the tables hold up to here reaches the disk before the checkpoint does, so
            // a run killed after it can be resumed with all its rows.
            tables.flush()?;
            let counts = tables.counts();
            save_checkpoint(&mut sim, &scenario, &scenario_file, out, counts)?;
            faults::abort_point("checkpoint");
        }
        bar.set_position(done - resumed_from);
        if tournament
            && sim
                .world()
                .get_resource::<crate::evolution::contest::ContestScores>()
                .is_some_and(|s| s.decided_at.is_some())
        {
            break;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    if let (Some(t), Some(b)) = (tables.types.as_mut(), tables.bodies.as_mut()) {
        drain_departed(t, b, &mut sim, keep_bodies)?;
    }
    // Recorded before the rows of the types kept at the end: a resume from the last checkpoint
    // (a run killed while it drew its pictures) writes those again.
    let counts = tables.counts();
    if let (Some(t), Some(b)) = (tables.types.as_mut(), tables.bodies.as_mut()) {
        write_kept_types(t, b, &mut sim)?;
    }
    tables.finish()?;
    faults::abort_point("tables");
    // The last state, always: a finished run can be drawn, resumed, extended and exported.
    let last = save_checkpoint(&mut sim, &scenario, &scenario_file, out, counts)?;
    faults::abort_point("pictures");

    let summary = summarise(&mut sim, &scenario, &scenario_file, resumed_from, wall);
    // Drawn from the files and the last checkpoint, after the world's last step (and before the
    // summary, so that a folder with a summary holds its pictures).
    let pictures = match options.pictures {
        Some(draw) => {
            let drawn = draw(out, &summary, &last);
            for (name, why) in &drawn.skipped {
                eprintln!(
                    "warning: {}: not drawn: {why}",
                    options.out.join(name).display()
                );
            }
            drawn.written
        }
        None => Vec::new(),
    };
    crate::io::output::remove_stale_pictures(out, &pictures)?;
    let json = serde_json::to_vec_pretty(&summary)
        .map_err(|e| Error::Usage(format!("cannot encode the summary: {e}")))?;
    write_atomic(&out.join("summary.json"), &json)?;
    folder.commit()?;
    if let Some(lock) = lock {
        lock.release()?;
    }
    Ok(summary)
}

/// Takes the run folder `out` for this command: refuses one no run may be written into, locks
/// it, and puts right a `--force` killed while it swapped a run in there ([`RunFolder::recover`]).
fn take_folder(out: &Path, overwrite: bool) -> Result<FolderLock> {
    crate::io::output::check_run_folder(out, overwrite)?;
    let lock = FolderLock::acquire(out)?;
    RunFolder::recover(out)?;
    Ok(lock)
}

/// Writes the state as `checkpoints/step_NNNNNNNNNN.json`; returns it.
fn save_checkpoint(
    sim: &mut Simulation,
    scenario: &Scenario,
    scenario_file: &str,
    out: &Path,
    tables: std::collections::BTreeMap<String, u64>,
) -> Result<Checkpoint> {
    let dir = out.join("checkpoints");
    std::fs::create_dir_all(&dir)
        .map_err(|e| Error::io(&dir, "create the checkpoint folder", e))?;
    let mut checkpoint = Checkpoint::capture(sim, scenario, scenario_file);
    checkpoint.tables = Some(tables);
    checkpoint.save(&checkpoint_path(out, sim.steps_done()))?;
    Ok(checkpoint)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

fn summarise(
    sim: &mut Simulation,
    scenario: &Scenario,
    scenario_file: &str,
    resumed_from: u64,
    wall: f64,
) -> Summary {
    let creatures = sim.reports();
    let world = sim.world();
    let types = world.resource::<TypeRegistry>();
    let counters = EvolutionCounters::of(world);
    let most_numerous = types.most_numerous().and_then(|(t, count)| {
        let info = types.types.get(&t)?;
        let body = info.description.as_ref()?;
        Some(TopType {
            r#type: t,
            name: info.name.clone(),
            count,
            parent: info.parent,
            points: body.points.len(),
            segments: body.segments.len(),
        })
    });
    let steps = sim.steps_done();
    let run = steps - resumed_from;
    Summary {
        version: env!("CARGO_PKG_VERSION"),
        scenario: scenario.name.clone(),
        scenario_file: scenario_file.to_string(),
        seed: scenario.seed,
        run_id: run_identity(scenario),
        steps,
        resumed_from,
        world: scenario.world,
        dt: scenario.physics.dt,
        integrator: scenario.physics.integrator.name(),
        physics: scenario.physics,
        stages: sim.stages().names(),
        wall_seconds: wall,
        steps_per_second: if wall > 0.0 { run as f64 / wall } else { 0.0 },
        population: creatures.len(),
        captures: counters.captures,
        births: counters.births,
        placement_failures: counters.placement_failures + sim.placement_failures,
        types_ever: types.count() as usize,
        live_types: types.live_types(),
        most_numerous,
        state_hash: format!("{:016x}", sim.state_hash()),
        contest: scenario.evolution.and_then(|e| match e.rule {
            crate::io::scenario::Rule::LoneAncestor => None,
            rule => crate::evolution::contest::ContestResult::of(
                sim.world(),
                rule == crate::io::scenario::Rule::Tournament,
            ),
        }),
        numerics: NumericsSummary::of(
            &sim.world()
                .get_resource::<NumericsRecord>()
                .copied()
                .unwrap_or_default(),
            scenario.physics.integrator,
        ),
        energy: crate::evolution::energy::EnergyCensus::of(sim.world_mut()),
        mating: crate::evolution::mating::MatingCounters::of(sim.world()),
        creatures,
    }
}

pub use crate::io::history::load_types;
