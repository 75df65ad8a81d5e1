//! `adof score`: L, C1 and C2 of a model beside the fixed baselines.
//!
//! `adof score`: L, C1 and C2 of a model on given CSV files or folders, next to the same
//! figures for the best fixed cardinal pair and the static covariance of its training
//! labels (from its card), all under the original label weighting.

use std::path::PathBuf;

use adof_data::reference_data::{ReferenceRow, read_paths};
use adof_learn::card::BaselineScores;
use adof_learn::data::is_held_out;
use adof_learn::inference::CARD_FILE;
use adof_learn::{ModelCard, OrderFlips, Scores, TrainedModel, order_flips, score_rows};
use serde::Serialize;

use crate::error::{AppError, AppResult};

/// Options of `adof score`.
#[derive(clap::Args, Debug, Clone)]
pub struct ScoreOptions {
    /// A model folder, or the name of a shipped model (`square-cnn`, `spikes-mlp`, ...).
    #[arg(long)]
    pub model: String,
    /// CSV files or folders (read recursively) in the reference format.
    #[arg(long = "data", required = true, num_args = 1..)]
    pub data: Vec<PathBuf>,
    /// Only the files the model's card lists as held out from training.
    #[arg(long)]
    pub held_out: bool,
    /// Stick commands of a smaller magnitude read as no input (gamepad drift; 0: the
    /// commands as recorded, whatever the model was trained with).
    #[arg(long, default_value_t = 0.0)]
    pub dead_zone: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Enforce the scene's mirror symmetry at inference (`true`) or not (`false`),
    /// whatever the model was saved with (default: as saved).
    #[arg(long)]
    pub symmetric: Option<bool>,
    /// Also measure how often the first two DoFs swap between consecutive frames, and the
    /// C1 left under `track-permutation` (every row's prediction, not only the labelled).
    #[arg(long)]
    pub order: bool,
}

/// What `adof score --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct ScoreReport {
    /// The model folder.
    pub model: String,
    /// Files scored.
    pub files: usize,
    /// rows, L, C1, C2 of the model.
    #[serde(flatten)]
    pub scores: Scores,
    /// The baselines on the same rows (absent without a model card).
    pub baselines: Option<BaselineScores>,
    /// Whether the mirror symmetry was enforced.
    pub symmetric: bool,
    /// The order flips over the runs (with `--order`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<OrderFlips>,
}

/// Runs `adof score`.
pub fn run_score(options: &ScoreOptions) -> AppResult<()> {
    let report = score_report(options)?;
    if options.json {
        return crate::print_json(&report);
    }
    println!(
        "{} on {} files, {} labelled rows:",
        report.model, report.files, report.scores.rows
    );
    let line = |name: &str, l: f64, c1: f64, c2: f64| {
        println!("  {name:<12} L {l:.3}  C1 {c1:.3}  C2 {c2:.3}");
    };
    let own = report.scores;
    let symmetry = if report.symmetric { ", symmetric" } else { "" };
    line(&format!("model{symmetry}"), own.loss, own.c1, own.c2);
    if let Some(b) = &report.baselines {
        let mut rows = vec![("cardinal", b.cardinal), ("static", b.static_labels)];
        rows.extend(b.static_root.map(|s| ("static root", s)));
        for (name, s) in rows {
            line(name, s.loss, s.c1, s.c2);
        }
    }
    if let Some(order) = report.order {
        println!(
            "  order flips {:.2} % of {} frame pairs; C1 under track-permutation {:.3}",
            100.0 * order.rate,
            order.pairs,
            order.tracked_c1
        );
    }
    Ok(())
}

/// Computes what `adof score` prints.
pub fn score_report(options: &ScoreOptions) -> AppResult<ScoreReport> {
    let location = crate::models::catalog().resolve(&options.model);
    let mut model = TrainedModel::load_from(&location)?;
    if let Some(symmetric) = options.symmetric {
        model = model.with_symmetry(symmetric);
    }
    let card = ModelCard::of_model(&location)?;
    let mut files = read_paths(&options.data)?;
    if options.held_out {
        let card = card.as_ref().ok_or_else(|| {
            AppError::Arguments(format!(
                "{}: missing (needed by --held-out)",
                location.file_path(CARD_FILE).display()
            ))
        })?;
        let held: Vec<PathBuf> = card.data.test_files.iter().map(PathBuf::from).collect();
        files.retain(|f| is_held_out(&f.path, &held));
        if files.is_empty() {
            return Err(AppError::Arguments(
                "none of the given files is held out by the model's card".into(),
            ));
        }
    }
    let runs: Vec<Vec<ReferenceRow>> = files
        .iter()
        .flat_map(|f| &f.sequences)
        .map(|s| {
            s.rows
                .iter()
                .map(|row| row.with_dead_zone(options.dead_zone))
                .collect()
        })
        .collect();
    let rows: Vec<ReferenceRow> = runs.iter().flatten().copied().collect();
    let scores = score_rows(&model, &rows)?;
    let order = options
        .order
        .then(|| {
            let runs: Vec<&[ReferenceRow]> = runs.iter().map(Vec::as_slice).collect();
            order_flips(&model, &runs)
        })
        .transpose()?;
    let baselines = card
        .as_ref()
        .map(|c| c.baseline_covariances.scores_on(&rows, &c.label_weighting))
        .transpose()?;
    Ok(ScoreReport {
        model: location.to_string(),
        files: files.len(),
        scores,
        baselines,
        symmetric: model.spec().model.symmetric,
        order,
    })
}
