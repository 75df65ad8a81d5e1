//! Small CSV tables of plain values (`adof eval`'s episodes, a study's runs): the header
//! is checked, each row split into its fields, and a field that does not parse is an error
//! naming file, line and column.

use std::path::Path;
use std::str::FromStr;

/// One row of a table being read.
#[derive(Debug)]
pub struct Row<'a> {
    path: &'a Path,
    line: usize,
    columns: &'a [&'a str],
    fields: Vec<&'a str>,
}

impl Row<'_> {
    /// The text of field `column`.
    pub fn text(&self, column: usize) -> &str {
        self.fields[column]
    }

    /// Field `column`, parsed.
    pub fn parse<T: FromStr>(&self, column: usize) -> Result<T, String> {
        let text = self.fields[column];
        text.parse()
            .map_err(|_| self.error(column, format!("cannot read `{text}`")))
    }

    /// Field `column` as a finite number.
    pub fn finite(&self, column: usize) -> Result<f64, String> {
        let value: f64 = self.parse(column)?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(column, format!("not finite: {value}")))
        }
    }

    /// `message` about field `column`, with file, line and column.
    pub fn error(&self, column: usize, message: String) -> String {
        format!(
            "{}:{}: column {}: {message}",
            self.path.display(),
            self.line,
            self.columns[column]
        )
    }
}

/// Reads the table at `path` whose header is `columns`: one `T` per non-empty row, made
/// by `row`.
pub fn read_table<T>(
    path: &Path,
    columns: &[&str],
    row: impl Fn(&Row) -> Result<T, String>,
) -> Result<Vec<T>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let header = columns.join(",");
    match lines.next() {
        Some((_, first)) if first.trim() == header => {}
        _ => {
            return Err(format!(
                "{}:1: expected the header `{header}`",
                path.display()
            ));
        }
    }
    let mut rows = Vec::new();
    for (index, line) in lines {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != columns.len() {
            return Err(format!(
                "{}:{}: {} fields, expected {}",
                path.display(),
                index + 1,
                fields.len(),
                columns.len()
            ));
        }
        rows.push(row(&Row {
            path,
            line: index + 1,
            columns,
            fields,
        })?);
    }
    Ok(rows)
}
