//! `stickyfeet check`: reads scenario, creature, checkpoint and original-format files and says what is wrong.

use std::path::PathBuf;

use sticky_feet::base::error::{Error, Result};
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::io::population::LoadedScenario;

use crate::cli::count;

/// Checks every file, printing a line for each (the valid ones on standard output, the others'
/// errors on standard error); fails if any failed: with that error if one did, else with a
/// count (exit 2).
pub fn check(files: &[PathBuf]) -> Result<()> {
    let mut errors: Vec<Error> = files.iter().filter_map(|f| check_one(f).err()).collect();
    match errors.len() {
        0 => Ok(()),
        1 => Err(errors.remove(0)),
        n => {
            for e in &errors {
                eprintln!("error: {e}");
            }
            Err(Error::Usage(format!(
                "{n} of {} files failed the check",
                files.len()
            )))
        }
    }
}

pub fn check_one(file: &std::path::Path) -> Result<()> {
    if file.is_dir() {
        return check_run(file);
    }
    {
        let text = sticky_feet::base::input::read_text(file, "read")?;
        if text.contains("tournament:") && text.contains("contest:") {
            let r = sticky_feet::experiments::replication::Replication::load(file)?;
            let world = file
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(&r.world);
            let loaded = LoadedScenario::load(&world)?;
            println!(
                "{}: replication `{}` is valid: {} runs of {} steps of `{}`",
                file.display(),
                r.name,
                r.runs,
                r.steps.unwrap_or(loaded.scenario.steps),
                loaded.scenario.name
            );
        } else if text.contains("population") {
            let loaded = LoadedScenario::from_ron(&text, file)?;
            println!(
                "{}: scenario `{}` is valid: {} of {}, {} steps{}",
                file.display(),
                loaded.scenario.name,
                count(loaded.requested_population(), "creature", "creatures"),
                count(loaded.founding_types() as u64, "type", "types"),
                loaded.scenario.steps,
                if loaded.scenario.evolution.is_some() {
                    ", evolving"
                } else {
                    ""
                }
            );
        } else {
            let desc = CreatureDesc::from_ron(&text, file)?;
            println!(
                "{}: creature `{}` is valid: {}, {}, {}",
                file.display(),
                desc.name,
                count(desc.points.len() as u64, "point", "points"),
                count(desc.segments.len() as u64, "segment", "segments"),
                if desc.mouth.is_some() {
                    "mouth and heart"
                } else {
                    "heart, no mouth"
                }
            );
        }
    }
    Ok(())
}

/// A run folder: whole, or what is wrong and what to do ([`sticky_feet::io::audit`]).
fn check_run(dir: &std::path::Path) -> Result<()> {
    let audit = sticky_feet::io::audit::audit(dir)?;
    for line in &audit.fine {
        println!("{}: {line}", dir.display());
    }
    match audit.problems.len() {
        0 => {
            println!("{}: the run is whole", dir.display());
            Ok(())
        }
        n => {
            for p in &audit.problems[..n - 1] {
                eprintln!("error: {}: {p}", dir.display());
            }
            Err(Error::Usage(format!(
                "{}: {}",
                dir.display(),
                audit.problems[n - 1]
            )))
        }
    }
}
