//! A run's type history: every creature type that lived in it, streamed to two tables as the
//! types leave the world's registry ([`crate::evolution::species`]) and, at the end, for those
//! still in it.
//!
//! - `types.csv`: one row per type ([`TYPES_HEADER`]): `left` (the step it left the registry,
//!   or the run's last step for a type still kept at the end), its index, name, parent, first
//!   and extinction steps, creatures born, peak, captures, creatures alive when written, its
//!   body's size and whether it has a mouth, whether its body is in `bodies.jsonl.gz`, and the
//!   mutations that made it.
//! - `bodies.jsonl.gz`: gzip-compressed JSON lines, `{"left":S,"type":T,"body":{…}}`, the
//!   bodies of the types that mattered: founders, types that reached
//!   [`crate::io::scenario::OutputOptions::bodies_from_peak`] creatures at once, every ancestor
//!   of living types (written as it dies out, `left` its extinction step) and every type alive
//!   at the end; of all types with `bodies_from_peak: Some(0)`.
//!
//! [`load_types`] reads them back, or a run's `types.ron` of versions that wrote the whole
//! history at the end.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::base::text::{csv_field, split_csv};
use crate::body::creature::CreatureDesc;
use crate::evolution::species::{TypeInfo, TypeTable};

/// The history table's name in a run folder.
pub const TYPES_CSV: &str = "types.csv";
/// The bodies' table's name in a run folder.
pub const BODIES: &str = "bodies.jsonl.gz";
/// The whole-history file of earlier versions.
pub const TYPES_RON: &str = "types.ron";

pub const TYPES_HEADER: &str = "left,type,name,parent,first_step,extinct_step,born,peak,captures,alive,points,segments,mouth,body,mutations";
const COLUMNS: usize = 15;

/// Peak population from which a type's body is kept, unless the scenario says otherwise.
pub const BODIES_FROM_PEAK: u64 = 5;

/// Which bodies of the types that leave a run's registry it keeps (those still kept at the end
/// are written in any case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeepBodies {
    /// Those of founders and of types that reached this many creatures at once: 0 keeps all.
    pub from_peak: u64,
}

impl KeepBodies {
    /// Whether the body of `info`, leaving the registry, is kept.
    pub fn keeps(&self, info: &TypeInfo) -> bool {
        info.parent.is_none() || info.peak >= self.from_peak
    }
}

/// One `types.csv` row of type `index`, written at step `left`.
pub fn type_row(left: u64, index: u32, info: &TypeInfo, body: bool) -> String {
    let opt = |v: Option<u64>| v.map_or(String::new(), |v| v.to_string());
    let (points, segments, mouth) =
        info.description
            .as_ref()
            .map_or((String::new(), String::new(), String::new()), |d| {
                (
                    d.points.len().to_string(),
                    d.segments.len().to_string(),
                    u8::from(d.mouth.is_some()).to_string(),
                )
            });
    format!(
        "{left},{index},{},{},{},{},{},{},{},{},{points},{segments},{mouth},{},{}",
        csv_field(&info.name),
        opt(info.parent.map(u64::from)),
        info.first_step,
        opt(info.extinct_step),
        info.born,
        info.peak,
        info.captures,
        info.alive,
        u8::from(body),
        info.mutations.join(" ")
    )
}

/// The step of a whole `types.csv` row (its `left`), `None` for anything else. (Its names may
/// be quoted, so it is split as CSV, not as [`crate::io::table::csv_step`] splits.)
pub fn type_row_step(line: &str) -> Option<u64> {
    split_csv(line)
        .filter(|f| f.len() == COLUMNS)
        .and_then(|f| f[0].parse().ok())
}

#[derive(Serialize, Deserialize)]
struct BodyLine {
    left: u64,
    r#type: u32,
    body: CreatureDesc,
}

#[derive(Deserialize)]
struct BodyLineHead {
    left: u64,
}

/// One `bodies.jsonl.gz` line: the body of type `index`, written at step `left`.
pub fn body_line(left: u64, index: u32, body: &CreatureDesc) -> Result<String> {
    serde_json::to_string(&BodyLine {
        left,
        r#type: index,
        body: body.clone(),
    })
    .map_err(|e| Error::Usage(format!("cannot encode the body of type {index}: {e}")))
}

/// The step of a whole `bodies.jsonl.gz` line, `None` for anything else.
pub fn body_line_step(line: &str) -> Option<u64> {
    serde_json::from_str::<BodyLineHead>(line)
        .ok()
        .map(|h| h.left)
}

