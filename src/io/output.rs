//! Writing output files and folders safely (the files of a run are listed in [`crate::sim::run`]).
//!
//! Three promises, each tested in `tests/safety.rs`:
//! - A folder never holds a half-written file under its final name: every file is written under
//!   a temporary name ([`partial_name`]) and renamed into place when complete, and a write that
//!   fails removes its temporary file.
//! - A folder is only ever replaced (`--force`) if this program wrote it (it holds the
//!   [`MARKER`] file, or a run's `summary.json`), and never the current folder, one of its
//!   parents, or a folder that holds an input.
//! - What is replaced stays whole until its replacement is complete: the new output is written
//!   aside and swapped in at the end ([`Staging`]).

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};

/// Name of the summary in a run folder.
pub const SUMMARY: &str = "summary.json";

/// The file that marks a folder as written by this program, and says what it holds.
pub const MARKER: &str = ".stickyfeet.json";

/// What [`MARKER`] holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Marker {
    /// Always `stickyfeet`.
    pub written_by: String,
    /// `run`, `import`, …
    pub kind: String,
    /// For a run: its identity ([`crate::sim::run::run_identity`]): the scenario as run (steps and
    /// output options left out) and its seed, hashed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<String>,
    /// For a run: the scenario's name and seed, for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl Marker {
    pub fn new(kind: &str) -> Marker {
        Marker {
            written_by: "stickyfeet".into(),
            kind: kind.into(),
            run: None,
            scenario: None,
            seed: None,
        }
    }

    /// Writes the marker into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_vec_pretty(self)
            .map_err(|e| Error::Usage(format!("cannot encode {MARKER}: {e}")))?;
        write_atomic(&dir.join(MARKER), &json)
    }

    /// The marker of `dir`, if it has a readable one.
    pub fn read(dir: &Path) -> Option<Marker> {
        let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
        serde_json::from_str::<Marker>(&text)
            .ok()
            .filter(|m| m.written_by == "stickyfeet")
    }
}

/// Whether `dir` was written by this program: it has a [`MARKER`], or a run's `summary.json`
/// (runs of versions before the marker).
pub fn written_by_us(dir: &Path) -> bool {
    Marker::read(dir).is_some() || dir.join(SUMMARY).is_file()
}

/// Refuses to replace `dir` if it is the filesystem's root, the current folder or one of its
/// parents, or holds one of `inputs` (at any depth): replacing it would delete what the command
/// runs from or reads.
pub fn check_replaceable(dir: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(target) = dir.canonicalize() else {
        return Ok(()); // not there: nothing to replace
    };
    let refuse = |why: String| {
        Err(Error::Usage(format!(
            "{}: will not replace this folder: {why}; name a new folder with --out",
            dir.display()
        )))
    };
    if target.parent().is_none() {
        return refuse("it is the root of the filesystem".into());
    }
    if let Ok(cwd) = std::env::current_dir().and_then(|c| c.canonicalize())
        && cwd.starts_with(&target)
    {
        return refuse(if cwd == target {
            "it is the current folder".into()
        } else {
            "it holds the current folder".into()
        });
    }
    for input in inputs {
        if let Ok(input) = input.canonicalize()
            && input.starts_with(&target)
        {
            return refuse(format!("it holds the input {}", input.display()));
        }
    }
    Ok(())
}

/// Refuses a run folder that no run may be written into, before anything is written: the root
/// of the filesystem, and, when it would replace a run there (`overwrite`), the current folder
/// or one holding it (`cd RUN/checkpoints && stickyfeet run … --out .. --force`): the files
/// being replaced are where the command runs.
pub fn check_run_folder(dir: &Path, overwrite: bool) -> Result<()> {
    if let Ok(target) = dir.canonicalize()
        && target.parent().is_none()
    {
        return Err(Error::Usage(format!(
            "{}: is the root of the filesystem: a run is written into a folder of its own; name one with --out",
            dir.display()
        )));
    }
    if overwrite && !run_entries(dir, false).is_empty() {
        check_replaceable(dir, &[])?;
    }
    Ok(())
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

/// The forms a table's file takes on the way to its name, besides [`partial_name`]'s: what a
/// resume copies into (`.copy`), what the compression writes (`.zipping`), and what an earlier
/// version moved aside while it resumed (`.resume`). Replacing a run removes them with it.
pub fn temporary_forms(path: &Path) -> [PathBuf; 4] {
    let tmp = partial_name(path);
    [
        tmp.with_extension("copy"),
        tmp.with_extension("zipping"),
        tmp.with_extension("resume"),
        tmp,
    ]
}

/// Writes `bytes` to `path` through a temporary file and a rename; a failed write leaves no
/// temporary file behind.
///
/// Only a regular file is ever replaced by the rename: a device, a FIFO or a socket
/// (`--out /dev/null`, `/dev/stdout`, a pipe a reader waits on) is written to as it is, and a
/// symbolic link is followed, so that the file it names is replaced and the link stays.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Ok(link) = path.symlink_metadata() {
        if link.file_type().is_symlink() {
            let target = path
                .canonicalize()
                .map_err(|e| Error::io(path, "follow the link", e))?;
            return write_atomic(&target, bytes);
        }
        if !link.is_file() && !link.is_dir() {
            return std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .and_then(|mut f| f.write_all(bytes))
                .map_err(|e| Error::io(path, "write", e));
        }
    }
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

