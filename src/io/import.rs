//! `stickyfeet import` and `stickyfeet export`: between the original program's creature files
//! ([`crate::io::original`]) and this project's creature files, scenarios, runs and checkpoints.

use std::path::Path;

use crate::base::error::{Error, Result};
use crate::io::checkpoint::Checkpoint;
use crate::io::original::{OriginalCreature, OriginalFile};
use crate::io::population::LoadedScenario;

/// Writes `original` as `out/creatures/<name>.ron` (one per creature) and `out/scenario.ron`,
/// which recreates the world. Everything is written into a staging folder beside `out` that is
/// put in place only once the scenario loads back; on any error nothing is left. An existing
/// `out` is replaced only with `overwrite`, only if this program wrote it (an import: its
/// marker), and never the current folder, a parent of it or of `source`. Returns a line saying
/// what was written.
pub fn write_import(
    original: &OriginalFile,
    source: &Path,
    out: &Path,
    overwrite: bool,
) -> Result<String> {
    // Two imports into one folder would share its staging folder.
    let _lock = crate::io::lock::FolderLock::beside(out)?;
    if out.exists() {
        if !overwrite {
            return Err(Error::Usage(format!(
                "{}: already exists; choose another --out or pass --force to replace it",
                out.display()
            )));
        }
        crate::io::output::check_replaceable(out, &[source])?;
        if !out.is_dir() || !is_import(out) {
            return Err(Error::Usage(format!(
                "{}: is not a folder that `stickyfeet import` wrote (no {} saying so): will not replace it; choose another --out",
                out.display(),
                crate::io::output::MARKER
            )));
        }
    }
    // Beside `out` by its real name, so that `--out some/dir/` and relative names work alike.
    let target = match out.canonicalize() {
        Ok(real) => real,
        Err(_) => out.to_path_buf(),
    };
    let staging = crate::io::output::Staging::beside(&target)?;
    let summary = write_into(original, source, staging.folder())?;
    // The scenario must load back before it is put in place; an error names `out`, not the
    // staging folder.
    LoadedScenario::load(&staging.folder().join("scenario.ron"))
        .map_err(|e| e.moved(staging.folder(), out))?;
    crate::io::output::Marker::new("import").write(staging.folder())?;
    staging.commit()?;
    Ok(summary)
}

