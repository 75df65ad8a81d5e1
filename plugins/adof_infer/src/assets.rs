//! Model folders as Bevy assets, for hosts with an asset server.
//!
//! Model folders as Bevy assets (the `assets` feature), for hosts with an asset server:
//! [`ModelAssetLoader`] reads a folder's `model.json` and the `weights.bpk` beside it into
//! a [`ModelAsset`] (a failure is Bevy's `AssetLoadFailedEvent<ModelAsset>`, with the file
//! named in its error), and [`GripperModelAssets`] gives a gripper the models behind its
//! two handles once both have loaded or failed: a failed one falls back to cardinal DoFs
//! and says why, a changed file is taken up when the asset server reloads it.

use std::path::PathBuf;
use std::sync::Arc;

use adof_learn::inference::{SPEC_FILE, WEIGHTS_FILE};
use adof_learn::{ModelError, ModelLocation, TrainedModel};
use bevy::asset::io::{AssetReaderError, Reader};
use bevy::asset::{AssetLoader, LoadContext, LoadState, ReadAssetBytesError};
use bevy::prelude::*;

use crate::models::{GripperModels, ModelSlot, SceneModels, named_predictor};
use crate::predictor::Predictor;

/// A model folder loaded by the asset server, ready to predict for the 2D gripper.
#[derive(Asset, TypePath, Clone)]
pub struct ModelAsset(pub Arc<dyn Predictor>);

/// Loads `FOLDER/model.json` with the `weights.bpk` beside it as a [`ModelAsset`] (checked
/// against the 2D gripper's DoFs): `asset_server.load::<ModelAsset>("models/square-cnn/model.json")`.
#[derive(Debug, Default, TypePath)]
pub struct ModelAssetLoader;

impl AssetLoader for ModelAssetLoader {
    type Asset = ModelAsset;
    type Settings = ();
    type Error = ModelError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<ModelAsset, ModelError> {
        let spec_path = load_context.path().clone();
        let folder = spec_path
            .path()
            .parent()
            .map_or_else(PathBuf::new, PathBuf::from);
        let location = ModelLocation::Folder(folder);
        let unreadable = |file: &str, message: String| ModelError::Unreadable {
            path: location.file_path(file),
            message,
        };
        let mut spec = Vec::new();
        reader
            .read_to_end(&mut spec)
            .await
            .map_err(|error| unreadable(SPEC_FILE, error.to_string()))?;
        let spec = String::from_utf8(spec).map_err(|e| unreadable(SPEC_FILE, e.to_string()))?;
        let weights_path = spec_path
            .resolve_embed_str(WEIGHTS_FILE)
            .map_err(|e| unreadable(WEIGHTS_FILE, e.to_string()))?;
        let weights = match load_context.read_asset_bytes(weights_path).await {
            Ok(bytes) => bytes,
            Err(ReadAssetBytesError::AssetReaderError(AssetReaderError::NotFound(_))) => {
                return Err(ModelError::Missing(location.file_path(WEIGHTS_FILE)));
            }
            Err(error) => return Err(unreadable(WEIGHTS_FILE, error.to_string())),
        };
        let dofs = adof_core::cardinal::planar_gripper().dim();
        let model =
            TrainedModel::from_files(&location, &spec, weights)?.for_robot(&location, dofs)?;
        Ok(ModelAsset(named_predictor(location.name(), model)))
    }
}

/// A gripper's models as asset handles (the scene without and with spikes): once both
/// have loaded or failed the gripper gets them as its [`GripperModels`], again whenever one
/// is reloaded. Add it with [`GripperModelAssets::new`].
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct GripperModelAssets {
    /// The model of the scene without spikes.
    pub square: Handle<ModelAsset>,
    /// The model of the scene with spikes.
    pub spikes: Handle<ModelAsset>,
    /// Whether the gripper has the models of the handles' current state.
    given: bool,
}

impl GripperModelAssets {
    /// The gripper's models once these handles have loaded.
    pub fn new(square: Handle<ModelAsset>, spikes: Handle<ModelAsset>) -> Self {
        Self {
            square,
            spikes,
            given: false,
        }
    }

    /// Whether the gripper has been given the handles' models.
    pub fn given(&self) -> bool {
        self.given
    }
}

/// Registers [`ModelAsset`] and its loader and gives grippers their
/// [`GripperModelAssets`]; the host adds Bevy's `AssetPlugin` first, and [`crate::InferPlugin`]
/// for the model sources.
#[derive(Debug, Clone, Copy, Default)]
pub struct ModelAssetPlugin;

impl Plugin for ModelAssetPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<ModelAsset>()
            .register_type::<GripperModelAssets>()
            .register_asset_loader(ModelAssetLoader)
            .add_systems(Update, give_model_assets);
    }
}

/// The slot of one handle once it has settled (loaded or failed), `None` while loading.
fn settled_slot(
    handle: &Handle<ModelAsset>,
    assets: &Assets<ModelAsset>,
    server: &AssetServer,
) -> Option<ModelSlot> {
    if let Some(asset) = assets.get(handle) {
        return Some(Ok(asset.0.clone()));
    }
    match server.load_state(handle) {
        LoadState::Failed(error) => Some(Err(ModelError::Unreadable {
            path: handle
                .path()
                .map_or_else(PathBuf::new, |p| p.path().to_path_buf()),
            message: error.to_string(),
        })),
        _ => None,
    }
}

/// Gives each gripper the models of its handles once both have settled, and again after
/// one of them was modified (reloaded).
fn give_model_assets(
    mut reloads: MessageReader<AssetEvent<ModelAsset>>,
    assets: Res<Assets<ModelAsset>>,
    server: Res<AssetServer>,
    mut grippers: Query<(Entity, &mut GripperModelAssets)>,
    mut commands: Commands,
) {
    let modified: Vec<AssetId<ModelAsset>> = reloads
        .read()
        .filter_map(|event| match event {
            AssetEvent::Modified { id } => Some(*id),
            _ => None,
        })
        .collect();
    for (gripper, mut handles) in &mut grippers {
        let reloaded = [handles.square.id(), handles.spikes.id()]
            .iter()
            .any(|id| modified.contains(id));
        if handles.given && !reloaded {
            continue;
        }
        let (Some(square), Some(spikes)) = (
            settled_slot(&handles.square, &assets, &server),
            settled_slot(&handles.spikes, &assets, &server),
        ) else {
            continue;
        };
        for slot in [&square, &spikes] {
            if let Err(reason) = slot {
                warn!("{reason}");
            }
        }
        handles.bypass_change_detection().given = true;
        commands
            .entity(gripper)
            .insert(GripperModels(SceneModels { square, spikes }));
    }
}
