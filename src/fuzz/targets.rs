//! The fuzz targets: every file reader with its seeds and its contract.
//!
//! The fuzz targets: every reader of a file a user writes or keeps, each with its seed
//! corpus of valid files and its contract beyond "no panic": for the CSV, log and settings
//! readers, a value read is written again and must read back equal.

use std::path::Path;

use adof_data::reference_data::{COLUMNS, Sequence, parse as parse_reference};
use adof_eval::EpisodeResult;
use adof_gripper::StoredDofSet;

use crate::settings::Settings;
use adof_study::protocol::StudyProtocol;
use adof_study::results::{RUN_COLUMNS, RunResult, parse_runs};

/// A reader under fuzzing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FuzzTarget {
    /// The original study's demonstration CSV (`adof_data::reference_data`).
    ReferenceCsv,
    /// `adof eval`'s `episodes.csv`.
    EpisodesCsv,
    /// A study participant's `runs.csv`.
    RunsCsv,
    /// `adof-log` session logs (JSON lines).
    Log,
    /// The settings TOML: control settings, `[gamepad]`, and the `[study]` protocol.
    Settings,
    /// A model folder's `card.json`.
    ModelCard,
    /// A model folder's `model.json`.
    ModelSpec,
    /// A stored DoF set (JSON, `adof dofs pca`).
    DofSet,
}

impl FuzzTarget {
    /// Every target, in order.
    pub const ALL: [FuzzTarget; 8] = [
        Self::ReferenceCsv,
        Self::EpisodesCsv,
        Self::RunsCsv,
        Self::Log,
        Self::Settings,
        Self::ModelCard,
        Self::ModelSpec,
        Self::DofSet,
    ];

