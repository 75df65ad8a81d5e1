//! Model-backed DoF sources in a headless scene: models drive option 4, never waited for.
//!
//! Model-backed DoF sources in a headless scene: the shipped models drive option 4, the
//! scene's model follows the spikes, the frame never waits for inference, inline
//! inference repeats, and each gripper runs its own models (the fallbacks are in
//! `infer_fallback.rs`).

use std::cell::Cell;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use adof_core::{CompleteDofSet, Covariance, DMatrix, SignRule, cardinal};
use adof_gripper::{
    ControlOption, ControlPlugin, ControlSettings, Controller, DeviceInput, DofSourceSlot,
};
use adof_infer::{
    InferPlugin, InferenceMode, ModelSource, Predictor, SceneModelLocations, SourceStats,
};
use adof_learn::{ModelError, ModelInput, ModelLocation};
use adof_sim::{GripperCommand, GripperObservation, ObservationSettings, SceneEntities, SimPlugin};
use bevy::prelude::*;

use crate::common::*;

pub(crate) fn infer_app(models: SceneModelLocations, attach: bool) -> (App, SceneEntities) {
    infer_app_in(models, attach, InferenceMode::Background)
}

fn infer_app_in(
    models: SceneModelLocations,
    attach: bool,
    mode: InferenceMode,
) -> (App, SceneEntities) {
    let settings = ControlSettings {
        option: ControlOption::AdaptiveButtons,
        ..default()
    };
    let mut app = app((
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
        InferPlugin {
            models,
            loaded: None,
            observation: ObservationSettings::default(),
            attach_to_grippers: attach,
            mode,
        },
    ));
    let (_, parts) = first_scene(&mut app);
    (app, parts)
}

pub(crate) fn cnn_models() -> SceneModelLocations {
    SceneModelLocations {
        square: ModelLocation::Folder(shipped("square-cnn")),
        spikes: ModelLocation::Folder(shipped("spikes-cnn")),
    }
}

pub(crate) fn source_name(app: &App, parts: &SceneEntities) -> String {
    app.world()
        .get::<DofSourceSlot>(parts.gripper)
        .unwrap()
        .0
        .name()
}

pub(crate) fn adaptive_set(app: &App, parts: &SceneEntities) -> CompleteDofSet {
    app.world()
        .get::<Controller>(parts.gripper)
        .unwrap()
        .adaptive_set()
        .clone()
}

pub(crate) fn command_of(app: &App, parts: &SceneEntities) -> [f32; 4] {
    app.world().get::<GripperCommand>(parts.gripper).unwrap().0
}

fn observation_of<'a>(app: &'a App, parts: &SceneEntities) -> &'a GripperObservation {
    app.world()
        .get::<GripperObservation>(parts.gripper)
        .unwrap()
}

fn state_row(app: &App, parts: &SceneEntities) -> adof_data::reference_data::ReferenceRow {
    app.world()
        .get::<adof_sim::GripperState>(parts.gripper)
        .unwrap()
        .to_reference_row()
}

/// One step, a little real time for worker threads, and no motion (no input is given).
pub(crate) fn step_still(app: &mut App, parts: &SceneEntities) {
    app.update();
    assert_eq!(command_of(app, parts), [0.0; 4], "zero input, zero motion");
    std::thread::sleep(Duration::from_millis(2));
}

/// Generous wall-clock bound on waiting for a worker thread (a loaded machine may take
/// seconds; a hang fails instead of blocking the run).
pub(crate) const PATIENCE: Duration = Duration::from_secs(30);

/// Steps through [`step_still`] until `done` holds (at most [`PATIENCE`]).
fn step_until(app: &mut App, parts: &SceneEntities, done: impl Fn(&App) -> bool) {
    let start = std::time::Instant::now();
    while !done(app) {
        assert!(
            start.elapsed() < PATIENCE,
            "not reached within {PATIENCE:?}"
        );
        step_still(app, parts);
    }
}

pub(crate) fn same_dofs(a: &CompleteDofSet, b: &CompleteDofSet) -> bool {
    (a.matrix() - b.matrix()).abs().max() < 1e-9
}

