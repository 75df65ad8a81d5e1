//! The figures a covariance model is judged by: L, C1, C2 and baselines.
//!
//! The figures a covariance model is judged by: L (mean v^T S^-1 v over unit labels),
//! C1 and C2 (mean share |D_m^T v|^2 of the label that the first one or two DoFs
//! reproduce), and the baselines' covariances they are compared with.

use adof_core::{Covariance, CovarianceError, DMatrix, DVector, SignRule};
use adof_data::dataset::{LabelWeighting, label_covariance};
use adof_data::reference_data::ReferenceRow;
use serde::{Deserialize, Serialize};

/// L, C1 and C2 over a set of labelled rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// Labelled rows scored.
    pub rows: usize,
    /// Mean v^T S^-1 v (4.0 for S = I/4, 1.0 at best).
    #[serde(rename = "L")]
    pub loss: f64,
    /// Mean share of the label along the first DoF.
    #[serde(rename = "C1")]
    pub c1: f64,
    /// Mean share of the label in the span of the first two DoFs.
    #[serde(rename = "C2")]
    pub c2: f64,
}

/// Running sums of [`Scores`].
#[derive(Debug, Clone, Copy, Default)]
pub struct ScoreSum {
    rows: usize,
    loss: f64,
    c1: f64,
    c2: f64,
}

impl ScoreSum {
    /// Adds one unit `label` scored against `covariance` (both in the same label space).
    pub fn add(&mut self, covariance: &Covariance, label: &[f64; 4]) {
        let v = DVector::from_row_slice(label);
        let inverse = covariance
            .matrix()
            .clone()
            .cholesky()
            .map(|c| c.inverse())
            .unwrap_or_else(|| DMatrix::from_element(4, 4, f64::NAN));
        let set = covariance.dof_set(SignRule::default(), None);
        let along = |i: usize| set.dof(i).map_or(0.0, |d| d.dot(&v).powi(2));
        self.rows += 1;
        self.loss += (v.transpose() * inverse * &v)[(0, 0)];
        self.c1 += along(0);
        self.c2 += along(0) + along(1);
    }

    /// The means.
    pub fn scores(&self) -> Scores {
        let n = self.rows.max(1) as f64;
        Scores {
            rows: self.rows,
            loss: self.loss / n,
            c1: self.c1 / n,
            c2: self.c2 / n,
        }
    }
}

/// Scores one fixed covariance on every labelled row of `rows` under `weighting`.
pub fn score_fixed<'a>(
    covariance: &Covariance,
    rows: impl IntoIterator<Item = &'a ReferenceRow>,
    weighting: &LabelWeighting,
) -> Scores {
    let mut sum = ScoreSum::default();
    for row in rows {
        if let Some(label) = weighting.label(row.command) {
            sum.add(covariance, &label);
        }
    }
    sum.scores()
}

/// The fixed covariances a model is compared with, computed from its training labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineCovariances {
    /// The second moment of the training labels (a model that ignores its input).
    #[serde(rename = "static")]
    pub static_labels: Vec<Vec<f64>>,
    /// Diagonal, S_ii proportional to the root of the mean squared label component (the
    /// best diagonal S for L); its first two DoFs are the best fixed cardinal pair.
    pub cardinal: Vec<Vec<f64>>,
}

impl BaselineCovariances {
    /// From the training rows' labels under `weighting`; `None` without labels.
    pub fn from_rows<'a>(
        rows: impl IntoIterator<Item = &'a ReferenceRow> + Clone,
        weighting: &LabelWeighting,
    ) -> Option<Self> {
        let moments = label_covariance(rows, weighting, 1e-7)?;
        let roots: Vec<f64> = (0..4).map(|i| moments.matrix()[(i, i)].sqrt()).collect();
        let total: f64 = roots.iter().sum();
        // A tiny tie-break keeps the eigen order of equal entries stable.
        let cardinal = DMatrix::from_fn(4, 4, |i, j| {
            if i == j {
                roots[i] / total + 1e-9 * (4 - i) as f64
            } else {
                0.0
            }
        });
        Some(Self {
            static_labels: rows_of(moments.matrix()),
            cardinal: rows_of(&cardinal),
        })
    }

    /// The static covariance, checked.
    pub fn static_covariance(&self) -> Result<Covariance, CovarianceError> {
        covariance_of(&self.static_labels)
    }

    /// The best static covariance for L: the square root of the second moment, scaled to
    /// trace 1 (minimises the mean v^T S^-1 v over all fixed S; same DoFs as the static
    /// covariance, so the same C1 and C2).
    pub fn static_root_covariance(&self) -> Result<Covariance, CovarianceError> {
        let moments = self.static_covariance()?;
        let set = moments.dof_set(SignRule::default(), None);
        let roots = set.weights().map(|w| w.max(0.0).sqrt());
        let vectors = set.matrix();
        let root = vectors * DMatrix::from_diagonal(&roots) * vectors.transpose();
        let trace = root.trace();
        Covariance::new(root / trace)
    }

    /// The cardinal covariance, checked.
    pub fn cardinal_covariance(&self) -> Result<Covariance, CovarianceError> {
        covariance_of(&self.cardinal)
    }
}

fn rows_of(matrix: &DMatrix<f64>) -> Vec<Vec<f64>> {
    matrix
        .row_iter()
        .map(|row| row.iter().copied().collect())
        .collect()
}

fn covariance_of(rows: &[Vec<f64>]) -> Result<Covariance, CovarianceError> {
    let n = rows.len();
    if let Some(row) = rows.iter().find(|r| r.len() != n) {
        return Err(CovarianceError::NotSquare {
            rows: n,
            cols: row.len(),
        });
    }
    Covariance::new(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(command: [f64; 4]) -> ReferenceRow {
        ReferenceRow {
            command,
            ..Default::default()
        }
    }

    #[test]
    fn uninformed_covariance_scores_four() {
        let s = Covariance::new(DMatrix::identity(4, 4) * 0.25).unwrap();
        let rows = [row([1.0, 0.0, 0.0, 0.0]), row([0.3, 0.4, 0.0, 0.0])];
        let scores = score_fixed(&s, &rows, &LabelWeighting::UNIT);
        assert_eq!(scores.rows, 2);
        assert!((scores.loss - 4.0).abs() < 1e-9, "{scores:?}");
    }

    #[test]
    fn cardinal_baseline_offers_the_most_used_axes() {
        let rows: Vec<ReferenceRow> = [[1.0, 0.0, 0.0, 0.0]; 5]
            .into_iter()
            .chain([[0.0, 0.0, 0.7, 0.0]; 3])
            .chain([[0.0, 1.0, 0.0, 0.0]; 1])
            .map(row)
            .collect();
        let baselines = BaselineCovariances::from_rows(&rows, &LabelWeighting::UNIT).unwrap();
        let cardinal = baselines.cardinal_covariance().unwrap();
        let scores = score_fixed(&cardinal, &rows, &LabelWeighting::UNIT);
        assert!((scores.c1 - 5.0 / 9.0).abs() < 1e-9, "{scores:?}");
        assert!((scores.c2 - 8.0 / 9.0).abs() < 1e-9, "{scores:?}");
        let fixed = baselines.static_covariance().unwrap();
        let static_scores = score_fixed(&fixed, &rows, &LabelWeighting::UNIT);
        assert!(static_scores.loss < 4.0 && static_scores.c2 >= scores.c2 - 1e-9);
    }
}
