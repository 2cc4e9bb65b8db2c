//! A table a run appends to as it goes (`census.csv`, `events.csv`, `positions.csv`,
//! `types.csv`, `bodies.jsonl.gz`): one row per line, each row led by the step it belongs to,
//! written under a temporary name and renamed into place when the run ends.
//!
//! A resumed run continues the table of the run it resumes: it copies the rows whose step its
//! checkpoint already covers and goes on from there, so that the folder ends as an
//! uninterrupted run's would. A table whose name ends in `.gz` is written plain under its
//! temporary name while the run goes (so that a killed run's rows can be read back up to its
//! last flush) and gzip-compressed into place at the end: its bytes depend on its rows alone,
//! and a resumed run's file is the uninterrupted run's, byte for byte.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;

use crate::base::error::{Error, Result};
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

/// The lines of a table file, decompressed if its name ends in `.gz`.
pub fn read_lines(path: &Path) -> Result<impl Iterator<Item = std::io::Result<String>>> {
    let file = File::open(path).map_err(|e| Error::io(path, "read", e))?;
    // A killed run's table (`….gz.partial`, `….gz.resume`) is plain text.
    let reader: Box<dyn Read> = if is_gzip(path) {
        Box::new(MultiGzDecoder::new(BufReader::new(file)))
    } else {
        Box::new(file)
    };
    Ok(BufReader::new(reader).lines())
}

/// A table being written; see the module's notes. A table dropped unfinished (the run failed)
/// removes its temporary file and puts back the rows of the killed run it continued, so that
/// nothing is left half-written and nothing already written is lost.
pub struct Table {
    path: PathBuf,
    tmp: PathBuf,
    /// The killed run's rows, moved aside while they are copied into `tmp`.
    aside: Option<PathBuf>,
    out: Option<BufWriter<File>>,
}

impl Table {
    /// Starts `path` with `header` (none if empty). With `keep` (a resumed run), first copies
    /// the rows of the interrupted run whose step passes it (`step_of` gives a row's step, or
    /// `None` for a line that is not a whole row): from `path` if that
    /// run finished, else from its temporary file (a run killed before its end), skipping a
    /// last row cut short by the kill.
    pub fn create(
        path: PathBuf,
        header: &str,
        step_of: &dyn Fn(&str) -> Option<u64>,
        keep: Option<&dyn Fn(u64) -> bool>,
    ) -> Result<Table> {
        let tmp = partial_name(&path);
        // A killed run's rows are in `tmp`, which is about to be rewritten: move them aside.
        let aside = tmp.with_extension("resume");
        let source = match keep {
            Some(_) if path.exists() => Some(path.clone()),
            Some(_) if tmp.exists() => {
                std::fs::rename(&tmp, &aside).map_err(|e| Error::io(&tmp, "read", e))?;
                Some(aside.clone())
            }
            _ => None,
        };
        let mut table = Table {
            aside: (source.as_ref() == Some(&aside)).then_some(aside),
            path,
            out: None,
            tmp,
        };
        let file = File::create(&table.tmp).map_err(|e| Error::io(&table.path, "create", e))?;
        let mut out = BufWriter::new(file);
        let shown = table.path.clone();
        let w = |e| Error::io(&shown, "write", e);
        if !header.is_empty() {
            writeln!(out, "{header}").map_err(w)?;
        }
        if let (Some(keep), Some(source)) = (keep, source.as_ref()) {
            let skip = usize::from(!header.is_empty());
            for line in read_lines(source)?.skip(skip) {
                let line = line.map_err(|e| Error::io(source, "read", e))?;
                if step_of(&line).is_some_and(keep) {
                    writeln!(out, "{line}").map_err(w)?;
                }
            }
        }
        table.out = Some(out);
        Ok(table)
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
        out.write_fmt(args)
            .and_then(|_| out.write_all(b"\n"))
            .map_err(|e| Error::io(&path, "write", e))
    }

    /// Pushes what is buffered to the (temporary) file, so progress can be watched and a run
    /// killed later can be resumed with these rows.
    pub fn flush(&mut self) -> Result<()> {
        let path = self.path.clone();
        self.writer()?
            .flush()
            .map_err(|e| Error::io(&path, "write", e))
    }

    /// Completes the file and renames it into place.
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
                compress(&self.tmp)
            } else {
                Ok(())
            }
        });
        if let Err(e) = done {
            // As a dropped table does: no half-written file, the killed run's rows put back.
            let _ = std::fs::remove_file(&self.tmp);
            if let Some(aside) = self.aside.take() {
                let _ = std::fs::rename(aside, &self.tmp);
            }
            return Err(Error::io(&path, "write", e));
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, "write", e))?;
        if let Some(aside) = self.aside.take() {
            let _ = std::fs::remove_file(aside);
        }
        Ok(())
    }
}

/// Compresses `tmp` in place (through a second temporary file), synced to the disk.
fn compress(tmp: &Path) -> std::io::Result<()> {
    let zipping = tmp.with_extension("zipping");
    let result = (|| {
        let mut plain = BufReader::new(File::open(tmp)?);
        let mut gz = GzEncoder::new(
            BufWriter::new(File::create(&zipping)?),
            Compression::default(),
        );
        std::io::copy(&mut plain, &mut gz)?;
        let file = gz.finish()?.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&zipping, tmp)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&zipping);
    }
    result
}

impl Drop for Table {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            if let Some(aside) = self.aside.take() {
                let _ = std::fs::rename(aside, &self.tmp);
            }
        }
    }
}