/// Whether `dir` holds a type history (`types.csv` or an earlier version's `types.ron`).
pub fn has_types(dir: &Path) -> bool {
    dir.join(TYPES_CSV).is_file() || dir.join(TYPES_RON).is_file()
}

/// The types of the run in `dir`, from its `types.csv` and `bodies.jsonl.gz`, or from the
/// `types.ron` of an earlier version.
pub fn load_types(dir: &Path) -> Result<TypeTable> {
    let csv = dir.join(TYPES_CSV);
    if csv.is_file() {
        let mut types = read_types_csv(&csv)?;
        let bodies = dir.join(BODIES);
        if bodies.is_file() {
            read_bodies(&bodies, &mut types)?;
        }
        return Ok(types);
    }
    let ron = dir.join(TYPES_RON);
    if ron.is_file() {
        return load_types_ron(&ron);
    }
    Err(Error::Usage(format!(
        "{}: no {TYPES_CSV} (nor an earlier version's {TYPES_RON}): is this the folder of a run whose world evolves?",
        dir.display()
    )))
}

fn read_types_csv(path: &Path) -> Result<TypeTable> {
    let mut types = TypeTable::new();
    for (n, line) in crate::io::table::read_lines(path)?.enumerate() {
        let line = line.map_err(|e| Error::io(path, "read", e))?;
        let at = Some((n + 1, 1));
        if n == 0 {
            if line != TYPES_HEADER {
                return Err(Error::input(
                    path,
                    at,
                    format!("not a types table: the first line must be `{TYPES_HEADER}`"),
                ));
            }
            continue;
        }
        if line.is_empty() {
            continue;
        }
        let f = split_csv(&line)
            .filter(|f| f.len() == COLUMNS)
            .ok_or_else(|| {
                Error::input(
                    path,
                    at,
                    format!("a row must have {COLUMNS} fields, as the header names them"),
                )
            })?;
        let bad = |k: usize| {
            Error::input(
                path,
                at,
                format!(
                    "bad `{}`: `{}`",
                    TYPES_HEADER.split(',').nth(k).unwrap_or("?"),
                    f[k]
                ),
            )
        };
        let num = |k: usize| f[k].parse::<u64>().map_err(|_| bad(k));
        let opt = |k: usize| {
            if f[k].is_empty() {
                Ok(None)
            } else {
                num(k).map(Some)
            }
        };
        let index = u32::try_from(num(1)?).map_err(|_| bad(1))?;
        let parent = opt(3)?
            .map(|p| u32::try_from(p).map_err(|_| bad(3)))
            .transpose()?;
        let info = TypeInfo {
            name: f[2].clone(),
            parent,
            description: None,
            mutations: f[14].split_whitespace().map(String::from).collect(),
            first_step: num(4)?,
            extinct_step: opt(5)?,
            born: num(6)?,
            peak: num(7)?,
            captures: num(8)?,
            alive: num(9)?,
        };
        if types.insert(index, info).is_some() {
            return Err(Error::input(
                path,
                at,
                format!("type {index} is listed twice"),
            ));
        }
    }
    Ok(types)
}

fn read_bodies(path: &Path, types: &mut TypeTable) -> Result<()> {
    for (n, line) in crate::io::table::read_lines(path)?.enumerate() {
        let line = line.map_err(|e| Error::io(path, "read", e))?;
        if line.is_empty() {
            continue;
        }
        let entry: BodyLine = serde_json::from_str(&line).map_err(|e| {
            Error::input(path, Some((n + 1, e.column())), format!("not a body: {e}"))
        })?;
        let Some(info) = types.get_mut(&entry.r#type) else {
            return Err(Error::input(
                path,
                Some((n + 1, 1)),
                format!(
                    "the body of type {}, which {TYPES_CSV} does not list",
                    entry.r#type
                ),
            ));
        };
        info.description = Some(entry.body);
    }
    Ok(())
}

/// Reads an earlier version's `types.ron` (every type, with its body).
pub fn load_types_ron(path: &Path) -> Result<TypeTable> {
    let text = crate::base::input::read_text(path, "read the types")?;
    let map: BTreeMap<u32, TypeInfo> = crate::body::creature::ron_options()
        .from_str(&text)
        .map_err(|e| Error::ron(path, &e))?;
    Ok(map)
}