/// Refuses an output file that is one of the inputs (`export cp.json --out cp.json`), or one of
/// the files of a run folder (`export RUN --out RUN/summary.json`, a table, a checkpoint):
/// writing it would make the run unreadable. A new name in a run folder, a picture included,
/// is fine.
pub fn check_output_file(out: &Path, inputs: &[&Path]) -> Result<()> {
    check_not_input(out, inputs)?;
    let Some(name) = out.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(());
    };
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let own = |dir: &Path| {
        RUN_FILES.iter().any(|f| {
            let file = dir.join(f);
            *f == name
                || temporary_forms(&file)
                    .iter()
                    .any(|t| t.file_name().is_some_and(|n| n.to_string_lossy() == name))
        })
    };
    let run = if parent.file_name().is_some_and(|n| n == "checkpoints") {
        // Any file in a run's checkpoint folder.
        parent.parent().map(Path::to_path_buf)
    } else {
        Some(parent.clone()).filter(|d| own(d))
    };
    if let Some(run) = run.filter(|d| written_by_us(d)) {
        return Err(Error::Usage(format!(
            "{}: is one of the files of the run in {}; writing it would spoil the run: name a file outside it, or a new name",
            out.display(),
            run.display()
        )));
    }
    Ok(())
}

/// Refuses an output file that is one of the inputs (`export cp.json --out cp.json`).
pub fn check_not_input(out: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(target) = out.canonicalize() else {
        return Ok(());
    };
    for input in inputs {
        if input.canonicalize().is_ok_and(|i| i == target) {
            return Err(Error::Usage(format!(
                "{}: is the input file; name another output file",
                out.display()
            )));
        }
    }
    Ok(())
}

/// Makes `folder` a new, empty folder. One left there is what a run of this program that was
/// killed wrote aside (a staging folder, or a replaced run moved aside): it was never put in
/// place, or was already replaced, so it is cleared.
fn empty_folder(folder: &Path) -> Result<()> {
    if folder.exists() {
        std::fs::remove_dir_all(folder)
            .map_err(|e| Error::io(folder, "clear the staging folder", e))?;
    }
    std::fs::create_dir_all(folder).map_err(|e| Error::io(folder, "create the staging folder", e))
}

/// Output written aside, to be put in place of `target` when complete.
///
/// [`Staging::folder`] is a fresh sibling folder of `target` (`.NAME.partial`) to fill;
/// [`Staging::commit`] puts it in place of `target`, which stays whole until then:
/// `target` is renamed aside, the new folder renamed to `target`, and only then is the old one
/// deleted. Dropping a staging that was not committed deletes what was written aside.
pub struct Staging {
    target: PathBuf,
    folder: PathBuf,
    committed: bool,
}

impl Staging {
    /// A new, empty folder beside `target`. `target` must not be `.`, `..` or end in them (check
    /// with [`check_replaceable`] first, which canonicalizes).
    pub fn beside(target: &Path) -> Result<Staging> {
        let name = target
            .file_name()
            .filter(|n| *n != "." && *n != "..")
            .ok_or_else(|| {
                Error::Usage(format!(
                    "{}: name the output folder by its name, not `.` or `..`",
                    target.display()
                ))
            })?;
        let mut hidden = std::ffi::OsString::from(".");
        hidden.push(name);
        hidden.push(".partial");
        let folder = target.with_file_name(hidden);
        empty_folder(&folder)?;
        Ok(Staging {
            target: target.to_path_buf(),
            folder,
            committed: false,
        })
    }

