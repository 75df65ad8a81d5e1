//! Reader of the original study's recorded demonstrations in their CSV format.
//!
//! Reader for the reference CSV format of the original study's demonstrations: a header,
//! 12 numeric columns (a 13th empty one in some files), all-zero rows between runs.
//!
//! Every malformed input is reported as a [`DataError`] naming file, line and column.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::fingers::{NOMINAL_FRAME_S, estimate_finger_closure, estimate_frame_time};
pub use crate::reference_row::{
    COLUMNS, MIN_RUN_ROWS, MIRROR_SIGNS, ReferenceRow, Sequence, csv_line,
};

/// What is wrong with a reference file, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct DataError {
    /// The file being read.
    pub file: PathBuf,
    /// 1-based line number (0 when the whole file is at fault).
    pub line: usize,
    /// The column name, where one field is at fault.
    pub column: Option<&'static str>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if let Some(column) = self.column {
            write!(f, ", column {column}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for DataError {}

/// Reads a reference CSV file into its sequences (separator rows removed, unlabelled rows
/// kept: replay needs them; training drops them).
pub fn read_file(path: &Path) -> Result<Vec<Sequence>, DataError> {
    let text = std::fs::read_to_string(path).map_err(|error| DataError {
        file: path.to_path_buf(),
        line: 0,
        column: None,
        message: format!("cannot read: {error}"),
    })?;
    parse(path, &text)
}

/// One file's sequences, as read by [`read_paths`].
#[derive(Debug, Clone, PartialEq)]
pub struct DataFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its runs, in order.
    pub sequences: Vec<Sequence>,
}

/// The demonstrator of a file: the name of the folder it lies in (the datasets keep one
/// folder per person).
pub fn person_of(path: &Path) -> String {
    path.parent()
        .and_then(Path::file_name)
        .map_or_else(String::new, |name| name.to_string_lossy().into_owned())
}

/// Reads every CSV file under each of `paths` (files or folders, recursively), in order.
pub fn read_paths(paths: &[PathBuf]) -> Result<Vec<DataFile>, DataError> {
    let mut files = Vec::new();
    for path in paths {
        for file in csv_files(path)? {
            let sequences = read_file(&file)?;
            files.push(DataFile {
                path: file,
                sequences,
            });
        }
    }
    Ok(files)
}

/// All `.csv` files under `path` (itself if it is a file), recursively, sorted, as the
/// original's loader read data folders.
pub fn csv_files(path: &Path) -> Result<Vec<PathBuf>, DataError> {
    let error = |message: String| DataError {
        file: path.to_path_buf(),
        line: 0,
        column: None,
        message,
    };
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files = Vec::new();
    for entry in walkdir::WalkDir::new(path).follow_links(true) {
        // walkdir's error names the entry it could not read.
        let entry = entry.map_err(|e| error(format!("cannot read folder: {e}")))?;
        if entry.file_type().is_file()
            && entry
                .path()
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            files.push(entry.into_path());
        }
    }
    // Sorted by path, component by component, as before the walk was walkdir's.
    files.sort();
    Ok(files)
}

/// The 1-based line on which the CSV record at `position` in `text` starts. The `csv`
/// crate gives a record the position its read began at, before any blank lines it skipped,
/// so those lines are counted here.
pub fn csv_record_line(text: &[u8], position: Option<&csv::Position>) -> usize {
    let Some(position) = position else { return 0 };
    let start = usize::try_from(position.byte()).unwrap_or(usize::MAX);
    let skipped = text
        .get(start..)
        .unwrap_or_default()
        .iter()
        .take_while(|&&b| b == b'\n' || b == b'\r')
        .filter(|&&b| b == b'\n')
        .count();
    position.line() as usize + skipped
}