#[test]
fn shipped_models_drive_option_4_and_follow_the_spikes() {
    let _turn = async_pool_turn();
    let (mut app, parts) = infer_app(cnn_models(), true);
    let cardinal = cardinal::planar_gripper();
    step_until(&mut app, &parts, |app| {
        !same_dofs(&adaptive_set(app, &parts), &cardinal)
    });
    assert_eq!(source_name(&app, &parts), "model square-cnn");
    // The rasterizer draws at the start of a step, before physics moves the scene (a box
    // may still settle while the gripper is still): the picture is of the state the step
    // began from, drawn anew only when that state changed.
    let row_before_step = state_row(&app, &parts);
    step_still(&mut app, &parts);
    let observation = observation_of(&app, &parts);
    assert_eq!(observation.image.size, 64);
    let drawn = adof_learn::observation::Rasterizer {
        size: 64,
        spikes: false,
    }
    .render(&row_before_step);
    assert_eq!(
        *observation.image, drawn,
        "the observation is the rasterizer's picture"
    );
    // Once the scene is still, no new picture is drawn.
    let previous_row = Cell::new(None);
    step_until(&mut app, &parts, |app| {
        let row = state_row(app, &parts);
        previous_row.replace(Some(row)) == Some(row)
    });
    let revision = observation_of(&app, &parts).revision;
    for _ in 0..3 {
        step_still(&mut app, &parts);
    }
    assert_eq!(
        observation_of(&app, &parts).revision,
        revision,
        "a still scene keeps its image"
    );
    let before = adaptive_set(&app, &parts);
    toggle_spikes(&mut app, parts.gripper);
    step_until(&mut app, &parts, |app| {
        source_name(app, &parts) == "model spikes-cnn"
            && !same_dofs(&adaptive_set(app, &parts), &before)
    });
}

/// A predictor that answers only when the test opens its gate (or fails after 20 s).
struct GatedPredictor {
    gate: Mutex<Receiver<()>>,
    answer: Covariance,
}

impl Predictor for GatedPredictor {
    fn name(&self) -> String {
        "gated".into()
    }
    fn image_size(&self) -> Option<usize> {
        None
    }
    fn predict(&self, _input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        let gate = self.gate.lock().unwrap();
        gate.recv_timeout(Duration::from_secs(20))
            .map_err(|_| ModelError::BadOutput("the gate never opened".into()))?;
        Ok(self.answer.dof_set(SignRule::default(), None))
    }
}

pub(crate) fn skewed() -> Covariance {
    Covariance::new(DMatrix::from_row_slice(
        4,
        4,
        &[
            4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0,
        ],
    ))
    .unwrap()
}

pub(crate) fn install(
    app: &mut App,
    parts: &SceneEntities,
    predictor: Arc<dyn Predictor>,
) -> SourceStats {
    let source = ModelSource::new(predictor);
    let stats = source.stats();
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(DofSourceSlot(Box::new(source)));
    stats
}

#[test]
fn the_frame_never_waits_for_the_model() {
    let _turn = async_pool_turn();
    let (mut app, parts) = infer_app(cnn_models(), false);
    let (open, gate): (Sender<()>, Receiver<()>) = channel();
    let answer = skewed();
    let stats = install(
        &mut app,
        &parts,
        Arc::new(GatedPredictor {
            gate: Mutex::new(gate),
            answer: answer.clone(),
        }),
    );
    // The model is stuck: steps go on, one request stays in flight, DoFs stay cardinal.
    for _ in 0..30 {
        step_still(&mut app, &parts);
    }
    let held = stats.lock().unwrap().clone();
    assert_eq!((held.requests, held.updates), (1, 0));
    assert!(same_dofs(
        &adaptive_set(&app, &parts),
        &cardinal::planar_gripper()
    ));
    open.send(()).unwrap();
    step_until(&mut app, &parts, |_| stats.lock().unwrap().updates == 1);
    let expected = answer.dof_set(SignRule::default(), None);
    // The controller applies its sign rule: compare up to the sign of each DoF.
    let got = adaptive_set(&app, &parts);
    for (a, b) in got
        .matrix()
        .column_iter()
        .zip(expected.matrix().column_iter())
    {
        assert!((a.dot(&b).abs() - 1.0).abs() < 1e-9);
    }
    assert_eq!(stats.lock().unwrap().eigenvalues.len(), 4);
}

