//! Means with intervals, medians and paired t-tests for the reports.
//!
//! The statistics of the reports (the paper's Table 1): means with 95 % intervals, medians,
//! and paired t-tests with their p-values, on `statrs` (Student's t distribution, its
//! survival function for the p-values, means and standard deviations); only the paired
//! test's edge cases (equal pairs, equal differences) are this file's own.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::Statistics;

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
    values.mean()
}

/// Median of `values` (NaN when empty).
pub fn median(values: &[f64]) -> f64 {
    adof_data::motion::median(values).unwrap_or(f64::NAN)
}

/// Sample standard deviation (n - 1; NaN below two values).
pub fn sample_sd(values: &[f64]) -> f64 {
    values.std_dev()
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
        2.0 * t_sf(t.abs(), df)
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

/// Student's t with `df` degrees of freedom (None unless `df` > 0).
fn students_t(df: f64) -> Option<StudentsT> {
    StudentsT::new(0.0, 1.0, df).ok()
}

/// P(T <= t) for Student's t with `df` degrees of freedom (NaN unless `df` > 0).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    students_t(df).map_or(f64::NAN, |d| d.cdf(t))
}

/// P(T > t), the survival function, computed directly (no `1 - cdf` cancellation, so
/// small p-values keep their digits; NaN unless `df` > 0).
pub fn t_sf(t: f64, df: f64) -> f64 {
    students_t(df).map_or(f64::NAN, |d| d.sf(t))
}

/// The `p` quantile of Student's t with `df` degrees of freedom (NaN outside 0..=1 or
/// unless `df` > 0).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    match students_t(df) {
        Some(d) if (0.0..=1.0).contains(&p) => d.inverse_cdf(p),
        _ => f64::NAN,
    }
}
