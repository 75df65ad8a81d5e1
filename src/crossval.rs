//! `adof crossval`: cross-validation of a training recipe by whole files or people.
//!
//! `adof crossval`: k-fold cross-validation by whole files (`--by files`) or one fold per
//! demonstrator (`--by person`). One model per fold is trained on the other folds and
//! scored on every row of its own, and the spread of L, C1 and C2 over the folds shows how
//! much a single held-out split's figures depend on its files, or how well a model serves
//! a person it never saw.

use std::path::PathBuf;

use adof_data::dataset::Fold;
use adof_data::reference_data::{DataFile, person_of, read_paths};
use adof_eval::stats::{mean, sample_sd};
use adof_learn::{OrderFlips, Scores};
use serde::Serialize;

use crate::error::{AppError, AppResult};
use crate::score::{ScoreOptions, ScoreReport, score_report};
use crate::train::{TrainOptions, train_on};

/// Options of `adof crossval`.
#[derive(clap::Args, Debug, Clone)]
pub struct CrossvalOptions {
    /// Number of folds (2 up to the number of files); the files are shuffled with `--seed`.
    #[arg(long, default_value_t = 5)]
    pub folds: usize,
    /// What a fold is: `files` (`--folds` seeded folds of whole files) or `person` (one fold
    /// per demonstrator, the folder a file lies in: each model is trained on everybody
    /// else and scored on every row of that person's; `--folds` does not apply).
    #[arg(long, value_enum, default_value_t = FoldBy::Files)]
    pub by: FoldBy,
    /// Score the held-out rows under this dead zone instead of the training's
    /// (`--score-dead-zone 0.2`: only rows with stick input beyond 0.2 or a grasp).
    #[arg(long)]
    pub score_dead_zone: Option<f64>,
    /// The training settings; `--out` is the folder that receives one model folder per
    /// fold (`fold-1`, ...) and `crossval.json`.
    #[command(flatten)]
    pub train: TrainOptions,
}

/// What the folds of `adof crossval` are.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FoldBy {
    /// Seeded folds of whole files.
    Files,
    /// One fold per demonstrator (the folder its files lie in).
    Person,
}