/// Drives option 4 with seeded button presses for `steps` steps under inline inference;
/// returns the scene's hash and the first DoF at each step.
fn inline_run(seed: u64, steps: usize) -> (u64, Vec<[f32; 4]>) {
    use rand::{Rng, SeedableRng};
    let (mut app, parts) = infer_app_in(cnn_models(), true, InferenceMode::Inline);
    let scene = first_scene(&mut app).0;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut firsts = Vec::new();
    for _ in 0..steps {
        let buttons = [
            rng.random_range(-1..=1) as f32,
            rng.random_range(-1..=1) as f32,
        ];
        app.world_mut()
            .get_mut::<DeviceInput>(parts.gripper)
            .unwrap()
            .dof_buttons = buttons;
        app.update();
        let first = adaptive_set(&app, &parts).dof(0).unwrap().map(|v| v as f32);
        firsts.push([first[0], first[1], first[2], first[3]]);
    }
    (adof_sim::scene_hash(app.world(), scene).unwrap(), firsts)
}

#[test]
fn inline_inference_gives_the_same_run_for_the_same_seed() {
    let (hash, firsts) = inline_run(7, 120);
    // The model's DoFs arrive at the first zero-input step and follow the moving scene.
    assert!(firsts.iter().any(|f| *f != [1.0, 0.0, 0.0, 0.0]));
    assert!(
        firsts.windows(2).any(|w| w[0] != w[1]),
        "the DoFs never changed"
    );
    assert_eq!(inline_run(7, 120), (hash, firsts));
    assert_ne!(inline_run(8, 120).0, hash, "another seed, another run");
}

#[test]
fn a_sources_samples_stay_bounded_and_the_latest_are_kept() {
    use adof_infer::{KEPT_SAMPLES, SourceStatistics};
    use std::time::Duration;
    let mut stats = SourceStatistics::default();
    let total = KEPT_SAMPLES as u32 + 25;
    for i in 0..total {
        stats.record(Duration::from_micros(u64::from(i)), i);
    }
    assert_eq!(stats.latencies.len(), KEPT_SAMPLES);
    assert_eq!(stats.polls_waited.len(), KEPT_SAMPLES);
    let (latencies, polls) = stats.latest(3);
    assert_eq!(polls, [total - 3, total - 2, total - 1]);
    assert_eq!(latencies[2], Duration::from_micros(u64::from(total - 1)));
    // More updates asked for than kept: the kept ones.
    assert_eq!(stats.latest(u64::MAX).1.len(), KEPT_SAMPLES);
    assert_eq!(stats.latest(u64::MAX).1[0], 25);
}

#[test]
fn a_gripper_runs_its_own_models_and_loading_others_swaps_every_marked_gripper() {
    let mlp = SceneModelLocations::from_setting("mlp", &shipped_catalog());
    let (mut app, parts) = infer_app_in(cnn_models(), true, InferenceMode::Inline);
    let second = app.world_mut().spawn(adof_sim::SimScene { seed: 2 }).id();
    app.update();
    let other = *app
        .world()
        .get::<SceneEntities>(second)
        .expect("the second scene is populated");
    app.world_mut()
        .entity_mut(other.gripper)
        .insert(adof_infer::GripperModels(adof_infer::SceneModels::load(
            &mlp,
        )));
    app.update();
    assert_eq!(source_name(&app, &parts), "model square-cnn");
    assert_eq!(source_name(&app, &other), "model square-mlp");
    // The app's models change to a third model: the gripper without its own takes it up;
    // the other keeps its own.
    let dir = crate::common::scratch_dir("infer-third-model");
    let third = dir.as_ref().join("square-third");
    std::fs::create_dir_all(&third).unwrap();
    for file in adof_learn::inference::HASHED_FILES {
        std::fs::copy(shipped("square-cnn").join(file), third.join(file)).unwrap();
    }
    app.world_mut()
        .trigger(adof_infer::LoadSceneModels(SceneModelLocations {
            square: ModelLocation::Folder(third),
            ..cnn_models()
        }));
    app.update();
    assert_eq!(source_name(&app, &parts), "model square-third");
    assert_eq!(source_name(&app, &other), "model square-mlp");
    app.world_mut()
        .entity_mut(other.gripper)
        .insert(adof_infer::GripperModels(adof_infer::SceneModels::load(
            &cnn_models(),
        )));
    app.update();
    assert_eq!(source_name(&app, &other), "model square-cnn");
}
