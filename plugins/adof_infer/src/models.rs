//! The two scenes' models, loaded once, and which gripper runs which.
//!
//! The models of the two scenes, loaded once, and the system that gives each gripper
//! marked [`SceneModelSource`] the model of its scene (square boxes or spikes), again
//! whenever the scene's spikes are switched. A model that failed to load gives a
//! [`FallbackSource`] that says why.

use std::sync::Arc;

use adof_gripper::DofSourceSlot;
use adof_learn::{ModelCatalog, ModelError, ModelLocation, TrainedModel};
use adof_sim::{InScene, ObservationRequest, Spikes};
use bevy::prelude::*;

use crate::predictor::{NamedModel, Predictor};
use crate::queue::InferenceQueue;
use crate::source::{FallbackSource, InferenceMode, ModelSource, SourceStats};

/// Where the models of the scene without and with spikes are.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneModelLocations {
    /// Boxes without spikes.
    pub square: ModelLocation,
    /// Boxes with a spike.
    pub spikes: ModelLocation,
}

/// The model setting used where none is given: the shipped models trained for people
/// they never saw (MLP ensembles, the people balanced, exactly mirror-symmetric).
pub const DEFAULT_MODEL_SETTING: &str = "balanced";

/// The settings that name a shipped model per scene (`square-KIND`, `spikes-KIND`).
pub const SCENE_MODEL_KINDS: [&str; 3] = ["balanced", "cnn", "mlp"];

/// The default shipped models ([`DEFAULT_MODEL_SETTING`]) under Bevy's `assets/models`
/// (relative to the working folder).
impl Default for SceneModelLocations {
    fn default() -> Self {
        Self::from_setting(
            DEFAULT_MODEL_SETTING,
            &ModelCatalog::folder("assets/models"),
        )
    }
}

impl SceneModelLocations {
    /// The models a model setting names in `catalog`: one of [`SCENE_MODEL_KINDS`]
    /// (`balanced`, `cnn`, `mlp`) gives the shipped model of that kind for each scene
    /// (`square-balanced`, `spikes-balanced`, ...); anything else is a model's name or a
    /// folder, used for both scenes.
    pub fn from_setting(model: &str, catalog: &ModelCatalog) -> Self {
        match model {
            kind if SCENE_MODEL_KINDS.contains(&kind) => Self {
                square: catalog.resolve(&format!("square-{kind}")),
                spikes: catalog.resolve(&format!("spikes-{kind}")),
            },
            other => {
                let location = catalog.resolve(other);
                Self {
                    square: location.clone(),
                    spikes: location,
                }
            }
        }
    }
}

/// A model ready to use, or why there is none.
pub type ModelSlot = Result<Arc<dyn Predictor>, ModelError>;

/// The loaded models of both scenes.
#[derive(Resource, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Clone)]
pub struct SceneModels {
    /// Boxes without spikes.
    pub square: ModelSlot,
    /// Boxes with a spike.
    pub spikes: ModelSlot,
}

impl std::fmt::Debug for SceneModels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = |slot: &ModelSlot| match slot {
            Ok(predictor) => predictor.name(),
            Err(reason) => format!("missing ({reason})"),
        };
        f.debug_struct("SceneModels")
            .field("square", &name(&self.square))
            .field("spikes", &name(&self.spikes))
            .finish()
    }
}

impl SceneModels {
    /// Loads both models; a failure is kept as its error.
    pub fn load(paths: &SceneModelLocations) -> Self {
        Self {
            square: load_slot(&paths.square),
            spikes: load_slot(&paths.spikes),
        }
    }

    /// [`SceneModels::load`], with a warning for each model that failed (its grippers
    /// fall back to cardinal DoFs).
    pub fn load_reporting(paths: &SceneModelLocations) -> Self {
        let models = Self::load(paths);
        for slot in [&models.square, &models.spikes] {
            if let Err(reason) = slot {
                warn!("{reason}");
            }
        }
        models
    }

    /// The slot of a scene with or without spikes.
    pub fn for_scene(&self, spikes: bool) -> &ModelSlot {
        if spikes { &self.spikes } else { &self.square }
    }
}

/// Loads one model as a named predictor.
pub fn load_slot(location: &ModelLocation) -> ModelSlot {
    TrainedModel::load_for_robot(location, adof_core::cardinal::planar_gripper().dim())
        .map(|model| named_predictor(location.name(), model))
}

/// A loaded model as the predictor shown under `name`.
pub(crate) fn named_predictor(name: String, model: TrainedModel) -> Arc<dyn Predictor> {
    Arc::new(NamedModel { name, model })
}

/// Asks for other scene models (a settings change, say): both are loaded, and
/// every gripper marked [`SceneModelSource`] gets its scene's new model at the next step.
#[derive(Event, Debug, Clone, PartialEq)]
pub struct LoadSceneModels(pub SceneModelLocations);

pub(crate) fn load_scene_models(
    load: On<LoadSceneModels>,
    mut models: ResMut<SceneModels>,
    mut markers: Query<&mut SceneModelSource>,
) {
    *models = SceneModels::load_reporting(&load.0);
    for mut marker in &mut markers {
        marker.chosen_for = None;
    }
}

/// A gripper's own models, used instead of the app's [`SceneModels`] (a host whose
/// grippers run different models); changing it gives the gripper its new model at the
/// next step.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct GripperModels(pub SceneModels);

/// Marks a gripper whose DoF source is its scene's model; remembers which it has.
#[derive(Component, Debug, Clone, Default, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, Clone)]
pub struct SceneModelSource {
    /// The spikes setting the current source was chosen for.
    pub chosen_for: Option<bool>,
    /// The figures of the current model source (none when the model is missing).
    pub stats: Option<SourceStats>,
}

/// A gripper marked for a scene model: its scene, marker, source and own models.
type MarkedGripper = (
    Entity,
    &'static InScene,
    &'static mut SceneModelSource,
    &'static mut DofSourceSlot,
    Option<Ref<'static, GripperModels>>,
);

pub(crate) fn select_scene_models(
    models: Res<SceneModels>,
    mode: Res<InferenceMode>,
    queue: Res<InferenceQueue>,
    scenes: Query<&Spikes>,
    mut grippers: Query<MarkedGripper>,
    mut commands: Commands,
) {
    for (gripper, in_scene, mut marker, mut slot, own) in &mut grippers {
        let Ok(spikes) = scenes.get(in_scene.0) else {
            continue;
        };
        let own_changed = own.as_ref().is_some_and(Ref::is_changed);
        if marker.chosen_for == Some(spikes.0) && !own_changed {
            continue;
        }
        marker.chosen_for = Some(spikes.0);
        let models = own.as_ref().map_or(&*models, |own| &own.0);
        match models.for_scene(spikes.0) {
            Ok(predictor) => {
                match predictor.image_size() {
                    Some(size) => commands.entity(gripper).insert(ObservationRequest { size }),
                    None => commands.entity(gripper).remove::<ObservationRequest>(),
                };
                let source = match *mode {
                    InferenceMode::Batched => {
                        ModelSource::new(predictor.clone()).with_queue(queue.clone())
                    }
                    mode => ModelSource::new(predictor.clone()).with_mode(mode),
                };
                marker.stats = Some(source.stats());
                slot.0 = Box::new(source);
            }
            Err(reason) => {
                commands.entity(gripper).remove::<ObservationRequest>();
                marker.stats = None;
                slot.0 = Box::new(FallbackSource::new(reason.to_string()));
            }
        }
    }
}
