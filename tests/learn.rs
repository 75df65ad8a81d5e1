//! The learning crate: covariance layer, training, model folders, scores.
//!
//! The learning crate: covariance layer and loss against the maths core, training on the
//! fixture (loss falls, same seed same run), model folders (round trip and every failure
//! mode), the split, and the shipped models.

use adof_core::{Covariance, DVector};
use adof_data::dataset::LabelWeighting;
use adof_data::reference_data::{ReferenceRow, read_paths};
use adof_learn::data::{DataSplit, SplitOptions, examples, is_held_out};
use adof_learn::inference::{SPEC_FILE, WEIGHTS_FILE};
use adof_learn::model::{covariance_layer, covariance_loss};
use adof_learn::{
    InputKind, ModelConfig, ModelError, ModelSpec, ScoreSum, TrainedModel, TrainingConfig, train,
};
use burn::prelude::*;
use proptest::prelude::*;

use crate::common::{fixture, fixture_rows};

fn scratch(name: &str) -> crate::common::ScratchDir {
    crate::common::scratch_dir(&format!("learn-{name}"))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The burn layer and loss agree with the f64 maths core on random vectors and labels.
    #[test]
    fn covariance_layer_and_loss_match_the_core(
        values in prop::collection::vec(-1.0f32..1.0, 12),
        label in prop::collection::vec(-1.0f64..1.0, 4),
    ) {
        let vectors: Vec<DVector<f64>> = values
            .chunks(4)
            .map(|c| DVector::from_iterator(4, c.iter().map(|&v| f64::from(v))))
            .collect();
        prop_assume!(vectors.iter().all(|v| v.norm() > 0.1));
        let norm = label.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assume!(norm > 0.1);
        let label: Vec<f64> = label.iter().map(|v| v / norm).collect();
        let eps = 1e-2;
        let raw = Covariance::from_vectors(&vectors, eps).unwrap();
        let expected = Covariance::new(raw.matrix() / raw.matrix().trace()).unwrap();
        let device = Device::flex();
        let input = Tensor::<3>::from_data(TensorData::new(values.clone(), [1, 3, 4]), &device);
        let s = covariance_layer(input, eps);
        let got: Vec<f32> = s.clone().into_data().try_to_vec().unwrap();
        for i in 0..4 {
            for j in 0..4 {
                prop_assert!((f64::from(got[i * 4 + j]) - expected.matrix()[(i, j)]).abs() < 1e-5);
            }
        }
        let v = DVector::from_vec(label.clone());
        let inverse = expected.matrix().clone().try_inverse().unwrap();
        let quadratic = (v.transpose() * inverse * &v)[(0, 0)];
        let log_det = expected.matrix().determinant().ln();
        let labels = Tensor::<2>::from_data(
            TensorData::new(label.iter().map(|&x| x as f32).collect::<Vec<_>>(), [1, 4]),
            &device,
        );
        let loss: f32 = covariance_loss(s, labels, 0.5).into_scalar();
        let want = quadratic + 0.5 * log_det;
        prop_assert!((f64::from(loss) - want).abs() < 1e-3 * want.abs().max(1.0), "{loss} vs {want}");
    }
}

/// burn's random initialisation draws from one seeded generator per process: tests that
/// train take turns so a parallel test cannot draw between another's seed and init.
pub static TRAINING: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn quick_config(input: InputKind) -> TrainingConfig {
    let model = ModelConfig::new(input)
        .with_image_size(32)
        .with_conv_channels(vec![4, 8])
        .with_hidden(vec![16]);
    TrainingConfig::new(model)
        .with_max_epochs(3)
        .with_batch_size(32)
        .with_seed(5)
        .with_time_limit_s(0.0)
}

pub fn fixture_split(step: usize) -> DataSplit {
    let files = read_paths(&[fixture("square")]).unwrap();
    let options = SplitOptions { step, ..SPLIT };
    DataSplit::new(files, &options, &LabelWeighting::ORIGINAL)
}

/// The tests' split: half the files held out, a fifth of the rest's runs validating.
const SPLIT: SplitOptions = SplitOptions {
    test_fraction: 0.5,
    fold: None,
    validation_fraction: 0.2,
    seed: 3,
    step: 1,
    dead_zone: 0.0,
    balance_people: false,
};

