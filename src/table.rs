//! Small CSV tables of plain records (`adof eval`'s episodes, a study's runs), read and
//! written by the `csv` crate through the records' serde derives: fields are quoted where
//! they need it, the header is checked, and a field that does not read is an error naming
//! file, line and column.

use std::path::Path;

use adof_core::reference_data::csv_record_line;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// A check of one record read: `Err((column, message))` refuses it.
pub type RecordCheck<'a, T> = &'a dyn Fn(&T) -> Result<(), (&'static str, String)>;

/// `rows` as CSV text: the header `columns`, then one line per row.
pub fn table_text<T: Serialize>(columns: &[&str], rows: &[T]) -> Result<String, String> {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    writer.write_record(columns).map_err(|e| e.to_string())?;
    serialized(writer, rows)
}

/// One record as a CSV line without its line end (for files appended row by row).
pub fn record_line<T: Serialize>(row: &T) -> Result<String, String> {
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
) -> Result<String, String> {
    for row in rows {
        writer.serialize(row).map_err(|e| e.to_string())?;
    }
    let bytes = writer.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// Writes `rows` under the header `columns` to `path`.
pub fn write_table<T: Serialize>(path: &Path, columns: &[&str], rows: &[T]) -> Result<(), String> {
    let text = table_text(columns, rows).map_err(|e| format!("{}: {e}", path.display()))?;
    adof_core::files::write_atomically(path, text.as_bytes())
}

/// Parses table `text` whose header is `columns`: one `T` per row, each passing `check`
/// (blank lines are skipped); `path` only names the source in errors.
pub fn parse_table<T: DeserializeOwned>(
    path: &Path,
    text: &[u8],
    columns: &[&str],
    check: RecordCheck<T>,
) -> Result<Vec<T>, String> {
    let at = |line: usize| format!("{}:{line}", path.display());
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        // Fields are read as written (text keeps its spaces); only the header is trimmed.
        .trim(csv::Trim::Headers)
        .from_reader(text);
    let mut records = reader.records();
    let header = columns.join(",");
    match records.next() {
        Some(Ok(first)) if first.iter().eq(columns.iter().copied()) => {}
        _ => return Err(format!("{}: expected the header `{header}`", at(1))),
    }
    let mut rows = Vec::new();
    for record in records {
        let record = record.map_err(|e| described(path, text, &e, columns))?;
        let line = csv_record_line(text, record.position());
        let column_error =
            |column: &str, message: String| format!("{}: column {column}: {message}", at(line));
        let row: T = record.deserialize(None).map_err(|e| match e.kind() {
            csv::ErrorKind::Deserialize { err, .. } => {
                let column = err.field().and_then(|f| columns.get(f as usize));
                column_error(column.copied().unwrap_or("?"), err.kind().to_string())
            }
            _ => described(path, text, &e, columns),
        })?;
        check(&row).map_err(|(column, message)| column_error(column, message))?;
        rows.push(row);
    }
    Ok(rows)
}

/// A csv error that is not about one field's value, with file and line.
fn described(path: &Path, text: &[u8], error: &csv::Error, columns: &[&str]) -> String {
    let line = csv_record_line(text, error.position());
    match error.kind() {
        csv::ErrorKind::UnequalLengths { len, .. } => format!(
            "{}:{line}: {len} fields, expected {}",
            path.display(),
            columns.len()
        ),
        _ => format!("{}:{line}: {error}", path.display()),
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
