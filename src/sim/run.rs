//! A whole run: a world stepped to its end while its outputs are written, fresh from a
//! scenario or resumed from a checkpoint. This is what `stickyfeet run` does.
//!
//! Files in the output folder (each written under a temporary name and renamed when complete):
//!
//! | file | when | what |
//! |---|---|---|
//! | `summary.json` | always | see [`Summary`] |
//! | `census.csv` | the world evolves | every `census_every` steps (and step 0) |
//! | `events.csv` | the world evolves | one row per capture |
//! | `types.ron` | the world evolves | every type that ever lived, by index: name, parent, body, counts |
//! | `positions.csv` | `record_every` | every point every `record_every` steps |
//! | `checkpoints/step_NNNNNNNNNN.json` | `checkpoint_every` | the whole state; also at the end |
//!
//! A resumed run writing into the folder of the run it resumes keeps the rows of `census.csv`,
//! `events.csv` and `positions.csv` up to the checkpoint and continues them, so the folder ends
//! as an uninterrupted run's would.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::evolution::reproduction::{EventLog, EvolutionCounters};
use crate::evolution::species::{TypeInfo, TypeRegistry};
use crate::io::checkpoint::Checkpoint;
use crate::io::output::{Marker, RunFolder, partial_name, write_atomic};
use crate::io::population::LoadedScenario;
use crate::io::scenario::Scenario;
use crate::sim::headless::{CreatureReport, Simulation};

/// Where a run starts.
pub enum Start {
    Fresh(LoadedScenario),
    Resume {
        checkpoint: Checkpoint,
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

const CENSUS_HEADER: &str =
    "step,population,live_types,births,captures,placement_failures,top_type,top_count";
const EVENTS_HEADER: &str =
    "step,time,predator,predator_type,prey,prey_type,child,child_type,mutations";
const POSITIONS_HEADER: &str = "step,creature,type,point,x,y,friction";

/// A CSV file written under a temporary name, renamed into place by [`Table::finish`]. A table
/// dropped unfinished (the run failed) removes its temporary file, and puts back the rows of the
/// killed run it continued, so that nothing is left half-written and nothing already written
/// is lost.
struct Table {
    path: PathBuf,
    tmp: PathBuf,
    /// The killed run's rows, moved aside while they are copied into `tmp`.
    aside: Option<PathBuf>,
    out: Option<BufWriter<File>>,
}

impl Table {
    /// Starts `path` with `header`. With `keep` (a resumed run), first copies the rows of the
    /// interrupted run whose step (first column) passes it: from `path` if that run finished,
    /// else from its temporary file (a run killed before its end), skipping a last row cut
    /// short by the kill.
    fn create(path: PathBuf, header: &str, keep: Option<&dyn Fn(u64) -> bool>) -> Result<Table> {
        let tmp = partial_name(&path);
        // A killed run's rows are in `tmp`, which is about to be rewritten: move them aside.
        let aside = tmp.with_extension("resume");
        let source = match keep {
            Some(_) if path.exists() => Some(path.clone()),
            Some(_) if tmp.exists() => {
                std::fs::rename(&tmp, &aside).map_err(|e| Error::io(&tmp, "read", e))?;
                Some(aside.clone())
            }
            _ => None,
        };
        let mut table = Table {
            aside: (source.as_ref() == Some(&aside)).then_some(aside),
            path,
            out: None,
            tmp,
        };
        let file = File::create(&table.tmp).map_err(|e| Error::io(&table.path, "create", e))?;
        let mut out = BufWriter::new(file);
        let shown = table.path.clone();
        let w = |e| Error::io(&shown, "write", e);
        writeln!(out, "{header}").map_err(w)?;
        if let (Some(keep), Some(source)) = (keep, source.as_ref()) {
            let columns = header.split(',').count();
            let old = File::open(source).map_err(|e| Error::io(source, "read", e))?;
            for line in BufReader::new(old).lines().skip(1) {
                let line = line.map_err(|e| Error::io(source, "read", e))?;
                let step = line.split(',').next().and_then(|s| s.parse::<u64>().ok());
                if step.is_some_and(keep) && line.split(',').count() == columns {
                    writeln!(out, "{line}").map_err(w)?;
                }
            }
        }
        table.out = Some(out);
        Ok(table)
    }

    fn writer(&mut self) -> Result<&mut BufWriter<File>> {
        self.out
            .as_mut()
            .ok_or_else(|| Error::Usage(format!("{}: table already closed", self.path.display())))
    }

    // Errors name the file by its final name: the temporary one is an implementation detail.
    fn row(&mut self, args: std::fmt::Arguments<'_>) -> Result<()> {
        let path = self.path.clone();
        let out = self.writer()?;
        out.write_fmt(args)
            .and_then(|_| out.write_all(b"\n"))
            .map_err(|e| Error::io(&path, "write", e))
    }

    /// Pushes what is buffered to the (temporary) file, so progress can be watched.
    fn flush(&mut self) -> Result<()> {
        let path = self.path.clone();
        self.writer()?
            .flush()
            .map_err(|e| Error::io(&path, "write", e))
    }

    fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        let out = self.writer()?;
        out.flush()
            .and_then(|_| out.get_ref().sync_all())
            .map_err(|e| Error::io(&path, "write", e))?;
        self.out = None;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, "write", e))?;
        if let Some(aside) = self.aside.take() {
            let _ = std::fs::remove_file(aside);
        }
        Ok(())
    }
}

