#![doc = include_str!("../README.md")]

mod camera;
mod proxies;

use bevy::prelude::*;

pub use camera::{HasObservationCamera, ObservationCamera, decode_rgba};
pub use proxies::{BOX_PROXY_COLOR, GOAL_PROXY_COLOR, ObservationLayer, SpikeProxy};

/// Ordering of the plugin's systems (`PostUpdate`).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CameraObservationSystems {
    /// Cameras are made for new requests and follow their grippers, before transforms
    /// propagate.
    Cameras,
}

/// Render-to-texture observations. Needs Bevy's render stack (`DefaultPlugins`).
#[derive(Debug, Clone)]
pub struct CameraObservationPlugin {
    /// The render layer of the proxies (keep it clear of the app's own layers).
    pub layer: usize,
}

impl Default for CameraObservationPlugin {
    fn default() -> Self {
        Self { layer: 7 }
    }
}

impl Plugin for CameraObservationPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(proxies::ObservationLayer(self.layer))
            .register_type::<proxies::ObservationLayer>()
            .register_type::<proxies::SpikeProxy>()
            .register_type::<camera::ObservationCamera>()
            .register_type::<camera::HasObservationCamera>()
            .init_resource::<adof_sim::ObservationSettings>()
            .add_observer(proxies::add_goal_proxy)
            .add_observer(proxies::add_box_proxy)
            .configure_sets(
                PostUpdate,
                CameraObservationSystems::Cameras
                    .before(bevy::transform::TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                (
                    camera::spawn_cameras,
                    camera::follow_grippers,
                    proxies::show_spike_proxies,
                )
                    .chain()
                    .in_set(CameraObservationSystems::Cameras),
            );
    }
}

/// The name of the wgpu adapter the renderer would get (hardware or software), or `None`
/// when there is none (then camera observations cannot work; use the rasterizer).
pub fn find_adapter() -> Option<String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = bevy::tasks::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
    }))
    .ok()?;
    Some(format!(
        "{} ({:?})",
        adapter.get_info().name,
        adapter.get_info().backend
    ))
}

/// Bevy's default plugins for rendering without a window (tests, benchmarks): no winit, no
/// primary window, pipelines compiled before the first frame.
pub fn headless_render_plugins() -> bevy::app::PluginGroupBuilder {
    DefaultPlugins
        .set(WindowPlugin {
            primary_window: None,
            exit_condition: bevy::window::ExitCondition::DontExit,
            ..default()
        })
        .set(bevy::render::RenderPlugin {
            synchronous_pipeline_compilation: true,
            ..default()
        })
        .disable::<bevy::winit::WinitPlugin>()
}

/// What a host needs for camera observations.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{CameraObservationPlugin, CameraObservationSystems, find_adapter};
}
