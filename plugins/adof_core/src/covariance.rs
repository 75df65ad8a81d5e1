//! A checked covariance of intended motions and its complete DoF set.
//!
//! A checked covariance S of intended motions and its complete DoF set (eigenvectors,
//! largest eigenvalue first), as in eq. 12-13 of Goldau & Frese (2021).

use nalgebra::{DMatrix, DVector};

use crate::{CompleteDofSet, CovarianceError, SignRule, apply_sign_rule};

/// Relative tolerance for the symmetry check: |S_ij - S_ji| <= tol * max(1, max |S|).
pub const SYMMETRY_TOLERANCE: f64 = 1e-6;

/// A symmetric positive definite n x n matrix, validated on construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Covariance {
    matrix: DMatrix<f64>,
    /// Eigenvectors as columns, sorted by descending eigenvalue, and those eigenvalues:
    /// computed once by the positive-definiteness check.
    dofs: DMatrix<f64>,
    eigenvalues: DVector<f64>,
}

/// The weight an oracle's S ([`Covariance::along`]) gives the directions it does not
/// intend (the first DoF's weight is 1 + this).
pub const ORACLE_EPS: f64 = 0.01;

impl Covariance {
    /// The covariance of motions along `direction` alone, d d^T / |d|^2 + eps I: its first
    /// DoF is the direction (up to sign), the others share the rest (an oracle's S, for any
    /// n). `None` for a direction of length below 1e-9 or not finite.
    pub fn along(direction: &[f64], eps: f64) -> Option<Self> {
        let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm >= 1e-9 && norm.is_finite()) {
            return None;
        }
        let n = direction.len();
        let s = DMatrix::from_fn(n, n, |i, j| {
            direction[i] * direction[j] / (norm * norm) + if i == j { eps } else { 0.0 }
        });
        Self::new(s).ok()
    }

    /// Checks `matrix` (finite, square, symmetric within [`SYMMETRY_TOLERANCE`], positive
    /// definite) and symmetrises it exactly.
    pub fn new(matrix: DMatrix<f64>) -> Result<Self, CovarianceError> {
        let (rows, cols) = matrix.shape();
        if rows == 0 || rows != cols {
            return Err(CovarianceError::NotSquare { rows, cols });
        }
        if let Some((index, value)) = matrix.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            // nalgebra stores column-major.
            return Err(CovarianceError::NotFinite {
                row: index % rows,
                col: index / rows,
                value: *value,
            });
        }
        let scale = matrix.amax().max(1.0);
        let mut worst = (0, 0, 0.0_f64);
        for row in 0..rows {
            for col in row + 1..cols {
                let difference = matrix[(row, col)] - matrix[(col, row)];
                if difference.abs() > worst.2.abs() {
                    worst = (row, col, difference);
                }
            }
        }
        if worst.2.abs() > SYMMETRY_TOLERANCE * scale {
            return Err(CovarianceError::NotSymmetric {
                row: worst.0,
                col: worst.1,
                difference: worst.2,
            });
        }
        let symmetric = (&matrix + matrix.transpose()) * 0.5;
        let eigen = symmetric.clone().symmetric_eigen();
        let smallest_eigenvalue = eigen.eigenvalues.min();
        if smallest_eigenvalue.is_nan() || smallest_eigenvalue <= 0.0 {
            return Err(CovarianceError::NotPositiveDefinite {
                smallest_eigenvalue,
            });
        }
        let mut order: Vec<usize> = (0..rows).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let mut dofs = DMatrix::<f64>::zeros(rows, rows);
        let mut eigenvalues = DVector::<f64>::zeros(rows);
        for (target, &source) in order.iter().enumerate() {
            dofs.set_column(target, &eigen.eigenvectors.column(source));
            eigenvalues[target] = eigen.eigenvalues[source];
        }
        Ok(Self {
            matrix: symmetric,
            dofs,
            eigenvalues,
        })
    }

    /// The covariance layer of the paper's network: normalise each of the k vectors (each
    /// of length n), average their outer products and add `eps * I`. The result has trace
    /// `1 + n * eps`. Fails on no vectors, unequal lengths, or a zero or non-finite vector.
    pub fn from_vectors(vectors: &[DVector<f64>], eps: f64) -> Result<Self, CovarianceError> {
        let Some(first) = vectors.first() else {
            return Err(CovarianceError::BadVectors("no vectors".into()));
        };
        if !(eps.is_finite() && eps > 0.0) {
            return Err(CovarianceError::BadVectors(format!(
                "eps must be positive, got {eps}"
            )));
        }
        let n = first.len();
        let mut sum = DMatrix::<f64>::zeros(n, n);
        for (index, vector) in vectors.iter().enumerate() {
            if vector.len() != n {
                return Err(CovarianceError::BadVectors(format!(
                    "vector {index} has length {}, expected {n}",
                    vector.len()
                )));
            }
            let norm = vector.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(CovarianceError::BadVectors(format!(
                    "vector {index} has norm {norm}"
                )));
            }
            let unit = vector / norm;
            sum += &unit * unit.transpose();
        }
        let matrix = sum / vectors.len() as f64 + DMatrix::identity(n, n) * eps;
        Self::new(matrix)
    }

    /// Number of DoFs n.
    pub fn dim(&self) -> usize {
        self.matrix.nrows()
    }

    /// The validated symmetric matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// The complete DoF set: eigenvectors as columns, sorted by descending eigenvalue, each
    /// oriented by `sign_rule` (with `previous` for [`SignRule::MatchPrevious`]).
    pub fn dof_set(
        &self,
        sign_rule: SignRule,
        previous: Option<&CompleteDofSet>,
    ) -> CompleteDofSet {
        let unsigned = CompleteDofSet::from_parts(self.dofs.clone(), self.eigenvalues.clone());
        apply_sign_rule(unsigned, sign_rule, previous)
    }

    /// tr(D^T S D): the expected squared length of the intended motion that D can
    /// reproduce (the quantity the top-m eigenvectors maximise).
    pub fn captured_variance(&self, dofs: &DMatrix<f64>) -> f64 {
        (dofs.transpose() * &self.matrix * dofs).trace()
    }
}
