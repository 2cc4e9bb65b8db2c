//! `World`: one world of the library's headless runner ([`Simulation`]), opened from a scenario
//! or a checkpoint, stepped, saved and hashed, with its creatures read out as NumPy arrays.
//! The same scenario and seed give the same bits as `stickyfeet run`, step for step.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sticky_feet::base::error::Error;
use sticky_feet::evolution::reproduction::EvolutionCounters;
use sticky_feet::evolution::species::TypeRegistry;
use sticky_feet::io::checkpoint::Checkpoint;
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::io::scenario::Scenario;
use sticky_feet::sim::headless::Simulation;

use crate::arrays::{self, PointField};
use crate::columns::{Columns, pairs};
use crate::errors::{to_py, usage};
use crate::events::{self, Events};

/// A world, stepped headless: its creatures, their bodies and their history.
///
/// Open one with `World.from_scenario(path, seed=None)` or `World.from_checkpoint(path)`, step
/// it with `step(n)`, and read it: every array property (`positions`, `velocities`,
/// `frictions`, `ids`, `types`, `hearts`, `mouths`, ...) and table (`census()`, `types_table()`,
/// `captures()`) is a fresh copy of the world's state when it is read: a NumPy array owned by
/// Python, which later steps do not change (the world's own memory moves as creatures are born
/// and die, so no view of it could stay valid). Creatures are in id order; points in each
/// creature's order (its file's), creature after creature.
///
/// A World belongs to the thread that made it.
#[pyclass(unsendable, module = "sticky_feet")]
pub struct World {
    sim: Simulation,
    /// The scenario as run (its seed override applied): what a checkpoint records.
    scenario: Scenario,
    scenario_file: String,
    events: Events,
}

impl World {
    fn new(
        mut sim: Simulation,
        scenario: Scenario,
        scenario_file: String,
        threads: usize,
    ) -> World {
        sim.set_threads(threads);
        Events::enable(&mut sim);
        World {
            sim,
            scenario,
            scenario_file,
            events: Events::default(),
        }
    }

    fn order(&mut self) -> Vec<(u64, u32, sticky_feet::bevy_ecs::entity::Entity)> {
        arrays::creatures(&mut self.sim)
    }

    fn points<'py>(
        &mut self,
        py: Python<'py>,
        field: PointField,
    ) -> Bound<'py, numpy::PyArray2<f64>> {
        let order = self.order();
        pairs(py, arrays::point_pairs(&self.sim, &order, field))
    }

    /// The stability guard's finding as the command line reports it, if it stopped the world.
    fn unstable(&self) -> Option<PyErr> {
        self.sim.instability().map(|fault| {
            to_py(Error::Unstable {
                file: PathBuf::from(&self.scenario_file),
                report: fault.to_string(),
            })
        })
    }
}

#[pymethods]
impl World {
    /// The world a scenario file describes, populated, at step 0: what `stickyfeet run PATH
    /// [--seed SEED]` starts from. `threads` (0: one per core) changes nothing in the results.
    /// Raises StickyFeetError with the command line's message for a file it would refuse.
    #[staticmethod]
    #[pyo3(signature = (path, seed=None, threads=1))]
    fn from_scenario(
        py: Python<'_>,
        path: PathBuf,
        seed: Option<u64>,
        threads: usize,
    ) -> PyResult<World> {
        let mut loaded = LoadedScenario::load(&path).map_err(to_py)?;
        if let Some(seed) = seed {
            loaded.scenario.seed = seed;
        }
        let mut sim = Simulation::from_scenario(&loaded);
        if let Some(unstable) = sim.preflight() {
            return Err(to_py(Error::Unstable {
                file: loaded.path.clone(),
                report: unstable.to_string(),
            }));
        }
        if let Some(note) = sim.stiff_damping_note() {
            warn(py, &format!("{}: {note}", loaded.path.display()))?;
        }
        let file = loaded.path.display().to_string();
        Ok(World::new(sim, loaded.scenario, file, threads))
    }

