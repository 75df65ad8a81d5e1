//! Cross-validation by whole files scores every file once.
//!
//! Cross-validation by whole files: `adof crossval` holds every fixture file out once,
//! scores each on every row with input (under a dead zone) with the model that did not see
//! it, and pools the folds; `--fold K/N` and `--folds` reject what they cannot split, and
//! a fold that cannot train says which it is.

use adof::cli::{Cli, Command};
use adof::error::AppError;
use adof_data::reference_data::read_paths;
use adof_learn::TrainingError;
use clap::Parser;

use crate::common::{fixture, scratch_dir};

fn parse(args: &[&str]) -> Result<Command, clap::Error> {
    Cli::try_parse_from(args).map(|cli| cli.command.expect("a subcommand"))
}

#[test]
fn crossval_holds_every_file_out_once_and_pools_the_folds() {
    let out = scratch_dir("crossval");
    // Three one-sequence files: each fold trains on one and validates on another.
    let data = [fixture("square"), fixture("spikes")];
    let [square, spikes] = data.clone().map(|d| d.display().to_string());
    let out_arg = out.display().to_string();
    let Command::Crossval(options) = parse(&[
        "adof",
        "crossval",
        "--folds",
        "3",
        "--data",
        &square,
        &spikes,
        "--input",
        "mlp",
        "--out",
        &out_arg,
        "--epochs",
        "2",
        "--step",
        "10",
        "--time-limit",
        "0",
        "--score-dead-zone",
        "0.3",
    ])
    .unwrap() else {
        panic!("not crossval");
    };
    adof::crossval::run_crossval(&options).unwrap();
    let text = std::fs::read_to_string(out.join("crossval.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    let results = report["results"].as_array().unwrap();
    assert_eq!(results.len(), 3, "{report}");

    // Each file is held out by exactly one fold, scored on all its rows with input
    // beyond the scoring dead zone (trained on the commands as recorded).
    assert_eq!(report["score_dead_zone"], 0.3);
    let files = read_paths(&data).unwrap();
    let mut held: Vec<String> = Vec::new();
    for result in results {
        let test_files = result["test_files"].as_array().unwrap();
        assert_eq!(test_files.len(), 1, "{result}");
        let name = test_files[0].as_str().unwrap().to_string();
        let file = files.iter().find(|f| f.path.ends_with(&name)).unwrap();
        let rows = || file.sequences.iter().flat_map(|s| &s.rows);
        let labelled = rows().filter(|r| r.is_labelled()).count();
        let with_input = rows()
            .filter(|r| r.with_dead_zone(0.3).is_labelled())
            .count();
        assert!(with_input < labelled, "{name}: the dead zone drops rows");
        assert_eq!(result["rows"].as_u64().unwrap() as usize, with_input);
        // The fold's saved model, scored anew on its held-out file as `adof score` does,
        // gives the figures the fold reports.
        let fold = result["fold"].as_u64().unwrap();
        let rescored = adof::score::score_report(&adof::score::ScoreOptions {
            model: out.join(format!("fold-{fold}")).display().to_string(),
            data: vec![file.path.clone()],
            held_out: false,
            dead_zone: 0.3,
            json: true,
            symmetric: None,
            order: false,
        })
        .unwrap()
        .scores;
        assert_eq!(rescored.rows, with_input, "{name}");
        for (key, value) in [
            ("L", rescored.loss),
            ("C1", rescored.c1),
            ("C2", rescored.c2),
        ] {
            let reported = result[key].as_f64().unwrap();
            assert!(
                (reported - value).abs() < 1e-9,
                "{name} {key}: {reported} against {value}"
            );
        }
        let card = adof_learn::ModelCard::load(&out.join(format!("fold-{fold}/card.json")));
        let card = card.unwrap();
        assert_eq!(card.data.test_files, vec![name.clone()]);
        assert_eq!(card.split.fold.map(|f| f.index + 1), Some(fold as usize));
        held.push(name);
    }
    held.sort();
    held.dedup();
    assert_eq!(held.len(), files.len());

    // Pooled figures weigh each fold by its rows; the mean counts folds once.
    let rows: Vec<f64> = results
        .iter()
        .map(|r| r["rows"].as_f64().unwrap())
        .collect();
    for key in ["L", "C1", "C2"] {
        let values: Vec<f64> = results.iter().map(|r| r[key].as_f64().unwrap()).collect();
        let pooled =
            values.iter().zip(&rows).map(|(v, n)| v * n).sum::<f64>() / rows.iter().sum::<f64>();
        let spread = &report[key];
        assert!(
            (spread["pooled"].as_f64().unwrap() - pooled).abs() < 1e-12,
            "{spread}"
        );
        let mean = values.iter().sum::<f64>() / 3.0;
        assert!(
            (spread["mean"].as_f64().unwrap() - mean).abs() < 1e-12,
            "{spread}"
        );
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(spread["min"].as_f64().unwrap(), min);
        assert_eq!(spread["max"].as_f64().unwrap(), max);
    }
}

#[test]
fn fold_arguments_outside_their_range_are_refused_with_a_reason() {
    let data = fixture("square").display().to_string();
    let train = |fold: &str| {
        parse(&[
            "adof", "train", "--data", &data, "--input", "mlp", "--out", "/tmp/x", "--fold", fold,
        ])
    };
    for bad in ["0/3", "4/3", "3", "a/b"] {
        let error = train(bad).unwrap_err().to_string();
        assert!(error.contains("is not a fold K/N"), "{bad}: {error}");
    }
    assert!(train("3/3").is_ok());
    // The fixture folder has two files: a third fold holds none of them out.
    let Command::Train(options) = train("3/3").unwrap() else {
        panic!("not train");
    };
    let error = adof::train::run_train(&options).unwrap_err();
    assert!(matches!(error, AppError::Arguments(_)), "{error:?}");
    let error = error.to_string();
    assert!(
        error.contains("fold 3 of 3 holds out no file: there are only 2 files"),
        "{error}"
    );

    let out_folder = scratch_dir("crossval-refused");
    let out = out_folder.display().to_string();
    // `adof crossval ARGS --data <square fixture> --input mlp --out ...`'s error.
    let crossval_error = |args: &[&str]| {
        let mut all = vec!["adof", "crossval"];
        all.extend(args);
        all.extend(["--data", &data, "--input", "mlp", "--out", &out]);
        let Command::Crossval(options) = parse(&all).unwrap() else {
            panic!("not crossval");
        };
        adof::crossval::run_crossval(&options).unwrap_err()
    };
    let is_arguments = |error: &AppError| matches!(error, AppError::Arguments(_));
    let error = crossval_error(&["--folds", "3"]);
    assert!(is_arguments(&error), "{error:?}");
    let error = error.to_string();
    assert!(
        error.contains("--folds 3 needs 2 up to the 2 files"),
        "{error}"
    );
    let error = crossval_error(&["--fold", "1/2"]);
    assert!(is_arguments(&error), "{error:?}");
    let error = error.to_string();
    assert!(error.contains("--fold is set by crossval"), "{error}");
    // Two one-sequence files: a fold trains on one sequence and has none to validate on.
    let error = crossval_error(&["--folds", "2"]);
    assert!(
        matches!(
            &error,
            AppError::Fold { fold: 1, folds: 2, error }
                if matches!(**error, AppError::Training(TrainingError::TooFewExamples { validation: 0, .. }))
        ),
        "{error:?}"
    );
    let error = error.to_string();
    assert!(
        error.starts_with("fold 1 of 2: too few examples") && error.contains("0 to validate"),
        "{error}"
    );
}
