//! What predicts the DoFs for an input, and what a prediction hands back.
//!
//! [`Predictor`]: what predicts the DoFs for an input (a trained model as
//! [`NamedModel`], or a stand-in in tests), and the result a finished prediction hands
//! back.

use adof_core::CompleteDofSet;
use adof_learn::{InputKind, ModelError, ModelInput, TrainedModel};

use crate::error::PredictionError;

/// Something that predicts the DoFs for an input (a trained model, or a stand-in in
/// tests).
pub trait Predictor: Send + Sync + 'static {
    /// A short name (the model's folder).
    fn name(&self) -> String;
    /// The side of the images it reads, or `None` when it reads the state.
    fn image_size(&self) -> Option<usize>;
    /// The complete DoF set as gripper commands, largest weight first.
    fn predict(&self, input: &ModelInput) -> Result<CompleteDofSet, ModelError>;
    /// The DoF sets of many inputs, one result per input in order, each the same as
    /// [`Self::predict`] gives for that input alone (a model runs them in one forward pass).
    fn predict_batch(&self, inputs: &[ModelInput]) -> Vec<Result<CompleteDofSet, ModelError>> {
        inputs.iter().map(|input| self.predict(input)).collect()
    }
}

/// A loaded model with the name it is shown under.
#[derive(Debug, Clone)]
pub struct NamedModel {
    /// The name (e.g. `square-cnn`).
    pub name: String,
    /// The model.
    pub model: TrainedModel,
}

impl Predictor for NamedModel {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn image_size(&self) -> Option<usize> {
        let config = &self.model.spec().model;
        (config.input == InputKind::Cnn).then_some(config.image_size)
    }

    fn predict(&self, input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        self.model.predict_dofs(input)
    }

    fn predict_batch(&self, inputs: &[ModelInput]) -> Vec<Result<CompleteDofSet, ModelError>> {
        self.model.predict_dofs_batch(inputs)
    }
}

/// What a finished prediction hands back.
pub(crate) struct Prediction {
    pub(crate) result: Result<CompleteDofSet, PredictionError>,
}
