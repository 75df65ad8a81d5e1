//! Error values of the file formats: a file that cannot be read or written, bad JSON.

use thiserror::Error;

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
