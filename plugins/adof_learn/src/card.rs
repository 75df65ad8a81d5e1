//! The model card written next to the weights.
//!
//! The model card written next to the weights: data, split, label weighting, architecture,
//! parameter count, per-epoch losses, held-out figures and baselines, training time, the
//! weights' hash and, where the recipe was cross-validated by person, how it served
//! people it never saw.

use std::path::Path;

use adof_data::dataset::LabelWeighting;
use adof_data::{FileError, JsonError};
use serde::{Deserialize, Serialize};

use crate::data::SplitOptions;
use crate::error::CardError;
use crate::folder::CARD_FILE;
use crate::location::ModelLocation;
use crate::metrics::{BaselineCovariances, Scores};
use crate::training::{MemberRun, TrainingConfig};

/// Where the examples came from and how many each part holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataSummary {
    /// The paths given to `adof train`.
    pub sources: Vec<String>,
    /// CSV files read.
    pub files: usize,
    /// Files in the training part (train + validation).
    pub train_files: usize,
    /// The held-out files (test set).
    pub test_files: Vec<String>,
    /// Examples fitted.
    pub train_examples: usize,
    /// Examples for early stopping.
    pub validation_examples: usize,
    /// Held-out examples.
    pub test_examples: usize,
}

/// Figures of the baselines on the same examples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaselineScores {
    /// The best fixed cardinal pair.
    pub cardinal: Scores,
    /// The static covariance of the training labels (their second moment).
    #[serde(rename = "static")]
    pub static_labels: Scores,
    /// The L-optimal static covariance (root of the second moment, trace 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_root: Option<Scores>,
}

/// Everything known about a trained model (`card.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelCard {
    /// The model's name (its folder).
    pub name: String,
    /// Data and split sizes.
    pub data: DataSummary,
    /// How the split was drawn.
    pub split: SplitOptions,
    /// Label weighting before normalising (also in the training config).
    pub label_weighting: LabelWeighting,
    /// All training settings, the architecture included.
    pub training: TrainingConfig,
    /// Trained parameters.
    pub parameters: usize,
    /// burn backend and threads it used.
    pub backend: String,
    /// Worker threads of the backend.
    pub threads: usize,
    /// Each ensemble member's epochs, best epoch and stop reason.
    pub members: Vec<MemberRun>,
    /// Wall-clock seconds of training.
    pub training_seconds: f64,
    /// L, C1, C2 on the held-out files.
    pub test: Scores,
    /// The baselines on the held-out files.
    pub test_baselines: BaselineScores,
    /// The baselines' covariances (from the training labels), for `adof score`.
    pub baseline_covariances: BaselineCovariances,
    /// BLAKE3 of the weights file as written ([`weights_blake3`]), hex; absent in cards
    /// of earlier versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_blake3: Option<String>,
    /// The same recipe's figures for people it never saw (`adof crossval --by person`),
    /// where they were attached (`adof train --new-person`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub new_person: Option<NewPersonFigures>,
}

/// How a training recipe served people it never saw: one model per demonstrator left
/// out, trained on the others and scored on every row of that person's files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NewPersonFigures {
    /// The data its folds were drawn from, named from the dataset's root (as
    /// [`DataSummary::sources`]).
    pub sources: Vec<String>,
    /// Each person left out, in fold order.
    pub people: Vec<PersonFigures>,
    /// L, C1, C2 over all the people's rows, each scored by the model that never saw it.
    pub pooled: Scores,
}

/// One person left out of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PersonFigures {
    /// The person (the folder of its files).
    pub person: String,
    /// The fold's model on every labelled row of that person's files.
    #[serde(flatten)]
    pub scores: Scores,
    /// The best fixed cardinal pair on the same rows.
    pub cardinal: Scores,
    /// Share of consecutive frames whose first DoF swaps with the second, if measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order_flip_rate: Option<f64>,
}

/// The BLAKE3 hash of a weights file's bytes, 64 hex digits.
pub fn weights_blake3(weights: &[u8]) -> String {
    blake3::hash(weights).to_hex().to_string()
}

impl ModelCard {
    /// Writes the card as pretty JSON.
    pub fn save(&self, path: &Path) -> Result<(), FileError> {
        adof_data::files::write_json(path, self)
    }

    /// Reads a card.
    pub fn load(path: &Path) -> Result<Self, CardError> {
        let text = adof_data::files::read_text(path)?;
        Self::parse(path, &text)
    }

    /// Reads the card of a model (its [`CARD_FILE`]), `None` where it has none.
    pub fn of_model(location: &ModelLocation) -> Result<Option<Self>, CardError> {
        if !location.has(CARD_FILE) {
            return Ok(None);
        }
        let text = location.read_text(CARD_FILE)?;
        Self::parse(&location.file_path(CARD_FILE), &text).map(Some)
    }

    /// Parses a card's `text` (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> Result<Self, CardError> {
        let error = |e| JsonError::of(path)(e);
        let mut value: serde_json::Value = serde_json::from_str(text).map_err(error)?;
        if let Some(training) = value.get_mut("training") {
            crate::training::fill_training_defaults(training);
        }
        Ok(serde_json::from_value(value).map_err(error)?)
    }
}
