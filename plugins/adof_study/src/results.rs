//! A participant's results: `runs.csv` and `participant.json`.
//!
//! A participant's results: `runs.csv` (one row per run, written as each run ends) and
//! `participant.json` (protocol, first method, ratings). Only the participant's ID, no
//! personal data.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::StudyResult;
use crate::protocol::StudyProtocol;
use adof_data::table::TableError;

/// The runs file's name in a participant's folder.
pub const RUNS_FILE: &str = "runs.csv";
/// The participant file's name.
pub const PARTICIPANT_FILE: &str = "participant.json";

/// The columns of `runs.csv`.
pub const RUN_COLUMNS: [&str; 9] = [
    "run",
    "block",
    "option",
    "spikes",
    "seed",
    "success",
    "time_s",
    "mode_switches",
    "idle_share",
];

/// One run's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// 1-based run number.
    pub run: usize,
    /// 1-based block.
    pub block: usize,
    /// The control option.
    pub option: u8,
    /// Boxes with spikes.
    pub spikes: bool,
    /// The layout's seed.
    pub seed: u64,
    /// Both boxes delivered within the time limit.
    pub success: bool,
    /// Scene seconds to completion (the time limit when unfinished).
    pub time_s: f64,
    /// Mode switches.
    pub mode_switches: u64,
    /// Share of the run without input.
    pub idle_share: f64,
}

impl RunResult {
    /// The CSV row (full precision).
    pub fn to_csv(&self) -> Result<String, adof_data::table::TableError> {
        adof_data::table::record_line(self)
    }
}

/// One method's answers: 1 (slow, hard) to 5 (fast, easy).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rating {
    /// The control option rated.
    pub option: u8,
    /// "How fast could you solve the task?"
    pub speed: u8,
    /// "How easy was the control?"
    pub ease: u8,
}

/// `participant.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticipantRecord {
    /// The ID given to `adof study --participant`.
    pub participant: String,
    /// The simulated user's preset, for a simulated participant.
    pub simulated: Option<String>,
    /// The protocol followed.
    pub protocol: StudyProtocol,
    /// The method of the first block (a control option).
    pub first_option: u8,
    /// Seconds since 1970 (UTC) when the study started.
    pub started_unix_s: f64,
    /// All runs were done (and the questionnaire, if asked).
    pub finished: bool,
    /// The questionnaire's answers, one per method.
    pub ratings: Vec<Rating>,
}

/// Writes `participant.json` atomically (a temporary file and a rename).
pub fn write_participant(folder: &Path, record: &ParticipantRecord) -> StudyResult<()> {
    Ok(adof_data::files::write_json(
        &folder.join(PARTICIPANT_FILE),
        record,
    )?)
}

/// A participant read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticipantResults {
    /// The folder.
    pub folder: PathBuf,
    /// `participant.json`.
    pub record: ParticipantRecord,
    /// `runs.csv`.
    pub runs: Vec<RunResult>,
}

/// Reads a participant's folder; errors name file, line and column.
pub fn read_participant(folder: &Path) -> StudyResult<ParticipantResults> {
    let path = folder.join(PARTICIPANT_FILE);
    let text = adof_data::files::read_text(&path)?;
    let record: ParticipantRecord =
        serde_json::from_str(&text).map_err(adof_data::JsonError::of(&path))?;
    let runs = read_runs(&folder.join(RUNS_FILE))?;
    Ok(ParticipantResults {
        folder: folder.to_path_buf(),
        record,
        runs,
    })
}

/// Reads `runs.csv`; errors name the file, line and column.
pub fn read_runs(path: &Path) -> Result<Vec<RunResult>, TableError> {
    parse_runs(path, &adof_data::table::read_bytes(path)?)
}

/// Parses the text of a `runs.csv` as [`read_runs`] does (`path` names it in errors).
pub fn parse_runs(path: &Path, text: &[u8]) -> Result<Vec<RunResult>, TableError> {
    use adof_data::table::finite;
    adof_data::table::parse_table(path, text, &RUN_COLUMNS, &|run: &RunResult| {
        finite("time_s", run.time_s)?;
        finite("idle_share", run.idle_share)
    })
}
