//! The tests the reports use, computed exactly: Student's t (its tail and its quantile, through
//! the regularized incomplete beta function), the χ² tail (through the regularized incomplete
//! gamma function), Fisher's exact test on a 2 × 2 table, Pearson's χ² test on a 2 × k table,
//! and Holm's correction for a family of tests.
//!
//! Written here rather than taken from a crate to keep the dependency tree as it is; the unit
//! tests below check every function against published table values.

/// `ln Γ(x)` for `x > 0` (Lanczos' approximation, g = 7, nine terms: about 15 significant
/// digits).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // The reflection formula.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (k, c) in C.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// The continued fraction of the incomplete beta function (modified Lentz), for
/// `x < (a + 1) / (a + b + 2)`.
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let even = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        let odd = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        for step in [even, odd] {
            d = 1.0 + step * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + step / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function `I_x(a, b)`, for `a, b > 0` and `0 ≤ x ≤ 1`.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// The two-sided tail of Student's t on `df` degrees of freedom (any `df > 0`, not only
/// whole ones): the chance of a |t| at least `t.abs()`.
pub fn t_two_sided_p(t: f64, df: f64) -> f64 {
    if !t.is_finite() {
        return if t.is_nan() { f64::NAN } else { 0.0 };
    }
    incomplete_beta(df / 2.0, 0.5, df / (df + t * t))
}

/// The `t` with two-sided tail `p` on `df` degrees of freedom (the quantile at `1 − p/2`), by
/// bisection on [`t_two_sided_p`], which falls as `t` grows.
pub fn t_two_sided_quantile(p: f64, df: f64) -> f64 {
    if df <= 0.0 || p <= 0.0 {
        return f64::INFINITY;
    }
    if p >= 1.0 {
        return 0.0;
    }
    let mut high = 1.0;
    while t_two_sided_p(high, df) > p {
        high *= 2.0;
        if high > 1e12 {
            return f64::INFINITY;
        }
    }
    let mut low = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if t_two_sided_p(mid, df) > p {
            low = mid;
        } else {
            high = mid;
        }
        if high - low <= 1e-14 * high {
            break;
        }
    }
    0.5 * (low + high)
}

/// Student's t for a two-sided 95 % interval on `df` degrees of freedom (infinite for 0).
pub fn t95(df: f64) -> f64 {
    t_two_sided_quantile(0.05, df)
}

/// The regularized upper incomplete gamma function `Q(a, x) = Γ(a, x) / Γ(a)`, for `a > 0`.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        // The series of the lower function P.
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        1.0 - sum * front
    } else {
        // The continued fraction of Q (modified Lentz).
        const TINY: f64 = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..=10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        front * h
    }
}

/// The upper tail of χ² on `df` degrees of freedom at `x`.
pub fn chi_square_p(x: f64, df: f64) -> f64 {
    gamma_q(df / 2.0, x / 2.0)
}

/// `ln C(n, k)`.
fn ln_choose(n: u64, k: u64) -> f64 {
    ln_gamma(n as f64 + 1.0) - ln_gamma(k as f64 + 1.0) - ln_gamma((n - k) as f64 + 1.0)
}

/// Fisher's exact test, two-sided, on the 2 × 2 table `[[a, b], [c, d]]` (rows: the two
/// samples; columns: the two outcomes): the chance, with the margins fixed, of a table no
/// likelier than this one.
pub fn fisher_exact(a: u64, b: u64, c: u64, d: u64) -> f64 {
    let (row, col, n) = (a + b, a + c, a + b + c + d);
    let ln_p = |x: u64| ln_choose(row, x) + ln_choose(n - row, col - x) - ln_choose(n, col);
    let observed = ln_p(a);
    let low = col.saturating_sub(n - row);
    let high = row.min(col);
    let p: f64 = (low..=high)
        .map(ln_p)
        .filter(|&l| l <= observed + 1e-7)
        .map(f64::exp)
        .sum();
    p.min(1.0)
}

/// Pearson's χ² test of two samples' counts over the same categories (`first[k]`, `second[k]`:
/// how many of each sample fell in category `k`): the statistic, its degrees of freedom and its
/// upper tail. Categories empty in both samples are left out.
pub fn chi_square_two_samples(first: &[u64], second: &[u64]) -> (f64, usize, f64) {
    let (n1, n2) = (
        first.iter().sum::<u64>() as f64,
        second.iter().sum::<u64>() as f64,
    );
    let n = n1 + n2;
    let mut statistic = 0.0;
    let mut categories: usize = 0;
    for (&x, &y) in first.iter().zip(second) {
        let total = (x + y) as f64;
        if total == 0.0 {
            continue;
        }
        categories += 1;
        for (observed, size) in [(x as f64, n1), (y as f64, n2)] {
            let expected = total * size / n;
            statistic += (observed - expected).powi(2) / expected;
        }
    }
    let df = categories.saturating_sub(1);
    let p = if df == 0 {
        1.0
    } else {
        chi_square_p(statistic, df as f64)
    };
    (statistic, df, p)
}

/// Holm's step-down correction: each of the `p` values of one family of tests, adjusted so that
/// comparing it with 0.05 holds the chance of any false finding in the family at 5 %.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// "p = 0.043", or "p < 0.0001": a p-value named `label` as a report prints it ([`show_p`]).
pub fn p_clause(label: &str, p: f64) -> String {
    let shown = show_p(p);
    if shown.starts_with('<') {
        format!("{label} {shown}")
    } else {
        format!("{label} = {shown}")
    }
}

