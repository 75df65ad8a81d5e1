//! Batch evaluation gives the rows each episode gives alone.
//!
//! Batch evaluation: the batched forward pass gives what one input alone gives, episodes
//! stepped in lockstep give the rows they give alone (whatever the batch size and thread
//! count), models are read once per process, and inference runs only when its result can
//! be used.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use adof_core::{CompleteDofSet, UpdatePolicy};
use adof_eval::{
    AdaptiveSource, EpisodeSpec, ModelLibrary, RunSettings, run_episode, run_episodes,
};
use adof_gripper::{ControlOption, ControlPlugin, ControlSettings, DeviceInput, DofSourceSlot};
use adof_infer::{InferPlugin, InferenceMode, ModelSource, Predictor, SceneModelLocations};
use adof_learn::observation::Rasterizer;
use adof_learn::{ModelError, ModelInput, TrainedModel};
use adof_sim::{Completion, ObservationSettings, SimPlugin};
use adof_users::UserProfile;
use bevy::prelude::*;

use crate::common::*;

fn max_difference(a: &adof_core::Covariance, b: &adof_core::Covariance) -> f64 {
    (a.matrix() - b.matrix()).abs().max()
}

#[test]
fn the_batched_forward_pass_equals_one_input_at_a_time_on_real_observations() {
    let rows = fixture_rows("square");
    let rows: Vec<_> = rows.iter().step_by(rows.len() / 70 + 1).take(64).collect();
    assert!(rows.len() > 40, "{}", rows.len());
    let cnn = TrainedModel::load(&shipped("square-cnn")).unwrap();
    let rasterizer = Rasterizer {
        size: cnn.spec().model.image_size,
        spikes: false,
    };
    let images: Vec<ModelInput> = rows
        .iter()
        .map(|row| ModelInput::Image {
            image: std::sync::Arc::new(rasterizer.render(row)),
            fingers: row.fingers,
        })
        .collect();
    let mlp = TrainedModel::load(&shipped("square-mlp")).unwrap();
    let states: Vec<ModelInput> = rows.iter().map(|r| ModelInput::State(**r)).collect();
    for (model, inputs) in [(&cnn, &images), (&mlp, &states)] {
        let batched = model.predict_batch(inputs);
        assert_eq!(batched.len(), inputs.len());
        for (input, together) in inputs.iter().zip(&batched) {
            let alone = model.predict(input).unwrap();
            let difference = max_difference(together.as_ref().unwrap(), &alone);
            assert!(difference <= 1e-5, "{difference}");
        }
        // A batch of 7 inside the 64 gives the same rows again.
        let part = model.predict_batch(&inputs[10..17]);
        for (a, b) in part.iter().zip(&batched[10..17]) {
            assert!(max_difference(a.as_ref().unwrap(), b.as_ref().unwrap()) <= 1e-5);
        }
    }
    // An input that does not fit fails alone; the others are still predicted.
    let mut mixed = images[..3].to_vec();
    mixed.insert(
        1,
        ModelInput::Image {
            image: std::sync::Arc::new(
                Rasterizer {
                    size: 8,
                    spikes: false,
                }
                .render(rows[0]),
            ),
            fingers: 0.0,
        },
    );
    let results = cnn.predict_batch(&mixed);
    assert!(
        matches!(results[1], Err(ModelError::BadInput(_))),
        "{results:?}"
    );
    assert!(
        results
            .iter()
            .enumerate()
            .all(|(i, r)| (i == 1) != r.is_ok())
    );
}

/// Episodes of options 2, 4 and 5 on the CNNs, with time limits that end them at
/// different steps, so scenes leave and join the batch at different times.
fn mixed_specs() -> Vec<EpisodeSpec> {
    let source = AdaptiveSource::from_setting("cnn", &shipped_catalog());
    let mut specs = Vec::new();
    for option in [
        ControlOption::AdaptiveButtons,
        ControlOption::CardinalPairs,
        ControlOption::AdaptiveStick,
    ] {
        for seed in 0..9u64 {
            specs.push(EpisodeSpec {
                option,
                user: if seed % 3 == 0 {
                    UserProfile::novice()
                } else {
                    UserProfile::expert()
                },
                seed: 40 + seed,
                spikes: seed % 4 == 1,
                time_limit_s: 2.0 + seed as f64 * 0.7,
                source: source.clone(),
                completion: Completion::EachDelivered,
                update_policy: adof_core::UpdatePolicy::default(),
                person: None,
                learned_intent: None,
                persons_task: false,
            });
        }
    }
    specs
}

