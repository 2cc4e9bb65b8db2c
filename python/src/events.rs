//! Captures and births since the last call: the world's event log (what `events.csv` is written
//! from) is drained after every stretch of steps into two buffers, one emptied by each call, so
//! that `captures()` and `births()` do not take each other's records.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sticky_feet::evolution::reproduction::{EventLog, LifeEvent};
use sticky_feet::sim::headless::Simulation;

use crate::columns::Columns;

/// The events not yet handed to Python.
#[derive(Debug, Default)]
pub struct Events {
    captures: Vec<LifeEvent>,
    births: Vec<LifeEvent>,
}

impl Events {
    /// Turns the world's event log on (it is off by default: a world that no one drains would
    /// only accumulate). It changes nothing the world does.
    pub fn enable(sim: &mut Simulation) {
        if let Some(mut log) = sim.world_mut().get_resource_mut::<EventLog>() {
            log.enabled = true;
        }
    }

    /// Moves what the world logged since the last drain into the buffers.
    pub fn drain(&mut self, sim: &mut Simulation) {
        let Some(mut log) = sim.world_mut().get_resource_mut::<EventLog>() else {
            return;
        };
        let events = std::mem::take(&mut log.events);
        self.births
            .extend(events.iter().filter(|e| e.child.is_some()).cloned());
        self.captures.extend(events);
    }

    /// The captures since the last call, emptied.
    pub fn take_captures(&mut self) -> Vec<LifeEvent> {
        std::mem::take(&mut self.captures)
    }

    /// The births since the last call, emptied.
    pub fn take_births(&mut self) -> Vec<LifeEvent> {
        std::mem::take(&mut self.births)
    }
}

/// Captures as columns: `events.csv`'s (`child` and `child_type` −1 where no child was placed;
/// `mutations` a list of strings, each the child's mutations joined by spaces).
pub fn capture_columns<'py>(py: Python<'py>, events: &[LifeEvent]) -> PyResult<Bound<'py, PyDict>> {
    let mut c = Columns::new(py);
    c.put("step", events.iter().map(|e| e.step).collect::<Vec<u64>>())?;
    c.put("time", events.iter().map(|e| e.time).collect::<Vec<f64>>())?;
    c.put(
        "predator",
        events.iter().map(|e| e.predator).collect::<Vec<u64>>(),
    )?;
    c.put(
        "predator_type",
        events
            .iter()
            .map(|e| e.predator_type as i64)
            .collect::<Vec<i64>>(),
    )?;
    c.put("prey", events.iter().map(|e| e.prey).collect::<Vec<u64>>())?;
    c.put(
        "prey_type",
        events
            .iter()
            .map(|e| e.prey_type as i64)
            .collect::<Vec<i64>>(),
    )?;
    c.put(
        "child",
        events
            .iter()
            .map(|e| e.child.map_or(-1, |(i, _)| i as i64))
            .collect::<Vec<i64>>(),
    )?;
    c.put(
        "child_type",
        events
            .iter()
            .map(|e| e.child.map_or(-1, |(_, t)| t as i64))
            .collect::<Vec<i64>>(),
    )?;
    c.put_any(
        "mutations",
        events
            .iter()
            .map(|e| e.mutations.join(" "))
            .collect::<Vec<String>>(),
    )?;
    Ok(c.finish())
}

/// Captures as a list of dicts, one per capture (`child` and `child_type` None where no child
/// was placed; `mutations` a list of strings).
pub fn capture_records<'py>(py: Python<'py>, events: &[LifeEvent]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for e in events {
        let d = PyDict::new(py);
        d.set_item("step", e.step)?;
        d.set_item("time", e.time)?;
        d.set_item("predator", e.predator)?;
        d.set_item("predator_type", e.predator_type)?;
        d.set_item("prey", e.prey)?;
        d.set_item("prey_type", e.prey_type)?;
        d.set_item("child", e.child.map(|(i, _)| i))?;
        d.set_item("child_type", e.child.map(|(_, t)| t))?;
        d.set_item("mutations", e.mutations.clone())?;
        list.append(d)?;
    }
    Ok(list)
}

/// Births as columns: the child, its type, its parent (the predator) and the parent's type,
/// the step and the mutations.
pub fn birth_columns<'py>(py: Python<'py>, events: &[LifeEvent]) -> PyResult<Bound<'py, PyDict>> {
    let (ids, types): (Vec<u64>, Vec<i64>) = events
        .iter()
        .filter_map(|e| e.child)
        .map(|(i, t)| (i, t as i64))
        .unzip();
    let mut c = Columns::new(py);
    c.put("step", events.iter().map(|e| e.step).collect::<Vec<u64>>())?;
    c.put("child", ids)?;
    c.put("child_type", types)?;
    c.put(
        "parent",
        events.iter().map(|e| e.predator).collect::<Vec<u64>>(),
    )?;
    c.put(
        "parent_type",
        events
            .iter()
            .map(|e| e.predator_type as i64)
            .collect::<Vec<i64>>(),
    )?;
    c.put_any(
        "mutations",
        events
            .iter()
            .map(|e| e.mutations.join(" "))
            .collect::<Vec<String>>(),
    )?;
    Ok(c.finish())
}