    /// The target's name on the command line.
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map_or_else(String::new, |v| v.get_name().to_string())
    }

    /// Valid files to mutate: built here, so the fuzzer runs anywhere, plus the committed
    /// fixtures and shipped models where this checkout has them.
    pub fn seeds(self) -> Vec<Vec<u8>> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut seeds: Vec<Vec<u8>> = match self {
            Self::ReferenceCsv => vec![reference_text(&[sample_sequence(3), sample_sequence(2)])],
            Self::EpisodesCsv => vec![
                adof_data::table::table_text(&crate::eval::episode_columns(), &sample_episodes())
                    .unwrap_or_default()
                    .into_bytes(),
            ],
            Self::RunsCsv => vec![
                adof_data::table::table_text(&RUN_COLUMNS, &sample_runs())
                    .unwrap_or_default()
                    .into_bytes(),
            ],
            Self::Log => vec![SAMPLE_LOG.as_bytes().to_vec()],
            Self::Settings => vec![
                Settings::default().to_toml().into_bytes(),
                b"[gamepad]\ndead_zone = 0.2\n\n[study]\nmethods = [2, 4]\nruns = 4\n".to_vec(),
            ],
            Self::ModelCard | Self::ModelSpec => Vec::new(),
            Self::DofSet => vec![
                serde_json::to_vec(&StoredDofSet::from_covariance(
                    "sample".into(),
                    10,
                    &adof_core::Covariance::new(adof_core::DMatrix::from_diagonal(
                        &adof_core::DVector::from_vec(vec![4.0, 3.0, 2.0, 1.0]),
                    ))
                    .expect("a diagonal covariance"),
                ))
                .unwrap_or_default(),
            ],
        };
        let files: Vec<std::path::PathBuf> = match self {
            Self::ReferenceCsv => {
                adof_data::reference_data::csv_files(&root.join("tests/fixtures"))
                    .unwrap_or_default()
            }
            Self::ModelCard => model_files(root, adof_learn::inference::CARD_FILE),
            Self::ModelSpec => model_files(root, adof_learn::inference::SPEC_FILE),
            _ => Vec::new(),
        };
        for file in files {
            if let Ok(bytes) = std::fs::read(&file) {
                // Long recordings are cut to their first lines: the same structure, quicker
                // inputs. (JSON files stay whole.)
                let lines: Vec<&[u8]> = bytes.split_inclusive(|&b| b == b'\n').collect();
                let keep = if self == Self::ReferenceCsv {
                    60
                } else {
                    lines.len()
                };
                seeds.push(lines[..keep.min(lines.len())].concat());
            }
        }
        seeds
    }

    /// Runs the reader on `input`: `Ok(true)` for a value, `Ok(false)` for a clean error,
    /// `Err` for a broken contract (a value that does not read back as written).
    pub fn check(self, input: &[u8]) -> Result<bool, BrokenContract> {
        let path = Path::new("fuzz-input");
        let text = String::from_utf8_lossy(input);
        match self {
            Self::ReferenceCsv => {
                let Ok(sequences) = parse_reference(path, &text) else {
                    return Ok(false);
                };
                let again =
                    parse_reference(path, &String::from_utf8_lossy(&reference_text(&sequences)))
                        .map_err(|e| {
                            BrokenContract(format!("written back, it does not read: {e}"))
                        })?;
                let rows =
                    |s: &[Sequence]| -> Vec<_> { s.iter().map(|s| s.rows.clone()).collect() };
                same("sequences", &rows(&sequences), &rows(&again))
            }
            Self::EpisodesCsv => {
                let Ok(rows) = crate::eval::parse_csv(path, input) else {
                    return Ok(false);
                };
                let text = adof_data::table::table_text(&crate::eval::episode_columns(), &rows)
                    .map_err(BrokenContract::unwritten)?;
                let again = crate::eval::parse_csv(path, text.as_bytes())
                    .map_err(BrokenContract::unread)?;
                same("episodes", &rows, &again)
            }
            Self::RunsCsv => {
                let Ok(rows) = parse_runs(path, input) else {
                    return Ok(false);
                };
                let text = adof_data::table::table_text(&RUN_COLUMNS, &rows)
                    .map_err(BrokenContract::unwritten)?;
                let again = parse_runs(path, text.as_bytes()).map_err(BrokenContract::unread)?;
                same("runs", &rows, &again)
            }
            Self::Log => {
                let Ok(session) = adof_record::parse_log(path, &text) else {
                    return Ok(false);
                };
                let again = adof_record::parse_log(path, &session.to_log_text())
                    .map_err(|e| BrokenContract(format!("written back, it does not read: {e}")))?;
                same("session", &session, &again)
            }
            Self::Settings => {
                let _ = StudyProtocol::parse(path, &text);
                let (settings, first_errors) = Settings::parse(path, &text);
                let (again, errors) = Settings::parse(path, &settings.to_toml());
                if !errors.is_empty() {
                    return Err(BrokenContract(format!(
                        "written back, it has errors: {errors:?}"
                    )));
                }
                same("settings", &settings, &again).map(|_| first_errors.is_empty())
            }
            Self::ModelCard => Ok(adof_learn::ModelCard::parse(path, &text).is_ok()),
            Self::ModelSpec => {
                Ok(adof_learn::parse_spec(&text).is_ok_and(|spec| spec.model.validate().is_ok()))
            }
            Self::DofSet => Ok(StoredDofSet::parse(path, &text, 4).is_ok()),
        }
    }
}

/// A reader that broke its contract: a value it gave does not write, or does not read back
/// as written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct BrokenContract(pub String);

impl BrokenContract {
    fn unwritten(error: impl std::fmt::Display) -> Self {
        Self(format!("the value read does not write: {error}"))
    }

    fn unread(error: impl std::fmt::Display) -> Self {
        Self(format!("written back, it does not read: {error}"))
    }
}

/// `Err` describing the difference unless `a == b`.
fn same<T: PartialEq + std::fmt::Debug>(what: &str, a: &T, b: &T) -> Result<bool, BrokenContract> {
    if a == b {
        Ok(true)
    } else {
        Err(BrokenContract(format!(
            "the {what} read back differ:\n{a:?}\n{b:?}"
        )))
    }
}