#[test]
fn split_holds_out_whole_files_and_is_seeded() {
    let split = fixture_split(10);
    assert_eq!(split.test_files.len(), 1);
    assert_eq!(split.train_files, 1);
    let held = &split.test_files[0];
    assert!(is_held_out(held, &split.test_files));
    let other = read_paths(&[fixture("square")])
        .unwrap()
        .into_iter()
        .find(|f| &f.path != held)
        .unwrap();
    assert!(!is_held_out(&other.path, &split.test_files));
    // Test examples are exactly the held-out file's labelled rows, every 10th.
    let held_file = read_paths(std::slice::from_ref(held)).unwrap();
    let expected = examples(&held_file[0].sequences, 10, 0.0, &LabelWeighting::ORIGINAL);
    assert_eq!(split.test, expected);
    assert_eq!(fixture_split(10).train, split.train);
    // On enough files the seed picks the files: another seed, another split.
    let many: Vec<adof_data::reference_data::DataFile> = (0..20)
        .map(|i| adof_data::reference_data::DataFile {
            path: format!("data/run-{i}.csv").into(),
            sequences: Vec::new(),
        })
        .collect();
    let held_with = |seed: u64| {
        let options = SplitOptions {
            seed,
            step: 10,
            ..SPLIT
        };
        DataSplit::new(many.clone(), &options, &LabelWeighting::ORIGINAL).test_files
    };
    assert_eq!(held_with(3), held_with(3));
    assert_ne!(held_with(3), held_with(4));
    assert_eq!(held_with(4).len(), 10);
    assert!(split.train.iter().all(|e| {
        let n: f32 = e.label.iter().map(|v| v * v).sum();
        (n - 1.0).abs() < 1e-5
    }));
}

#[test]
fn mlp_training_lowers_the_loss_and_is_deterministic() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(2);
    let config = quick_config(InputKind::Mlp).with_max_epochs(4);
    // The fixture's training file is one sequence: its held-out file validates.
    let first = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let second = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let losses = |o: &adof_learn::TrainingOutcome| -> Vec<f64> {
        o.epochs().map(|e| e.validation_loss).collect()
    };
    assert_eq!(losses(&first), losses(&second), "same seed, same run");
    let epochs = &first.members[0].epochs;
    assert!(
        epochs.last().unwrap().train_loss < epochs[0].train_loss,
        "{epochs:?}"
    );
    assert!(epochs.iter().all(|e| e.validation_loss.is_finite()));
}

#[test]
fn the_time_budget_ends_training_before_an_epoch_or_member_that_would_overrun_it() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(2);
    let config = quick_config(InputKind::Mlp)
        .with_max_epochs(5)
        .with_time_limit_s(1e-6);
    let outcome = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let run = &outcome.members[0];
    // The first epoch always runs; the second would end past the budget.
    assert_eq!(run.epochs.len(), 1, "{run:?}");
    assert_eq!(run.stop_reason, adof_learn::StopReason::TimeLimit);
    let unlimited = config.clone().with_time_limit_s(0.0);
    let outcome = train(&unlimited, &split.train, &split.test, &mut ()).unwrap();
    assert!(outcome.members[0].epochs.len() > 1);
    // An ensemble out of time keeps the members trained so far.
    let mut ensemble = config;
    ensemble.model = ensemble.model.with_members(3);
    let outcome = train(&ensemble, &split.train, &split.test, &mut ()).unwrap();
    assert_eq!(outcome.members.len(), 1);
    assert_eq!(outcome.model.members().len(), 1);
}

#[test]
fn an_ensemble_averages_its_separately_trained_members() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(4);
    let base = quick_config(InputKind::Mlp).with_max_epochs(2);
    let mut config = base.clone();
    config.model = config.model.with_members(2);
    let ensemble = train(&config, &split.train, &split.test, &mut ()).unwrap();
    assert_eq!(ensemble.members.len(), 2);
    assert_eq!(ensemble.model.member_count(), 2);
    assert_eq!(ensemble.members[1].seed, base.seed + 1);
    let single = |seed| {
        let config = base.clone().with_seed(seed);
        let outcome = train(&config, &split.train, &split.test, &mut ()).unwrap();
        spec_model(&config, outcome.model)
    };
    let (first, second) = (single(base.seed), single(base.seed + 1));
    let joined = spec_model(&config, ensemble.model);
    let rows: Vec<ReferenceRow> = split.test.iter().map(|e| e.row).collect();
    let (a, b, mean) = (
        first.covariances(&rows).unwrap(),
        second.covariances(&rows).unwrap(),
        joined.covariances(&rows).unwrap(),
    );
    let weighting = LabelWeighting::ORIGINAL;
    let (mut members_loss, mut ensemble_loss) = (ScoreSum::default(), ScoreSum::default());
    for (((x, y), m), row) in a.iter().zip(&b).zip(&mean).zip(&rows) {
        let expected = (x.matrix() + y.matrix()) / 2.0;
        assert!((m.matrix() - expected).abs().max() < 1e-5);
        let label = weighting.label(row.command).unwrap();
        members_loss.add(x, &label);
        members_loss.add(y, &label);
        ensemble_loss.add(m, &label);
    }
    // The inverse is operator convex: the mean S never scores worse than its members.
    assert!(ensemble_loss.scores().loss <= members_loss.scores().loss + 1e-9);
}

