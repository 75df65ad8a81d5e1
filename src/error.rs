//! The application's error, naming the file, line and field where there is one.
//!
//! The application's error: every command returns it, and it names the file, line and
//! field where there is one. The reusable crates' errors convert into it unchanged.

use std::path::PathBuf;

use adof_data::table::TableError;

/// Why a command of `adof` failed.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// A file that cannot be read or written.
    #[error(transparent)]
    File(#[from] adof_data::FileError),
    /// An episode or runs table that does not read.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A reference demonstration file that does not read.
    #[error(transparent)]
    ReferenceData(#[from] adof_data::reference_data::DataError),
    /// A recorded session log that does not read.
    #[error(transparent)]
    Log(#[from] adof_record::log::LogError),
    /// A recorded file that cannot be finished.
    #[error(transparent)]
    Recording(#[from] adof_record::FinishError),
    /// A model folder that cannot be used, or a model that fails.
    #[error(transparent)]
    Model(#[from] adof_learn::ModelError),
    /// A model card that does not read.
    #[error(transparent)]
    Card(#[from] adof_learn::CardError),
    /// A model or a baseline that could not be scored.
    #[error(transparent)]
    Score(#[from] adof_learn::ScoreError),
    /// An architecture that does not check.
    #[error("the architecture: {0}")]
    Spec(#[from] adof_learn::SpecError),
    /// Training that stopped without a model.
    #[error(transparent)]
    Training(#[from] adof_learn::TrainingError),
    /// A network that does not compile for inference.
    #[error(transparent)]
    Compile(#[from] adof_learn::CompileError),
    /// A covariance that is not one.
    #[error(transparent)]
    Covariance(#[from] adof_core::CovarianceError),
    /// A stored DoF set that cannot be used.
    #[error(transparent)]
    DofSet(#[from] adof_gripper::DofSetFileError),
    /// A simulated user that is not a preset.
    #[error(transparent)]
    User(#[from] adof_users::UnknownUser),
    /// The worker threads cannot be started.
    #[error("worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// A study whose results could not all be saved (the message names the file).
    #[error("the study's results are not all saved: {0}")]
    Study(String),
    /// A JSON file adof wrote that does not read back.
    #[error(transparent)]
    Json(#[from] adof_data::JsonError),
    /// A study that cannot start (its protocol), or results that do not read.
    #[error(transparent)]
    StudySetup(#[from] adof_study::StudyError),
    /// A cross-validation fold that failed.
    #[error("fold {fold} of {folds}: {error}")]
    Fold {
        /// 1-based fold.
        fold: usize,
        /// The folds.
        folds: usize,
        /// Why it failed.
        error: Box<AppError>,
    },
    /// Command-line arguments that do not fit together, or do not fit the data given; the
    /// message names the argument.
    #[error("{0}")]
    Arguments(String),
    /// Files that read but together do not make the input a command needs (no labelled
    /// rows, shards of different runs); the message names the files.
    #[error("{0}")]
    Input(String),
    /// What this build or machine cannot do (no window feature, no adapter), or a window
    /// that ended with an error.
    #[error("{0}")]
    Unavailable(String),
    /// A windowed command on a machine without a display; the message names the
    /// variables looked at and the headless ways out (exit code 2).
    #[error("{0}")]
    NoDisplay(String),
    /// A plot that cannot be drawn.
    #[error("plot: {0}")]
    Plot(String),
    /// Fuzzing found inputs that break a reader's contract.
    #[error("{count} failing input(s), saved under {}", folder.display())]
    FuzzFailures {
        /// Failing inputs.
        count: usize,
        /// Where they were saved.
        folder: PathBuf,
    },
    /// A replay that did not reproduce its log (the message says where it drifted).
    #[error("{0}")]
    Replay(String),
}

/// `file:line: field: message`, leaving out a line of 0 and an empty field.
impl AppError {
    /// The process's exit code for this error: 2 for a missing display (the command
    /// cannot run on this machine as asked), 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::NoDisplay(_) => 2,
            _ => 1,
        }
    }
}

/// A command's result.
pub type AppResult<T> = Result<T, AppError>;
