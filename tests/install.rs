//! The installed binary runs from an empty folder with its built-in models.
//!
//! The binary as `cargo install` leaves it: run from an empty folder, with no checkout or
//! assets in reach, it finds the built-in models; a user's assets path (`ADOF_ASSETS`,
//! `--assets`) is preferred where it holds a model of the name.

use std::path::Path;
use std::process::{Command, Output};

use adof_learn::{ModelLocation, TrainedModel};

use crate::common::{fixture, fixture_rows, scratch_dir, shipped};

/// The binary run in `folder` with neither the checkout (`CARGO_MANIFEST_DIR`, which
/// cargo sets for tests) nor `ADOF_ASSETS` in its environment.
fn adof_in(folder: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_adof"))
        .current_dir(folder)
        .env_remove("CARGO_MANIFEST_DIR")
        .env_remove(adof::models::ASSETS_VARIABLE)
        .args(args)
        .output()
        .unwrap()
}

fn succeeded(output: &Output) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

/// `adof eval` of 2 episodes per option 2 and 4, 20 s each, in `folder`, with `extra`.
fn short_eval(folder: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "eval",
        "--scene",
        "square",
        "--options",
        "2,4",
        "--episodes",
        "2",
        "--time-limit",
        "20",
    ];
    args.extend_from_slice(extra);
    succeeded(&adof_in(folder, &args))
}

/// The listing of `adof models --json` as (name, location) pairs.
fn listing(output: &Output) -> Vec<(String, String)> {
    let value: serde_json::Value = serde_json::from_str(&succeeded(output)).unwrap();
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let text = |key: &str| m[key].as_str().unwrap().to_string();
            (text("name"), text("location"))
        })
        .collect()
}

#[test]
fn from_an_empty_folder_the_binary_scores_a_built_in_model_and_runs_an_eval() {
    let empty = scratch_dir("install-empty");
    let models = listing(&adof_in(&empty, &["models", "--json"]));
    let names: Vec<&str> = models.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(
        names,
        [
            "spikes-balanced",
            "spikes-cnn",
            "spikes-mlp",
            "square-balanced",
            "square-cnn",
            "square-mlp"
        ]
    );
    assert!(models.iter().all(|(_, from)| from.starts_with("built-in")));

    let data = fixture("square");
    let scored = succeeded(&adof_in(
        &empty,
        &[
            "score",
            "--model",
            "square-mlp",
            "--data",
            data.to_str().unwrap(),
        ],
    ));
    assert!(scored.contains("built-in square-mlp"), "{scored}");
    assert!(scored.contains("L "), "{scored}");

    let out = empty.join("eval");
    let evaluated = short_eval(&empty, &["--out", "eval"]);
    let default = ModelLocation::Folder(shipped("square-balanced")).content_hash();
    assert!(
        evaluated.contains(&format!("model: built-in square-balanced (hash {default})")),
        "{evaluated}"
    );
    let rows = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 4, "{rows}");
    let run = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(run.contains(&default), "{run}");

    // The README's cluster path: shards run there, one folder copied as from another
    // machine, merged into the unsharded run's rows.
    for shard in ["0/2", "1/2"] {
        let out = format!("s{}", &shard[..1]);
        short_eval(&empty, &["--shard", shard, "--out", &out]);
    }
    let copied = empty.join("from-another-machine");
    std::fs::create_dir_all(&copied).unwrap();
    for entry in std::fs::read_dir(empty.join("s1")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, copied.join(path.file_name().unwrap())).unwrap();
    }
    succeeded(&adof_in(
        &empty,
        &[
            "eval-merge",
            "s0",
            "from-another-machine",
            "--out",
            "merged",
        ],
    ));
    let merged = std::fs::read_to_string(empty.join("merged/episodes.csv")).unwrap();
    assert_eq!(merged, rows);
    // A shard run on other model files does not merge.
    let run_file = copied.join("run.json");
    let other = std::fs::read_to_string(&run_file)
        .unwrap()
        .replace(&default, "0123456789abcdef");
    std::fs::write(&run_file, other).unwrap();
    let refused = adof_in(
        &empty,
        &[
            "eval-merge",
            "s0",
            "from-another-machine",
            "--out",
            "refused",
        ],
    );
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("run.json differs"), "{stderr}");

    // A built-in model's files can be written out, e.g. to start training from them.
    let data_arg = data.to_str().unwrap();
    let output = adof_in(
        &empty,
        &[
            "train",
            "--data",
            data_arg,
            "--init",
            "square-mlp",
            "--input",
            "mlp",
            "--out",
            "m",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("adof models --export square-mlp"),
        "{stderr}"
    );
    succeeded(&adof_in(
        &empty,
        &["models", "--export", "square-mlp", "--out", "exported"],
    ));
    for file in adof_learn::inference::HASHED_FILES {
        assert_eq!(
            std::fs::read(empty.join("exported").join(file)).unwrap(),
            std::fs::read(shipped("square-mlp").join(file)).unwrap(),
            "{file}"
        );
    }

    let version = succeeded(&adof_in(&empty, &["--version"]));
    assert!(version.contains("built-in square-cnn"), "{version}");
}

