//! One evaluation episode: a headless app with one scene, the control option under test,
//! a simulated user and (for the adaptive options) the scene's model running inline, so
//! the same spec always gives the same result, on whatever thread.

use adof_control::{
    ControlOption, ControlPlugin, ControlSettings, Controller, DeviceInput, DofSourceSlot,
};
use adof_infer::{InferPlugin, InferenceMode, SceneModelPaths};
use adof_sim::headless::headless_app;
use adof_sim::{
    Completion, Layout, ObservationSettings, SceneEntities, SimPlugin, Spikes, TaskProgress,
};
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{OracleSource, SimulatedUser, SimulatedUserPlugin, UserProfile};

/// What one episode runs.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSpec {
    /// The control option under test.
    pub option: ControlOption,
    /// The simulated user.
    pub user: UserProfile,
    /// Seed of the layout and of the user's noise.
    pub seed: u64,
    /// Boxes with spikes.
    pub spikes: bool,
    /// Scene seconds before the episode counts as failed.
    pub time_limit_s: f64,
    /// Where the adaptive options' DoFs come from.
    pub source: AdaptiveSource,
    /// What completes the run.
    pub completion: Completion,
}

/// The DoF source of the adaptive options (4, 5) in an episode.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptiveSource {
    /// The scene's models, run inline.
    Models(SceneModelPaths),
    /// An [`crate::OracleSource`]: the user's own intention as the first DoF (the bound).
    Oracle,
}

impl AdaptiveSource {
    /// `oracle`, or a model setting (`cnn`, `mlp`, a name or a folder) under `models_dir`.
    pub fn from_setting(setting: &str, models_dir: &std::path::Path) -> Self {
        match setting {
            "oracle" => Self::Oracle,
            model => Self::Models(SceneModelPaths::from_setting(model, models_dir)),
        }
    }
}

/// What one episode gave (a CSV row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// Control option 1-5.
    pub option: u8,
    /// The user preset.
    pub user: String,
    /// The seed.
    pub seed: u64,
    /// Both boxes delivered within the time limit.
    pub success: bool,
    /// Scene seconds to completion (the time limit when it failed).
    pub time_s: f64,
    /// Scene seconds until a box first lay on the goal, if one did.
    pub first_delivery_s: Option<f64>,
    /// Mode switches (idle switches and E/Q).
    pub mode_switches: u64,
    /// Share of the time without input.
    pub idle_share: f64,
    /// Button presses (an input going from released to pressed).
    pub button_presses: u64,
    /// Distance the gripper travelled, px.
    pub path_length_px: f64,
    /// The user's phase when the episode ended (for a failure: where it got stuck).
    pub final_phase: String,
}

/// Runs one episode.
pub fn run_episode(spec: &EpisodeSpec) -> EpisodeResult {
    let settings = ControlSettings {
        option: spec.option,
        ..default()
    };
    let scene_plugins = (
        SimPlugin {
            seed: spec.seed,
            spikes: spec.spikes,
            completion: spec.completion,
            ..default()
        },
        ControlPlugin::headless(settings),
        SimulatedUserPlugin,
    );
    let mut app =
        if let (true, AdaptiveSource::Models(models)) = (spec.option.is_adaptive(), &spec.source) {
            let infer = InferPlugin {
                models: models.clone(),
                observation: ObservationSettings::default(),
                attach_to_grippers: true,
                mode: InferenceMode::Inline,
            };
            headless_app((scene_plugins, infer), 1)
        } else {
            headless_app(scene_plugins, 1)
        };
    app.update();
    let (scene, parts) = {
        let mut scenes = app.world_mut().query::<(Entity, &SceneEntities)>();
        let (scene, parts) = scenes.single(app.world()).expect("one scene");
        (scene, *parts)
    };
    app.world_mut().get_mut::<Spikes>(scene).expect("scene").0 = spec.spikes;
    app.world_mut().trigger(adof_sim::ResetScene {
        entity: scene,
        layout: Layout::random(spec.seed),
    });
    let user = SimulatedUser::new(spec.user.clone(), spec.seed);
    let intention = user.shared_intention();
    let mut gripper = app.world_mut().entity_mut(parts.gripper);
    gripper.insert(user);
    if spec.option.is_adaptive() && spec.source == AdaptiveSource::Oracle {
        gripper.insert(DofSourceSlot(Box::new(OracleSource::new(intention))));
    }
    let step_s = app
        .world()
        .resource::<Time<Fixed>>()
        .timestep()
        .as_secs_f64();
    let limit = (spec.time_limit_s / step_s).ceil() as u64;
    let (mut presses, mut path, mut was_pressed) = (0, 0.0, false);
    let mut last = None;
    let mut steps = 0;
    let mut success = false;
    let mut first_delivery = None;
    while steps < limit {
        app.update();
        steps += 1;
        let world = app.world();
        let input = world.get::<DeviceInput>(parts.gripper).expect("gripper");
        let pressed = input
            .cardinal_buttons
            .iter()
            .chain(&input.dof_buttons)
            .chain(&input.axes)
            .any(|&v| v != 0.0);
        presses += u64::from(pressed && !was_pressed);
        was_pressed = pressed;
        let at = world
            .get::<Transform>(parts.gripper)
            .expect("gripper")
            .translation
            .truncate();
        if let Some(previous) = last {
            path += f64::from(at.distance(previous));
        }
        last = Some(at);
        let progress = world.get::<TaskProgress>(scene).expect("scene");
        if first_delivery.is_none() && progress.delivered.contains(&true) {
            first_delivery = Some(steps as f64 * step_s);
        }
        if progress.completed_at.is_some() {
            success = true;
            break;
        }
    }
    let controller = app
        .world()
        .get::<Controller>(parts.gripper)
        .expect("gripper");
    let (idle_s, total_s) = controller.selector().idle_and_total_s();
    EpisodeResult {
        option: spec.option.number(),
        user: spec.user.name.clone(),
        seed: spec.seed,
        success,
        time_s: steps as f64 * step_s,
        first_delivery_s: first_delivery,
        mode_switches: controller.selector().mode_switches(),
        idle_share: if total_s > 0.0 { idle_s / total_s } else { 0.0 },
        button_presses: presses,
        path_length_px: path,
        final_phase: app
            .world()
            .get::<SimulatedUser>(parts.gripper)
            .map_or(String::new(), |u| format!("{:?}", u.policy().phase())),
    }
}