#[test]
fn an_episode_gives_the_same_row_in_any_batch_on_any_thread_count() {
    let specs = mixed_specs();
    let run = |threads: usize, batch: usize| {
        let models = ModelLibrary::default();
        let (results, stats) = run_episodes(
            &specs,
            RunSettings {
                threads,
                batch,
                record_frames: false,
            },
            &models,
            &|_| {},
        )
        .unwrap();
        (results, stats, models.loads())
    };
    let (single, single_stats, _) = run(1, 1);
    assert_eq!(single_stats.inference.largest_batch, 1);
    // Each episode alone in its own app, as the runner before batching ran it.
    let alone: Vec<_> = specs.iter().take(9).map(run_episode).collect();
    assert_eq!(alone, single[..9]);
    let (seven, seven_stats, loads) = run(1, 7);
    assert_eq!(seven, single);
    assert!(seven_stats.inference.largest_batch > 1, "{seven_stats:?}");
    // Square and spikes CNN, each read once for the whole run.
    assert_eq!(loads, 2);
    assert!(seven_stats.inference.batches < single_stats.inference.batches);
    assert_eq!(seven_stats.inference.inputs, single_stats.inference.inputs);
    assert_eq!(seven_stats.scene_steps, single_stats.scene_steps);
    let (sixty_four, _, _) = run(1, 64);
    assert_eq!(sixty_four, single);
    let (two_threads, _, loads) = run(2, 7);
    assert_eq!(two_threads, single);
    assert_eq!(loads, 2, "both threads share the loaded models");
    // The episodes ran: the users moved and the adaptive options used the model.
    assert!(single.iter().all(|r| r.path_length_px > 0.0), "{single:?}");
    assert!(single_stats.inference.inputs > 0);
    // Some pictures came again unchanged (the fingers moved), so their encodings were kept.
    assert!(
        single_stats.inference.reused_encodings > 0,
        "{single_stats:?}"
    );
}

#[test]
fn a_model_library_reads_each_folder_once_and_shares_it() {
    let library = ModelLibrary::default();
    let paths = SceneModelLocations::from_setting("mlp", &shipped_catalog());
    let first = library.scene_models(&paths);
    let second = library.scene_models(&paths);
    assert_eq!(library.loads(), 2);
    let (Ok(a), Ok(b)) = (&first.square, &second.square) else {
        panic!("{first:?}");
    };
    assert!(Arc::ptr_eq(a, b));
    let missing = library.scene_models(&SceneModelLocations::from_setting(
        "no-such-model",
        &shipped_catalog(),
    ));
    assert!(missing.square.is_err() && missing.spikes.is_err());
    // One folder named for both scenes is read once.
    assert_eq!(library.loads(), 3);
}

/// Counts the inputs it is asked about; answers the cardinal set.
struct CountingPredictor {
    calls: AtomicU64,
}

impl Predictor for CountingPredictor {
    fn name(&self) -> String {
        "counting".into()
    }
    fn image_size(&self) -> Option<usize> {
        None
    }
    fn predict(&self, _input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        Ok(adof_core::cardinal::planar_gripper())
    }
}

/// An option-4 scene whose gripper's source is a [`CountingPredictor`] in `mode`, under
/// `policy`; returns the app, the gripper, the predictor and the source's figures.
fn counting_app(
    policy: UpdatePolicy,
    mode: InferenceMode,
) -> (App, Entity, Arc<CountingPredictor>, adof_infer::SourceStats) {
    let settings = ControlSettings {
        option: ControlOption::AdaptiveButtons,
        policy,
        ..default()
    };
    let mut app = app((
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
        InferPlugin {
            models: SceneModelLocations::from_setting(
                "none",
                &adof_learn::ModelCatalog::folder("/nonexistent"),
            ),
            loaded: None,
            observation: ObservationSettings::default(),
            attach_to_grippers: false,
            mode,
        },
    ));
    let (_, parts) = first_scene(&mut app);
    let predictor = Arc::new(CountingPredictor {
        calls: AtomicU64::new(0),
    });
    let source = match mode {
        InferenceMode::Batched => ModelSource::new(predictor.clone())
            .with_queue(app.world().resource::<adof_infer::InferenceQueue>().clone()),
        mode => ModelSource::new(predictor.clone()).with_mode(mode),
    };
    let stats = source.stats();
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(DofSourceSlot(Box::new(source)));
    (app, parts.gripper, predictor, stats)
}

fn press(app: &mut App, gripper: Entity, buttons: [f32; 2]) {
    app.world_mut()
        .get_mut::<DeviceInput>(gripper)
        .unwrap()
        .dof_buttons = buttons;
    app.update();
}

