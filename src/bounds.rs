//! Range checks run while a file is parsed, so an out-of-range number is reported at its line
//! and column. Used with `#[serde(deserialize_with = "...")]`.

use serde::{Deserialize, Deserializer};

pub fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be a finite number"
        )))
    }
}

pub fn non_negative<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be a finite number ≥ 0"
        )))
    }
}

pub fn non_negative_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    match Option::<f64>::deserialize(d)? {
        Some(v) if !(v.is_finite() && v >= 0.0) => Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be a finite number ≥ 0"
        ))),
        other => Ok(other),
    }
}

pub fn positive_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    match Option::<f64>::deserialize(d)? {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be a finite number > 0"
        ))),
        other => Ok(other),
    }
}

pub fn unit_interval<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: a phase is in cycles, from 0 to 1"
        )))
    }
}

pub fn positive<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be a finite number > 0"
        )))
    }
}

pub fn probability<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: a probability is from 0 to 1"
        )))
    }
}

pub fn probability_below_one<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "value {v} is out of range: it must be at least 0 and below 1"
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
