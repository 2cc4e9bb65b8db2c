//! Stage 2, friction accumulation ("sticky feet").
//!
//! Each segment adds its friction term f_k to its first point's accumulator and subtracts it from
//! its second's; each accumulator is then clamped to [0, 1]. A point at 1 is fully sticky, a point
//! at 0 slides freely (the integration stage turns f_i into the force −k_f f_i V_i).

use crate::body::Spring;

/// The friction stage for one body: each point's clamped sum of its segments' terms, into
/// `frictions` (one per point; `sums` is scratch).
#[inline]
pub fn accumulate_body(frictions: &mut [f64], segments: &[Spring], sums: &mut Vec<f64>) {
    sums.clear();
    sums.resize(frictions.len(), 0.0);
    for s in segments.iter() {
        let (a, b) = (s.a as usize, s.b as usize);
        if a < sums.len() && b < sums.len() {
            sums[a] += s.drive.friction_term;
            sums[b] -= s.drive.friction_term;
        }
    }
    for (f, sum) in frictions.iter_mut().zip(sums.iter()) {
        *f = sum.clamp(0.0, 1.0);
    }
}
