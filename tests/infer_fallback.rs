//! A failing model falls back to cardinal DoFs with a notice, input zero stays still.
//!
//! Every way a model-backed DoF source can fail (a bad output, a panicking task, an image
//! of the wrong size, a missing or unreadable model, a non-finite output of a real model)
//! falls back to the cardinal DoFs with a notice that says why, while zero input stays
//! zero motion.

use std::sync::Arc;
use std::time::Duration;

use adof_core::{CompleteDofSet, SignRule, cardinal};
use adof_gripper::{Controller, DofControl, DofSourceNotice};
use adof_infer::{InferenceMode, ModelSource, Predictor, SceneModelLocations};
use adof_learn::{ModelError, ModelInput, ModelLocation};
use adof_sim::{ObservationRequest, SceneEntities};
use bevy::prelude::*;

use crate::common::*;
use crate::infer::{
    PATIENCE, adaptive_set, cnn_models, command_of, infer_app, install, same_dofs, skewed,
    source_name, step_still,
};

/// A predictor that fails in a chosen way.
struct BrokenPredictor {
    image_size: Option<usize>,
    panics: bool,
}

impl Predictor for BrokenPredictor {
    fn name(&self) -> String {
        "broken".into()
    }
    fn image_size(&self) -> Option<usize> {
        self.image_size
    }
    fn predict(&self, _input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        if self.panics {
            panic!("inference blew up");
        }
        Err(ModelError::BadOutput("not finite".into()))
    }
}

/// Steps until the source has fallen back; returns the notices sent meanwhile.
fn fallback_notices(app: &mut App, parts: &SceneEntities) -> Vec<String> {
    let mut notices = Vec::new();
    let start = std::time::Instant::now();
    while start.elapsed() < PATIENCE {
        notices.extend(
            step_collecting::<DofSourceNotice>(app, 1)
                .into_iter()
                .map(|n| n.message),
        );
        assert_eq!(command_of(app, parts), [0.0; 4], "zero input, zero motion");
        if !notices.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(!notices.is_empty(), "no notice within {PATIENCE:?}");
    step_still(app, parts);
    assert!(same_dofs(
        &adaptive_set(app, parts),
        &cardinal::planar_gripper()
    ));
    assert!(
        source_name(app, parts).starts_with("cardinal"),
        "{}",
        source_name(app, parts)
    );
    notices
}

#[test]
fn a_bad_output_a_failed_task_or_a_misfit_image_fall_back_with_a_notice() {
    let _turn = async_pool_turn();
    let cases: [(BrokenPredictor, Option<usize>, &str); 3] = [
        (
            BrokenPredictor {
                image_size: None,
                panics: false,
            },
            None,
            "not finite",
        ),
        (
            BrokenPredictor {
                image_size: None,
                panics: true,
            },
            None,
            "panicked",
        ),
        (
            BrokenPredictor {
                image_size: Some(32),
                panics: false,
            },
            Some(16),
            "32 x 32",
        ),
    ];
    for (predictor, request, expected) in cases {
        let (mut app, parts) = infer_app(cnn_models(), false);
        // Adaptive DoFs first, so that the fallback visibly returns to cardinal ones.
        let skew = skewed().dof_set(SignRule::default(), None);
        let mut gripper = app.world_mut().entity_mut(parts.gripper);
        let (mut controller, mut control) = gripper
            .get_components_mut::<(&mut Controller, &mut DofControl)>()
            .unwrap();
        controller.propose(skew, &mut control);
        if let Some(size) = request {
            app.world_mut()
                .entity_mut(parts.gripper)
                .insert(ObservationRequest { size });
        }
        install(&mut app, &parts, Arc::new(predictor));
        let notices = fallback_notices(&mut app, &parts);
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(notices[0].contains(expected), "{notices:?}");
        assert!(notices[0].contains("falling back to cardinal DoFs"));
    }
}

#[test]
fn a_missing_or_unreadable_model_falls_back_with_a_notice_naming_the_file() {
    let _turn = async_pool_turn();
    let broken = crate::common::scratch_dir("infer-broken");
    std::fs::write(broken.join(adof_learn::inference::SPEC_FILE), "{ not json").unwrap();
    let missing = broken.join("nowhere");
    let (mut app, parts) = infer_app(
        SceneModelLocations {
            square: ModelLocation::Folder(missing.clone()),
            spikes: ModelLocation::Folder(broken.to_path_buf()),
        },
        true,
    );
    let notices = fallback_notices(&mut app, &parts);
    assert!(
        notices[0].contains(&missing.display().to_string()),
        "{notices:?}"
    );
    toggle_spikes(&mut app, parts.gripper);
    let notices = fallback_notices(&mut app, &parts);
    assert!(notices[0].contains("model.json"), "{notices:?}");
}

#[test]
fn a_non_finite_output_of_a_real_model_falls_back_with_a_notice() {
    use adof_gripper::{DofSource, SourceInput};
    let model = adof_learn::TrainedModel::load(&shipped("square-mlp")).unwrap();
    let named = adof_infer::NamedModel {
        name: "square-mlp".into(),
        model,
    };
    let mut source = ModelSource::new(Arc::new(named)).with_mode(InferenceMode::Inline);
    // A state the features cannot describe: the network's output is NaN.
    let state = adof_sim::GripperState {
        target: Vec2::new(f32::NAN, 0.0),
        ..default()
    };
    let set = source.poll(&SourceInput {
        state: &state,
        observation: None,
        applies_now: true,
    });
    assert_eq!(set, Some(cardinal::planar_gripper()));
    let notice = source.take_notice().unwrap();
    assert!(notice.contains("not a covariance"), "{notice}");
    assert!(source.name().starts_with("cardinal"));
    assert_eq!(
        source.poll(&SourceInput {
            state: &state,
            observation: None,
            applies_now: true,
        }),
        None
    );
}
