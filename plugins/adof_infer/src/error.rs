//! Why a model's DoF source fell back to cardinal DoFs.
//!
//! Why a model's DoF source fell back to cardinal DoFs: the model failed, its task
//! panicked, or the gripper cannot give it the input it reads.

use adof_learn::ModelError;

/// Why a prediction gave no DoF set (the source then falls back to cardinal DoFs for good).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PredictionError {
    /// The model refused the input or gave no usable covariance.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The inference task panicked.
    #[error("the inference task panicked")]
    Panicked,
    /// A batch gave another number of answers than it had inputs.
    #[error("{answers} answers to {inputs} inputs")]
    AnswerCount {
        /// Answers given.
        answers: usize,
        /// Inputs sent.
        inputs: usize,
    },
    /// The model reads images and the gripper has no observation.
    #[error("the model reads images, but the gripper has no observation")]
    NoObservation,
    /// The gripper's images are of another size than the model reads.
    #[error("the model takes {model} x {model} images, the {source_name} draws {drawn} x {drawn}")]
    ImageSize {
        /// The model's image side.
        model: usize,
        /// The observation source's name.
        source_name: String,
        /// The side it draws.
        drawn: usize,
    },
}
