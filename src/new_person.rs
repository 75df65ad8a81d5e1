//! A recipe's figures for people it never saw, attached to a model card.
//!
//! `adof train --new-person DIR` reads `adof crossval --by person`'s `DIR/crossval.json`,
//! checks that its folds were trained with the same recipe as the model being trained
//! (every training setting but where the files come from and which are held out), and
//! writes the per-person and pooled figures into the model's card.

use std::path::Path;

use adof_learn::{ModelCard, NewPersonFigures, PersonFigures, Scores, TrainingConfig};
use serde_json::Value;

use crate::crossval_report::{CrossvalReport, FoldBy};
use crate::error::{AppError, AppResult};

/// The cross-validation in `dir` as new-person figures of a model trained with `config`
/// and `split` (`step`, `dead_zone`, `balance_people`, `validation_fraction`, `seed`).
pub fn new_person_figures(
    dir: &Path,
    config: &TrainingConfig,
    split: &adof_learn::SplitOptions,
) -> AppResult<NewPersonFigures> {
    let path = dir.join("crossval.json");
    let text = adof_data::files::read_text(&path)?;
    let report: CrossvalReport = serde_json::from_str(&text)
        .map_err(|e| AppError::Input(format!("{}: {e}", path.display())))?;
    if report.by != FoldBy::Person {
        return Err(AppError::Input(format!(
            "{}: field `by`: the folds are files, not people (run `adof crossval --by person`)",
            path.display()
        )));
    }
    let mut people = Vec::new();
    let mut sources = Vec::new();
    let mut rows = 0;
    for fold in &report.results {
        let person = fold.person.clone().ok_or_else(|| {
            AppError::Input(format!(
                "{}: fold {}: field `person` is missing",
                path.display(),
                fold.fold
            ))
        })?;
        let card_path = dir
            .join(format!("fold-{person}"))
            .join(adof_learn::inference::CARD_FILE);
        let card = ModelCard::load(&card_path)?;
        same_recipe(&card_path, &card, config, split)?;
        sources.extend(card.data.sources.iter().cloned());
        rows += fold.scores.rows;
        people.push(PersonFigures {
            person,
            scores: fold.scores,
            cardinal: fold.cardinal,
            order_flip_rate: fold.order.map(|o| o.rate),
        });
    }
    sources.sort();
    sources.dedup();
    Ok(NewPersonFigures {
        sources,
        people,
        pooled: Scores {
            rows,
            loss: report.loss.pooled,
            c1: report.c1.pooled,
            c2: report.c2.pooled,
        },
    })
}

/// Checks that the fold model whose card is `card` was trained as `config` and `split`
/// say (every setting but which files are held out), naming the first that differs.
fn same_recipe(
    card_path: &Path,
    card: &ModelCard,
    config: &TrainingConfig,
    split: &adof_learn::SplitOptions,
) -> AppResult<()> {
    let held_out_as_ours = adof_learn::SplitOptions {
        test_fraction: split.test_fraction,
        fold: split.fold,
        ..card.split
    };
    let value = |training: &TrainingConfig, split: &adof_learn::SplitOptions| serde_json::json!({ "training": training, "split": split });
    let theirs = value(&card.training, &held_out_as_ours);
    match first_difference("", &theirs, &value(config, split)) {
        None => Ok(()),
        Some((field, theirs, ours)) => Err(AppError::Input(format!(
            "{}: field `{}`: the fold was trained with {theirs}, this model with {ours}: \
             the new-person figures must come from the same recipe",
            card_path.display(),
            field.trim_start_matches('.')
        ))),
    }
}

/// The first field (a dotted path under `at`) whose value differs between `a` and `b`.
fn first_difference(at: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|key| {
                let null = Value::Null;
                let (x, y) = (a.get(key).unwrap_or(&null), b.get(key).unwrap_or(&null));
                first_difference(&format!("{at}.{key}"), x, y)
            })
        }
        _ if a == b => None,
        _ => Some((at.to_string(), a.to_string(), b.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn first_difference_names_the_nested_field() {
        let a = json!({"model": {"eps": 0.1, "members": 5}, "seed": 42});
        let b = json!({"model": {"eps": 0.2, "members": 5}, "seed": 42});
        let (field, x, y) = first_difference("training", &a, &b).expect("differs");
        assert_eq!(field, "training.model.eps");
        assert_eq!((x.as_str(), y.as_str()), ("0.1", "0.2"));
        assert!(first_difference("training", &a, &a).is_none());
        let missing = json!({"model": {"eps": 0.1}, "seed": 42});
        let (field, _, y) = first_difference("training", &a, &missing).expect("differs");
        assert_eq!(
            (field.as_str(), y.as_str()),
            ("training.model.members", "null")
        );
    }
}
