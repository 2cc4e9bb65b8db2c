//! A table a run appends to as it goes (`census.csv`, `events.csv`, `positions.csv`,
//! `types.csv`, `bodies.jsonl.gz`): one row per line, each row led by the step it belongs to,
//! written under a temporary name (`NAME.partial`) and renamed into place when the run ends.
//!
//! A resumed run continues the table of the run it resumes: it copies the rows whose step its
//! checkpoint already covers and goes on from there, so that the folder ends as an
//! uninterrupted run's would. A table whose name ends in `.gz` is written plain under its
//! temporary name while the run goes (so that a killed run's rows can be read back up to its
//! last flush) and gzip-compressed into place at the end: its bytes depend on its rows alone,
//! and a resumed run's file is the uninterrupted run's, byte for byte.
//!
//! Recovery never loses a row (issue 42; `tests/recovery.rs`):
//! - The rows a resume starts from are read from whichever copy of the table holds the most
//!   whole rows: the finished file, the temporary one, or a copy an earlier version moved aside
//!   (`NAME.resume`). All are prefixes of the same rows (a run's rows depend on its scenario and
//!   seed alone), so the longest one holds every row another does.
//! - Those rows are copied into `NAME.copy`, synced, and only then renamed over the temporary
//!   file: a resume killed while it copies leaves the rows it copied from as they were.
//! - A table that fails (a full disk, an error in the run) keeps its temporary file: its rows
//!   are what a resume goes on from, and the checkpoints stay.
//! - Each checkpoint records how many rows every table held when it was written
//!   ([`Table::rows`]); a resume whose copies hold fewer refuses, naming the table, rather than
//!   go on with a gap.
//! - Only whole lines count: a line cut short by a kill (a number cut in two still parses) is
//!   dropped.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;

use crate::base::error::{Error, Result};
use crate::base::faults;
use crate::io::output::partial_name;

/// The step of a row of the CSV table whose header is `header`, its fields plain (unquoted,
/// comma-free): its first field, if it has as many fields as the header.
pub fn csv_step(header: &str) -> impl Fn(&str) -> Option<u64> {
    let columns = header.split(',').count();
    move |line: &str| {
        (line.split(',').count() == columns)
            .then(|| line.split(',').next())
            .flatten()
            .and_then(|s| s.parse().ok())
    }
}

fn is_gzip(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "gz")
}

/// The reader of a table file, decompressed if its name ends in `.gz` (a killed run's
/// temporary forms, `….gz.partial`, are plain text).
fn open(path: &Path) -> Result<Box<dyn BufRead>> {
    let file = crate::base::input::open_file(path, "read")?;
    Ok(if is_gzip(path) {
        Box::new(BufReader::new(MultiGzDecoder::new(BufReader::new(file))))
    } else {
        Box::new(BufReader::new(file))
    })
}

/// The lines of a table file, decompressed if its name ends in `.gz`.
pub fn read_lines(path: &Path) -> Result<impl Iterator<Item = std::io::Result<String>>> {
    Ok(open(path)?.lines())
}

/// The whole lines of a table file (each ended by a line break; a last line cut short by a
/// kill is left out), without their line breaks.
pub fn whole_lines(path: &Path) -> Result<impl Iterator<Item = std::io::Result<String>>> {
    let mut reader = open(path)?;
    Ok(std::iter::from_fn(move || {
        let mut line = String::new();
        match reader.read_line(&mut line) {
            Ok(0) => None,
            Ok(_) if !line.ends_with('\n') => None,
            Ok(_) => {
                line.pop();
                Some(Ok(line))
            }
            Err(e) => Some(Err(e)),
        }
    }))
}

/// How a resumed table continues the run it resumes: which rows to keep, and how many rows the
/// table held when the checkpoint was written (none for a checkpoint of an earlier version).
pub struct Continue<'a> {
    pub keep: &'a dyn Fn(u64) -> bool,
    pub rows: Option<u64>,
    /// The checkpoint resumed from, and its step, for the message when rows are missing.
    pub checkpoint: &'a Path,
    pub step: u64,
}

/// A table being written; see the module's notes.
pub struct Table {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
    rows: u64,
}

/// A copy of a table that a resume may continue, and how many whole rows it holds.
struct Source {
    path: PathBuf,
    rows: u64,
}

impl Table {
    /// Starts `path` with `header` (none if empty). With `resume`, first copies the rows of the
    /// interrupted run whose step it keeps (`step_of` gives a row's step, or `None` for a line
    /// that is not a row), from the copy of the table that holds the most rows.
    pub fn create(
        path: PathBuf,
        header: &str,
        step_of: &dyn Fn(&str) -> Option<u64>,
        resume: Option<Continue<'_>>,
    ) -> Result<Table> {
        let tmp = partial_name(&path);
        let mut table = Table {
            path,
            tmp,
            out: None,
            rows: 0,
        };
        let skip = usize::from(!header.is_empty());
        let source = match &resume {
            Some(how) => table.source(skip, step_of, how)?,
            None => None,
        };
        let target = if source.is_some() {
            table.tmp.with_extension("copy")
        } else {
            table.tmp.clone()
        };
        let shown = table.path.clone();
        let w = |e| Error::io(&shown, "write", e);
        let file = File::create(&target).map_err(|e| Error::io(&table.path, "create", e))?;
        let mut out = BufWriter::new(file);
        if !header.is_empty() {
            writeln!(out, "{header}").map_err(w)?;
        }
        if let (Some(source), Some(how)) = (source, &resume) {
            for line in whole_lines(&source.path)?.skip(skip) {
                let line = line.map_err(|e| Error::io(&source.path, "read", e))?;
                if step_of(&line).is_some_and(how.keep) {
                    writeln!(out, "{line}").map_err(w)?;
                    table.rows += 1;
                }
            }
            // The copy is put in place only once whole and on disk.
            out.into_inner()
                .map_err(|e| e.into_error())
                .and_then(|f| f.sync_all())
                .map_err(w)?;
            faults::abort_point("copied");
            std::fs::rename(&target, &table.tmp).map_err(w)?;
            let aside = table.tmp.with_extension("resume");
            if aside.exists() {
                std::fs::remove_file(&aside).map_err(|e| Error::io(&aside, "remove", e))?;
            }
            let file = OpenOptions::new()
                .append(true)
                .open(&table.tmp)
                .map_err(w)?;
            out = BufWriter::new(file);
        }
        table.out = Some(out);
        Ok(table)
    }

