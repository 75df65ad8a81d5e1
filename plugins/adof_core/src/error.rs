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

/// A file that cannot be read or written, named with the system's reason.
#[derive(Debug, Error)]
pub enum FileError {
    /// The file (or folder) cannot be read.
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        /// The file.
        file: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file (or folder) cannot be written or created.
    #[error("{}: cannot write: {source}", file.display())]
    Write {
        /// The file.
        file: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
}

impl FileError {
    /// A read error of `file`, for `map_err`.
    pub fn read(file: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self::Read {
            file: file.to_path_buf(),
            source,
        }
    }

    /// A write error of `file`, for `map_err`.
    pub fn write(file: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self::Write {
            file: file.to_path_buf(),
            source,
        }
    }

    /// A write error of `file` whose cause is not the system's (a value that does not
    /// encode, a library's own error).
    pub fn unwritable(
        file: &std::path::Path,
        cause: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self::write(file)(std::io::Error::other(cause))
    }

    /// The file at fault.
    pub fn file(&self) -> &std::path::Path {
        match self {
            Self::Read { file, .. } | Self::Write { file, .. } => file,
        }
    }
}

/// A JSON file whose text does not read: where, and the JSON reader's message (which
/// names the field).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{}:{line}:{column}: {message}", file.display())]
pub struct JsonError {
    /// The file.
    pub file: std::path::PathBuf,
    /// 1-based line (0 where the reader names none).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The JSON reader's message.
    pub message: String,
}

impl JsonError {
    /// The error of `file`'s text, for `map_err` on `serde_json`'s results.
    pub fn of(file: &std::path::Path) -> impl FnOnce(serde_json::Error) -> Self + '_ {
        move |error| Self {
            file: file.to_path_buf(),
            line: error.line(),
            column: error.column(),
            message: error.to_string(),
        }
    }
}
