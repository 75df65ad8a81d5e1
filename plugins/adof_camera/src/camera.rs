//! A camera per gripper renders its observation and reads it back.
//!
//! One observation camera per gripper that asks for an image ([`ObservationRequest`]),
//! when the camera is the observation source: a 2D orthographic camera riding on the
//! gripper (gripper at the middle of the left edge, looking along +x, 600 scene pixels
//! across) renders the observation layer into an RGBA image, which is read back every
//! frame; at the configured rate a readback becomes the gripper's [`GripperObservation`].

use std::time::{Duration, Instant};

use adof_core::observation::{BOX_CHANNEL, FIELD_OF_VIEW_PX, GOAL_CHANNEL, Observation};
use adof_sim::{GripperObservation, ObservationRequest, ObservationSettings, ObservationSource};
use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::RenderLayers;
use bevy::camera::{ClearColorConfig, RenderTarget, ScalingMode};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::view::Msaa;

use crate::proxies::ObservationLayer;

/// The observation camera of a gripper (on the camera entity).
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct ObservationCamera {
    /// The gripper it rides on.
    pub gripper: Entity,
    /// Side of its image.
    pub size: usize,
    /// Readbacks received so far (the first one comes back empty and is skipped).
    pub readbacks: u64,
    /// When the next readback may become the observation.
    next_due: Option<Instant>,
}

/// Links a gripper to its observation camera.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, PartialEq)]
pub struct HasObservationCamera(pub Entity);

/// The camera's image, its target and readback: spawned for grippers that ask for one.
pub(crate) fn spawn_cameras(
    settings: Res<ObservationSettings>,
    layer: Res<ObservationLayer>,
    grippers: Query<(Entity, &ObservationRequest, Option<&HasObservationCamera>)>,
    cameras: Query<&ObservationCamera>,
    mut images: ResMut<Assets<Image>>,
    mut commands: Commands,
) {
    if settings.source != ObservationSource::Camera {
        return;
    }
    for (gripper, request, linked) in &grippers {
        if let Some(HasObservationCamera(camera)) = linked {
            match cameras.get(*camera) {
                Ok(existing) if existing.size == request.size => continue,
                // Another size asked for (another model): a new camera.
                _ => commands.entity(*camera).despawn(),
            }
        }
        let side = request.size as u32;
        let mut image = Image::new_target_texture(side, side, TextureFormat::Rgba8UnormSrgb, None);
        image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        image.asset_usage = RenderAssetUsages::RENDER_WORLD;
        let handle = images.add(image);
        let camera = commands
            .spawn((
                Name::new("Observation camera"),
                Camera2d,
                Camera {
                    order: -1,
                    clear_color: ClearColorConfig::Custom(Color::BLACK),
                    ..default()
                },
                RenderTarget::from(handle.clone()),
                Projection::Orthographic(OrthographicProjection {
                    scaling_mode: ScalingMode::Fixed {
                        width: FIELD_OF_VIEW_PX,
                        height: FIELD_OF_VIEW_PX,
                    },
                    ..OrthographicProjection::default_2d()
                }),
                RenderLayers::layer(layer.0),
                Msaa::Off,
                Tonemapping::None,
                ObservationCamera {
                    gripper,
                    size: request.size,
                    readbacks: 0,
                    next_due: None,
                },
                Readback::texture(handle),
            ))
            .observe(receive_readback)
            .id();
        commands
            .entity(gripper)
            .insert(HasObservationCamera(camera));
    }
}

/// Keeps each camera on its gripper: centred 300 scene pixels ahead, turned with it.
pub(crate) fn follow_grippers(
    mut cameras: Query<(&ObservationCamera, &mut Transform)>,
    grippers: Query<&Transform, Without<ObservationCamera>>,
) {
    for (camera, mut transform) in &mut cameras {
        let Ok(gripper) = grippers.get(camera.gripper) else {
            continue;
        };
        let ahead = gripper.rotation * Vec3::new(FIELD_OF_VIEW_PX / 2.0, 0.0, 0.0);
        *transform = Transform::from_translation(
            gripper.translation.with_z(0.0) + ahead.with_z(0.0) + Vec3::Z * 100.0,
        )
        .with_rotation(gripper.rotation);
    }
}

fn receive_readback(
    readback: On<ReadbackComplete>,
    settings: Res<ObservationSettings>,
    mut cameras: Query<&mut ObservationCamera>,
    mut observations: Query<&mut GripperObservation>,
) {
    let Ok(mut camera) = cameras.get_mut(readback.entity) else {
        return;
    };
    camera.readbacks += 1;
    let now = Instant::now();
    if camera.readbacks == 1 || camera.next_due.is_some_and(|due| now < due) {
        return;
    }
    camera.next_due = Some(now + Duration::from_secs_f64(1.0 / settings.rate_hz.max(1e-3)));
    let Some(image) = decode_rgba(&readback.data, camera.size) else {
        warn!(
            "observation readback of {} bytes does not fit a {0} x {0} image",
            readback.data.len()
        );
        return;
    };
    // Every gripper with a request has an observation (required component).
    if let Ok(mut observation) = observations.get_mut(camera.gripper) {
        observation.replace(image, ObservationSource::Camera);
    }
}

/// The observation in RGBA8 bytes (rows maybe padded to 256 bytes): red is the goal
/// channel, blue the box channel, each lit above half intensity.
pub fn decode_rgba(bytes: &[u8], size: usize) -> Option<Observation> {
    if size == 0 || !bytes.len().is_multiple_of(size) {
        return None;
    }
    let row_bytes = bytes.len() / size;
    if row_bytes < size * 4 {
        return None;
    }
    let mut image = Observation::blank(size);
    let plane = size * size;
    for row in 0..size {
        for col in 0..size {
            let pixel = &bytes[row * row_bytes + col * 4..][..4];
            let at = row * size + col;
            image.data[GOAL_CHANNEL * plane + at] = f32::from(u8::from(pixel[0] > 127));
            image.data[BOX_CHANNEL * plane + at] = f32::from(u8::from(pixel[2] > 127));
        }
    }
    Some(image)
}