    /// The world a checkpoint holds (a run's `checkpoints/step_NNNNNNNNNN.json`, or one written
    /// by `save_checkpoint`), ready to step on exactly as the run would have.
    #[staticmethod]
    #[pyo3(signature = (path, threads=1))]
    fn from_checkpoint(path: PathBuf, threads: usize) -> PyResult<World> {
        let checkpoint = Checkpoint::load(&path).map_err(to_py)?;
        let sim = checkpoint.restore();
        Ok(World::new(
            sim,
            checkpoint.scenario,
            checkpoint.scenario_file,
            threads,
        ))
    }

    /// Runs `n` steps; returns the world's step count after them. With `callback`, calls
    /// `callback(done, n)` after every `every` steps and at the end (a tqdm bar's `update` fits
    /// through `lambda done, n: bar.update(...)`). Ctrl-C stops between stretches of `every`
    /// steps. Raises StickyFeetError if the stability guard stops the world (its report, as the
    /// command line gives it). Stepping in stretches gives the same bits as in one go.
    #[pyo3(signature = (n=1, callback=None, every=10_000))]
    fn step(
        &mut self,
        py: Python<'_>,
        n: u64,
        callback: Option<Bound<'_, PyAny>>,
        every: u64,
    ) -> PyResult<u64> {
        let every = every.max(1);
        let mut done = 0;
        while done < n {
            let k = every.min(n - done);
            self.sim.step(k);
            self.events.drain(&mut self.sim);
            if let Some(e) = self.unstable() {
                return Err(e);
            }
            done += k;
            if let Some(cb) = &callback {
                cb.call1((done, n))?;
            }
            if done < n {
                py.check_signals()?;
            }
        }
        Ok(self.sim.steps_done())
    }

    /// Writes the whole state as a checkpoint file (JSON; written under a temporary name and
    /// renamed when complete): `World.from_checkpoint` and `stickyfeet run --resume` continue
    /// from it bit for bit. The folder must exist.
    fn save_checkpoint(&mut self, path: PathBuf) -> PyResult<()> {
        Checkpoint::capture(&mut self.sim, &self.scenario, &self.scenario_file)
            .save(&path)
            .map_err(to_py)
    }

    /// The 64-bit hash of the whole simulated state as 16 hex digits: `summary.json`'s
    /// `state_hash` for a run of the same scenario, seed and steps.
    fn state_hash(&mut self) -> String {
        format!("{:016x}", self.sim.state_hash())
    }

    /// Steps done.
    #[getter]
    fn step_count(&self) -> u64 {
        self.sim.steps_done()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The seed the world was founded with.
    #[getter]
    fn seed(&self) -> u64 {
        self.scenario.seed
    }

    /// The scenario file the world came from (as a checkpoint records it).
    #[getter]
    fn scenario_file(&self) -> String {
        self.scenario_file.clone()
    }

    /// (width, height) of the torus.
    #[getter]
    fn size(&self) -> (f64, f64) {
        (self.scenario.world.width, self.scenario.world.height)
    }

    /// The time step.
    #[getter]
    fn dt(&self) -> f64 {
        self.scenario.physics.dt
    }

    /// The stages each step runs, in order.
    #[getter]
    fn stages(&self) -> Vec<&'static str> {
        self.sim.stages().names()
    }

    /// Creatures alive.
    #[getter]
    fn n_creatures(&mut self) -> usize {
        self.order().len()
    }

    /// Points of all creatures alive.
    #[getter]
    fn n_points(&mut self) -> usize {
        let order = self.order();
        arrays::point_counts(&self.sim, &order).iter().sum::<i64>() as usize
    }