pub fn spec_model(config: &TrainingConfig, network: adof_learn::CovarianceNet) -> TrainedModel {
    let spec = ModelSpec {
        format: adof_learn::inference::FORMAT,
        model: config.model.clone(),
        weighting: config.weighting,
    };
    TrainedModel::new(spec, network)
}

#[test]
fn cnn_model_folder_round_trips_and_failures_are_named() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(20);
    let config = quick_config(InputKind::Cnn).with_max_epochs(1);
    let outcome = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let model = spec_model(&config, outcome.model);
    let spec = model.spec().clone();
    let dir = scratch("roundtrip");
    model.save(&dir).unwrap();
    let loaded = TrainedModel::load(&dir).unwrap();
    let rows: Vec<ReferenceRow> = split.test.iter().take(5).map(|e| e.row).collect();
    let (a, b) = (
        model.covariances(&rows).unwrap(),
        loaded.covariances(&rows).unwrap(),
    );
    for (x, y) in a.iter().zip(&b) {
        assert!((x.matrix() - y.matrix()).abs().max() < 1e-6);
    }
    // A spec written before `fingers` and `members` existed loads with their defaults.
    let mut older: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(SPEC_FILE)).unwrap()).unwrap();
    let fields = older["model"].as_object_mut().unwrap();
    fields.remove("fingers");
    fields.remove("members");
    let older_dir = scratch("older-spec");
    std::fs::create_dir_all(&older_dir).unwrap();
    std::fs::write(older_dir.join(SPEC_FILE), older.to_string()).unwrap();
    std::fs::copy(dir.join(WEIGHTS_FILE), older_dir.join(WEIGHTS_FILE)).unwrap();
    let older = TrainedModel::load(&older_dir).unwrap();
    assert_eq!(older.spec(), model.spec(), "defaults filled in");
    let _ = std::fs::remove_dir_all(&older_dir);

    // Missing folder or weights.
    let missing = TrainedModel::load(&dir.join("nothing")).unwrap_err();
    assert!(matches!(missing, ModelError::Missing(ref p) if p.ends_with(SPEC_FILE)));
    let no_weights = scratch("no-weights");
    std::fs::create_dir_all(&no_weights).unwrap();
    std::fs::copy(dir.join(SPEC_FILE), no_weights.join(SPEC_FILE)).unwrap();
    let error = TrainedModel::load(&no_weights).unwrap_err();
    assert!(matches!(error, ModelError::Missing(ref p) if p.ends_with(WEIGHTS_FILE)));
    // Unreadable spec.
    std::fs::write(no_weights.join(SPEC_FILE), "{ not json").unwrap();
    let error = TrainedModel::load(&no_weights).unwrap_err();
    assert!(matches!(error, ModelError::Unreadable { .. }), "{error}");
    assert!(error.to_string().contains(SPEC_FILE));
    // Weights of another architecture.
    let other = ModelSpec {
        model: spec.model.clone().with_hidden(vec![24]),
        ..spec
    };
    std::fs::write(
        no_weights.join(SPEC_FILE),
        serde_json::to_string(&other).unwrap(),
    )
    .unwrap();
    std::fs::copy(dir.join(WEIGHTS_FILE), no_weights.join(WEIGHTS_FILE)).unwrap();
    let error = TrainedModel::load(&no_weights).unwrap_err();
    assert!(matches!(error, ModelError::Mismatch { .. }), "{error}");
    // Corrupt weights.
    std::fs::write(no_weights.join(WEIGHTS_FILE), b"garbage").unwrap();
    std::fs::write(
        no_weights.join(SPEC_FILE),
        serde_json::to_string(&model.spec()).unwrap(),
    )
    .unwrap();
    assert!(TrainedModel::load(&no_weights).is_err());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&no_weights);
}