#[test]
fn inference_waits_for_zero_input_under_the_default_policy_only() {
    for mode in [InferenceMode::Inline, InferenceMode::Batched] {
        for policy in [
            UpdatePolicy::ApplyAtZeroInput,
            UpdatePolicy::TrackPermutation,
            UpdatePolicy::KeepIndex,
            UpdatePolicy::Threshold,
        ] {
            let (mut app, gripper, predictor, stats) = counting_app(policy, mode);
            let requests = || stats.lock().unwrap().requests;
            press(&mut app, gripper, [0.0, 0.0]);
            assert_eq!(requests(), 1, "the state model runs at zero input");
            // The gripper drives forward: a new state every step.
            for _ in 0..10 {
                press(&mut app, gripper, [1.0, 0.0]);
            }
            let pressing = requests() - 1;
            press(&mut app, gripper, [0.0, 0.0]);
            let released = requests() - 1 - pressing;
            match policy {
                UpdatePolicy::ApplyAtZeroInput => {
                    assert_eq!((pressing, released), (0, 1), "{mode:?}");
                }
                _ => assert_eq!(pressing, 10, "{policy:?} {mode:?}"),
            }
            assert_eq!(predictor.calls.load(Ordering::Relaxed), requests());
        }
    }
}

#[test]
fn the_live_demos_background_source_works_ahead_while_the_user_presses() {
    let _turn = async_pool_turn();
    let (mut app, gripper, _, stats) =
        counting_app(UpdatePolicy::ApplyAtZeroInput, InferenceMode::Background);
    let requests = || stats.lock().unwrap().requests;
    press(&mut app, gripper, [0.0, 0.0]);
    let start = std::time::Instant::now();
    // Its first request finishes on a worker thread; the next starts while pressing, so
    // the set of the latest state waits for the moment the user lets go.
    while requests() < 3 {
        assert!(start.elapsed().as_secs() < 30, "no request while pressing");
        press(&mut app, gripper, [1.0, 0.0]);
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// The systems of a batch-evaluation app (scene, control, models, simulated users) are
/// ordered wherever two touch the same data.
#[test]
fn the_headless_apps_schedules_have_no_ambiguities_among_adofs_systems() {
    let mut app = app((
        SimPlugin::original_rate(),
        adof_gripper::ControlPlugin::headless(adof_gripper::ControlSettings::default()),
        adof_users::SimulatedUserPlugin,
        adof_infer::InferPlugin {
            mode: adof_infer::InferenceMode::Batched,
            ..default()
        },
    ));
    app.update();
    let data = adof_data(&app);
    assert_schedules_ordered(&app, &data);
}

/// The check above sees an ambiguity: two unordered systems writing the same component.
#[test]
fn the_ambiguity_check_finds_two_unordered_writers() {
    fn adof_probe_forward(mut commands: Query<&mut adof_sim::GripperCommand>) {
        commands.iter_mut().for_each(|mut c| c.0[0] = 1.0);
    }
    fn adof_probe_backward(mut commands: Query<&mut adof_sim::GripperCommand>) {
        commands.iter_mut().for_each(|mut c| c.0[0] = -1.0);
    }
    let mut app = app(SimPlugin::original_rate());
    app.add_systems(
        FixedUpdate,
        (adof_probe_forward, adof_probe_backward).in_set(adof_sim::SimSystems::Input),
    );
    app.update();
    let found = ambiguities_on(&app, FixedUpdate, &adof_data(&app));
    assert_eq!(found, ["adof_sim::components::GripperCommand"]);
}

#[test]
fn the_update_policy_of_a_spec_reaches_its_episodes_controller() {
    // The same adaptive-button episodes under the original's policy (new DoFs at zero
    // input) and with new DoFs taken in at once: the oracle offers each new intention
    // as the first DoF, so taking it in during input changes the presses and the path.
    let specs = |update_policy: adof_core::UpdatePolicy| -> Vec<EpisodeSpec> {
        (0..3u64)
            .map(|seed| EpisodeSpec {
                option: ControlOption::AdaptiveButtons,
                user: UserProfile::expert(),
                seed: 60 + seed,
                spikes: false,
                time_limit_s: 20.0,
                source: AdaptiveSource::Oracle,
                completion: Completion::EachDelivered,
                update_policy,
                person: None,
                learned_intent: None,
                persons_task: false,
            })
            .collect()
    };
    let run = |policy| {
        let settings = RunSettings {
            threads: 1,
            ..RunSettings::default()
        };
        run_episodes(&specs(policy), settings, &ModelLibrary::default(), &|_| {})
            .unwrap()
            .0
    };
    let at_zero = run(adof_core::UpdatePolicy::ApplyAtZeroInput);
    let at_once = run(adof_core::UpdatePolicy::TrackPermutation);
    assert_eq!(at_zero, run(adof_core::UpdatePolicy::ApplyAtZeroInput));
    let paths = |rows: &[adof_eval::EpisodeResult]| -> Vec<u64> {
        rows.iter()
            .map(|r| r.path_length_px.round() as u64)
            .collect()
    };
    assert_ne!(paths(&at_zero), paths(&at_once), "{at_zero:?}");
}
