//! The entry points of the fuzz targets (`fuzz/fuzz_targets/*.rs`) and of their smoke test
//! (`tests/fuzz_corpus.rs`): one function per reader, taking any bytes. None of them may panic,
//! hang or allocate without a bound, whatever the bytes; each panics only when a reader broke a
//! promise (it accepted something it should not have, or what it accepted does not read back).
//! Each returns whether the reader accepted the input.
//!
//! Inputs that are not UTF-8 are not read (every reader takes text). Paths are fixed, so a run
//! is deterministic: a scenario or replication file is read as if it lay in the repository's
//! `scenarios/` folder, so the creature paths of the seed corpus (`../assets/creatures/…`)
//! resolve; nothing is ever written.

use std::path::{Path, PathBuf};

use crate::body::creature::CreatureDesc;
use crate::experiments::replication::Replication;
use crate::io::checkpoint::Checkpoint;
use crate::io::original::OriginalFile;
use crate::io::population::LoadedScenario;

/// Steps a restored checkpoint is stepped on (where a bad checkpoint bites).
pub const CHECKPOINT_STEPS: u64 = 3;

/// The folder a fuzzed scenario or replication file is read from (the repository's
/// `scenarios/`).
pub fn scenario_folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A creature file: `CreatureDesc::from_ron`. An accepted body is valid, and its RON reads back
/// to the same body.
pub fn creature(data: &[u8]) -> bool {
    let Some(text) = text(data) else {
        return false;
    };
    let path = Path::new("fuzz/creature.ron");
    let Ok(desc) = CreatureDesc::from_ron(text, path) else {
        return false;
    };
    if let Err(e) = desc.validate() {
        panic!("an accepted body is invalid: {e}");
    }
    let again = CreatureDesc::from_ron(&desc.to_ron(), path)
        .unwrap_or_else(|e| panic!("an accepted body does not read back: {e}"));
    assert_eq!(again.points.len(), desc.points.len());
    assert_eq!(again.segments.len(), desc.segments.len());
    true
}

/// A scenario file: `LoadedScenario::from_ron`, read as `scenarios/fuzz.ron`. An accepted
/// scenario has at least one group, each of a valid body.
pub fn scenario(data: &[u8]) -> bool {
    let Some(text) = text(data) else {
        return false;
    };
    let Ok(loaded) = LoadedScenario::from_ron(text, &scenario_folder().join("fuzz.ron")) else {
        return false;
    };
    assert!(
        !loaded.groups.is_empty(),
        "an accepted scenario has no group"
    );
    for g in &loaded.groups {
        if let Err(e) = g.desc.validate() {
            panic!("an accepted scenario's body is invalid: {e}");
        }
    }
    let _ = (loaded.requested_population(), loaded.founding_types());
    true
}

/// A file of the original program: `OriginalFile::recognise`, then `parse_with` (the first
/// byte, odd or even, picks `drop_mouth_on_heart`). An accepted file's bodies are valid, and
/// what it writes reads back with as many creatures.
pub fn original(data: &[u8]) -> bool {
    let Some(text) = text(data) else {
        return false;
    };
    let _ = OriginalFile::recognise(text);
    let drop_mouth = data.first().is_some_and(|b| b % 2 == 1);
    let Ok(file) = OriginalFile::parse_with(text, Path::new("fuzz.txt"), drop_mouth) else {
        return false;
    };
    for (c, body) in file.bodies() {
        if let Err(e) = body.validate() {
            panic!("the body of line {} is invalid: {e}", c.line);
        }
    }
    let again = OriginalFile::parse_with(&file.write(), Path::new("again.txt"), drop_mouth)
        .unwrap_or_else(|e| panic!("what an accepted file writes does not read back: {e}"));
    assert_eq!(again.creatures.len(), file.creatures.len());
    true
}

/// A checkpoint: `Checkpoint::from_json`; an accepted one is restored and stepped
/// [`CHECKPOINT_STEPS`] steps.
pub fn checkpoint(data: &[u8]) -> bool {
    let Some(text) = text(data) else {
        return false;
    };
    let Ok(cp) = Checkpoint::from_json(text, Path::new("fuzz.json")) else {
        return false;
    };
    // What loads has been validated: every type's body is one a scenario would take (the
    // fuzzer found children born from bodies that were not: fuzz/artifacts-found/checkpoint/).
    let torus = cp.scenario.world;
    for t in cp.types.values() {
        assert!(
            t.description.as_ref().is_none_or(
                |d| d.validate().is_ok() && crate::io::scenario::check_fits(d, &torus).is_ok()
            ),
            "an accepted checkpoint holds a type whose body a scenario refuses"
        );
    }
    let mut sim = cp.restore();
    let _ = sim.try_step(CHECKPOINT_STEPS);
    let _ = sim.state_hash();
    true
}

/// A replication file: `Replication::from_ron`, read as `scenarios/fuzz.ron`.
pub fn replication(data: &[u8]) -> bool {
    let Some(text) = text(data) else {
        return false;
    };
    Replication::from_ron(text, &scenario_folder().join("fuzz.ron")).is_ok()
}

/// An entry point: any bytes in, whether the reader accepted them out.
pub type Target = fn(&[u8]) -> bool;

/// The targets by name (as in `fuzz/fuzz_targets/` and `fuzz/corpus/`).
pub const TARGETS: [(&str, Target); 5] = [
    ("scenario", scenario),
    ("creature", creature),
    ("original", original),
    ("checkpoint", checkpoint),
    ("replication", replication),
];