impl Drop for Table {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            if let Some(aside) = self.aside.take() {
                let _ = std::fs::rename(aside, &self.tmp);
            }
        }
    }
}

fn census_row(table: &mut Table, sim: &mut Simulation) -> Result<()> {
    let step = sim.steps_done();
    let population = sim.creatures().len();
    let world = sim.world();
    let types = world.resource::<TypeRegistry>();
    let counters = EvolutionCounters::of(world);
    let (top, count) = types.most_numerous().unwrap_or((0, 0));
    table.row(format_args!(
        "{step},{population},{},{},{},{},{},{count}",
        types.live_types(),
        counters.births,
        counters.captures,
        counters.placement_failures + sim.placement_failures,
        top
    ))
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
    let (scenario, scenario_file, mut sim, resumed_from, resuming_in_place) = match start {
        Start::Fresh(loaded) => {
            let sim = Simulation::from_scenario(&loaded);
            let file = loaded.path.display().to_string();
            (loaded.scenario, file, sim, 0, false)
        }
        Start::Resume { checkpoint, path } => {
            if checkpoint.scenario.steps <= checkpoint.step {
                return Err(Error::Usage(format!(
                    "{}: the checkpoint is at step {}, so --steps {} leaves nothing to run: give a total above {}",
                    path.display(),
                    checkpoint.step,
                    checkpoint.scenario.steps,
                    checkpoint.step
                )));
            }
            let in_place = path
                .parent()
                .and_then(Path::parent)
                .is_some_and(|run| same_dir(run, &options.out));
            if in_place {
                check_resume_in_place(&path, &checkpoint.scenario, checkpoint.step, &options.out)?;
            }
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

    // A run resumed in its own folder keeps the rows up to its checkpoint: samples taken at
    // steps ≤ the checkpoint's, events of steps before it.
    let resumed = resumed_from > 0 && resuming_in_place;
    let upto = move |s: u64| s <= resumed_from;
    let before = move |s: u64| s < resumed_from;
    let table = |wanted: bool, name: &str, header: &str, keep: &dyn Fn(u64) -> bool| {
        wanted
            .then(|| Table::create(out.join(name), header, resumed.then_some(keep)))
            .transpose()
    };
    let mut census = table(evolves, "census.csv", CENSUS_HEADER, &upto)?;
    let mut events = table(evolves, "events.csv", EVENTS_HEADER, &before)?;
    let mut positions = table(
        output.record_every.is_some(),
        "positions.csv",
        POSITIONS_HEADER,
        &upto,
    )?;
    if resumed_from == 0 || !resuming_in_place {
        if let Some(t) = census.as_mut() {
            census_row(t, &mut sim)?;
        }
        if let Some(t) = positions.as_mut() {
            positions_rows(t, &mut sim)?;
        }
    }

    let census_every = output.census_every.unwrap_or(10_000).max(1);
    // A tournament stops when one type is left (checked every 100 steps).
    let tournament = scenario
        .evolution
        .is_some_and(|e| e.rule == crate::io::scenario::Rule::Tournament);
    let cadences = [
        Some(census_every).filter(|_| evolves),
        output.record_every,
        output.checkpoint_every,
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
        if let Some(fault) = sim.instability().cloned() {
            // Keep every row written so far, the captures of this last stretch included; write
            // no checkpoint of the broken state. (A run replacing another is dropped whole.)
            bar.finish_and_clear();
            if let Some(t) = events.as_mut() {
                drain_events(t, &mut sim)?;
            }
            for t in [census, events, positions].into_iter().flatten() {
                t.finish()?;
            }
            return Err(Error::Unstable {
                file: std::path::PathBuf::from(&scenario_file),
                report: fault.to_string(),
            });
        }
        done = next;
        if let Some(t) = events.as_mut() {
            drain_events(t, &mut sim)?;
        }
        if let Some(t) = census.as_mut()
            && done % census_every == 0
        {
            census_row(t, &mut sim)?;
            t.flush()?;
        }
        if let (Some(t), Some(k)) = (positions.as_mut(), output.record_every)
            && done % k == 0
        {
            positions_rows(t, &mut sim)?;
        }
        if let Some(k) = output.checkpoint_every
            && done % k == 0
        {
            // What the tables hold up to here reaches the disk before the checkpoint does, so
            // a run killed after it can be resumed with all its rows.
            for t in [census.as_mut(), events.as_mut(), positions.as_mut()]
                .into_iter()
                .flatten()
            {
                t.flush()?;
            }
            save_checkpoint(&mut sim, &scenario, &scenario_file, out)?;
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

    for t in [census, events, positions].into_iter().flatten() {
        t.finish()?;
    }
    if evolves {
        let types = sim.world().resource::<TypeRegistry>();
        let records: BTreeMap<u32, &TypeInfo> = types
            .types
            .iter()
            .enumerate()
            .map(|(i, info)| (i as u32, info))
            .collect();
        let pretty = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .compact_structs(true)
            .depth_limit(4);
        let text = ron::ser::to_string_pretty(&records, pretty)
            .map_err(|e| Error::Usage(format!("cannot encode types.ron: {e}")))?;
        write_atomic(&out.join("types.ron"), text.as_bytes())?;
    }
    if output.checkpoint_every.is_some() {
        save_checkpoint(&mut sim, &scenario, &scenario_file, out)?;
    }

    let summary = summarise(&mut sim, &scenario, &scenario_file, resumed_from, wall);
    let json = serde_json::to_vec_pretty(&summary)
        .map_err(|e| Error::Usage(format!("cannot encode the summary: {e}")))?;
    write_atomic(&out.join("summary.json"), &json)?;
    folder.commit()?;
    Ok(summary)
}

fn save_checkpoint(
    sim: &mut Simulation,
    scenario: &Scenario,
    scenario_file: &str,
    out: &Path,
) -> Result<()> {
    let dir = out.join("checkpoints");
    std::fs::create_dir_all(&dir)
        .map_err(|e| Error::io(&dir, "create the checkpoint folder", e))?;
    Checkpoint::capture(sim, scenario, scenario_file).save(&checkpoint_path(out, sim.steps_done()))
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
    let most_numerous = types.most_numerous().map(|(t, count)| {
        let info = &types.types[t as usize];
        TopType {
            r#type: t,
            name: info.name.clone(),
            count,
            parent: info.parent,
            points: info.description.points.len(),
            segments: info.description.segments.len(),
        }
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
        types_ever: types.types.len(),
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
        creatures,
    }
}

pub use crate::evolution::species::load_types;