#[test]
fn a_users_assets_folder_is_preferred_and_hides_the_built_in_model() {
    let empty = scratch_dir("install-assets-run");
    let assets = scratch_dir("install-assets");
    let copy = assets.join("models/square-mlp");
    std::fs::create_dir_all(&copy).unwrap();
    for file in adof_learn::inference::HASHED_FILES {
        std::fs::copy(shipped("square-mlp").join(file), copy.join(file)).unwrap();
    }
    let assets_arg = assets.to_str().unwrap();
    let by_option = listing(&adof_in(
        &empty,
        &["models", "--json", "--assets", assets_arg],
    ));
    let by_variable = listing(
        &Command::new(env!("CARGO_BIN_EXE_adof"))
            .current_dir(&*empty)
            .env_remove("CARGO_MANIFEST_DIR")
            .env(adof::models::ASSETS_VARIABLE, &*assets)
            .args(["models", "--json"])
            .output()
            .unwrap(),
    );
    for models in [&by_option, &by_variable] {
        let from = |name: &str| models.iter().find(|(n, _)| n == name).unwrap().1.clone();
        assert_eq!(from("square-mlp"), copy.display().to_string());
        assert_eq!(from("square-cnn"), "built-in square-cnn");
    }
    // A model folder that does not load is reported with its file, not replaced.
    std::fs::write(copy.join("model.json"), "{ broken").unwrap();
    let data = fixture("square");
    let output = adof_in(
        &empty,
        &[
            "score",
            "--assets",
            assets_arg,
            "--model",
            "square-mlp",
            "--data",
            data.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&copy.join("model.json").display().to_string()),
        "{stderr}"
    );
}

#[test]
fn a_built_in_model_predicts_what_its_folder_predicts() {
    let rows = fixture_rows("square");
    for model in &adof::models::BUILT_IN_MODELS {
        let built_in = TrainedModel::load_from(&ModelLocation::BuiltIn(model)).unwrap();
        let folder = TrainedModel::load(&shipped(model.name)).unwrap();
        assert_eq!(built_in.spec(), folder.spec(), "{}", model.name);
        let a = built_in.covariances(&rows[..40]).unwrap();
        let b = folder.covariances(&rows[..40]).unwrap();
        assert_eq!(a, b, "{}", model.name);
        for file in adof_learn::inference::HASHED_FILES {
            let bytes = ModelLocation::BuiltIn(model).read(file).unwrap();
            assert_eq!(
                *bytes,
                std::fs::read(shipped(model.name).join(file)).unwrap(),
                "{} {file}",
                model.name
            );
        }
    }
}
