//! Range checks run while a file is parsed, so an out-of-range number is reported at its line
//! and column. Used with `#[serde(deserialize_with = "...")]`.

use serde::{Deserialize, Deserializer};

pub fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {} is out of range: it must be a finite number",
            crate::base::text::short(v),
        )))
    }
}

/// What is wrong with `v` as a finite number ≥ 0, if anything: `0.5 is out of range: …`.
/// The rule of [`non_negative`], for checks that run after parsing (a checkpoint's).
pub fn not_non_negative(v: f64) -> Option<String> {
    (!(v.is_finite() && v >= 0.0)).then(|| {
        format!(
            "{} is out of range: it must be a finite number ≥ 0",
            crate::base::text::short(v)
        )
    })
}

/// What is wrong with `v` as a finite number > 0, if anything. The rule of [`positive`].
pub fn not_positive(v: f64) -> Option<String> {
    (!(v.is_finite() && v > 0.0)).then(|| {
        format!(
            "{} is out of range: it must be a finite number > 0",
            crate::base::text::short(v)
        )
    })
}

/// `Ok(v)`, or the error of `problem` as a value out of range.
fn checked<E: serde::de::Error>(v: f64, problem: Option<String>) -> Result<f64, E> {
    match problem {
        None => Ok(v),
        Some(p) => Err(E::custom(format!("value {p}"))),
    }
}

pub fn non_negative<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    checked(v, not_non_negative(v))
}

pub fn non_negative_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)?
        .map(|v| checked(v, not_non_negative(v)))
        .transpose()
}

pub fn positive_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)?
        .map(|v| checked(v, not_positive(v)))
        .transpose()
}

pub fn unit_interval<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {} is out of range: a phase is in cycles, from 0 to 1",
            crate::base::text::short(v),
        )))
    }
}

pub fn positive<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    checked(v, not_positive(v))
}

pub fn probability<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {} is out of range: a probability is from 0 to 1",
            crate::base::text::short(v),
        )))
    }
}

pub fn probability_below_one<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {} is out of range: it must be at least 0 and below 1",
            crate::base::text::short(v),
        )))
    }
}

pub fn positive_count_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
    match Option::<u64>::deserialize(d)? {
        Some(0) => Err(serde::de::Error::custom(
            "value 0 is out of range: give a number of steps ≥ 1, or leave it out",
        )),
        other => Ok(other),
    }
}

/// The most substeps a step may be cut into.
pub const MAX_SUBSTEPS: u32 = 4096;

pub fn substep_count<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    let v = u32::deserialize(d)?;
    if (1..=MAX_SUBSTEPS).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: substeps is a whole number from 1 to {MAX_SUBSTEPS}"
        )))
    }
}

/// What is wrong with `name` as a name that is also a folder name, if anything.
pub fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("is empty")
    } else if name == "." || name == ".." {
        Some("is a path, not a name")
    } else if name.contains(['/', '\\']) {
        Some("holds a path separator")
    } else if name.chars().any(char::is_control) {
        Some("holds a control character")
    } else {
        None
    }
}

pub fn plain_name<'de, D: Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let name = String::deserialize(d)?;
    match name_problem(&name) {
        None => Ok(name),
        Some(problem) => Err(serde::de::Error::custom(format!(
            "name {name:?} {problem}: names are names: no path separators (`/`, `\\`) or control characters, and not empty, `.` or `..` (the default output folder is runs/<name>); leave `name` out to use the file's stem"
        ))),
    }
}