/// Parses reference CSV `text`; `path` only names the source in errors. Fields are read
/// by the `csv` crate (quotes honoured, spaces around a field trimmed); lines that are
/// empty or only spaces are skipped.
pub fn parse(path: &Path, text: &str) -> Result<Vec<Sequence>, DataError> {
    let error = |line: usize, column: Option<&'static str>, message: String| DataError {
        file: path.to_path_buf(),
        line,
        column,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut records = reader.records().filter_map(|record| {
        let line = |position| csv_record_line(text.as_bytes(), position);
        match record {
            Ok(r) if r.len() == 1 && r[0].is_empty() => None,
            Ok(r) => Some(Ok((line(r.position()), r))),
            Err(e) => Some(Err(error(line(e.position()), None, e.to_string()))),
        }
    });
    let Some(header) = records.next().transpose()? else {
        return Err(error(0, None, "empty file: no header row".into()));
    };
    let (header_line, names) = header;
    // Some of the original files carry a placeholder header of column letters.
    const LETTERS: [&str; 12] = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L"];
    let known =
        |expected: &[&str]| names.len() >= 12 && names.iter().take(12).eq(expected.iter().copied());
    if !known(&COLUMNS) && !known(&LETTERS) {
        let found: Vec<&str> = names.iter().collect();
        return Err(error(
            header_line,
            None,
            format!(
                "header must start with {}, found {:?}",
                COLUMNS.join(","),
                found.join(",")
            ),
        ));
    }
    let mut sequences = Vec::new();
    let mut current = Sequence::default();
    for record in records {
        let (number, fields) = record?;
        let extra_ok = fields.len() == COLUMNS.len() + 1 && fields[COLUMNS.len()].is_empty();
        if fields.len() != COLUMNS.len() && !extra_ok {
            return Err(error(
                number,
                None,
                format!("expected {} columns, found {}", COLUMNS.len(), fields.len()),
            ));
        }
        let mut values = [0.0; 12];
        for (index, (value, field)) in values.iter_mut().zip(fields.iter()).enumerate() {
            let column = Some(COLUMNS[index]);
            *value = field
                .parse::<f64>()
                .map_err(|_| error(number, column, format!("not a number: {field:?}")))?;
            if !value.is_finite() {
                return Err(error(number, column, format!("not finite: {field}")));
            }
        }
        if values.iter().all(|&v| v == 0.0) {
            if !current.rows.is_empty() {
                sequences.push(std::mem::take(&mut current));
            }
            continue;
        }
        if current.rows.is_empty() {
            current.first_line = number;
        }
        current.rows.push(ReferenceRow::from_array(values));
    }
    if !current.rows.is_empty() {
        sequences.push(current);
    }
    if sequences.is_empty() {
        return Err(error(0, None, "no data rows".into()));
    }
    let frame_s = estimate_frame_time(&sequences).unwrap_or(NOMINAL_FRAME_S);
    for sequence in &mut sequences {
        estimate_finger_closure(&mut sequence.rows, frame_s);
    }
    Ok(sequences)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "gripperX,gripperY,gripperRot,gripperGrasp,targetX,targetY,box1X,box1Y,box1Rot,box2X,box2Y,box2Rot";

    fn parse_str(text: &str) -> Result<Vec<Sequence>, DataError> {
        parse(Path::new("demo.csv"), text)
    }

    #[test]
    fn splits_sequences_at_zero_rows_and_accepts_blank_13th_column() {
        let text = format!(
            "{HEADER}, blank\n1,0,0,0,1,2,3,4,5,6,7,8,\n0,0,0,0,0,0,0,0,0,0,0,0,\n0,0,0,0,9,9,9,9,9,9,9,9,\n"
        );
        let sequences = parse_str(&text).unwrap();
        assert_eq!(sequences.len(), 2);
        assert_eq!(sequences[0].rows[0].target, [1.0, 2.0]);
        assert!(sequences[0].rows[0].is_labelled());
        assert!(!sequences[1].rows[0].is_labelled());
        assert_eq!(sequences[1].first_line, 4);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let bad_number = parse_str(&format!("{HEADER}\n1,0,0,0,1,2,x,4,5,6,7,8\n")).unwrap_err();
        assert_eq!((bad_number.line, bad_number.column), (2, Some("box1X")));
        assert!(
            bad_number
                .to_string()
                .starts_with("demo.csv:2, column box1X")
        );
        let nan = parse_str(&format!("{HEADER}\n1,0,0,0,1,2,3,4,NaN,6,7,8\n")).unwrap_err();
        assert_eq!(nan.column, Some("box1Rot"));
        let inf = parse_str(&format!("{HEADER}\n1,0,0,0,inf,2,3,4,5,6,7,8\n")).unwrap_err();
        assert_eq!((inf.line, inf.column), (2, Some("targetX")));
        let short = parse_str(&format!("{HEADER}\n1,0,0\n")).unwrap_err();
        assert_eq!((short.line, short.column), (2, None));
        assert!(parse_str("").unwrap_err().message.contains("empty"));
        assert!(parse_str("a,b\n").unwrap_err().message.contains("header"));
        // Blank and space-only lines are skipped but counted, CR LF line ends read.
        let late = parse_str(&format!("{HEADER}\r\n\r\n   \n\n1,0,0,0,1,2,3,4,y,6,7,8\n"));
        assert_eq!(late.unwrap_err().line, 5);
        // Quoted fields are read as the csv crate reads them.
        let quoted = format!("{HEADER}\n\"1\",0,0,0,\"2\",2,3,4,5,6,7,8\n");
        assert_eq!(parse_str(&quoted).unwrap()[0].rows[0].target, [2.0, 2.0]);
        let letters = "A,B,C,D,E,F,G,H,I,J,K,L\n1,0,0,0,1,2,3,4,5,6,7,8\n";
        assert_eq!(parse_str(letters).unwrap()[0].rows[0].box2, [6.0, 7.0, 8.0]);
    }
}