    /// Creature ids, in id order: uint64 (n_creatures,). A copy.
    #[getter]
    fn ids<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        let ids = self.order().into_iter().map(|(id, _, _)| id).collect();
        PyArray1::from_vec(py, ids)
    }

    /// Each creature's type, in id order: int64 (n_creatures,). A copy.
    #[getter]
    fn types<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let types = self.order().into_iter().map(|(_, t, _)| t as i64).collect();
        PyArray1::from_vec(py, types)
    }

    /// Every point's position, creature after creature: float64 (n_points, 2), wrapped into
    /// the torus. `point_creature` says whose each row is. A copy.
    #[getter]
    fn positions<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.points(py, PointField::Position)
    }

    /// Every point's velocity: float64 (n_points, 2), rows as `positions`. A copy.
    #[getter]
    fn velocities<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.points(py, PointField::Velocity)
    }

    /// Every point's position at the start of the last step: float64 (n_points, 2). A copy.
    #[getter]
    fn previous_positions<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.points(py, PointField::Previous)
    }

    /// Every point's friction accumulation f_i in [0, 1] (0 slides, 1 sticks): float64
    /// (n_points,), rows as `positions`. A copy.
    #[getter]
    fn frictions<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let order = self.order();
        PyArray1::from_vec(py, arrays::frictions(&self.sim, &order))
    }

    /// Every point's mass: float64 (n_points,). A copy.
    #[getter]
    fn masses<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let order = self.order();
        PyArray1::from_vec(py, arrays::masses(&self.sim, &order))
    }

    /// For each point row, the row of its creature in `ids` (so `ids[point_creature]` is each
    /// point's creature id): int64 (n_points,). A copy.
    #[getter]
    fn point_creature<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let order = self.order();
        PyArray1::from_vec(py, arrays::point_owners(&self.sim, &order).0)
    }

    /// For each point row, its index in its creature: int64 (n_points,). A copy.
    #[getter]
    fn point_index<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let order = self.order();
        PyArray1::from_vec(py, arrays::point_owners(&self.sim, &order).1)
    }

    /// Each creature's point count, in id order: int64 (n_creatures,). A copy.
    #[getter]
    fn point_counts<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let order = self.order();
        PyArray1::from_vec(py, arrays::point_counts(&self.sim, &order))
    }

    /// Each creature's heart position, in id order: float64 (n_creatures, 2). A copy.
    #[getter]
    fn hearts<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let order = self.order();
        pairs(py, arrays::organs(&self.sim, &order, false))
    }

    /// Each creature's mouth position, in id order: float64 (n_creatures, 2), NaN for a
    /// creature without a mouth (food). A copy.
    #[getter]
    fn mouths<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let order = self.order();
        pairs(py, arrays::organs(&self.sim, &order, true))
    }

    /// Every per-point and per-creature array at once, from one pass over the world (cheaper
    /// than reading the properties one by one): ids, types, point_counts, hearts, mouths,
    /// positions, velocities, frictions, masses, point_creature, point_index. Copies.
    fn arrays<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let order = self.order();
        let sim = &self.sim;
        let (rows, index) = arrays::point_owners(sim, &order);
        let mut c = Columns::new(py);
        c.put(
            "ids",
            order.iter().map(|&(id, _, _)| id).collect::<Vec<u64>>(),
        )?;
        c.put(
            "types",
            order
                .iter()
                .map(|&(_, t, _)| t as i64)
                .collect::<Vec<i64>>(),
        )?;
        c.put("point_counts", arrays::point_counts(sim, &order))?;
        c.put_pairs("hearts", arrays::organs(sim, &order, false))?;
        c.put_pairs("mouths", arrays::organs(sim, &order, true))?;
        c.put_pairs(
            "positions",
            arrays::point_pairs(sim, &order, PointField::Position),
        )?;
        c.put_pairs(
            "velocities",
            arrays::point_pairs(sim, &order, PointField::Velocity),
        )?;
        c.put("frictions", arrays::frictions(sim, &order))?;
        c.put("masses", arrays::masses(sim, &order))?;
        c.put("point_creature", rows)?;
        c.put("point_index", index)?;
        Ok(c.finish())
    }

    /// One creature's points: positions and velocities (n, 2), frictions and masses (n,).
    /// Copies. Raises StickyFeetError if no creature `id` is alive.
    fn points_of<'py>(&mut self, py: Python<'py>, id: u64) -> PyResult<Bound<'py, PyDict>> {
        let entity = arrays::entity_of(&mut self.sim, id)
            .ok_or_else(|| usage(format!("no creature {id} is alive in this world")))?;
        let one = [(id, 0, entity)];
        let mut c = Columns::new(py);
        c.put_pairs(
            "positions",
            arrays::point_pairs(&self.sim, &one, PointField::Position),
        )?;
        c.put_pairs(
            "velocities",
            arrays::point_pairs(&self.sim, &one, PointField::Velocity),
        )?;
        c.put("frictions", arrays::frictions(&self.sim, &one))?;
        c.put("masses", arrays::masses(&self.sim, &one))?;
        Ok(c.finish())
    }

    /// One row per creature alive, in id order, as `summary.json`'s `creatures` list: columns
    /// id, type, type_name (a list of str), points, segments, centre (n, 2: the centre of mass,
    /// wrapped), displacement (n, 2: unwrapped, since it was born), distance and
    /// speed_per_1000_steps. Copies.
    fn census<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let reports = self.sim.reports();
        let mut c = Columns::new(py);
        c.put("id", reports.iter().map(|r| r.id).collect::<Vec<u64>>())?;
        c.put(
            "type",
            reports
                .iter()
                .map(|r| r.r#type as i64)
                .collect::<Vec<i64>>(),
        )?;
        c.put_any(
            "type_name",
            reports
                .iter()
                .map(|r| r.type_name.clone())
                .collect::<Vec<String>>(),
        )?;
        c.put(
            "points",
            reports
                .iter()
                .map(|r| r.points as i64)
                .collect::<Vec<i64>>(),
        )?;
        c.put(
            "segments",
            reports
                .iter()
                .map(|r| r.segments as i64)
                .collect::<Vec<i64>>(),
        )?;
        c.put_pairs("centre", reports.iter().map(|r| r.centre).collect())?;
        c.put_pairs(
            "displacement",
            reports.iter().map(|r| r.displacement).collect(),
        )?;
        c.put(
            "distance",
            reports.iter().map(|r| r.distance).collect::<Vec<f64>>(),
        )?;
        c.put(
            "speed_per_1000_steps",
            reports
                .iter()
                .map(|r| r.speed_per_1000_steps)
                .collect::<Vec<f64>>(),
        )?;
        Ok(c.finish())
    }

    /// The world's totals as a `census.csv` row has them: step, population, live_types,
    /// types_ever, births, captures, placement_failures, top_type and top_count (the most
    /// numerous type; -1 and 0 in an empty world).
    fn counters<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let population = self.order().len();
        let world = self.sim.world();
        let types = world.resource::<TypeRegistry>();
        let counters = EvolutionCounters::of(world);
        let (top, count) = types
            .most_numerous()
            .map_or((-1, 0), |(t, n)| (t as i64, n));
        let d = PyDict::new(py);
        d.set_item("step", self.sim.steps_done())?;
        d.set_item("population", population)?;
        d.set_item("live_types", types.live_types())?;
        d.set_item("types_ever", types.count())?;
        d.set_item("births", counters.births)?;
        d.set_item("captures", counters.captures)?;
        d.set_item(
            "placement_failures",
            counters.placement_failures + self.sim.placement_failures,
        )?;
        d.set_item("top_type", top)?;
        d.set_item("top_count", count)?;
        Ok(d)
    }

    /// One row per type the world keeps (founders, types alive, their ancestors), by index:
    /// columns type, name (list of str), parent (-1 for founders), alive, peak, born, captures,
    /// first_step, extinct_step (-1 while alive), mutations (list of str, joined by spaces).
    fn types_table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let types = &self.sim.world().resource::<TypeRegistry>().types;
        let mut c = Columns::new(py);
        c.put(
            "type",
            types.keys().map(|&t| t as i64).collect::<Vec<i64>>(),
        )?;
        c.put_any(
            "name",
            types
                .values()
                .map(|i| i.name.clone())
                .collect::<Vec<String>>(),
        )?;
        c.put(
            "parent",
            types
                .values()
                .map(|i| i.parent.map_or(-1, |p| p as i64))
                .collect::<Vec<i64>>(),
        )?;
        c.put(
            "alive",
            types.values().map(|i| i.alive).collect::<Vec<u64>>(),
        )?;
        c.put("peak", types.values().map(|i| i.peak).collect::<Vec<u64>>())?;
        c.put("born", types.values().map(|i| i.born).collect::<Vec<u64>>())?;
        c.put(
            "captures",
            types.values().map(|i| i.captures).collect::<Vec<u64>>(),
        )?;
        c.put(
            "first_step",
            types.values().map(|i| i.first_step).collect::<Vec<u64>>(),
        )?;
        c.put(
            "extinct_step",
            types
                .values()
                .map(|i| i.extinct_step.map_or(-1, |s| s as i64))
                .collect::<Vec<i64>>(),
        )?;
        c.put_any(
            "mutations",
            types
                .values()
                .map(|i| i.mutations.join(" "))
                .collect::<Vec<String>>(),
        )?;
        Ok(c.finish())
    }

    /// The captures since the last call (or since the world was opened), in the order they
    /// happened: the rows `events.csv` gets. As columns (step, time, predator, predator_type,
    /// prey, prey_type, child, child_type: -1 where no child was placed; mutations: list of
    /// str) or, with `records=True`, a list of dicts (None where no child was placed).
    #[pyo3(signature = (records=false))]
    fn captures<'py>(&mut self, py: Python<'py>, records: bool) -> PyResult<Bound<'py, PyAny>> {
        let taken = self.events.take_captures();
        if records {
            Ok(events::capture_records(py, &taken)?.into_any())
        } else {
            Ok(events::capture_columns(py, &taken)?.into_any())
        }
    }

    /// The children placed since the last call (or since the world was opened), each a copy of
    /// a predator made by one of its captures: columns step, child, child_type, parent,
    /// parent_type, mutations; or, with `records=True`, a list of the captures' dicts that
    /// placed a child. Independent of `captures()`: each call empties only its own list.
    #[pyo3(signature = (records=false))]
    fn births<'py>(&mut self, py: Python<'py>, records: bool) -> PyResult<Bound<'py, PyAny>> {
        let taken = self.events.take_births();
        if records {
            Ok(events::capture_records(py, &taken)?.into_any())
        } else {
            Ok(events::birth_columns(py, &taken)?.into_any())
        }
    }

    /// Creature `id`'s body as creature-file RON text, in its current shape (unwrapped across
    /// the seam): `spawn` and a scenario's `population` take it.
    fn body(&mut self, id: u64) -> PyResult<String> {
        crate::bodies::body_of(&mut self.sim, id)
    }

    /// The body type `t`'s creatures are born with, as creature-file RON text.
    fn type_body(&self, t: u32) -> PyResult<String> {
        crate::bodies::type_body(&self.sim, t)
    }

    /// Places a creature of RON text `body` (checked as a creature file is), its bounding box
    /// centred at (x, y) and turned by `angle_degrees`, with no overlap check; of type `type`
    /// (one the world keeps) or, with None, of a new founding type. Returns its id. A body that
    /// needs a stage this world runs without (capture in a world of creatures without mouths,
    /// say) is refused: the stages are chosen once, from the scenario.
    #[pyo3(signature = (body, x, y, angle_degrees=0.0, r#type=None))]
    fn spawn(
        &mut self,
        body: &str,
        x: f64,
        y: f64,
        angle_degrees: f64,
        r#type: Option<u32>,
    ) -> PyResult<u64> {
        crate::bodies::spawn(
            &mut self.sim,
            &self.scenario,
            body,
            (x, y, angle_degrees),
            r#type,
        )
    }

    /// Removes living creature `id` (its type's count drops; no capture is counted).
    fn remove(&mut self, id: u64) -> PyResult<()> {
        crate::bodies::remove(&mut self.sim, id)
    }

    fn __repr__(&mut self) -> String {
        let n = self.order().len();
        format!(
            "World({:?}, seed={}, step={}, creatures={})",
            self.scenario.name,
            self.scenario.seed,
            self.sim.steps_done(),
            n
        )
    }
}

/// Issues a Python `UserWarning` (what the command line prints as `warning: …`).
fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    let text =
        std::ffi::CString::new(message.replace('\0', " ")).map_err(|e| usage(e.to_string()))?;
    PyErr::warn(py, &category, &text, 1)
}