/// Whether `dir` holds an import: its marker says so, or (written before the marker) it holds
/// only `scenario.ron`, written by import, and `creatures/`.
fn is_import(dir: &Path) -> bool {
    if let Some(m) = crate::io::output::Marker::read(dir) {
        return m.kind == "import";
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let scenario = std::fs::read_to_string(dir.join("scenario.ron")).unwrap_or_default();
    names
        .iter()
        .all(|n| n == "scenario.ron" || n == "creatures")
        && scenario.starts_with("// Imported from")
        && scenario.contains("by `stickyfeet import`")
}

fn write_into(original: &OriginalFile, source: &Path, dir: &Path) -> Result<String> {
    let creatures = dir.join("creatures");
    std::fs::create_dir_all(&creatures)
        .map_err(|e| Error::io(&creatures, "create the output folder", e))?;
    let mut used = std::collections::BTreeSet::new();
    let mut entries = String::new();
    for (c, mut body) in original.bodies() {
        let mut name = body.name.clone();
        let mut k = 1;
        while !used.insert(name.clone()) {
            k += 1;
            name = format!("{}-{k}", body.name);
        }
        body.name = name.clone();
        std::fs::write(creatures.join(format!("{name}.ron")), body.to_ron())
            .map_err(|e| Error::io(&creatures, "write a creature file", e))?;
        entries.push_str(&format!(
            "        (creature: \"creatures/{name}.ron\", species: \"s{}\", placement: AsAuthored),\n",
            c.species
        ));
    }
    let mut species: Vec<i64> = original.creatures.iter().map(|c| c.species).collect();
    species.sort_unstable();
    species.dedup();
    let (w, h) = (original.world_width, original.world_height());
    let scenario = format!(
        "// Imported from {} (counter {}) by `stickyfeet import`: {} creatures of {} species,\n\
         // each where it was and as far into its cycles (phases moved on by the file's time).\n\
         // The world is the original's: width {w}, height width·3/4.\n\
         // Under the original program's rules (preset Original); write `preset: Paper` for the paper's.\n\
         (\n    name: \"{}\",\n    seed: {},\n    steps: 100000,\n    world: (width: {w:?}, height: {h:?}),\n    preset: Original,\n    evolution: (),\n    population: [\n{entries}    ],\n)\n",
        source.display(),
        original.counter,
        original.creatures.len(),
        species.len(),
        scenario_name(source),
        original.world_seed.max(0),
    );
    std::fs::write(dir.join("scenario.ron"), scenario)
        .map_err(|e| Error::io(dir, "write the scenario", e))?;
    Ok(format!(
        "{}: {} creatures of {} species, world {w} × {h}",
        source.display(),
        original.creatures.len(),
        species.len()
    ))
}

/// The imported scenario's name: the source file's stem, with what a name may not hold
/// ([`crate::base::bounds::name_problem`]: separators, control characters) made `_`.
fn scenario_name(source: &Path) -> String {
    let stem = source
        .file_stem()
        .map_or_else(|| "import".into(), |s| s.to_string_lossy().into_owned());
    let clean: String = stem
        .chars()
        .map(|c| {
            if c == '/' || c == '\\' || c == '"' || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if crate::base::bounds::name_problem(&clean).is_some() {
        "import".into()
    } else {
        clean
    }
}

/// The original-format file for a checkpoint (its creatures as they are) or a run folder (one
/// creature per type alive at the end, at rest). The second value warns of what the format
/// cannot hold.
pub fn export_original(path: &Path) -> Result<(OriginalFile, Option<String>)> {
    if path.is_dir() {
        let types = crate::io::history::load_types(path)?;
        let creatures: Vec<OriginalCreature> = types
            .into_iter()
            .filter(|(_, t)| t.alive > 0)
            .filter_map(|(index, t)| Some((index, t.description?)))
            .enumerate()
            .map(|(i, (index, body))| OriginalCreature {
                line: 0,
                species: index as i64,
                individual: i as i64,
                body,
                dropped_mouth: false,
            })
            .collect();
        let file = OriginalFile {
            counter: 0,
            time: 0.0,
            dt: 0.1,
            world_width: 70.0,
            birth_count: creatures.len() as u64,
            species_count: creatures
                .iter()
                .map(|c| c.species as u64 + 1)
                .max()
                .unwrap_or(0),
            world_seed: 0,
            creatures,
        };
        refuse_hinges(path, &file, "type", |c| c.species)?;
        return Ok((file, None));
    }
    let cp = Checkpoint::load(path)?;
    let s = &cp.scenario;
    let creatures = cp
        .creatures
        .iter()
        .map(|c| OriginalCreature {
            line: 0,
            species: c.species as i64,
            individual: c.id as i64,
            body: c.describe(&s.physics, &s.world),
            dropped_mouth: false,
        })
        .collect();
    let warning = (s.world.height != s.world.width * 0.75).then(|| {
        format!(
            "the world is {} × {}; the original reads only the width and makes the height {}",
            s.world.width,
            s.world.height,
            s.world.width * 0.75
        )
    });
    let file = OriginalFile {
        counter: cp.step,
        time: cp.step as f64 * s.physics.dt,
        dt: s.physics.dt,
        world_width: s.world.width,
        birth_count: cp.next_id,
        species_count: u64::from(
            cp.type_count
                .unwrap_or(cp.types.keys().next_back().map_or(0, |&i| i + 1)),
        ),
        world_seed: (s.seed % (i64::MAX as u64)) as i64,
        creatures,
    };
    refuse_hinges(path, &file, "creature", |c| c.individual)?;
    Ok((file, warning))
}

/// The original program has no torsional springs: a body with hinges cannot be written in its
/// format (dropping them would change how the body moves). The error names the first such
/// creature as `what` and its `id`.
fn refuse_hinges(
    path: &Path,
    file: &OriginalFile,
    what: &str,
    id: fn(&OriginalCreature) -> i64,
) -> Result<()> {
    let Some(c) = file.creatures.iter().find(|c| !c.body.hinges.is_empty()) else {
        return Ok(());
    };
    let id = id(c);
    Err(crate::base::error::Error::input(
        path,
        None,
        format!(
            "{what} {id} has {} torsional spring(s) (`hinges`), which the original program's format cannot hold: nothing was written; export a world without hinges",
            c.body.hinges.len()
        ),
    ))
}
