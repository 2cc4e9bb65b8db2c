//! What a run writes: `summary.json` and, on request, `positions.csv`.
//!
//! Every file is written under a temporary name in the output folder and renamed into place when
//! complete, so a folder never holds a half-written file under its final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::headless::{CreatureReport, Simulation};

/// Name of the summary in an output folder.
pub const SUMMARY: &str = "summary.json";
/// Name of the sampled positions in an output folder.
pub const POSITIONS: &str = "positions.csv";

/// Creates `dir` for a new run. Refuses a folder that already holds a run unless `overwrite`.
pub fn prepare_out_dir(dir: &Path, overwrite: bool) -> Result<()> {
    if dir.join(SUMMARY).exists() && !overwrite {
        return Err(Error::Usage(format!(
            "{}: already holds a run ({SUMMARY}); choose another --out or pass --force to replace it",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the output folder", e))
}

fn partial_name(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = partial_name(path);
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, "write", e)
    })
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Version of this program.
    pub version: &'static str,
    /// The scenario's name and file.
    pub scenario: String,
    pub scenario_file: String,
    pub seed: u64,
    /// Steps run.
    pub steps: u64,
    pub dt: f64,
    pub integrator: &'static str,
    /// Stages that ran, in step order.
    pub stages: Vec<&'static str>,
    pub wall_seconds: f64,
    pub steps_per_second: f64,
    /// Creatures alive at the end.
    pub population: usize,
    /// Creatures the initial placement could not fit.
    pub placement_failures: u64,
    /// [`Simulation::state_hash`] of the final state, as 16 hex digits.
    pub state_hash: String,
    pub creatures: Vec<CreatureReport>,
}

/// Streams sampled point positions to `positions.csv`:
/// `step,creature,type,point,x,y,friction`, one row per point per sample.
pub struct PositionRecorder {
    path: PathBuf,
    tmp: PathBuf,
    out: BufWriter<File>,
}

impl PositionRecorder {
    /// Starts `dir/positions.csv` (under a temporary name until [`PositionRecorder::finish`]).
    pub fn create(dir: &Path) -> Result<Self> {
        let path = dir.join(POSITIONS);
        let tmp = partial_name(&path);
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, "create", e))?;
        let mut out = BufWriter::new(file);
        writeln!(out, "step,creature,type,point,x,y,friction")
            .map_err(|e| Error::io(&tmp, "write", e))?;
        Ok(PositionRecorder { path, tmp, out })
    }

    /// Appends one sample of every point of `sim`.
    pub fn record(&mut self, sim: &mut Simulation) -> Result<()> {
        let step = sim.steps_done();
        for (e, c) in sim.creatures() {
            for p in sim.points_of(e) {
                writeln!(
                    self.out,
                    "{step},{},{},{},{},{},{}",
                    c.id, c.species, p.index, p.position.x, p.position.y, p.friction
                )
                .map_err(|e| Error::io(&self.tmp, "write", e))?;
            }
        }
        Ok(())
    }

    /// Flushes and renames the file into place.
    pub fn finish(mut self) -> Result<()> {
        self.out
            .flush()
            .map_err(|e| Error::io(&self.tmp, "write", e))?;
        self.out
            .get_ref()
            .sync_all()
            .map_err(|e| Error::io(&self.tmp, "write", e))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, "write", e))
    }
}