    /// The folder to write into.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// Puts the staged folder in place of the target (which may not exist).
    pub fn commit(mut self) -> Result<()> {
        let mut old = self.folder.clone().into_os_string();
        old.push(".old");
        let old = PathBuf::from(old);
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "clear", e))?;
        }
        let had_target = self.target.exists();
        if had_target {
            std::fs::rename(&self.target, &old)
                .map_err(|e| Error::io(&self.target, "move aside to replace", e))?;
        }
        if let Err(e) = std::fs::rename(&self.folder, &self.target) {
            if had_target {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(Error::io(&self.target, "put in place", e));
        }
        self.committed = true;
        if had_target {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "delete the replaced", e))?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.folder);
        }
    }
}

/// The pictures a run draws of itself at its end ([`crate::sim::run::RunOptions::pictures`]):
/// part of the run's files, so replaced with it, and regenerated (or, when not drawn, removed)
/// when it is resumed. A folder that holds only these does not hold a run.
pub const RUN_PICTURES: [&str; 7] = [
    "world.png",
    "lineage.png",
    "captures.png",
    "speed.png",
    "energy.png",
    "gallery.png",
    "report.html",
];

/// The files and folders a run writes into its folder (and their `.partial` forms): what
/// replacing a run replaces. Anything else in the folder (a scenario file, notes, plots) is
/// left alone. [`RUN_PICTURES`] are replaced with them.
/// The summary comes last: it is moved aside first and put in place last, so that a folder
/// with a `summary.json` always holds that run's files.
pub const RUN_FILES: [&str; 12] = [
    MARKER,
    "census.csv",
    "energy.csv",
    "energy_events.csv",
    "mating.csv",
    "events.csv",
    "positions.csv",
    "types.csv",
    "bodies.jsonl.gz",
    // An earlier version's history, replaced with the run it belongs to.
    "types.ron",
    "checkpoints",
    SUMMARY,
];

/// The entries of `dir` that belong to a run: [`RUN_FILES`] (and with `pictures`
/// [`RUN_PICTURES`], before the summary) and their temporary forms.
fn run_entries(dir: &Path, pictures: bool) -> Vec<PathBuf> {
    let (data, summary) = RUN_FILES.split_at(RUN_FILES.len() - 1);
    let pictures: &[&str] = if pictures { &RUN_PICTURES } else { &[] };
    data.iter()
        .chain(pictures)
        .chain(summary)
        .flat_map(|name| {
            let path = dir.join(name);
            let mut forms = temporary_forms(&path).to_vec();
            forms.push(path);
            forms
        })
        .filter(|p| p.symlink_metadata().is_ok())
        .collect()
}

/// Removes a file or a folder with what it holds.
fn remove_entry(path: &Path) -> Result<()> {
    let removed = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    removed.map_err(|e| Error::io(path, "remove", e))
}

/// Removes the [`RUN_PICTURES`] in `dir` that are not in `keep` (and every temporary form):
/// pictures of an earlier state of the run, which a resume did not draw again.
pub fn remove_stale_pictures(dir: &Path, keep: &[PathBuf]) -> Result<()> {
    for name in RUN_PICTURES {
        let path = dir.join(name);
        for p in [partial_name(&path), path] {
            if !keep.contains(&p) && p.symlink_metadata().is_ok() {
                std::fs::remove_file(&p).map_err(|e| Error::io(&p, "remove the old picture", e))?;
            }
        }
    }
    Ok(())
}

/// Where a run writes: its folder, or (when it replaces a run there) a staging folder inside it
/// whose files are moved in when the run is complete.
pub struct RunFolder {
    dir: PathBuf,
    staging: Option<PathBuf>,
}

impl RunFolder {
    /// Name of the staging folder inside a run folder.
    pub const STAGING: &'static str = ".run.partial";

