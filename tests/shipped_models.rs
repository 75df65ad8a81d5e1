//! The shipped models decode, score and reproduce their figures.
//!
//! The shipped models: each decodes and gives a symmetric positive-definite S of trace 1,
//! beats the uninformed S on the fixture, scores with the documented keys, and reads the
//! fingers' closure.

use std::path::PathBuf;

use adof_data::reference_data::ReferenceRow;
use adof_learn::data::is_held_out;
use adof_learn::{InputKind, ModelLocation, TrainedModel};

use crate::common::{fixture, fixture_rows, shipped};

/// Every shipped model's name (each built into the binary).
pub fn shipped_names() -> impl Iterator<Item = &'static str> {
    adof::models::BUILT_IN_MODELS.iter().map(|model| model.name)
}

#[test]
fn shipped_models_decode_and_give_unit_trace_covariances() {
    for (name, fixture_dir, spikes) in [
        ("square-balanced", "square", false),
        ("square-cnn", "square", false),
        ("square-mlp", "square", false),
        ("spikes-balanced", "spikes", true),
        ("spikes-cnn", "spikes", true),
        ("spikes-mlp", "spikes", true),
    ] {
        let model = TrainedModel::load(&shipped(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        if model.spec().model.input == InputKind::Cnn {
            assert_eq!(model.spec().model.spikes, spikes, "{name}");
        }
        let rows = fixture_rows(fixture_dir);
        let state = rows.iter().find(|r| r.is_labelled()).unwrap();
        let covariances = model.covariances(std::slice::from_ref(state)).unwrap();
        let s = covariances[0].matrix();
        assert!(
            (s.trace() - 1.0).abs() < 1e-4,
            "{name}: trace {}",
            s.trace()
        );
        assert!((s - s.transpose()).abs().max() < 1e-6, "{name}: symmetric");
        assert!(s.clone().cholesky().is_some(), "{name}: positive definite");
        let dofs = model
            .predict_dofs(&adof_learn::ModelInput::State(*state))
            .unwrap();
        let labels = covariances[0].dof_set(adof_core::SignRule::default(), None);
        assert_eq!(
            dofs.weights(),
            labels.weights(),
            "{name}: the model's order"
        );
        for j in 0..4 {
            assert!((dofs.dof(j).unwrap().norm() - 1.0).abs() < 1e-9, "{name}");
        }
        let card = adof_learn::ModelCard::load(&shipped(name).join("card.json")).unwrap();
        assert_eq!(card.parameters, model.parameters(), "{name}");
    }
}

/// `adof score` of the shipped model `name` on `data` (as recorded, no dead zone).
fn score_shipped(name: &str, data: PathBuf, held_out: bool) -> adof::score::ScoreReport {
    adof::score::score_report(&adof::score::ScoreOptions {
        model: shipped(name).display().to_string(),
        data: vec![data],
        held_out,
        dead_zone: 0.0,
        json: true,
        symmetric: None,
        order: false,
    })
    .unwrap()
}

#[test]
fn shipped_models_beat_their_baselines_on_the_fixture() {
    for (name, fixture_dir) in [
        ("square-balanced", "square"),
        ("square-cnn", "square"),
        ("square-mlp", "square"),
        ("spikes-balanced", "spikes"),
        ("spikes-cnn", "spikes"),
        ("spikes-mlp", "spikes"),
    ] {
        let report = score_shipped(name, fixture(fixture_dir), false);
        let (scores, baselines) = (report.scores, report.baselines.unwrap());
        assert!(scores.rows > 1000, "{name}: {scores:?}");
        // On the same rows: a lower loss than the training set's static S, and more of
        // each label offered than by the best fixed cardinal pair.
        let best_static = baselines.static_root.unwrap_or(baselines.static_labels);
        assert!(
            scores.loss < best_static.loss && scores.c2 > baselines.cardinal.c2,
            "{name}: {scores:?} against {baselines:?}"
        );
    }
}

#[test]
fn shipped_models_reproduce_the_readmes_held_out_figures() {
    let Some(data) =
        crate::common::shared_dataset("shipped_models_reproduce_the_readmes_held_out_figures")
    else {
        return;
    };
    // The table "Held-out figures of the shipped models" (docs/results): rows, L, C1, C2
    // as recorded, printed to three decimals.
    for (name, folder, rows, figures) in [
        (
            "square-balanced",
            "Dataset_square_boxes",
            51_551,
            [2.356, 0.785, 0.954],
        ),
        (
            "spikes-balanced",
            "Dataset_boxes_with_poles",
            21_449,
            [2.814, 0.665, 0.867],
        ),
        (
            "square-cnn",
            "Dataset_square_boxes",
            51_551,
            [2.657, 0.739, 0.930],
        ),
        (
            "square-mlp",
            "Dataset_square_boxes",
            51_551,
            [2.380, 0.777, 0.954],
        ),
        (
            "spikes-cnn",
            "Dataset_boxes_with_poles",
            21_449,
            [3.089, 0.587, 0.816],
        ),
        (
            "spikes-mlp",
            "Dataset_boxes_with_poles",
            21_449,
            [2.780, 0.676, 0.868],
        ),
    ] {
        let report = score_shipped(name, data.join(folder), true);
        let ours = report.scores;
        assert_eq!(ours.rows, rows, "{name}");
        for (what, value, printed) in [
            ("L", ours.loss, figures[0]),
            ("C1", ours.c1, figures[1]),
            ("C2", ours.c2, figures[2]),
        ] {
            assert!(
                (value - printed).abs() <= 5e-4 + 1e-9,
                "{name}: {what} {value:.4}, the table prints {printed}"
            );
        }
    }
}

#[test]
fn score_report_has_the_documented_keys() {
    let options = adof::score::ScoreOptions {
        model: "square-cnn".into(),
        data: vec![fixture("square/sDJRPFA_100-72.csv")],
        held_out: false,
        dead_zone: 0.0,
        json: true,
        symmetric: None,
        order: false,
    };
    let report = adof::score::score_report(&options).unwrap();
    let json: serde_json::Value = serde_json::to_value(&report).unwrap();
    for key in ["rows", "L", "C1", "C2"] {
        assert!(json[key].is_number(), "{key} in {json}");
    }
    for baseline in ["cardinal", "static"] {
        assert!(json["baselines"][baseline]["C2"].is_number(), "{json}");
    }
    // The model offers more of the label than the best fixed cardinal pair.
    let baselines = report.baselines.unwrap();
    assert!(report.scores.c2 > baselines.cardinal.c2, "{json}");
    // --held-out keeps only the files the card lists as held out.
    let card = adof_learn::ModelCard::load(&shipped("square-cnn").join("card.json")).unwrap();
    let listed: Vec<PathBuf> = card.data.test_files.iter().map(PathBuf::from).collect();
    let is_listed = is_held_out(&options.data[0], &listed);
    let held_out = adof::score::ScoreOptions {
        held_out: true,
        ..options
    };
    assert_eq!(adof::score::score_report(&held_out).is_ok(), is_listed);
}

#[test]
fn held_out_scores_only_the_files_the_card_holds_out() {
    let listed_file = fixture("held-out/sDJRPFA_100/12.csv");
    let other = fixture("square/sDJRPFA_100-72.csv");
    for model in ["square-cnn", "square-mlp"] {
        let card = adof_learn::ModelCard::load(&shipped(model).join("card.json")).unwrap();
        let listed: Vec<PathBuf> = card.data.test_files.iter().map(PathBuf::from).collect();
        assert!(
            is_held_out(&listed_file, &listed),
            "{model} holds out 12.csv"
        );
        assert!(!is_held_out(&other, &listed), "{model} trained on 72.csv");
        let options = |data: Vec<PathBuf>, held_out: bool| adof::score::ScoreOptions {
            model: model.into(),
            data,
            held_out,
            dead_zone: 0.0,
            json: true,
            symmetric: None,
            order: false,
        };
        // Given both, --held-out scores the held-out file alone: the same figures.
        let both =
            adof::score::score_report(&options(vec![listed_file.clone(), other.clone()], true))
                .unwrap()
                .scores;
        let alone = adof::score::score_report(&options(vec![listed_file.clone()], false))
            .unwrap()
            .scores;
        let all =
            adof::score::score_report(&options(vec![listed_file.clone(), other.clone()], false))
                .unwrap()
                .scores;
        assert_eq!(both.rows, alone.rows, "{model}");
        assert_eq!(
            (both.loss, both.c1, both.c2),
            (alone.loss, alone.c1, alone.c2),
            "{model}"
        );
        assert!(
            all.rows > both.rows,
            "{model}: without --held-out both files count"
        );
    }
}

#[test]
fn shipped_models_take_the_fingers_and_the_mlps_offer_the_grasp_only_while_open() {
    // The small box between the fingers, the goal and the other box away from them.
    let state = |fingers: f64| ReferenceRow {
        command: [0.0; 4],
        target: [250.0, -150.0],
        box1: [f64::from(adof_core::scene::FINGER_OFFSET_X), 0.0, 0.0],
        box2: [-150.0, 220.0, 0.4],
        fingers,
    };
    // Closing but not yet on the box (2/3 for the small box), and closed on it.
    let (open, closed) = (state(0.3), state(2.0 / 3.0));
    for name in shipped_names() {
        let model = TrainedModel::load(&shipped(name)).unwrap();
        assert!(model.spec().model.fingers, "{name} reads the fingers");
        // The CNNs take the closure but learned little from it (S moves by 0.003 on the
        // spikes scene): only the MLPs are held to using it.
        if model.spec().model.input == InputKind::Mlp {
            let s = model.covariances(&[open, closed]).unwrap();
            let change = (s[0].matrix() - s[1].matrix()).abs().max();
            assert!(change > 0.1, "{name}: S moved by {change} only");
            // The grasp's share of the first offered DoF.
            let grasp_first = |row: ReferenceRow| {
                let dofs = model
                    .predict_dofs(&adof_learn::ModelInput::State(row))
                    .unwrap();
                dofs.dof(0).unwrap()[3].powi(2)
            };
            let (when_open, when_closed) = (grasp_first(open), grasp_first(closed));
            assert!(
                when_open > 0.5 && when_closed < 0.5,
                "{name}: grasp share of DoF 1 open {when_open:.2}, closed {when_closed:.2}"
            );
        }
    }
}

/// Burn's forward pass and the compiled one on the same flat rows: the largest difference
/// of any entry of S.
fn compiled_against_burn(model: &TrainedModel, rows: &[Vec<f32>]) -> f32 {
    use burn::prelude::*;
    let width = model.spec().model.input_len();
    let flat: Vec<f32> = rows.iter().flatten().copied().collect();
    let data = TensorData::new(flat.clone(), [rows.len(), width]);
    let reference: Vec<f32> = model
        .network()
        .forward(Tensor::from_data(data, model.device()))
        .into_data()
        .try_to_vec()
        .unwrap();
    let net = adof_learn::CompiledNet::new(model.network()).unwrap();
    let compiled = net.forward_rows(&flat, rows.len()).unwrap();
    // Rows of another length are an error, not a panic.
    assert!(net.forward_rows(&flat[1..], rows.len()).is_err());
    assert_eq!(compiled.len(), reference.len());
    compiled
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
}

#[test]
fn the_compiled_forward_pass_equals_burns_on_real_observations() {
    for (name, fixture_dir) in [
        ("square-cnn", "square"),
        ("square-mlp", "square"),
        ("spikes-cnn", "spikes"),
        ("spikes-mlp", "spikes"),
    ] {
        let model = TrainedModel::load(&shipped(name)).unwrap();
        // Image models predict on the compiled network, MLPs on burn's.
        let cnn = model.spec().model.input == InputKind::Cnn;
        assert_eq!(model.compiled().is_some(), cnn, "{name}");
        let all = fixture_rows(fixture_dir);
        let states: Vec<&ReferenceRow> = all.iter().step_by(all.len() / 40 + 1).collect();
        let rows: Vec<Vec<f32>> = states.iter().map(|r| model.encoder().encode(r)).collect();
        assert!(rows.len() >= 30, "{name}: {}", rows.len());
        let difference = compiled_against_burn(&model, &rows);
        assert!(difference <= 1e-5, "{name}: {difference}");
    }
    // An ensemble without the fingers, of another image size, with batch norm statistics
    // away from (0, 1): every path of the compiled network.
    let config = adof_learn::ModelConfig::new(InputKind::Cnn)
        .with_image_size(32)
        .with_conv_channels(vec![4, 8, 8])
        .with_hidden(vec![16])
        .with_members(2)
        .with_vectors(5);
    let device = burn::prelude::Device::flex();
    let network = burn::module::Module::map(config.init(&device), &mut ShiftedStatistics);
    let spec = adof_learn::ModelSpec {
        format: adof_learn::inference::FORMAT,
        model: config,
        weighting: adof_data::dataset::LabelWeighting::ORIGINAL,
    };
    let model = TrainedModel::new(spec, network);
    let rows = crate::common::encoded_fixture_rows(&model, "square", 97);
    let difference = compiled_against_burn(&model, &rows);
    assert!(difference <= 1e-5, "ensemble: {difference}");
}

/// Moves every vector parameter and statistic (biases, batch norm's gamma, beta, running
/// mean and variance) from its initial value: `x -> 1.5 x + 0.25` keeps variances positive.
struct ShiftedStatistics;

impl burn::module::ModuleMapper for ShiftedStatistics {
    fn map_float<const D: usize>(
        &mut self,
        param: burn::module::Param<burn::prelude::Tensor<D>>,
    ) -> burn::module::Param<burn::prelude::Tensor<D>> {
        if D == 1 {
            param.map(|t| t * 1.5 + 0.25)
        } else {
            param
        }
    }
}

#[test]
fn the_long_version_names_each_shipped_model_with_the_hash_of_its_files() {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_adof"))
        .arg("--version")
        .output()
        .unwrap();
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.contains(env!("CARGO_PKG_VERSION")), "{text}");
    for name in ["spikes-cnn", "spikes-mlp", "square-cnn", "square-mlp"] {
        let hash = ModelLocation::Folder(shipped(name)).content_hash();
        assert_eq!(hash.len(), 16);
        assert!(
            text.lines()
                .any(|line| line.contains(name) && line.contains(&hash)),
            "{name} {hash}: {text}"
        );
    }
    // Another weight file is another hash.
    let dir = crate::common::scratch_dir("version-hash");
    for file in adof_learn::inference::HASHED_FILES {
        std::fs::copy(shipped("square-mlp").join(file), dir.join(file)).unwrap();
    }
    let copied = ModelLocation::Folder(dir.to_path_buf()).content_hash();
    assert_eq!(
        copied,
        ModelLocation::Folder(shipped("square-mlp")).content_hash()
    );
    let mut weights = std::fs::read(dir.join("weights.bpk")).unwrap();
    weights[100] ^= 1;
    std::fs::write(dir.join("weights.bpk"), weights).unwrap();
    assert_ne!(
        ModelLocation::Folder(dir.to_path_buf()).content_hash(),
        copied
    );
}
