//! The study's errors: a protocol entry, a results file that cannot be used.

use std::path::PathBuf;

/// Why a study cannot start or its results cannot be read or written; each names the
/// file, and the line and field where there is one.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A protocol entry of the settings file that the study cannot run with.
    #[error("{}", setting_text(.file, *.line, .field, .message))]
    Setting {
        /// The settings file.
        file: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// The field, e.g. `study.runs`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A file that cannot be read or written.
    #[error(transparent)]
    File(#[from] adof_data::FileError),
    /// A JSON file that does not read.
    #[error(transparent)]
    Json(#[from] adof_data::JsonError),
    /// A `runs.csv` that does not read.
    #[error(transparent)]
    Table(#[from] adof_data::table::TableError),
}

/// The result of the study's fallible functions.
pub type StudyResult<T> = Result<T, StudyError>;

fn setting_text(file: &std::path::Path, line: usize, field: &str, message: &str) -> String {
    let mut text = file.display().to_string();
    if line > 0 {
        text += &format!(":{line}");
    }
    if !field.is_empty() {
        text += &format!(": {field}");
    }
    format!("{text}: {message}")
}
