//! Error values of the DoF maths: a bad covariance or mismatched dimensions, never a panic.

use thiserror::Error;

/// Why a covariance matrix was rejected. Every S that enters adof is checked; a rejected S
/// leaves the previous DoFs in place instead of producing NaN motions.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CovarianceError {
    /// The matrix is not square or has no rows.
    #[error("covariance must be a non-empty square matrix, got {rows} x {cols}")]
    NotSquare {
        /// Rows of the offending matrix.
        rows: usize,
        /// Columns of the offending matrix.
        cols: usize,
    },
    /// An entry is NaN or infinite.
    #[error("covariance entry ({row}, {col}) is not finite: {value}")]
    NotFinite {
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
        /// The entry itself.
        value: f64,
    },
    /// S differs from its transpose by more than the tolerance.
    #[error("covariance is not symmetric: S[{row},{col}] - S[{col},{row}] = {difference:e}")]
    NotSymmetric {
        /// Row of the worst asymmetric pair.
        row: usize,
        /// Column of the worst asymmetric pair.
        col: usize,
        /// Signed difference of the pair.
        difference: f64,
    },
    /// The smallest eigenvalue is not positive.
    #[error("covariance is not positive definite: smallest eigenvalue {smallest_eigenvalue:e}")]
    NotPositiveDefinite {
        /// The smallest eigenvalue found.
        smallest_eigenvalue: f64,
    },
    /// The vectors given to [`crate::Covariance::from_vectors`] were unusable.
    #[error("cannot build a covariance from vectors: {0}")]
    BadVectors(String),
}

/// Two operands whose sizes do not fit together.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("dimension mismatch in {what}: expected {expected}, got {actual}")]
pub struct DimensionError {
    /// What was being combined.
    pub what: &'static str,
    /// The size that fits.
    pub expected: usize,
    /// The size that was given.
    pub actual: usize,
}
