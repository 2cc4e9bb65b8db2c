//! One writer per folder: every command that writes a run folder (run, resume, a batch's runs,
//! a replication's units, import) holds a lock on it while it writes, so that two commands
//! started at once on one folder cannot both write it. The second is refused at once with a
//! line naming the holder.
//!
//! The lock is the operating system's (`flock`, through [`File::try_lock`]) on the file
//! [`LOCK`] in the folder: it goes with the process that holds it, however that process ends,
//! so a lock left by a killed command is simply taken over. The file also says who holds it
//! (process, host, command, since when), for the message. It is removed when the command is
//! done.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};

/// The lock file in a folder being written.
pub const LOCK: &str = ".stickyfeet.lock";

/// A held lock on a folder; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    file: Option<File>,
    /// The folder was made for this command: removed again if nothing else was written there.
    made: Option<PathBuf>,
}

impl FolderLock {
    /// Locks `dir` (made if it is not there), or says who holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock> {
        let made = (!dir.exists()).then(|| dir.to_path_buf());
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the output folder", e))?;
        Self::take(dir, dir.join(LOCK), made, false)
    }

    /// As [`FolderLock::acquire`], waiting for a holder to be done instead of refusing: for a
    /// short write that several commands make in turn (a batch's shards each writing
    /// `batch.csv` as they end).
    pub fn wait(dir: &Path) -> Result<FolderLock> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the output folder", e))?;
        Self::take(dir, dir.join(LOCK), None, true)
    }

    /// Locks a folder that is written aside and put in place whole (an import's): the lock is
    /// the file `.NAME.lock` beside it, in its parent folder.
    pub fn beside(dir: &Path) -> Result<FolderLock> {
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = dir
            .file_name()
            .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
        std::fs::create_dir_all(&parent)
            .map_err(|e| Error::io(&parent, "create the output folder", e))?;
        Self::take(dir, parent.join(format!(".{name}.lock")), None, false)
    }

    fn take(dir: &Path, path: PathBuf, made: Option<PathBuf>, block: bool) -> Result<FolderLock> {
        // A holder that is done removes the file after we opened it: then we hold the lock of a
        // file no longer there, and open it again.
        for _ in 0..8 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| Error::io(&path, "create the lock", e))?;
            let locked = if block {
                file.lock().map_err(std::fs::TryLockError::Error)
            } else {
                file.try_lock()
            };
            match locked {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = file.read_to_string(&mut holder);
                    return Err(Error::Usage(format!(
                        "{}: another stickyfeet command is writing this folder ({}); wait for it to end, or stop it, then run this again",
                        dir.display(),
                        describe(&holder)
                    )));
                }
                Err(std::fs::TryLockError::Error(e)) => {
                    return Err(Error::io(&path, "lock", e));
                }
            }
            if !same_file(&file, &path) {
                continue;
            }
            let about = holder_line();
            file.set_len(0)
                .and_then(|_| file.write_all(about.as_bytes()))
                .and_then(|_| file.flush())
                .map_err(|e| Error::io(&path, "write the lock", e))?;
            return Ok(FolderLock {
                path,
                file: Some(file),
                made,
            });
        }
        Err(Error::Usage(format!(
            "{}: the folder's lock keeps changing hands; another command is starting and ending here: try again",
            dir.display()
        )))
    }

    /// Releases the lock and removes its file.
    pub fn release(mut self) -> Result<()> {
        self.unlock()
    }

    fn unlock(&mut self) -> Result<()> {
        let Some(file) = self.file.take() else {
            return Ok(());
        };
        // Removed while held, so that no one takes the lock of a file about to go.
        let removed = std::fs::remove_file(&self.path);
        drop(file);
        if let Some(dir) = self.made.take() {
            // Nothing was written: the folder this command made goes too.
            let _ = std::fs::remove_dir(dir);
        }
        removed.map_err(|e| Error::io(&self.path, "remove the lock", e))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = self.unlock();
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Who holds the lock: process, host, command, since when (one JSON line).
fn holder_line() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "?".into());
    let command: Vec<String> = std::env::args()
        .map(|a| crate::base::error::printable(&a).into_owned())
        .collect();
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    serde_json::json!({
        "pid": std::process::id(),
        "host": host,
        "command": command.join(" "),
        "since": since,
    })
    .to_string()
}

/// The holder, for people: `pid 123 on host h, since 2026-12-25 14:03:12 UTC: stickyfeet run …`.
fn describe(holder: &str) -> String {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(holder) else {
        return "its holder did not say who it is".into();
    };
    let since = v["since"].as_u64().map_or("?".into(), utc);
    format!(
        "pid {} on host {}, since {since}: {}",
        v["pid"].as_u64().map_or("?".into(), |p| p.to_string()),
        v["host"].as_str().unwrap_or("?"),
        v["command"].as_str().unwrap_or("?")
    )
}

/// Seconds since 1970 as `YYYY-MM-DD HH:MM:SS UTC` (the civil calendar from days, after
/// Howard Hinnant's algorithm).
fn utc(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let rest = seconds % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rest / 3600,
        rest % 3600 / 60,
        rest % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc(1_798_195_385), "2026-12-25 10:43:05 UTC");
    }

    #[test]
    fn a_second_lock_is_refused_and_a_released_one_taken() {
        let dir = tempfile::tempdir().expect("temp dir");
        let first = FolderLock::acquire(dir.path()).expect("first");
        let second = FolderLock::acquire(dir.path()).expect_err("second");
        assert!(
            second
                .to_string()
                .contains(&format!("pid {}", std::process::id())),
            "{second}"
        );
        first.release().expect("release");
        assert!(!dir.path().join(LOCK).exists());
        FolderLock::acquire(dir.path()).expect("taken after release");
    }
}
