//! The learning crate's errors, each naming the file and the field.
//!
//! The learning crate's errors: a model folder that cannot be used, an architecture that
//! does not check, a network that does not compile, a card that does not read, a training
//! run that fails. Each names the file, and the field where there is one.

use std::path::PathBuf;

use adof_data::FileError;

use crate::folder::SPEC_FILE;

/// Why a model cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A file of the model folder does not exist.
    #[error("{}: missing", .0.display())]
    Missing(PathBuf),
    /// A file exists but cannot be read or parsed.
    #[error("{}: {message}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The weights do not fit the architecture (or the architecture is invalid).
    #[error("{}: does not match {SPEC_FILE}: {message}", path.display())]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The architecture in the spec file does not check.
    #[error("{}: {error}", path.display())]
    InvalidSpec {
        /// The spec file.
        path: PathBuf,
        /// What does not fit.
        error: SpecError,
    },
    /// The model predicts the DoFs of a robot with another number of DoFs (every adof
    /// model's label space is the 2D gripper's four).
    #[error("{}: the model predicts {model_dofs} robot DoFs, this robot has {robot_dofs}", path.display())]
    OtherRobot {
        /// The spec file.
        path: PathBuf,
        /// The DoFs of the model's label space.
        model_dofs: usize,
        /// The DoFs of the robot it was loaded for.
        robot_dofs: usize,
    },
    /// The network produced no usable covariance (e.g. non-finite output).
    #[error("the model's output is not a covariance: {0}")]
    BadOutput(String),
    /// The input does not fit the model (e.g. an image of another size).
    #[error("the input does not fit the model: {0}")]
    BadInput(String),
}

/// An architecture whose sizes do not fit together (checked before any tensor is made).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// `vectors` is 0.
    #[error("field vectors: must be at least 1")]
    NoVectors,
    /// `members` is 0.
    #[error("field members: must be at least 1")]
    NoMembers,
    /// `eps` is not a positive number.
    #[error("field eps: must be positive, got {0}")]
    Eps(f64),
    /// `image_size` cannot be halved once per conv block.
    #[error(
        "field image_size: {image_size} must be a positive multiple of 2^{blocks} (one halving per conv block)"
    )]
    ImageSize {
        /// The size given.
        image_size: usize,
        /// The conv blocks, each halving the image.
        blocks: usize,
    },
}

/// A network that does not compile for inference, or input the compiled network refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompileError {
    /// A tensor's values cannot be read as `f32`.
    #[error("cannot read a tensor's values: {0}")]
    Values(String),
    /// A conv layer of another shape than the compiled 3x3 one.
    #[error(
        "only 3x3 convs of stride 1, dilation 1, one group compile (kernel {kernel:?}, stride {stride:?}, dilation {dilation:?}, groups {groups})"
    )]
    UnsupportedConv {
        /// Kernel height and width.
        kernel: [usize; 2],
        /// Stride.
        stride: [usize; 2],
        /// Dilation.
        dilation: [usize; 2],
        /// Groups.
        groups: usize,
    },
    /// The flat input does not hold the stated rows.
    #[error("{values} values for {batch} rows of {row_len}")]
    InputLength {
        /// Values given.
        values: usize,
        /// Rows stated.
        batch: usize,
        /// The network's input length.
        row_len: usize,
    },
}

/// A model card that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CardError {
    /// The file cannot be read.
    #[error(transparent)]
    File(#[from] FileError),
    /// The text is not a card's JSON (or a field does not read).
    #[error(transparent)]
    Syntax(#[from] adof_data::JsonError),
    /// The model's card cannot be read from where the model is.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Why training stopped without a model.
#[derive(Debug, thiserror::Error)]
pub enum TrainingError {
    /// The architecture does not check.
    #[error("the architecture to train: {0}")]
    Spec(#[from] SpecError),
    /// Too few examples to train and validate on.
    #[error("too few examples: {train} to train, {validation} to validate")]
    TooFewExamples {
        /// Training examples.
        train: usize,
        /// Validation examples.
        validation: usize,
    },
    /// The model to start from cannot be loaded.
    #[error("the model to start from: {0}")]
    Init(#[from] ModelError),
    /// The model to start from has another architecture.
    #[error("{}: another architecture than the one to train ({theirs} against {ours})", dir.display())]
    InitArchitecture {
        /// Its folder.
        dir: PathBuf,
        /// Its architecture.
        theirs: String,
        /// The one to train.
        ours: String,
    },
    /// The validation loss stopped being a number.
    #[error("validation loss became {loss} in epoch {epoch}")]
    Diverged {
        /// The loss.
        loss: f64,
        /// The epoch (0-based).
        epoch: usize,
    },
    /// The first member ran no epoch.
    #[error("no epoch ran (max_epochs 0?)")]
    NoEpoch,
    /// The time budget ended before any member trained.
    #[error("no member trained")]
    NoMember,
}

/// Why a model or a baseline could not be scored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScoreError {
    /// The model failed on the rows.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A covariance did not convert into the scores' label space (or a baseline is not one).
    #[error(transparent)]
    Covariance(#[from] adof_core::CovarianceError),
}
