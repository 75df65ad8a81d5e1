#![doc = include_str!("../README.md")]

#[cfg(feature = "assets")]
mod assets;
mod error;
mod models;
mod observe;
mod predictor;
mod queue;
mod source;

use adof_gripper::{ControlSystems, ControlledScenePlugins, Controller};
use adof_sim::{ObservationRequest, ObservationSettings, SimSystems};
use bevy::prelude::*;

pub use adof_learn::{ModelCatalog, ModelLocation};
#[cfg(feature = "assets")]
pub use assets::{GripperModelAssets, ModelAsset, ModelAssetLoader, ModelAssetPlugin};
pub use error::PredictionError;
pub use models::{
    DEFAULT_MODEL_SETTING, GripperModels, LoadSceneModels, ModelSlot, SCENE_MODEL_KINDS,
    SceneModelLocations, SceneModelSource, SceneModels, load_slot,
};
pub use observe::RasterizerClock;
pub use predictor::{NamedModel, Predictor};
pub use queue::{InferenceQueue, QueueStatistics};
pub use source::{
    FallbackSource, InferenceMode, KEPT_SAMPLES, ModelSource, SourceStatistics, SourceStats,
};

/// Ordering of the plugin's systems (`FixedUpdate`, inside `SimSystems::Input`, before
/// the DoF sources are polled).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InferSystems {
    /// Grippers get their scene's model.
    SelectModel,
    /// The rasterizer draws observations.
    Observe,
    /// The queued requests of batched sources run (inside
    /// [`ControlSystems::SourceWork`]).
    Batch,
}

/// Model-backed DoF sources for the grippers of a scene.
#[derive(Debug, Clone)]
pub struct InferPlugin {
    /// The model folders of both scenes.
    pub models: SceneModelLocations,
    /// Models loaded already (shared by the apps of a batch run, so each is read from
    /// disk once per process): used instead of loading `models`.
    pub loaded: Option<SceneModels>,
    /// Who draws observations, and how often.
    pub observation: ObservationSettings,
    /// Mark every new gripper [`SceneModelSource`] (else the app marks the ones it wants).
    pub attach_to_grippers: bool,
    /// Where the scene models run (background for the app, inline for reproducible runs).
    pub mode: InferenceMode,
}

/// The scene, its control options and the learned DoFs: [`ControlledScenePlugins`] and
/// [`InferPlugin`], the set an app of the scene with models adds.
#[derive(Debug, Clone, Default)]
pub struct LearnedScenePlugins {
    /// The scene and the control options.
    pub scene: ControlledScenePlugins,
    /// The models.
    pub infer: InferPlugin,
}

impl PluginGroup for LearnedScenePlugins {
    fn build(self) -> bevy::app::PluginGroupBuilder {
        bevy::app::PluginGroupBuilder::start::<Self>()
            .add_group(self.scene)
            .add(self.infer)
    }
}

/// The default shipped models of `assets/models` ([`DEFAULT_MODEL_SETTING`]), the
/// rasterizer at its default rate, every gripper given its scene's model, inference in
/// the background (the live demo's setting).
impl Default for InferPlugin {
    fn default() -> Self {
        Self {
            models: SceneModelLocations::default(),
            loaded: None,
            observation: ObservationSettings::default(),
            attach_to_grippers: true,
            mode: InferenceMode::default(),
        }
    }
}

impl Plugin for InferPlugin {
    fn build(&self, app: &mut App) {
        let models = match &self.loaded {
            Some(models) => models.clone(),
            None => SceneModels::load_reporting(&self.models),
        };
        app.insert_resource(models)
            .register_type::<SceneModels>()
            .register_type::<GripperModels>()
            .register_type::<SceneModelSource>()
            .register_type::<RasterizerClock>()
            .register_type::<InferenceQueue>()
            .register_type::<InferenceMode>()
            .add_observer(models::load_scene_models)
            .insert_resource(self.mode)
            .init_resource::<InferenceQueue>()
            .insert_resource(self.observation)
            .register_required_components::<ObservationRequest, RasterizerClock>()
            .configure_sets(
                FixedUpdate,
                (InferSystems::SelectModel, InferSystems::Observe)
                    .chain()
                    .in_set(SimSystems::Input)
                    .before(ControlSystems::Sources),
            )
            // The rasterizer reads this step's input (to skip images nobody uses).
            .configure_sets(
                FixedUpdate,
                InferSystems::Observe.after(ControlSystems::DeviceInput),
            )
            .add_systems(
                FixedUpdate,
                (
                    models::select_scene_models.in_set(InferSystems::SelectModel),
                    observe::rasterize_observations.in_set(InferSystems::Observe),
                    queue::run_queued_requests
                        .in_set(InferSystems::Batch)
                        .in_set(ControlSystems::SourceWork),
                ),
            );
        if self.attach_to_grippers {
            app.add_observer(|add: On<Add, Controller>, mut commands: Commands| {
                commands
                    .entity(add.entity)
                    .insert(SceneModelSource::default());
            });
        }
    }
}

/// What a host needs to drive its grippers with learned DoFs.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        GripperModels, InferPlugin, InferSystems, InferenceMode, LearnedScenePlugins, ModelCatalog,
        ModelLocation, SceneModelLocations, SceneModelSource,
    };
}
