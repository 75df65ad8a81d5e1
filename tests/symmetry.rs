//! Models made exactly symmetric under the scene's mirror, and their order flips.
//!
//! The mirror across the gripper's forward axis maps the task onto itself; a model with
//! `symmetric` set gives the mirrored S (M S M) for the mirrored state or image, scores a
//! row and its mirror alike, and without it the shipped models do not (so the check can
//! fail). The order-flip rate counts swaps of the first two DoFs.

use std::sync::Arc;

use adof_core::Covariance;
use adof_data::reference_data::ReferenceRow;
use adof_learn::observation::Rasterizer;
use adof_learn::{InputKind, ModelInput, TrainedModel, order_flips, score_rows, train};

use crate::common::{fixture_rows, shipped};
use crate::learn::{TRAINING, fixture_split, quick_config, spec_model};

const MIRROR: [f64; 4] = [1.0, -1.0, -1.0, 1.0];

/// The largest entry of |S(mirror) - M S M|.
fn asymmetry(own: &Covariance, mirrored: &Covariance) -> f64 {
    let (a, b) = (own.matrix(), mirrored.matrix());
    (0..4)
        .flat_map(|i| (0..4).map(move |j| (i, j)))
        .map(|(i, j)| (b[(i, j)] - MIRROR[i] * MIRROR[j] * a[(i, j)]).abs())
        .fold(0.0, f64::max)
}

/// The largest asymmetry of `model` over `inputs` and their mirrors.
fn largest_asymmetry(model: &TrainedModel, inputs: &[ModelInput]) -> f64 {
    let mirrors: Vec<ModelInput> = inputs.iter().map(ModelInput::mirrored).collect();
    let own = model.predict_batch(inputs);
    let mirrored = model.predict_batch(&mirrors);
    own.iter()
        .zip(&mirrored)
        .map(|(a, b)| asymmetry(a.as_ref().unwrap(), b.as_ref().unwrap()))
        .fold(0.0, f64::max)
}

fn labelled(fixture: &str, count: usize) -> Vec<ReferenceRow> {
    let rows: Vec<ReferenceRow> = fixture_rows(fixture)
        .into_iter()
        .filter(|r| r.is_labelled())
        .collect();
    let step = (rows.len() / count).max(1);
    rows.into_iter().step_by(step).take(count).collect()
}

#[test]
fn symmetric_models_give_the_mirrored_covariance_for_the_mirrored_state_and_image() {
    for (name, fixture, spikes) in [
        ("square-cnn", "square", false),
        ("spikes-mlp", "spikes", true),
    ] {
        let model = TrainedModel::load(&shipped(name)).unwrap();
        let rows = labelled(fixture, 24);
        let states: Vec<ModelInput> = rows.iter().copied().map(ModelInput::State).collect();
        let as_saved = largest_asymmetry(&model, &states);
        assert!(
            as_saved > 1e-3,
            "{name} is not symmetric by itself: {as_saved}"
        );
        let symmetric = model.with_symmetry(true);
        let enforced = largest_asymmetry(&symmetric, &states);
        assert!(enforced < 1e-12, "{name}: {enforced}");
        if symmetric.spec().model.input == InputKind::Cnn {
            let size = symmetric.spec().model.image_size;
            let images: Vec<ModelInput> = rows
                .iter()
                .map(|row| ModelInput::Image {
                    image: Arc::new(Rasterizer { size, spikes }.render(row)),
                    fingers: row.fingers,
                })
                .collect();
            let on_images = largest_asymmetry(&symmetric, &images);
            assert!(on_images < 1e-12, "{name} on images: {on_images}");
        }
        // The mirror of the mirror is the row itself.
        assert!(rows.iter().all(|r| r.mirrored().mirrored() == *r));
    }
}

#[test]
fn a_symmetric_model_trained_on_the_fixture_scores_a_row_and_its_mirror_alike() {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let split = fixture_split(10);
    let config = quick_config(InputKind::Mlp).with_max_epochs(2);
    let outcome = train(&config, &split.train, &split.test, &mut ()).unwrap();
    let plain = spec_model(&config, outcome.model);
    let rows: Vec<ReferenceRow> = split.test.iter().map(|e| e.row).collect();
    let mirrors: Vec<ReferenceRow> = rows.iter().map(ReferenceRow::mirrored).collect();
    let gap = |model: &TrainedModel| {
        let (a, b) = (
            score_rows(model, &rows).unwrap(),
            score_rows(model, &mirrors).unwrap(),
        );
        assert_eq!(a.rows, b.rows);
        [a.loss - b.loss, a.c1 - b.c1, a.c2 - b.c2].map(f64::abs)
    };
    let unenforced = gap(&plain);
    assert!(unenforced.iter().any(|g| *g > 1e-4), "{unenforced:?}");
    let enforced = gap(&plain.with_symmetry(true));
    assert!(enforced.iter().all(|g| *g < 1e-9), "{enforced:?}");
}

#[test]
fn order_flips_count_swaps_of_the_first_two_dofs_and_tracking_removes_them() {
    let model = TrainedModel::load(&shipped("square-mlp")).unwrap();
    let rows = fixture_rows("square");
    let flips = order_flips(&model, &[&rows]).unwrap();
    assert_eq!(flips.pairs, rows.len() - 1);
    assert_eq!(flips.rows, rows.iter().filter(|r| r.is_labelled()).count());
    // Count the swaps independently, on the DoF sets of the model's covariances.
    let sets: Vec<_> = model
        .covariances(&rows)
        .unwrap()
        .iter()
        .map(|s| s.dof_set(adof_core::SignRule::default(), None))
        .collect();
    let swaps = sets
        .windows(2)
        .filter(|w| {
            let first = w[1].dof(0).unwrap();
            first.dot(&w[0].dof(1).unwrap()).abs() > first.dot(&w[0].dof(0).unwrap()).abs()
        })
        .count();
    assert!(swaps > 0, "the fixture run has swaps to count");
    assert_eq!(flips.rate, swaps as f64 / flips.pairs as f64);
    // Two runs of one row each have no pair to compare.
    let single = order_flips(&model, &[&rows[..1], &rows[1..2]]).unwrap();
    assert_eq!(single.pairs, 0);
    assert!(flips.tracked_c1 > 0.0 && flips.tracked_c1 < 1.0);
}
