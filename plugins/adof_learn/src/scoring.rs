//! Scores of a model and its fixed baselines on recorded rows.
//!
//! Scoring: L, C1 and C2 of a model and of its fixed baselines on recorded rows, always
//! under the original label weighting (a model's output is converted into it first), and
//! the model card of a finished training run, whose held-out figures are such scores.

use std::path::{Path, PathBuf};

use adof_data::dataset::LabelWeighting;
use adof_data::reference_data::ReferenceRow;

use crate::card::{BaselineScores, DataSummary, ModelCard};
use crate::data::{DataSplit, SplitOptions};
use crate::error::ScoreError;
use crate::inference::TrainedModel;
use crate::metrics::{BaselineCovariances, ScoreSum, Scores, score_fixed};
use crate::training::{MemberRun, TrainingConfig};

/// The label space every score is given in.
pub const SCORE_WEIGHTING: LabelWeighting = LabelWeighting::ORIGINAL;

/// Scores `model` on the labelled rows of `rows` under [`SCORE_WEIGHTING`] (the model's
/// output is converted into that label space first).
pub fn score_rows(model: &TrainedModel, rows: &[ReferenceRow]) -> Result<Scores, ScoreError> {
    let labelled: Vec<ReferenceRow> = rows.iter().filter(|r| r.is_labelled()).copied().collect();
    let covariances = model.covariances(&labelled)?;
    let weighting = model.spec().weighting;
    let mut sum = ScoreSum::default();
    for (row, covariance) in labelled.iter().zip(&covariances) {
        let covariance = weighting.convert(covariance, &SCORE_WEIGHTING)?;
        if let Some(label) = SCORE_WEIGHTING.label(row.command) {
            sum.add(&covariance, &label);
        }
    }
    Ok(sum.scores())
}

impl BaselineCovariances {
    /// The three baselines (cardinal, static, static root), whose covariances are in the
    /// label space `own`, scored on `rows` under [`SCORE_WEIGHTING`].
    pub fn scores_on(
        &self,
        rows: &[ReferenceRow],
        own: &LabelWeighting,
    ) -> Result<BaselineScores, ScoreError> {
        let score = |covariance: adof_core::Covariance| -> Result<Scores, ScoreError> {
            let converted = own.convert(&covariance, &SCORE_WEIGHTING)?;
            Ok(score_fixed(&converted, rows, &SCORE_WEIGHTING))
        };
        Ok(BaselineScores {
            cardinal: score(self.cardinal_covariance()?)?,
            static_labels: score(self.static_covariance()?)?,
            static_root: Some(score(self.static_root_covariance()?)?),
        })
    }
}

/// What a finished training run hands to its [`ModelCard`].
#[derive(Debug, Clone, Copy)]
pub struct TrainingRun<'a> {
    /// The model's name (its folder).
    pub name: &'a str,
    /// The paths the data was read from.
    pub sources: &'a [PathBuf],
    /// CSV files read.
    pub files: usize,
    /// The split trained on.
    pub split: &'a DataSplit,
    /// How the split was drawn.
    pub split_options: &'a SplitOptions,
    /// The training settings.
    pub config: &'a TrainingConfig,
    /// Each ensemble member's epochs, best epoch and stop reason.
    pub members: &'a [MemberRun],
    /// Wall-clock seconds of training.
    pub training_seconds: f64,
    /// The baselines' covariances from the training labels.
    pub baselines: &'a BaselineCovariances,
}

impl ModelCard {
    /// The card of `model` after `run`: the model and its baselines scored on the held-out
    /// examples.
    pub fn of_training(model: &TrainedModel, run: TrainingRun<'_>) -> Result<Self, ScoreError> {
        let test_rows: Vec<ReferenceRow> = run.split.test.iter().map(|e| e.row).collect();
        Ok(Self {
            name: run.name.to_string(),
            data: DataSummary {
                sources: run.sources.iter().map(|p| dataset_relative(p)).collect(),
                files: run.files,
                train_files: run.split.train_files,
                test_files: run
                    .split
                    .test_files
                    .iter()
                    .map(|file| relative_to_sources(file, run.sources))
                    .collect(),
                train_examples: run.split.train.len(),
                validation_examples: run.split.validation.len(),
                test_examples: run.split.test.len(),
            },
            split: *run.split_options,
            label_weighting: run.config.weighting,
            parameters: model.parameters(),
            backend: "burn 0.22 flex (CPU)".into(),
            threads: rayon::current_num_threads(),
            members: run.members.to_vec(),
            training_seconds: run.training_seconds,
            test: score_rows(model, &test_rows)?,
            test_baselines: run.baselines.scores_on(&test_rows, &run.config.weighting)?,
            baseline_covariances: run.baselines.clone(),
            training: run.config.clone(),
            weights_blake3: None,
            new_person: None,
        })
    }
}

/// `source` named from its dataset's root: the path from the nearest folder above it that
/// holds a `README.md` (the dataset's description), that folder's name first
/// (`reference-2d/Dataset_square_boxes`), so that a card names its data the same on every
/// machine; the path as given where no such folder is found.
pub fn dataset_relative(source: &Path) -> String {
    let absolute = std::fs::canonicalize(source).unwrap_or_else(|_| source.to_path_buf());
    absolute
        .ancestors()
        .skip(1)
        .find(|folder| folder.join("README.md").is_file())
        .and_then(|root| {
            let name = root.file_name()?;
            let relative = absolute.strip_prefix(root).ok()?;
            Some(Path::new(name).join(relative).display().to_string())
        })
        .unwrap_or_else(|| source.display().to_string())
}

/// `file` relative to the source folder it was found under (as the card lists held-out
/// files, so `adof score --held-out` finds them from another checkout).
fn relative_to_sources(file: &Path, sources: &[PathBuf]) -> String {
    sources
        .iter()
        .find_map(|source| file.strip_prefix(source).ok())
        .filter(|relative| !relative.as_os_str().is_empty())
        .unwrap_or(file)
        .display()
        .to_string()
}
