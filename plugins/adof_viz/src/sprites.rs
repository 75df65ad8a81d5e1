//! Sprites and meshes for the scene's bodies in the original's colours.
//!
//! Sprites and meshes for the bodies, attached when the scene spawns them, in the
//! original's flat colours; the spikes follow the scene's [`Spikes`] setting.

use adof_sim::constants::{FINGER_SIZE, GOAL_RADIUS, GRIPPER_SIZE, SPIKE_SIZE};
use adof_sim::{Finger, Goal, Gripper, SceneEntities, SimBox, Spikes};
use bevy::prelude::*;

/// Marks the spike drawn on a box.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct SpikeSprite;

const GRIPPER_COLOR: Color = Color::srgb(0.25, 0.25, 0.3);
const FINGER_COLOR: Color = Color::srgb(0.45, 0.45, 0.5);
const BOX_COLORS: [Color; 2] = [Color::srgb(0.85, 0.45, 0.1), Color::srgb(0.6, 0.35, 0.15)];
const SPIKE_COLOR: Color = Color::srgb(0.75, 0.1, 0.1);
const GOAL_COLOR: Color = Color::srgb(0.1, 0.65, 0.25);

pub(crate) fn spawn_camera(mut commands: Commands) {
    commands.spawn((Name::new("Camera"), Camera2d));
}

pub(crate) fn dress_gripper(add: On<Add, Gripper>, mut commands: Commands) {
    commands
        .entity(add.entity)
        .insert(Sprite::from_color(GRIPPER_COLOR, Vec2::from(GRIPPER_SIZE)));
}

pub(crate) fn dress_finger(add: On<Add, Finger>, mut commands: Commands) {
    commands
        .entity(add.entity)
        .insert(Sprite::from_color(FINGER_COLOR, Vec2::from(FINGER_SIZE)));
}

pub(crate) fn dress_box(
    add: On<Add, SimBox>,
    boxes: Query<&SimBox>,
    mut commands: Commands,
) -> Result {
    let sim_box = boxes.get(add.entity)?;
    let size = sim_box.size;
    commands
        .entity(add.entity)
        .insert(Sprite::from_color(
            BOX_COLORS[sim_box.index],
            Vec2::splat(size),
        ))
        .with_child((
            Name::new("Spike"),
            SpikeSprite,
            Sprite::from_color(SPIKE_COLOR, Vec2::from(SPIKE_SIZE)),
            Transform::from_xyz(size / 2.0 + SPIKE_SIZE[0] / 2.0, 0.0, 0.1),
            Visibility::Hidden,
        ));
    Ok(())
}

pub(crate) fn dress_goal(
    add: On<Add, Goal>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<ColorMaterial>>,
    mut commands: Commands,
) {
    commands.entity(add.entity).insert((
        Mesh2d(meshes.add(Circle::new(GOAL_RADIUS))),
        MeshMaterial2d(materials.add(GOAL_COLOR)),
    ));
}

pub(crate) fn show_spikes(
    scenes: Query<(&Spikes, &SceneEntities), Changed<Spikes>>,
    children: Query<&Children>,
    mut spikes: Query<&mut Visibility, With<SpikeSprite>>,
) {
    for (enabled, parts) in &scenes {
        let visibility = if enabled.0 {
            Visibility::Inherited
        } else {
            Visibility::Hidden
        };
        for child in parts
            .boxes
            .iter()
            .flat_map(|b| children.iter_descendants(*b))
        {
            if let Ok(mut shown) = spikes.get_mut(child) {
                shown.set_if_neq(visibility);
            }
        }
    }
}