    /// The copy of the table a resume goes on from: the one with the most whole rows. Refuses
    /// when even that one holds fewer rows than the checkpoint says the table had.
    fn source(
        &self,
        skip: usize,
        step_of: &dyn Fn(&str) -> Option<u64>,
        how: &Continue<'_>,
    ) -> Result<Option<Source>> {
        let candidates = [
            self.path.clone(),
            self.tmp.clone(),
            self.tmp.with_extension("resume"),
        ];
        let mut best: Option<Source> = None;
        for path in candidates.into_iter().filter(|p| p.is_file()) {
            let mut rows = 0;
            for line in whole_lines(&path)?.skip(skip) {
                let line = line.map_err(|e| Error::io(&path, "read", e))?;
                rows += u64::from(step_of(&line).is_some());
            }
            if best.as_ref().is_none_or(|b| rows > b.rows) {
                best = Some(Source { path, rows });
            }
        }
        if let Some(expected) = how.rows {
            let held = best.as_ref().map_or(0, |b| b.rows);
            if held < expected {
                return Err(Error::Usage(format!(
                    "{}: holds {held} of the {expected} rows the run had written by step {} ({}): rows were lost (a full disk, or a file removed), so resuming from there would leave a gap; resume from an earlier checkpoint whose rows are all there (`stickyfeet check {}` lists them), or start the run again with --force",
                    self.path.display(),
                    how.step,
                    how.checkpoint.display(),
                    self.path
                        .parent()
                        .map_or_else(|| ".".into(), |d| d.display().to_string()),
                )));
            }
        }
        Ok(best)
    }

    /// The table's file name (`census.csv`), as a checkpoint records it.
    pub fn name(&self) -> String {
        self.path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    }

    /// Rows in the table so far (the header not counted): what a checkpoint records.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    fn writer(&mut self) -> Result<&mut BufWriter<File>> {
        self.out
            .as_mut()
            .ok_or_else(|| Error::Usage(format!("{}: table already closed", self.path.display())))
    }

    /// Writes one row (a line break is added). Errors name the file by its final name: the
    /// temporary one is an implementation detail.
    pub fn row(&mut self, args: std::fmt::Arguments<'_>) -> Result<()> {
        let path = self.path.clone();
        let out = self.writer()?;
        faults::disk_full()
            .and_then(|_| out.write_fmt(args))
            .and_then(|_| out.write_all(b"\n"))
            .map_err(|e| Error::io(&path, "write", e))?;
        self.rows += 1;
        Ok(())
    }

    /// Pushes what is buffered to the (temporary) file, so progress can be watched and a run
    /// killed later can be resumed with these rows.
    pub fn flush(&mut self) -> Result<()> {
        let path = self.path.clone();
        self.writer()?
            .flush()
            .map_err(|e| Error::io(&path, "write", e))
    }

    /// Completes the file and puts it in place. On failure the temporary file stays, with the
    /// rows a resume goes on from.
    pub fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        let out = self
            .out
            .take()
            .ok_or_else(|| Error::Usage(format!("{}: table already closed", path.display())))?;
        let done = out
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all());
        let done = done.and_then(|_| {
            if is_gzip(&self.path) {
                // Compressed straight into place; the plain rows go only once it is there.
                compress(&self.tmp, &self.path).and_then(|_| std::fs::remove_file(&self.tmp))
            } else {
                std::fs::rename(&self.tmp, &self.path)
            }
        });
        done.map_err(|e| Error::io(&path, "write", e))
    }
}

/// Compresses `plain` into `to` (through a temporary file, synced to the disk, then renamed).
fn compress(plain: &Path, to: &Path) -> std::io::Result<()> {
    let zipping = partial_name(to).with_extension("zipping");
    let result = (|| {
        let mut plain = BufReader::new(File::open(plain)?);
        let mut gz = GzEncoder::new(
            BufWriter::new(File::create(&zipping)?),
            Compression::default(),
        );
        std::io::copy(&mut plain, &mut gz)?;
        let file = gz.finish()?.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&zipping, to)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&zipping);
    }
    result
}

impl Drop for Table {
    /// A table left unfinished (the run failed) keeps its temporary file, with what was
    /// buffered written out: those rows are what a resume goes on from.
    fn drop(&mut self) {
        if let Some(mut out) = self.out.take() {
            let _ = out.flush();
        }
    }
}