#[test]
fn bench_infer_times_every_stage_and_the_live_path() {
    let _turn = crate::common::async_pool_turn();
    let options = adof::bench::InferBenchOptions {
        model: "square-mlp".into(),
        calls: 30,
        seed: 2,
        batch: 8,
        live_frames: 20,
        observation: adof_sim::ObservationSource::Rasterizer,
        json: true,
    };
    let report = adof::bench::measure_infer(&options).unwrap();
    assert_eq!(report.calls, 30);
    assert!(
        report.median_ms > 0.0 && report.p99_ms >= report.median_ms,
        "{report:?}"
    );
    assert!(report.forward_median_ms > 0.0 && report.eigen_median_ms > 0.0);
    assert_eq!(report.batch, 8);
    assert!(report.batched_forward_ms_per_input > 0.0, "{report:?}");
    assert!(report.burn_batched_forward_ms_per_input > 0.0, "{report:?}");
    // The gripper drives in a circle: every frame a new state, so the model runs on each.
    // Inference is asynchronous: a request made in the last warm-up frame may land in the
    // first measured one, and the last measured frame's after the window, so the count is
    // the frames give or take one (it was 21 of 20 once on a loaded machine).
    let live = report.live.unwrap();
    assert!((19..=21).contains(&live.updates), "{live:?}");
    assert!(live.latency_median_ms > 0.0 && live.latency_p99_ms >= live.latency_median_ms);
    assert!(live.frame_ms_with_model[0] > 0.0 && live.frame_ms_without_model[0] > 0.0);
}

#[test]
fn mirrored_example_is_the_flipped_image_and_label() {
    let rows = fixture_rows("spikes");
    let weighting = LabelWeighting::ORIGINAL;
    let row = *rows
        .iter()
        .find(|r| r.command[1] != 0.0 && r.command[2] != 0.0)
        .unwrap();
    let label = weighting.label(row.command).unwrap().map(|v| v as f32);
    let example = adof_learn::Example { row, label };
    let mirrored = example.mirrored();
    // The label is the mirrored command's label, and mirroring twice is the identity.
    let expected = weighting.label(mirrored.row.command).unwrap();
    for (a, b) in mirrored.label.iter().zip(expected) {
        assert!((f64::from(*a) - b).abs() < 1e-6);
    }
    assert_eq!(mirrored.mirrored(), example);
    // The image is flipped top to bottom (up to pixels on the centre line's rounding).
    let rasterizer = adof_learn::observation::Rasterizer {
        size: 64,
        spikes: true,
    };
    let (a, b) = (rasterizer.render(&row), rasterizer.render(&mirrored.row));
    let mut differing = 0;
    for c in 0..3 {
        for r in 0..64 {
            for col in 0..64 {
                if a.get(c, r, col) != b.get(c, 63 - r, col) {
                    differing += 1;
                }
            }
        }
    }
    let lit = a.lit(0) + a.lit(2);
    assert!(
        lit > 0 && differing * 20 <= lit,
        "{differing} of {lit} lit pixels differ"
    );
}

#[test]
fn fine_tuning_starts_from_the_given_model_and_checks_its_architecture() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(2);
    let mut config = quick_config(InputKind::Mlp).with_max_epochs(4);
    config.model = config.model.with_fingers(true);
    let trained = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let dir = scratch("fine-tune-init");
    spec_model(&config, trained.model).save(&dir).unwrap();
    let first_epoch = |config: &TrainingConfig| {
        let outcome = train(config, &split.train, &split.test, &mut ()).unwrap();
        outcome.members[0].epochs[0]
    };
    let one_epoch = config.clone().with_max_epochs(1).with_seed(9);
    let fresh = first_epoch(&one_epoch);
    let tuned = first_epoch(&one_epoch.clone().with_init(Some(dir.display().to_string())));
    assert!(
        tuned.train_loss < fresh.train_loss - 0.3,
        "fine-tuned {tuned:?} against fresh {fresh:?}"
    );
    let mut other = one_epoch.with_init(Some(dir.display().to_string()));
    other.model = other.model.with_hidden(vec![8]);
    let error = train(&other, &split.train, &split.test, &mut ()).unwrap_err();
    assert!(
        matches!(error, adof_learn::TrainingError::InitArchitecture { .. }),
        "{error:?}"
    );
    let error = error.to_string();
    assert!(
        error.contains("fine-tune-init") && error.contains("another architecture"),
        "{error}"
    );
}
