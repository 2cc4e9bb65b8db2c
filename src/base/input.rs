//! Reading input files: only regular files are read. A FIFO would make a command wait forever
//! for a writer, and a device such as `/dev/zero` would be read until memory runs out; both,
//! and folders, are refused with one clear line instead.

use std::fs::File;
use std::path::Path;

use crate::base::error::{Error, Result};

/// Refuses `path` unless it is a regular file (symbolic links followed).
pub fn check_regular(path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) => Err(Error::input(
            path,
            None,
            format!(
                "is {}, not a regular file: give the path of a file",
                if m.is_dir() {
                    "a folder"
                } else {
                    "a FIFO, a socket or a device"
                }
            ),
        )),
        // Not there, or not readable: opening it says which.
        Err(_) => Ok(()),
    }
}

/// Opens a regular file for reading; `action` says what for in errors ("read the checkpoint").
pub fn open_file(path: &Path, action: &'static str) -> Result<File> {
    check_regular(path)?;
    File::open(path).map_err(|e| Error::io(path, action, e))
}

/// The text of a regular file; `action` says what for in errors.
pub fn read_text(path: &Path, action: &'static str) -> Result<String> {
    use std::io::Read;
    let mut text = String::new();
    open_file(path, action)?
        .read_to_string(&mut text)
        .map_err(|e| Error::io(path, action, e))?;
    Ok(text)
}
