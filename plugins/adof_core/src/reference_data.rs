//! Reader for the reference CSV format of the original study's demonstrations: a header,
//! 12 numeric columns (a 13th empty one in some files), all-zero rows between runs.
//!
//! Every malformed input is reported as a [`DataError`] naming file, line and column.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::fingers::{NOMINAL_FRAME_S, estimate_finger_closure, estimate_frame_time};

/// Column names of the reference format, in order.
pub const COLUMNS: [&str; 12] = [
    "gripperX",
    "gripperY",
    "gripperRot",
    "gripperGrasp",
    "targetX",
    "targetY",
    "box1X",
    "box1Y",
    "box1Rot",
    "box2X",
    "box2Y",
    "box2Rot",
];

/// One frame's line in the reference format: its 12 values, comma-separated, in
/// [`COLUMNS`] order (what the study's recorder and `adof eval --record` write).
pub fn csv_line(values: &[f32; 12]) -> String {
    let fields: Vec<String> = values.iter().map(f32::to_string).collect();
    fields.join(",")
}

/// One frame: the user's command on the four cardinal DoFs and the poses of goal and boxes
/// relative to the gripper (pixels, gripper frame; angles in radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceRow {
    /// Forward, sideways, rotation, grasp, each in [-1, 1].
    pub command: [f64; 4],
    /// Goal position relative to the gripper.
    pub target: [f64; 2],
    /// Small box (20 px): x, y, angle relative to the gripper.
    pub box1: [f64; 3],
    /// Large box (30 px): x, y, angle relative to the gripper.
    pub box2: [f64; 3],
    /// How far the fingers are closed, 0 (open) to 1 (closed): not a column of the format.
    /// The reader estimates it from the grasp commands before the row
    /// ([`crate::fingers::estimate_finger_closure`]); a live scene measures it.
    pub fingers: f64,
}

impl ReferenceRow {
    /// The 12 values in column order.
    pub fn to_array(&self) -> [f64; 12] {
        let [c0, c1, c2, c3] = self.command;
        let [tx, ty] = self.target;
        let [a0, a1, a2] = self.box1;
        let [b0, b1, b2] = self.box2;
        [c0, c1, c2, c3, tx, ty, a0, a1, a2, b0, b1, b2]
    }

    /// Builds a row from 12 values in column order.
    pub fn from_array(v: [f64; 12]) -> Self {
        Self {
            command: [v[0], v[1], v[2], v[3]],
            target: [v[4], v[5]],
            box1: [v[6], v[7], v[8]],
            box2: [v[9], v[10], v[11]],
            fingers: 0.0,
        }
    }

    /// The original's 8 features: 10 / distance and bearing / pi of the goal and each box,
    /// then each box's relative rotation / pi. Distances below 1 px count as 1 px.
    pub fn polar_features(&self) -> [f64; 8] {
        use std::f64::consts::PI;
        let polar = |x: f64, y: f64| [10.0 / x.hypot(y).max(1.0), y.atan2(x) / PI];
        let [t0, t1] = polar(self.target[0], self.target[1]);
        let [a0, a1] = polar(self.box1[0], self.box1[1]);
        let [b0, b1] = polar(self.box2[0], self.box2[1]);
        [t0, t1, a0, a1, b0, b1, self.box1[2] / PI, self.box2[2] / PI]
    }

    /// The row with each stick component of the command (forward, sideways, rotation) of
    /// magnitude below `dead_zone` set to 0: a gamepad stick resting off centre (drift) is
    /// no input. The grasp (the triggers, which do not drift), the poses and the fingers'
    /// closure, which the recorded commands moved, stay as they are.
    pub fn with_dead_zone(&self, dead_zone: f64) -> Self {
        let mut command = self.command;
        for value in &mut command[..3] {
            if value.abs() < dead_zone {
                *value = 0.0;
            }
        }
        Self { command, ..*self }
    }

    /// Whether the user gave input in this frame (rows without input carry no label).
    pub fn is_labelled(&self) -> bool {
        self.command.iter().any(|&c| c != 0.0)
    }
}

/// A run between two separator rows: consecutive frames, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sequence {
    /// 1-based line number of the first row in the file.
    pub first_line: usize,
    /// The frames.
    pub rows: Vec<ReferenceRow>,
}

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
