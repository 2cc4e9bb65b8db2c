//! Writing output files safely (the files themselves are listed in [`crate::run`]).
//!
//! Every file is written under a temporary name in the output folder and renamed into place when
//! complete, so a folder never holds a half-written file under its final name.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Name of the summary in an output folder.
pub const SUMMARY: &str = "summary.json";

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

/// The temporary name a file is written under before it is renamed into place.
pub fn partial_name(path: &Path) -> PathBuf {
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
