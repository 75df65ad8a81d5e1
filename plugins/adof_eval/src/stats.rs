//! The statistics of the reports (the paper's Table 1): means with 95 % intervals, medians,
//! and paired t-tests with their p-values, from Student's t distribution (regularised
//! incomplete beta function by continued fraction, as in Numerical Recipes).

use serde::{Deserialize, Serialize};

/// A paired t-test of `a - b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairedTest {
    /// Pairs.
    pub pairs: usize,
    /// Mean of the differences.
    pub mean_diff: f64,
    /// Sample standard deviation of the differences.
    pub sd_diff: f64,
    /// t statistic.
    pub t: f64,
    /// Degrees of freedom (pairs - 1).
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// One-sided p-value for "a is smaller than b" (mean difference below 0).
    pub p_less: f64,
}

/// Mean of `values` (NaN when empty).
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Median of `values` (NaN when empty).
pub fn median(values: &[f64]) -> f64 {
    adof_core::motion::median(values).unwrap_or(f64::NAN)
}

/// Sample standard deviation (n - 1; NaN below two values).
pub fn sample_sd(values: &[f64]) -> f64 {
    let m = mean(values);
    let n = values.len() as f64;
    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// The 95 % confidence interval of the mean (Student's t; NaN below two values).
pub fn mean_interval_95(values: &[f64]) -> [f64; 2] {
    let n = values.len() as f64;
    let half = t_quantile(0.975, n - 1.0) * sample_sd(values) / n.sqrt();
    let m = mean(values);
    [m - half, m + half]
}

/// The paired t-test of `a[i] - b[i]` (None below two pairs or with unequal lengths).
pub fn paired_t_test(a: &[f64], b: &[f64]) -> Option<PairedTest> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let diffs: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (mean_diff, sd_diff) = (mean(&diffs), sample_sd(&diffs));
    let df = diffs.len() as f64 - 1.0;
    // No difference at all (every pair equal) is t = 0, not 0 / 0.
    let t = if mean_diff == 0.0 && sd_diff == 0.0 {
        0.0
    } else {
        mean_diff / (sd_diff / (diffs.len() as f64).sqrt())
    };
    let p = if t.is_finite() {
        2.0 * (1.0 - t_cdf(t.abs(), df))
    } else if mean_diff == 0.0 {
        1.0
    } else {
        0.0
    };
    let p_less = if t.is_finite() {
        t_cdf(t, df)
    } else if mean_diff < 0.0 {
        0.0
    } else {
        1.0
    };
    Some(PairedTest {
        pairs: diffs.len(),
        mean_diff,
        sd_diff,
        t,
        df,
        p,
        p_less,
    })
}

/// P(T <= t) for Student's t with `df` degrees of freedom.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The `p` quantile of Student's t with `df` degrees of freedom (bisection on the CDF).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    let (mut low, mut high) = (-1e4, 1e4);
    for _ in 0..200 {
        let mid = (low + high) / 2.0;
        if t_cdf(mid, df) < p {
            low = mid;
        } else {
            high = mid;
        }
    }
    (low + high) / 2.0
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7).
fn ln_gamma(x: f64) -> f64 {
    const COEFFICIENTS: [f64; 9] = [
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
        // Reflection.
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = COEFFICIENTS[0];
    for (i, c) in COEFFICIENTS.iter().enumerate().skip(1) {
        sum += c / (x + i as f64);
    }
    let t = x + 7.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// The regularised incomplete beta function I_x(a, b).
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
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

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / if d.abs() < TINY { TINY } else { d };
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        let step = |numerator: f64, c: &mut f64, d: &mut f64| {
            *d = 1.0 + numerator * *d;
            *d = 1.0 / if d.abs() < TINY { TINY } else { *d };
            *c = 1.0 + numerator / *c;
            if c.abs() < TINY {
                *c = TINY;
            }
            *d * *c
        };
        let even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        h *= step(even, &mut c, &mut d);
        let odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        let delta = step(odd, &mut c, &mut d);
        h *= delta;
        if (delta - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}
