//! The live path of `adof bench infer` in a running headless scene.
//!
//! The live path of `adof bench infer`: a headless scene at 60 frames per second with the
//! model as DoF source, its observation drawn by the rasterizer or the camera (render to
//! texture + readback), the gripper driving in a circle (option 1, so that the view keeps
//! changing whatever DoFs the model offers). Measures the time from an observation to the
//! DoFs reaching the controller, and the frame time with the model running and with the
//! same scene and observations but no model.

use std::time::{Duration, Instant};

use adof_gripper::{
    CardinalSource, ControlOption, ControlPlugin, ControlSettings, DeviceInput, DofSourceSlot,
};
use adof_infer::{
    InferPlugin, InferenceMode, ModelLocation, SceneModelLocations, SceneModelSource,
    SourceStatistics,
};
use adof_sim::headless::headless_app;
use adof_sim::{Gripper, ObservationSettings, ObservationSource, SimPlugin};
use bevy::prelude::*;
use serde::Serialize;

use super::percentile;

use crate::error::{AppError, AppResult};

/// One frame at 60 FPS.
pub const FRAME: Duration = Duration::from_nanos(16_666_667);

/// Figures of the live path, milliseconds.
#[derive(Debug, Clone, Serialize)]
pub struct LiveReport {
    /// Who drew the observations.
    pub observation: String,
    /// Frames run per variant (at 60 FPS).
    pub frames: usize,
    /// DoF updates handed to the controller.
    pub updates: u64,
    /// Observation (readback or rasterizer image) to DoFs at the controller: median.
    pub latency_median_ms: f64,
    /// The same, 99th percentile.
    pub latency_p99_ms: f64,
    /// Share of updates handed to the controller by the next frame: latency at most one
    /// 60 FPS frame (+5 % for the pacing's sleep jitter).
    pub within_one_frame: f64,
    /// Most polls an update waited after its request (three polls per frame).
    pub polls_waited_max: u32,
    /// Frame time (one `app.update()`) with the model running: median, p99, max.
    pub frame_ms_with_model: [f64; 3],
    /// The same scene and observations with no model.
    pub frame_ms_without_model: [f64; 3],
    /// Frames over 20 ms with the model, and without.
    pub frames_over_20_ms: [usize; 2],
}

fn spread(mut values: Vec<f64>) -> [f64; 3] {
    values.sort_by(f64::total_cmp);
    [
        percentile(&values, 0.5),
        percentile(&values, 0.99),
        values.last().copied().unwrap_or(f64::NAN),
    ]
}

fn live_app(model: &ModelLocation, source: ObservationSource) -> AppResult<App> {
    let settings = ControlSettings {
        option: ControlOption::CardinalButtons,
        ..default()
    };
    let plugins = (
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
        InferPlugin {
            models: SceneModelLocations {
                square: model.clone(),
                spikes: model.clone(),
            },
            loaded: None,
            observation: ObservationSettings {
                source,
                rate_hz: 60.0,
            },
            attach_to_grippers: true,
            mode: InferenceMode::Background,
        },
    );
    let mut app = match source {
        ObservationSource::Rasterizer => headless_app(plugins, 1),
        ObservationSource::Camera => camera_app(plugins)?,
    };
    app.update();
    Ok(app)
}

#[cfg(feature = "window")]
fn camera_app<M>(plugins: impl bevy::app::Plugins<M>) -> AppResult<App> {
    if adof_camera::find_adapter().is_none() {
        return Err(AppError::Unavailable("no wgpu adapter for camera observations (install a Vulkan driver, e.g. Debian's mesa-vulkan-drivers)".into()));
    }
    let mut app = App::new();
    app.add_plugins((
        adof_camera::headless_render_plugins(),
        adof_camera::CameraObservationPlugin::default(),
    ))
    .add_plugins(plugins)
    .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app.finish();
    app.cleanup();
    Ok(app)
}

#[cfg(not(feature = "window"))]
fn camera_app<M>(_plugins: impl bevy::app::Plugins<M>) -> AppResult<App> {
    Err(AppError::Unavailable(
        "camera observations need the `window` feature (Bevy's renderer)".into(),
    ))
}

/// Runs `frames` paced frames with the gripper driving forward and turning (so the
/// observation changes every frame); returns the frame times in ms.
fn run_frames(app: &mut App, frames: usize) -> Vec<f64> {
    let mut times = Vec::with_capacity(frames);
    let mut grippers = app
        .world_mut()
        .query_filtered::<&mut DeviceInput, With<Gripper>>();
    for _ in 0..frames {
        let start = Instant::now();
        for mut input in grippers.iter_mut(app.world_mut()) {
            input.cardinal_buttons = [0.5, 0.0, 1.0, 0.0];
        }
        app.update();
        let took = start.elapsed();
        times.push(took.as_secs_f64() * 1e3);
        std::thread::sleep(FRAME.saturating_sub(took));
    }
    times
}

/// The live path with `model`, `frames` frames per variant.
pub fn measure_live(
    model: &ModelLocation,
    source: ObservationSource,
    frames: usize,
) -> AppResult<LiveReport> {
    let mut app = live_app(model, source)?;
    // Warm-up: the model loads its weights into caches, pipelines settle.
    run_frames(&mut app, 30);
    let stats_before = model_stats(&mut app)?;
    let with_model = run_frames(&mut app, frames);
    let stats = model_stats(&mut app)?;
    let mut sources = app.world_mut().query::<&mut DofSourceSlot>();
    for mut slot in sources.iter_mut(app.world_mut()) {
        slot.0 = Box::new(CardinalSource);
    }
    let without_model = run_frames(&mut app, frames);
    let (latencies, polls_waited) = stats.latest(stats.updates - stats_before.updates);
    let latencies: Vec<f64> = latencies.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    let within = latencies
        .iter()
        .filter(|&&ms| ms <= FRAME.as_secs_f64() * 1e3 * 1.05)
        .count();
    let over = |times: &[f64]| times.iter().filter(|&&ms| ms > 20.0).count();
    let [latency_median_ms, latency_p99_ms, _] = spread(latencies.clone());
    Ok(LiveReport {
        observation: source.name().into(),
        frames,
        updates: stats.updates - stats_before.updates,
        latency_median_ms,
        latency_p99_ms,
        within_one_frame: within as f64 / latencies.len().max(1) as f64,
        polls_waited_max: polls_waited.into_iter().max().unwrap_or(0),
        frames_over_20_ms: [over(&with_model), over(&without_model)],
        frame_ms_with_model: spread(with_model),
        frame_ms_without_model: spread(without_model),
    })
}

/// The figures of the (first) gripper's model source.
fn model_stats(app: &mut App) -> AppResult<SourceStatistics> {
    let mut markers = app.world_mut().query::<&SceneModelSource>();
    let stats = markers
        .iter(app.world())
        .find_map(|m| m.stats.clone())
        .ok_or_else(|| AppError::Input("the model did not load".into()))?;
    let stats = stats
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .clone();
    Ok(stats)
}
