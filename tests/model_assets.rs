//! Model folders as Bevy assets, loaded through a host's asset server.
//!
//! Model folders as Bevy assets (`adof_infer`'s `assets` feature): a host with an asset
//! server loads them through `ModelAssetPlugin`, a gripper runs the loaded model, and a
//! folder that does not load gives an asset event and a fallback that name the file.

use std::time::{Duration, Instant};

use adof_gripper::{ControlOption, ControlPlugin, ControlSettings, DofSourceNotice, DofSourceSlot};
use adof_infer::{
    GripperModelAssets, InferPlugin, InferenceMode, ModelAsset, ModelAssetPlugin, ModelCatalog,
    SceneModelLocations,
};
use adof_sim::{ObservationSettings, SimPlugin};
use bevy::asset::{AssetLoadFailedEvent, AssetPlugin};
use bevy::prelude::*;

use crate::common::*;

/// The paths of the failed model loads the app has seen.
#[derive(Resource, Default)]
struct FailedLoads(Vec<String>);

fn note_failed_loads(
    mut failed: MessageReader<AssetLoadFailedEvent<ModelAsset>>,
    mut seen: ResMut<FailedLoads>,
) {
    seen.0.extend(
        failed
            .read()
            .map(|event| format!("{}: {}", event.path, event.error)),
    );
}

#[test]
fn model_folders_load_as_assets_and_one_without_weights_falls_back_naming_the_file() {
    let _turn = async_pool_turn();
    let assets = scratch_dir("model-assets");
    let good = assets.join("models/square-mlp");
    let broken = assets.join("models/no-weights");
    for dir in [&good, &broken] {
        std::fs::create_dir_all(dir).unwrap();
    }
    for file in adof_learn::inference::HASHED_FILES {
        std::fs::copy(shipped("square-mlp").join(file), good.join(file)).unwrap();
    }
    std::fs::copy(
        shipped("square-mlp").join("model.json"),
        broken.join("model.json"),
    )
    .unwrap();

    let settings = ControlSettings {
        option: ControlOption::AdaptiveButtons,
        ..default()
    };
    let mut app = app((
        AssetPlugin {
            file_path: assets.display().to_string(),
            ..default()
        },
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
        InferPlugin {
            // No scene models of the app's own: the gripper's come from the assets.
            models: SceneModelLocations::from_setting(
                "none",
                &ModelCatalog::folder("/nonexistent"),
            ),
            loaded: None,
            observation: ObservationSettings::default(),
            attach_to_grippers: true,
            mode: InferenceMode::Inline,
        },
        ModelAssetPlugin,
    ));
    app.init_resource::<FailedLoads>()
        .add_systems(Update, note_failed_loads);
    let (_, parts) = first_scene(&mut app);
    let server = app.world().resource::<AssetServer>().clone();
    let handles = GripperModelAssets::new(
        server.load::<ModelAsset>("models/square-mlp/model.json"),
        server.load::<ModelAsset>("models/no-weights/model.json"),
    );
    app.world_mut().entity_mut(parts.gripper).insert(handles);

    let source = |app: &App| {
        app.world()
            .get::<DofSourceSlot>(parts.gripper)
            .unwrap()
            .0
            .name()
    };
    let start = Instant::now();
    while source(&app) != "model square-mlp" {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "still {} after 30 s",
            source(&app)
        );
        app.update();
        std::thread::sleep(Duration::from_millis(2));
    }
    let given = app
        .world()
        .get::<GripperModelAssets>(parts.gripper)
        .unwrap();
    assert!(given.given());
    let failed = &app.world().resource::<FailedLoads>().0;
    assert_eq!(failed.len(), 1, "{failed:?}");
    assert!(
        failed[0].contains("models/no-weights/weights.bpk: missing"),
        "{failed:?}"
    );

    // The scene with spikes takes the broken one: cardinal DoFs, and a notice naming it.
    toggle_spikes(&mut app, parts.gripper);
    let notices: Vec<String> = step_collecting::<DofSourceNotice>(&mut app, 3)
        .into_iter()
        .map(|notice| notice.message)
        .collect();
    assert!(
        notices
            .iter()
            .any(|n| n.contains("models/no-weights/weights.bpk")),
        "{notices:?}"
    );
    assert_eq!(source(&app), "cardinal (no model)");
}