/// One fold's held-out figures.
#[derive(Debug, Clone, Serialize)]
pub struct FoldResult {
    /// Which fold (from 1).
    pub fold: usize,
    /// The person held out (`--by person`): the folder of its files.
    #[serde(skip_serializing_if = "Option::is_none")]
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
#[derive(Debug, Clone, Copy, Serialize)]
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
    fn of(folds: &[FoldResult], figure: impl Fn(&Scores) -> f64) -> Self {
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
#[derive(Debug, Clone, Serialize)]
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

/// Runs `adof crossval`.
pub fn run_crossval(options: &CrossvalOptions) -> AppResult<()> {
    if options.train.fold.is_some() {
        return Err(AppError::Arguments(
            "--fold is set by crossval for each fold; leave it out".into(),
        ));
    }
    let files = read_paths(&options.train.data)?;
    let score_dead_zone = options.score_dead_zone.unwrap_or(options.train.dead_zone);
    let root = &options.train.out;
    let results = match options.by {
        FoldBy::Files => file_folds(options, files, score_dead_zone)?,
        FoldBy::Person => person_folds(options, files, score_dead_zone)?,
    };
    let report = CrossvalReport {
        by: options.by,
        folds: results.len(),
        seed: options.train.seed,
        score_dead_zone,
        loss: Spread::of(&results, |s| s.loss),
        c1: Spread::of(&results, |s| s.c1),
        c2: Spread::of(&results, |s| s.c2),
        results,
    };
    print_report(&report);
    let path: PathBuf = root.join("crossval.json");
    adof_data::files::write_json(&path, &report)?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The error of fold `fold` of `folds`.
fn in_fold(fold: usize, folds: usize) -> impl Fn(AppError) -> AppError {
    move |error| AppError::Fold {
        fold,
        folds,
        error: Box::new(error),
    }
}

/// Trains the model of one fold on `train_files` into `out` and scores it on the rows
/// of `scored` (only the card's held-out files with `held_out`).
fn train_and_score(
    train: TrainOptions,
    train_files: Vec<DataFile>,
    (scored, held_out, dead_zone): (Vec<PathBuf>, bool, f64),
) -> AppResult<(adof_learn::ModelCard, ScoreReport, Scores)> {
    let out = train.out.clone();
    let card = train_on(&train, train_files)?;
    let report = score_report(&ScoreOptions {
        model: out.display().to_string(),
        data: scored,
        held_out,
        dead_zone,
        json: false,
        symmetric: None,
        order: true,
    })?;
    let cardinal = report
        .baselines
        .map(|b| b.cardinal)
        .ok_or_else(|| AppError::Input(format!("{}: the model has no card", out.display())))?;
    Ok((card, report, cardinal))
}

/// `--by files`: `--folds` seeded folds of whole files.
fn file_folds(
    options: &CrossvalOptions,
    files: Vec<DataFile>,
    dead_zone: f64,
) -> AppResult<Vec<FoldResult>> {
    if options.folds < 2 || options.folds > files.len() {
        return Err(AppError::Arguments(format!(
            "--folds {} needs 2 up to the {} files found",
            options.folds,
            files.len()
        )));
    }
    let root = &options.train.out;
    adof_data::files::create_folder(root)?;
    let mut results = Vec::new();
    for index in 0..options.folds {
        println!("== fold {} of {}", index + 1, options.folds);
        let train = TrainOptions {
            fold: Some(Fold {
                index,
                count: options.folds,
            }),
            out: root.join(format!("fold-{}", index + 1)),
            ..options.train.clone()
        };
        let scored = (options.train.data.clone(), true, dead_zone);
        let (card, report, cardinal) = train_and_score(train, files.clone(), scored)
            .map_err(in_fold(index + 1, options.folds))?;
        results.push(FoldResult {
            fold: index + 1,
            person: None,
            test_files: card.data.test_files,
            scores: report.scores,
            cardinal,
            order: report.order,
            training_seconds: card.training_seconds,
        });
    }
    Ok(results)
}

/// `--by person`: one fold per demonstrator, its model (`fold-PERSON`) trained on all the
/// others' files and scored on every row of the person's.
fn person_folds(
    options: &CrossvalOptions,
    files: Vec<DataFile>,
    dead_zone: f64,
) -> AppResult<Vec<FoldResult>> {
    let mut people: Vec<String> = files.iter().map(|f| person_of(&f.path)).collect();
    people.sort();
    people.dedup();
    if people.len() < 2 {
        return Err(AppError::Arguments(format!(
            "--by person needs files of 2 or more people (folders); found {}",
            people.join(", ")
        )));
    }
    let root = &options.train.out;
    adof_data::files::create_folder(root)?;
    let mut results = Vec::new();
    for (index, person) in people.iter().enumerate() {
        println!(
            "== fold {} of {}: {person} left out",
            index + 1,
            people.len()
        );
        let (theirs, others): (Vec<DataFile>, Vec<DataFile>) = files
            .iter()
            .cloned()
            .partition(|f| &person_of(&f.path) == person);
        let train = TrainOptions {
            test_fraction: 0.0,
            out: root.join(format!("fold-{person}")),
            ..options.train.clone()
        };
        let scored: Vec<PathBuf> = theirs.iter().map(|f| f.path.clone()).collect();
        let (card, report, cardinal) =
            train_and_score(train, others, (scored.clone(), false, dead_zone))
                .map_err(in_fold(index + 1, people.len()))?;
        results.push(FoldResult {
            fold: index + 1,
            person: Some(person.clone()),
            test_files: scored.iter().map(|p| p.display().to_string()).collect(),
            scores: report.scores,
            cardinal,
            order: report.order,
            training_seconds: card.training_seconds,
        });
    }
    Ok(results)
}

fn print_report(report: &CrossvalReport) {
    println!("fold  rows     L      C1     C2     cardinal C1 / C2  flips   tracked C1  held out");
    for fold in &report.results {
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
    for (name, spread) in [("L", report.loss), ("C1", report.c1), ("C2", report.c2)] {
        println!(
            "{name:<2}  mean {:.3}  sd {:.3}  min {:.3}  max {:.3}  pooled {:.3}",
            spread.mean, spread.sd, spread.min, spread.max, spread.pooled
        );
    }
}
