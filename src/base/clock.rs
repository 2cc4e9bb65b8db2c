//! The simulation clock: an integer step count, from which every phase is computed directly.
//!
//! The original program kept time as a running `float` sum that stops advancing at step
//! 18,073,720. Here simulated time is `step · dt` and a segment's phase in cycles is
//! `frac(step · c + p)` with `c = f·dt/2π` its cycles per step; the product `step · c` is split into
//! its rounded value and its exact rounding error (one fused multiply-add), so the phase carries an
//! absolute error of about 10⁻¹⁶ cycles at any step count: no drift, at step 10⁹ or 10¹⁵.

use bevy_ecs::prelude::*;

/// Steps completed so far. The step being computed uses time `step · dt`.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimClock {
    pub step: u64,
}

/// Cycles per step of a segment of angular frequency `frequency` (radians per unit time).
#[inline]
pub fn cycles_per_step(frequency: f64, dt: f64) -> f64 {
    frequency * dt / std::f64::consts::TAU
}

/// The phase in cycles, in `[0, 1)`, of an oscillator with `cycles_per_step` and initial `phase`
/// (cycles) after `step` steps.
#[inline]
pub fn phase_cycles(step: u64, cycles_per_step: f64, phase: f64) -> f64 {
    // Exact for step < 2^53.
    let n = step as f64;
    let product = n * cycles_per_step;
    // The exact rounding error of the product: n·c = product + error exactly.
    let error = n.mul_add(cycles_per_step, -product);
    // product − floor(product) is exact; error and phase are small.
    let whole = product - product.floor();
    let cycles = whole + (error + phase.fract());
    let wrapped = cycles - cycles.floor();
    if wrapped >= 1.0 { 0.0 } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact fractional part of n·c, by integer arithmetic on c's binary representation.
    fn exact_frac(n: u64, c: f64) -> f64 {
        let bits = c.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i32;
        let mantissa = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
        // c = mantissa · 2^(exponent − 1075)
        let shift = 1075 - exponent; // > 0 for c < 2^52
        assert!(shift > 0 && shift < 120);
        let product = (mantissa as u128) * (n as u128);
        let mask = (1u128 << shift) - 1;
        let frac = product & mask;
        // frac / 2^shift, rounded to f64
        (frac as f64) / 2f64.powi(shift)
    }

    #[test]
    fn phase_is_exact_after_a_billion_steps() {
        for &f in &[1.0, 0.5, 0.3172, 0.999_999] {
            let c = cycles_per_step(f, 0.1);
            for &n in &[
                0u64,
                1,
                62,
                1_000_000,
                999_999_999,
                1_000_000_000,
                1_000_000_007,
            ] {
                let got = phase_cycles(n, c, 0.0);
                let want = exact_frac(n, c);
                let diff = (got - want).abs();
                let diff = diff.min(1.0 - diff);
                assert!(diff < 1e-15, "f={f} n={n}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn phase_offset_adds_in_cycles() {
        let c = cycles_per_step(1.0, 0.1);
        let a = phase_cycles(1234, c, 0.25);
        let b = phase_cycles(1234, c, 0.0);
        let d = (a - b).rem_euclid(1.0);
        assert!((d - 0.25).abs() < 1e-15);
        assert_eq!(phase_cycles(0, c, 0.0), 0.0);
        assert!(phase_cycles(5, c, 1.0) < 1.0);
    }
}
