//! What `adof crossval` writes to `crossval.json`, and reads back.
//!
//! The report of a cross-validation: each fold's held-out figures and their spread over
//! the folds. `adof crossval` writes it; `adof train --new-person` reads it back.

use adof_eval::stats::{mean, sample_sd};
use adof_learn::{OrderFlips, Scores};
use serde::{Deserialize, Serialize};

/// What the folds of `adof crossval` are.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FoldBy {
    /// Seeded folds of whole files.
    Files,
    /// One fold per demonstrator (the folder its files lie in).
    Person,
}

/// One fold's held-out figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldResult {
    /// Which fold (from 1).
    pub fold: usize,
    /// The person held out (`--by person`): the folder of its files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub person: Option<String>,
    /// Its held-out files, relative to the data sources.
    pub test_files: Vec<String>,
    /// The model's L, C1, C2 on every labelled row of those files (under the scoring
    /// dead zone).
    #[serde(flatten)]
    pub scores: Scores,
    /// The best fixed cardinal pair on the same rows.
    pub cardinal: Scores,
    /// How often the model's first two DoFs swap between consecutive frames of those
    /// files, and C1 under `track-permutation`.
    pub order: Option<OrderFlips>,
    /// Seconds the fold's training took.
    pub training_seconds: f64,
}

/// Mean and spread of one figure over the folds.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Spread {
    /// Mean over the folds (each fold counts once).
    pub mean: f64,
    /// Sample standard deviation over the folds.
    pub sd: f64,
    /// Lowest fold.
    pub min: f64,
    /// Highest fold.
    pub max: f64,
    /// Mean over all held-out rows (each file scored by the model that did not see it).
    pub pooled: f64,
}

impl Spread {
    /// The spread of `figure` over `folds`, pooled by their rows.
    pub fn of(folds: &[FoldResult], figure: impl Fn(&Scores) -> f64) -> Self {
        let values: Vec<f64> = folds.iter().map(|f| figure(&f.scores)).collect();
        let rows: usize = folds.iter().map(|f| f.scores.rows).sum();
        let pooled = folds
            .iter()
            .map(|f| figure(&f.scores) * f.scores.rows as f64)
            .sum::<f64>()
            / rows.max(1) as f64;
        Self {
            mean: mean(&values),
            sd: sample_sd(&values),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            pooled,
        }
    }
}

/// What `crossval.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossvalReport {
    /// What a fold is.
    pub by: FoldBy,
    /// Number of folds.
    pub folds: usize,
    /// Seed of the file shuffle (and of training).
    pub seed: u64,
    /// The dead zone the held-out rows were scored under.
    pub score_dead_zone: f64,
    /// Each fold's figures, in fold order.
    pub results: Vec<FoldResult>,
    /// L over the folds.
    #[serde(rename = "L")]
    pub loss: Spread,
    /// C1 over the folds.
    #[serde(rename = "C1")]
    pub c1: Spread,
    /// C2 over the folds.
    #[serde(rename = "C2")]
    pub c2: Spread,
}

impl CrossvalReport {
    /// Prints each fold's figures and the spread over the folds.
    pub fn print(&self) {
        println!(
            "fold  rows     L      C1     C2     cardinal C1 / C2  flips   tracked C1  held out"
        );
        for fold in &self.results {
            let order = fold.order.unwrap_or_default();
            println!(
                "{:>4}  {:>6}  {:.3}  {:.3}  {:.3}  {:.3} / {:.3}     {:>5.2} %  {:.3}       {}",
                fold.fold,
                fold.scores.rows,
                fold.scores.loss,
                fold.scores.c1,
                fold.scores.c2,
                fold.cardinal.c1,
                fold.cardinal.c2,
                100.0 * order.rate,
                order.tracked_c1,
                fold.person
                    .clone()
                    .unwrap_or_else(|| fold.test_files.join(", "))
            );
        }
        for (name, spread) in [("L", self.loss), ("C1", self.c1), ("C2", self.c2)] {
            println!(
                "{name:<2}  mean {:.3}  sd {:.3}  min {:.3}  max {:.3}  pooled {:.3}",
                spread.mean, spread.sd, spread.min, spread.max, spread.pooled
            );
        }
    }
}
