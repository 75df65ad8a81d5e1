//! A small picture of what the network sees, in the window's corner.
//!
//! A small picture of what the network sees (the first gripper's observation) in the
//! bottom-right corner, under the HUD's toggle: the goal channel in red, the box channel in
//! blue, on black, as the model gets it.

use adof_core::observation::{BOX_CHANNEL, GOAL_CHANNEL, Observation};
use adof_sim::GripperObservation;
use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};

use crate::hud::HudVisible;

/// Side of the picture on screen, in logical pixels.
pub const THUMBNAIL_PX: f32 = 128.0;

/// The observation picture (an image node).
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct ObservationThumbnail {
    /// Revision of the observation shown.
    pub revision: u64,
}

pub(crate) fn spawn_thumbnail(mut commands: Commands) {
    commands.spawn((
        Name::new("Observation thumbnail"),
        ObservationThumbnail::default(),
        ImageNode::default(),
        Node {
            position_type: PositionType::Absolute,
            right: Val::Px(8.0),
            bottom: Val::Px(8.0),
            width: Val::Px(THUMBNAIL_PX),
            height: Val::Px(THUMBNAIL_PX),
            ..default()
        },
        Visibility::Hidden,
    ));
}

/// The RGBA picture of an observation.
pub fn observation_picture(observation: &Observation) -> Image {
    let size = observation.size;
    let plane = size * size;
    let mut bytes = Vec::with_capacity(plane * 4);
    for at in 0..plane {
        let lit = |channel: usize| {
            if observation.data[channel * plane + at] > 0.5 {
                255
            } else {
                0
            }
        };
        bytes.extend_from_slice(&[lit(GOAL_CHANNEL), 0, lit(BOX_CHANNEL), 255]);
    }
    Image::new(
        Extent3d {
            width: size as u32,
            height: size as u32,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        bytes,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD | RenderAssetUsages::MAIN_WORLD,
    )
}

pub(crate) fn update_thumbnail(
    observations: Query<&GripperObservation>,
    visible: Res<HudVisible>,
    mut thumbnail: Single<(&mut ObservationThumbnail, &mut ImageNode, &mut Visibility)>,
    mut images: ResMut<Assets<Image>>,
) {
    let (shown, node, visibility) = &mut *thumbnail;
    let observation = observations.iter().find(|o| o.revision > 0);
    let wanted = match (observation, visible.0) {
        (Some(_), true) => Visibility::Inherited,
        _ => Visibility::Hidden,
    };
    if **visibility != wanted {
        **visibility = wanted;
    }
    let Some(observation) = observation else {
        return;
    };
    if observation.revision == shown.revision {
        return;
    }
    shown.revision = observation.revision;
    let picture = observation_picture(&observation.image);
    if let Some(mut image) = images.get_mut(&node.image)
        && image.size() == picture.size()
    {
        *image = picture;
        return;
    }
    node.image = images.add(picture);
}
