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
use adof_learn::Scores;

pub use crate::crossval_report::{CrossvalReport, FoldBy, FoldResult, Spread};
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

/// Runs `adof crossval`.
pub fn run_crossval(options: &CrossvalOptions) -> AppResult<()> {
    if options.train.fold.is_some() {
        return Err(AppError::Arguments(
            "--fold is set by crossval for each fold; leave it out".into(),
        ));
    }
    if options.train.new_person.is_some() {
        return Err(AppError::Arguments(
            "--new-person attaches a cross-validation to `adof train`'s model; leave it out".into(),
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
    report.print();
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
