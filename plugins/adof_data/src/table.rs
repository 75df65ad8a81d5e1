//! Small CSV tables of plain records, read and written through serde.
//!
//! Small CSV tables of plain records (`adof eval`'s episodes, a study's runs), read and
//! written by the `csv` crate through the records' serde derives: fields are quoted where
//! they need it, the header is checked, and a field that does not read is an error naming
//! file, line and column.

use std::path::{Path, PathBuf};

use crate::reference_data::csv_record_line;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// What is wrong with a table, and where: each names the file, and the line and column
/// where there is one.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file cannot be read.
    #[error(transparent)]
    Read(#[from] crate::FileError),
    /// The first line is not the expected header.
    #[error("{}:1: expected the header `{expected}`", file.display())]
    Header {
        /// The table's file.
        file: PathBuf,
        /// The header it must have.
        expected: String,
    },
    /// A row has too many or too few fields.
    #[error("{}:{line}: {found} fields, expected {expected}", file.display())]
    FieldCount {
        /// The table's file.
        file: PathBuf,
        /// 1-based line of the row.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields expected (the header's).
        expected: usize,
    },
    /// A field's value cannot be used.
    #[error("{}:{line}: column {column}: {message}", file.display())]
    Field {
        /// The table's file.
        file: PathBuf,
        /// 1-based line of the row.
        line: usize,
        /// The column's name.
        column: String,
        /// What is wrong with the value.
        message: String,
    },
    /// A row cannot be written as CSV.
    #[error("cannot write a row as CSV: {0}")]
    Encode(String),
    /// The text is not CSV at this line (or cannot be written as CSV, line 0).
    #[error("{}:{line}: {message}", file.display())]
    Csv {
        /// The table's file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The csv crate's message.
        message: String,
    },
}

/// Reads the file at `path` for [`parse_table`].
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, TableError> {
    Ok(std::fs::read(path).map_err(crate::FileError::read(path))?)
}

/// A check of one record read: `Err((column, message))` refuses it.
pub type RecordCheck<'a, T> = &'a dyn Fn(&T) -> Result<(), (&'static str, String)>;

/// `rows` as CSV text: the header `columns`, then one line per row.
pub fn table_text<T: Serialize>(columns: &[&str], rows: &[T]) -> Result<String, TableError> {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    writer.write_record(columns).map_err(encode_error)?;
    serialized(writer, rows)
}

/// One record as a CSV line without its line end (for files appended row by row).
pub fn record_line<T: Serialize>(row: &T) -> Result<String, TableError> {
    let writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let text = serialized(writer, std::slice::from_ref(row))?;
    Ok(text.trim_end_matches(['\r', '\n']).to_string())
}

/// The text of `writer` once `rows` are written to it.
fn serialized<T: Serialize>(
    mut writer: csv::Writer<Vec<u8>>,
    rows: &[T],
) -> Result<String, TableError> {
    for row in rows {
        writer.serialize(row).map_err(encode_error)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| TableError::Encode(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| TableError::Encode(e.to_string()))
}

fn encode_error(error: csv::Error) -> TableError {
    TableError::Encode(error.to_string())
}

/// Writes `rows` under the header `columns` to `path`.
pub fn write_table<T: Serialize>(
    path: &Path,
    columns: &[&str],
    rows: &[T],
) -> Result<(), crate::FileError> {
    let text = table_text(columns, rows).map_err(|e| crate::FileError::unwritable(path, e))?;
    crate::files::write_atomically(path, text.as_bytes())
}

/// Parses table `text` whose header is `columns`: one `T` per row, each passing `check`
/// (blank lines are skipped); `path` only names the source in errors.
pub fn parse_table<T: DeserializeOwned>(
    path: &Path,
    text: &[u8],
    columns: &[&str],
    check: RecordCheck<T>,
) -> Result<Vec<T>, TableError> {
    let file = || path.to_path_buf();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        // Fields are read as written (text keeps its spaces); only the header is trimmed.
        .trim(csv::Trim::Headers)
        .from_reader(text);
    let mut records = reader.records();
    match records.next() {
        Some(Ok(first)) if first.iter().eq(columns.iter().copied()) => {}
        _ => {
            return Err(TableError::Header {
                file: file(),
                expected: columns.join(","),
            });
        }
    }
    let mut rows = Vec::new();
    for record in records {
        let record = record.map_err(|e| described(path, text, &e, columns))?;
        let line = csv_record_line(text, record.position());
        let field_error = |column: &str, message: String| TableError::Field {
            file: file(),
            line,
            column: column.to_string(),
            message,
        };
        let row: T = record.deserialize(None).map_err(|e| match e.kind() {
            csv::ErrorKind::Deserialize { err, .. } => {
                let column = err.field().and_then(|f| columns.get(f as usize));
                field_error(column.copied().unwrap_or("?"), err.kind().to_string())
            }
            _ => described(path, text, &e, columns),
        })?;
        check(&row).map_err(|(column, message)| field_error(column, message))?;
        rows.push(row);
    }
    Ok(rows)
}

/// A csv error that is not about one field's value, with file and line.
fn described(path: &Path, text: &[u8], error: &csv::Error, columns: &[&str]) -> TableError {
    let line = csv_record_line(text, error.position());
    match error.kind() {
        csv::ErrorKind::UnequalLengths { len, .. } => TableError::FieldCount {
            file: path.to_path_buf(),
            line,
            found: *len as usize,
            expected: columns.len(),
        },
        _ => TableError::Csv {
            file: path.to_path_buf(),
            line,
            message: error.to_string(),
        },
    }
}

/// `Err` naming `column` unless `value` is finite (for [`RecordCheck`]s).
pub fn finite(column: &'static str, value: f64) -> Result<(), (&'static str, String)> {
    if value.is_finite() {
        Ok(())
    } else {
        Err((column, format!("not finite: {value}")))
    }
}
