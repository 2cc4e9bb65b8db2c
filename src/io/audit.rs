//! `stickyfeet check RUN_DIR`: whether a run folder is whole, and what to do when it is not.
//!
//! It reads, and writes nothing but its brief lock: the marker and `summary.json` (which run, finished or not),
//! every checkpoint (each must load and pass the checks a resume makes), every table against the
//! rows the last checkpoint records ([`crate::io::table`]: a finished run's tables hold at least
//! those rows, the census, events and positions exactly those), the census's last step against
//! the summary's, the temporary files a run leaves only while it runs, and whether another
//! command holds the folder ([`crate::io::lock`]).

use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::io::checkpoint::Checkpoint;
use crate::io::output::{MARKER, Marker, RUN_FILES, SUMMARY, partial_name};

/// What the check found.
#[derive(Debug, Default)]
pub struct Audit {
    /// Lines for people, each a finding that holds.
    pub fine: Vec<String>,
    /// Problems, each with what to do.
    pub problems: Vec<String>,
    /// The run finished (it has its summary).
    pub finished: bool,
}

/// The tables whose every row a checkpoint's record counts (the types and bodies tables also
/// get the rows of the types kept at the end, after the last record).
const EXACT: [&str; 6] = [
    "census.csv",
    "events.csv",
    "positions.csv",
    "energy.csv",
    "energy_events.csv",
    "mating.csv",
];

/// Rows of a table file (whole lines, the header not counted).
fn rows(path: &Path) -> Result<u64> {
    let header = u64::from(!path.to_string_lossy().ends_with(".jsonl.gz"));
    let mut n = 0u64;
    for line in crate::io::table::whole_lines(path)? {
        line.map_err(|e| Error::io(path, "read", e))?;
        n += 1;
    }
    Ok(n.saturating_sub(header))
}

/// The checkpoints of a run folder, by step.
pub fn checkpoints(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut found: Vec<(u64, PathBuf)> = std::fs::read_dir(dir.join("checkpoints"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let step = name
                .strip_prefix("step_")?
                .strip_suffix(".json")?
                .parse()
                .ok()?;
            Some((step, e.path()))
        })
        .collect();
    found.sort();
    found
}

/// Checks the run folder `dir`.
pub fn audit(dir: &Path) -> Result<Audit> {
    if !dir.is_dir() {
        return Err(Error::Usage(format!("{}: is not a folder", dir.display())));
    }
    if Marker::read(dir).is_none() && !dir.join(SUMMARY).is_file() {
        return Err(Error::Usage(format!(
            "{}: holds no run ({MARKER} or {SUMMARY}): give the folder a `stickyfeet run` wrote",
            dir.display()
        )));
    }
    let mut a = Audit::default();
    match crate::io::lock::FolderLock::acquire(dir) {
        Ok(lock) => lock.release()?,
        Err(e) => a.problems.push(format!("{e}")),
    }
    let summary_steps = read_summary_steps(dir)?;
    a.finished = summary_steps.is_some();
    match summary_steps {
        Some(steps) => a.fine.push(format!("finished at step {steps} ({SUMMARY})")),
        None => a.fine.push("unfinished: no summary.json yet".into()),
    }

    // Checkpoints: each loads; the last one that loads carries the tables' record.
    let mut last: Option<(u64, PathBuf, Checkpoint)> = None;
    let all = checkpoints(dir);
    for (step, path) in &all {
        match Checkpoint::load(path) {
            Ok(cp) => last = Some((*step, path.clone(), cp)),
            Err(e) => a.problems.push(format!(
                "{e}: this checkpoint cannot be resumed from; remove it (`rm {}`) and resume from an earlier one",
                path.display()
            )),
        }
    }
    a.fine.push(format!("{} checkpoints", all.len()));
    let Some((step, cp_path, cp)) = last else {
        a.problems.push(format!(
            "{}: no checkpoint loads, so the run cannot be resumed: start it again with --force",
            dir.display()
        ));
        return Ok(a);
    };
    if let Some(steps) = summary_steps
        && steps != step
    {
        a.problems.push(format!(
            "{SUMMARY} says step {steps} but the last checkpoint is at step {step}: the folder mixes two states of the run; start it again with --force"
        ));
    }

    // Tables against the record.
    let record = cp.tables.clone().unwrap_or_default();
    if record.is_empty() {
        a.fine.push(format!(
            "{}: written by a version that recorded no row counts; tables checked for leftovers only",
            cp_path.display()
        ));
    }
    let mut resumable = true;
    for (name, &want) in &record {
        let file = dir.join(name);
        let copies = [file.clone(), partial_name(&file)];
        let mut held = 0;
        for c in copies.iter().filter(|c| c.is_file()) {
            held = held.max(rows(c)?);
        }
        let finished_table = file.is_file();
        if a.finished && !finished_table {
            a.problems.push(format!(
                "{name}: missing from a finished run: resume from {} to write it again",
                cp_path.display()
            ));
        } else if held < want {
            resumable = false;
            a.problems.push(format!(
                "{name}: holds {held} of the {want} rows recorded at step {step}: rows were lost; resume from an earlier checkpoint that is whole, or start the run again with --force"
            ));
        } else if a.finished && EXACT.contains(&name.as_str()) && held != want {
            a.problems.push(format!(
                "{name}: holds {held} rows, but the run wrote {want}: it was changed after the run; start the run again with --force"
            ));
        } else {
            a.fine.push(format!("{name}: {held} rows"));
        }
    }
    // The census's last step is the summary's, to a census interval.
    if let Some(steps) = summary_steps
        && dir.join("census.csv").is_file()
    {
        let every = cp.scenario.output.census_every.unwrap_or(10_000).max(1);
        let want = steps / every * every;
        let last_row = crate::io::table::whole_lines(&dir.join("census.csv"))?
            .filter_map(|l| l.ok())
            .last()
            .and_then(|l| l.split(',').next().and_then(|s| s.parse::<u64>().ok()));
        if last_row != Some(want) {
            a.problems.push(format!(
                "census.csv: its last row is at step {}, not {want}: start the run again with --force",
                last_row.map_or("none".into(), |s| s.to_string())
            ));
        }
    }
    // Temporary files: expected while a run is unfinished, never after.
    let leftovers: Vec<String> = RUN_FILES
        .iter()
        .flat_map(|f| crate::io::output::temporary_forms(&dir.join(f)))
        .chain([dir.join(".run.partial"), dir.join(".run.old")])
        .filter(|p| p.symlink_metadata().is_ok())
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    if a.finished && !leftovers.is_empty() {
        a.problems.push(format!(
            "temporary files left in a finished run: {}; remove them",
            leftovers.join(", ")
        ));
    }
    if !a.finished && resumable {
        a.problems.push(format!(
            "the run is unfinished: resume it with `stickyfeet run --resume {}`",
            cp_path.display()
        ));
    }
    Ok(a)
}

fn read_summary_steps(dir: &Path) -> Result<Option<u64>> {
    let path = dir.join(SUMMARY);
    if !path.is_file() {
        return Ok(None);
    }
    let text = crate::base::input::read_text(&path, "read the summary")?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::input(&path, Some((e.line(), e.column())), e.to_string()))?;
    Ok(Some(v["steps"].as_u64().ok_or_else(|| {
        Error::input(&path, None, "has no `steps`: it is not a run's summary")
    })?))
}