/// A p-value as a report prints it: three significant digits, or "< 0.0001".
pub fn show_p(p: f64) -> String {
    if p < 1e-4 {
        "< 0.0001".into()
    } else if p < 0.001 {
        format!("{p:.5}")
    } else if p < 0.01 {
        format!("{p:.4}")
    } else {
        format!("{p:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        (a - b).abs() <= tolerance
    }

    #[test]
    fn ln_gamma_meets_factorials_and_the_half() {
        for (n, f) in [(1.0, 1.0), (5.0, 24.0), (11.0, 3_628_800.0)] {
            assert!(close(ln_gamma(n), f64::ln(f), 1e-12), "{n}");
        }
        // Γ(1/2) = √π.
        assert!(close(
            ln_gamma(0.5),
            std::f64::consts::PI.sqrt().ln(),
            1e-13
        ));
    }

    #[test]
    fn t_quantiles_meet_the_published_table() {
        // Two-sided 95 % (the 0.975 quantile), as printed in the usual tables (NIST/SEMATECH
        // e-Handbook, table 1.3.6.7.2), to their three decimals.
        let table = [
            (1.0, 12.706),
            (2.0, 4.303),
            (5.0, 2.571),
            (10.0, 2.228),
            (20.0, 2.086),
            (30.0, 2.042),
            (31.0, 2.040),
            (40.0, 2.021),
            (50.0, 2.009),
            (60.0, 2.000),
            (100.0, 1.984),
        ];
        for (df, t) in table {
            assert!(
                close(t95(df), t, 0.0005),
                "df {df}: {} against {t}",
                t95(df)
            );
        }
        // Two-sided 99 % and 90 % at 10 degrees of freedom.
        assert!(close(t_two_sided_quantile(0.01, 10.0), 3.169, 0.0005));
        assert!(close(t_two_sided_quantile(0.10, 10.0), 1.812, 0.0005));
        // Far out, t meets the normal's 1.95996.
        assert!(close(t95(1e7), 1.959_964, 1e-5));
        assert!(t95(0.0).is_infinite());
    }

    #[test]
    fn t_tails_are_exact_where_they_have_a_closed_form() {
        // One degree of freedom is Cauchy: P(|t| > 1) = 1/2; two: P(|t| > t) = 1 − t/√(2 + t²).
        assert!(close(t_two_sided_p(1.0, 1.0), 0.5, 1e-14));
        for t in [0.5_f64, 1.0, 3.0, 10.0] {
            let exact = 1.0 - t / (2.0 + t * t).sqrt();
            assert!(close(t_two_sided_p(t, 2.0), exact, 1e-13), "{t}");
        }
        assert_eq!(t_two_sided_p(0.0, 7.0), 1.0);
        assert!(close(t_two_sided_p(t95(13.4), 13.4), 0.05, 1e-12));
    }

    #[test]
    fn chi_square_tails_meet_the_published_table() {
        // Upper 5 % and 1 % points (NIST/SEMATECH e-Handbook, table 1.3.6.7.4).
        for (df, x, p) in [
            (1.0, 3.841, 0.05),
            (2.0, 5.991, 0.05),
            (3.0, 7.815, 0.05),
            (10.0, 18.307, 0.05),
            (2.0, 9.210, 0.01),
            (30.0, 50.892, 0.01),
        ] {
            assert!(close(chi_square_p(x, df), p, 2e-5), "df {df}");
        }
        // Two degrees of freedom: exactly e^(−x/2).
        assert!(close(chi_square_p(10.708, 2.0), (-5.354f64).exp(), 1e-14));
    }

    #[test]
    fn fisher_s_exact_test_meets_known_cases() {
        // Fisher's tea-tasting table: 3 of 4 right each way, two-sided p = 34/70.
        assert!(close(fisher_exact(3, 1, 1, 3), 34.0 / 70.0, 1e-12));
        // A table as extreme as it can be: 1 / C(8, 4), twice.
        assert!(close(fisher_exact(4, 0, 0, 4), 2.0 / 70.0, 1e-12));
        // The same proportions: nothing to find.
        assert!(close(fisher_exact(5, 5, 5, 5), 1.0, 1e-12));
        // The replication's earlier wins, 2 of 100 against the paper's 11 of 100 (by the
        // hypergeometric sum in exact rationals: 0.018414).
        assert!(close(fisher_exact(2, 98, 11, 89), 0.018_414, 5e-6));
    }

    #[test]
    fn pearson_s_test_counts_its_categories() {
        let (x, df, p) = chi_square_two_samples(&[89, 2, 9], &[87, 11, 2]);
        assert_eq!(df, 2);
        assert!(close(x, 10.708_041_958, 1e-8), "{x}");
        assert!(close(p, (-x / 2.0).exp(), 1e-14));
        // A category empty in both is no category.
        let (_, df, _) = chi_square_two_samples(&[3, 0, 4], &[5, 0, 1]);
        assert_eq!(df, 1);
    }

    #[test]
    fn p_values_print_as_reports_show_them() {
        assert_eq!(p_clause("p", 0.04995), "p = 0.050");
        assert_eq!(p_clause("Holm p", 0.0017), "Holm p = 0.0017");
        assert_eq!(p_clause("p", 0.00042), "p = 0.00042");
        assert_eq!(p_clause("p", 3e-6), "p < 0.0001");
    }

    #[test]
    fn holm_steps_down_and_stays_monotone() {
        let adjusted = holm(&[0.01, 0.04, 0.03, 0.005]);
        // Sorted: 0.005·4, 0.01·3, 0.03·2, 0.04·1 → 0.02, 0.03, 0.06, max(0.06, 0.04).
        let expect = [0.03, 0.06, 0.06, 0.02];
        for (a, e) in adjusted.iter().zip(expect) {
            assert!(close(*a, e, 1e-15), "{adjusted:?}");
        }
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
        assert!(holm(&[]).is_empty());
    }
}