    /// Prepares `dir` for a new run. A folder without a run is used as it is. A folder that holds
    /// a run (finished or not) is refused unless `overwrite`; with it, the run must be one this
    /// program wrote, and the new run is written aside and replaces the old one only when
    /// complete ([`RunFolder::commit`]).
    pub fn new_run(dir: &Path, overwrite: bool, marker: &Marker) -> Result<RunFolder> {
        if dir.exists() && !dir.is_dir() {
            return Err(Error::Usage(format!(
                "{}: is a file, not a folder; choose another --out",
                dir.display()
            )));
        }
        // A run killed while it wrote its marker, before anything else: nothing of it to keep.
        let marker_partial = partial_name(&dir.join(MARKER));
        if !dir.join(MARKER).exists()
            && !dir.join(SUMMARY).exists()
            && marker_partial.is_file()
            && run_entries(dir, false) == [marker_partial.clone()]
        {
            std::fs::remove_file(&marker_partial)
                .map_err(|e| Error::io(&marker_partial, "remove", e))?;
        }
        let existing = run_entries(dir, false);
        let staging = if existing.is_empty() {
            std::fs::create_dir_all(dir)
                .map_err(|e| Error::io(dir, "create the output folder", e))?;
            None
        } else {
            let finished = dir.join(SUMMARY).is_file();
            if !overwrite {
                return Err(Error::Usage(if finished {
                    format!(
                        "{}: already holds a run ({SUMMARY}); choose another --out or pass --force to replace it",
                        dir.display()
                    )
                } else {
                    format!(
                        "{}: holds an unfinished run; resume it with --resume {} or pass --force to replace it",
                        dir.display(),
                        dir.join("checkpoints").join("step_….json").display()
                    )
                }));
            }
            if !written_by_us(dir) {
                let names: Vec<String> = existing
                    .iter()
                    .filter_map(|p| p.file_name())
                    .map(|n| n.to_string_lossy().into_owned())
                    .collect();
                return Err(Error::Usage(format!(
                    "{}: holds {} but no {MARKER} or {SUMMARY}, so stickyfeet did not write it: will not replace it; choose another --out",
                    dir.display(),
                    names.join(", ")
                )));
            }
            let staging = dir.join(Self::STAGING);
            empty_folder(&staging)?;
            Some(staging)
        };
        let folder = RunFolder {
            dir: dir.to_path_buf(),
            staging,
        };
        marker.write(folder.path())?;
        Ok(folder)
    }

    /// Puts right what a `--force` killed while it replaced the run in `dir` left (call with
    /// the folder locked). The new run is written whole in [`RunFolder::STAGING`] before
    /// [`RunFolder::commit`] moves the old run's files into `.run.old` (its summary first) and
    /// then the new run's in (its marker first, its summary last); so a staging folder with
    /// its summary holds a complete run, which is put in place, and one without is a run that
    /// never finished, which goes. Either way the folder ends holding one run, never a mix.
    pub fn recover(dir: &Path) -> Result<()> {
        let staging = dir.join(Self::STAGING);
        let old = dir.join(".run.old");
        if staging.join(SUMMARY).is_file() {
            if staging.join(MARKER).is_file() {
                // Killed before a file of the new run was moved in: move the old one aside.
                std::fs::create_dir_all(&old).map_err(|e| Error::io(&old, "create", e))?;
                for entry in run_entries(dir, true).iter().rev() {
                    if let Some(name) = entry.file_name() {
                        let to = old.join(name);
                        if to.symlink_metadata().is_ok() {
                            remove_entry(&to)?;
                        }
                        std::fs::rename(entry, &to)
                            .map_err(|e| Error::io(entry, "move aside to replace", e))?;
                    }
                }
            }
            for entry in run_entries(&staging, true) {
                if let Some(name) = entry.file_name() {
                    let to = dir.join(name);
                    std::fs::rename(&entry, &to).map_err(|e| Error::io(&to, "put in place", e))?;
                }
            }
        }
        for leftover in [staging, old] {
            if leftover.symlink_metadata().is_ok() {
                remove_entry(&leftover)?;
            }
        }
        Ok(())
    }

    /// The folder of a run that goes on in place (a resume): written directly.
    pub fn in_place(dir: &Path) -> RunFolder {
        RunFolder {
            dir: dir.to_path_buf(),
            staging: None,
        }
    }

    /// Where to write the run's files.
    pub fn path(&self) -> &Path {
        self.staging.as_deref().unwrap_or(&self.dir)
    }

    /// The run is complete: put it in place of the run it replaces (moved aside, then deleted).
    pub fn commit(mut self) -> Result<()> {
        let Some(staging) = self.staging.take() else {
            return Ok(());
        };
        let old = self.dir.join(".run.old");
        let result = (|| {
            empty_folder(&old)?;
            for entry in run_entries(&self.dir, true).iter().rev() {
                if let Some(name) = entry.file_name() {
                    std::fs::rename(entry, old.join(name))
                        .map_err(|e| Error::io(entry, "move aside to replace", e))?;
                    crate::base::faults::abort_point("commit");
                }
            }
            for entry in run_entries(&staging, true) {
                if let Some(name) = entry.file_name() {
                    let to = self.dir.join(name);
                    std::fs::rename(&entry, &to).map_err(|e| Error::io(&to, "put in place", e))?;
                    crate::base::faults::abort_point("commit");
                }
            }
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "delete the replaced run", e))
        })();
        let _ = std::fs::remove_dir_all(&staging);
        result
    }
}

impl Drop for RunFolder {
    /// A replacing run that did not complete leaves the old run as it was.
    fn drop(&mut self) {
        if let Some(staging) = self.staging.take() {
            let _ = std::fs::remove_dir_all(staging);
        }
    }
}