/// The shipped models' files named `name`.
fn model_files(root: &Path, name: &str) -> Vec<std::path::PathBuf> {
    let Ok(entries) = std::fs::read_dir(root.join("assets/models")) else {
        return Vec::new();
    };
    let mut files: Vec<_> = entries
        .filter_map(Result::ok)
        .map(|e| e.path().join(name))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Sequences as a reference CSV file: the header, each row's 12 values in full, an
/// all-zero row between sequences.
fn reference_text(sequences: &[Sequence]) -> Vec<u8> {
    let mut text = COLUMNS.join(",") + "\n";
    for (index, sequence) in sequences.iter().enumerate() {
        if index > 0 {
            text += &["0"; 12].join(",");
            text.push('\n');
        }
        for row in &sequence.rows {
            let fields: Vec<String> = row.to_array().iter().map(f64::to_string).collect();
            text += &fields.join(",");
            text.push('\n');
        }
    }
    text.into_bytes()
}

fn sample_sequence(rows: usize) -> Sequence {
    Sequence {
        first_line: 0,
        rows: (0..rows)
            .map(|i| {
                let v = i as f64;
                adof_data::reference_data::ReferenceRow::from_array([
                    1.0,
                    0.0,
                    -0.5,
                    0.25 * v,
                    120.0,
                    -80.5,
                    40.0 + v,
                    3.0,
                    0.1,
                    -200.0,
                    150.0,
                    3.1,
                ])
            })
            .collect(),
    }
}

fn sample_episodes() -> Vec<EpisodeResult> {
    let episode = |option: u8, user: &str, success: bool| EpisodeResult {
        option,
        user: user.into(),
        seed: 1001,
        success,
        time_s: 64.699999353,
        first_delivery_s: success.then_some(0.033333333),
        mode_switches: 7,
        idle_share: 0.6419371458011335,
        button_presses: 106,
        path_length_px: 793.3358823060989,
        final_phase: "Release(1)".into(),
        cardinal_dof_share: 0.875,
        approach_s: 20.5,
        enter_s: 4.25,
        grasp_s: 1.0,
        carry_s: 30.0,
        release_s: 0.6,
        back_off_s: 0.0,
        approach_switches: 3,
        enter_switches: 1,
        grasp_switches: 0,
        carry_switches: 2,
        release_switches: 1,
        back_off_switches: 0,
        frames: Vec::new(),
        file: None,
        sequence: None,
        off_intent_s: None,
        switch_wait_share: None,
        first_dof_share: None,
    };
    vec![
        episode(2, "expert", true),
        episode(4, "arrow, \"novice\"", false),
    ]
}

fn sample_runs() -> Vec<RunResult> {
    (1..=2)
        .map(|run| RunResult {
            run,
            block: 1,
            option: 4,
            spikes: run == 2,
            seed: 7 + run as u64,
            success: run == 1,
            time_s: 174.8,
            mode_switches: 23,
            idle_share: 0.25,
        })
        .collect()
}

/// A short valid session log: a session, one run of two steps, an event, the end.
const SAMPLE_LOG: &str = concat!(
    r#"{"kind":"session","format":"adof-log","version":1,"name":"s","started_unix_s":1.5,"step_hz":30.0,"settings":{"option":"adaptive_buttons"}}"#,
    "\n",
    r#"{"kind":"run","run":1,"seed":3,"spikes":false,"option":4,"layout":{"gripper":[0.0,0.0,0.0],"boxes":[[10.0,20.0,0.5],[-30.0,40.0,1.0]],"goal":[100.0,-50.0]}}"#,
    "\n",
    r#"{"kind":"step","run":1,"step":0,"t":0.0,"wall_s":0.0,"option":4,"spikes":false,"input":{"cardinal_buttons":[0.0,0.0,0.0,0.0],"dof_buttons":[1.0,0.0],"axes":[0.0,0.0,0.0,0.0]},"command":[1.0,0.0,0.0,0.0],"poses":[[0.0,0.0,0.0],[1.0,2.0,0.0],[3.0,4.0,0.0],[10.0,20.0,0.5],[-30.0,40.0,1.0]],"dofs":[[1.0,0.0],[0.0,1.0]],"eigenvalues":[0.6,0.4]}"#,
    "\n",
    r#"{"kind":"step","run":1,"step":1,"t":0.0333,"wall_s":0.03,"option":4,"spikes":false,"input":{"cardinal_buttons":[0.0,0.0,0.0,0.0],"dof_buttons":[0.0,0.0],"axes":[0.0,0.0,0.0,0.0]},"command":[0.0,0.0,0.0,0.0],"poses":[[0.0,1.0,0.0],[1.0,3.0,0.0],[3.0,5.0,0.0],[10.0,20.0,0.5],[-30.0,40.0,1.0]],"dofs":[],"eigenvalues":[]}"#,
    "\n",
    r#"{"kind":"event","run":1,"step":1,"t":0.0333,"event":"grasp","box_index":0}"#,
    "\n",
    r#"{"kind":"end","runs":1,"steps":2}"#,
    "\n",
);
