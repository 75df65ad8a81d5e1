//! Flat-colour proxies of goal, boxes and spikes for the observation camera.
//!
//! What the observation camera sees: a flat-colour proxy of the goal (pure red, the
//! image's goal channel) and of each box and its spike (pure blue, the box channel) on
//! the observation render layer, riding on the scene's bodies. The spikes follow the
//! scene's [`Spikes`] setting.

use adof_core::scene::{GOAL_RADIUS, SPIKE_SIZE};
use adof_sim::{Goal, SceneEntities, SimBox, Spikes};
use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;

/// Colour of the goal channel (red: channel 0).
pub const GOAL_PROXY_COLOR: Color = Color::srgb(1.0, 0.0, 0.0);
/// Colour of the box channel (blue: channel 2).
pub const BOX_PROXY_COLOR: Color = Color::srgb(0.0, 0.0, 1.0);

/// The render layer only the observation cameras draw.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Resource, Debug, PartialEq)]
pub struct ObservationLayer(pub usize);

/// Marks a spike proxy.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct SpikeProxy;

pub(crate) fn add_goal_proxy(
    add: On<Add, Goal>,
    layer: Res<ObservationLayer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<ColorMaterial>>,
    mut commands: Commands,
) {
    // The proxies inherit visibility: make sure the body has it (headless scenes do not).
    commands
        .entity(add.entity)
        .insert_if_new(Visibility::default())
        .with_child((
            Name::new("Goal proxy"),
            Mesh2d(meshes.add(Circle::new(GOAL_RADIUS))),
            MeshMaterial2d(materials.add(GOAL_PROXY_COLOR)),
            // Below the boxes: where they overlap the goal, the box channel wins.
            Transform::from_xyz(0.0, 0.0, -0.5),
            RenderLayers::layer(layer.0),
        ));
}

pub(crate) fn add_box_proxy(
    add: On<Add, SimBox>,
    layer: Res<ObservationLayer>,
    boxes: Query<&SimBox>,
    mut commands: Commands,
) -> Result {
    let size = boxes.get(add.entity)?.size;
    let layers = RenderLayers::layer(layer.0);
    commands
        .entity(add.entity)
        .insert_if_new(Visibility::default())
        .with_children(|parent| {
            parent.spawn((
                Name::new("Box proxy"),
                Sprite::from_color(BOX_PROXY_COLOR, Vec2::splat(size)),
                Transform::from_xyz(0.0, 0.0, 0.5),
                layers.clone(),
            ));
            parent.spawn((
                Name::new("Spike proxy"),
                SpikeProxy,
                Sprite::from_color(BOX_PROXY_COLOR, Vec2::from(SPIKE_SIZE)),
                Transform::from_xyz(size / 2.0 + SPIKE_SIZE[0] / 2.0, 0.0, 0.5),
                Visibility::Hidden,
                layers,
            ));
        });
    Ok(())
}

pub(crate) fn show_spike_proxies(
    scenes: Query<(&Spikes, &SceneEntities), Changed<Spikes>>,
    children: Query<&Children>,
    mut spikes: Query<&mut Visibility, With<SpikeProxy>>,
) {
    for (enabled, parts) in &scenes {
        for child in parts
            .boxes
            .iter()
            .flat_map(|&b| children.get(b).into_iter().flatten())
        {
            if let Ok(mut visibility) = spikes.get_mut(*child) {
                *visibility = if enabled.0 {
                    Visibility::Inherited
                } else {
                    Visibility::Hidden
                };
            }
        }
    }
}
