//! The camera observation shows the rasterizer's picture.
//!
//! The camera observation (render to texture, GPU readback) shows the same picture as the
//! CPU rasterizer: per-channel IoU >= 0.95 over several layouts, with and without spikes.
//! Needs a wgpu adapter (a software Vulkan driver will do); without one the test says so
//! and returns, unless `ADOF_REQUIRE_ADAPTER` is set (CI sets it), when it fails.

use adof_camera::CameraObservationPlugin;
use adof_core::observation::{BOX_CHANNEL, GOAL_CHANNEL, Observation};
use adof_learn::observation::Rasterizer;
use adof_sim::{
    GripperObservation, GripperState, Layout, ObservationRequest, ObservationSettings,
    ObservationSource, SceneEntities, SimPlugin, Spikes,
};
use bevy::prelude::*;

use crate::common::{first_scene, reset};

/// Intersection over union of the lit pixels of one channel (1 when both are dark).
fn iou(a: &Observation, b: &Observation, channel: usize) -> f64 {
    let plane = a.size * a.size;
    let (mut both, mut either) = (0usize, 0usize);
    for i in channel * plane..(channel + 1) * plane {
        let (x, y) = (a.data[i] > 0.5, b.data[i] > 0.5);
        both += usize::from(x && y);
        either += usize::from(x || y);
    }
    if either == 0 {
        1.0
    } else {
        both as f64 / either as f64
    }
}

fn camera_app() -> App {
    let mut app = App::new();
    app.add_plugins((
        adof_camera::headless_render_plugins(),
        SimPlugin::original_rate(),
        CameraObservationPlugin::default(),
    ))
    .insert_resource(ObservationSettings {
        source: ObservationSource::Camera,
        rate_hz: 1000.0,
    })
    .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app.finish();
    app.cleanup();
    app.update();
    app
}

/// Image side: the original's 600 x 600, where the goal disc covers about 300 pixels and
/// a box 400 to 900 (at 64 px they are a handful each, and one boundary pixel moves the
/// IoU by a tenth).
const SIZE: usize = 600;

/// Layouts with the goal and boxes in view, turned and placed in different ways.
fn layouts() -> Vec<(Layout, bool)> {
    let pose = |x: f32, y: f32, angle: f32| adof_sim::frames::Pose2::new(Vec2::new(x, y), angle);
    let layout = |gripper, small, large, goal| Layout {
        gripper,
        boxes: [small, large],
        goal,
    };
    vec![
        (
            layout(
                pose(-250.0, 0.0, 0.0),
                pose(-100.0, 60.0, 0.3),
                pose(0.0, -80.0, -0.7),
                Vec2::new(150.0, 20.0),
            ),
            false,
        ),
        (
            layout(
                pose(-250.0, 0.0, 0.0),
                pose(-100.0, 60.0, 0.3),
                pose(0.0, -80.0, -0.7),
                Vec2::new(150.0, 20.0),
            ),
            true,
        ),
        (
            layout(
                pose(0.0, -200.0, 1.2),
                pose(60.0, -50.0, 2.5),
                pose(-40.0, 60.0, -2.0),
                Vec2::new(90.0, 150.0),
            ),
            true,
        ),
        (
            layout(
                pose(200.0, 100.0, 2.8),
                pose(0.0, 150.0, 1.0),
                pose(-100.0, 0.0, 0.1),
                Vec2::new(-50.0, 120.0),
            ),
            true,
        ),
        (
            layout(
                pose(100.0, 150.0, -1.9),
                pose(20.0, -10.0, -3.0),
                pose(160.0, -60.0, 0.8),
                Vec2::new(60.0, 40.0),
            ),
            false,
        ),
        (Layout::random(3), true),
        (Layout::random(7), false),
    ]
}

fn revision(app: &App, parts: &SceneEntities) -> u64 {
    app.world()
        .get::<GripperObservation>(parts.gripper)
        .map_or(0, |o| o.revision)
}

#[test]
fn camera_observation_matches_the_rasterizer() {
    match adof_camera::find_adapter() {
        Some(adapter) => eprintln!("vision test on wgpu adapter {adapter}"),
        None if std::env::var_os("ADOF_REQUIRE_ADAPTER").is_some() => {
            panic!("no wgpu adapter, and ADOF_REQUIRE_ADAPTER is set")
        }
        None => {
            eprintln!("SKIPPED camera_observation_matches_the_rasterizer: no wgpu adapter");
            return;
        }
    }
    let mut app = camera_app();
    let (scene, parts) = first_scene(&mut app);
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(ObservationRequest { size: SIZE });
    for (index, (layout, spikes)) in layouts().into_iter().enumerate() {
        app.world_mut().get_mut::<Spikes>(scene).unwrap().0 = spikes;
        reset(&mut app, scene, layout);
        // The poses settle at the next step; then a few readbacks (one frame late each).
        app.update();
        let start = revision(&app, &parts);
        for _ in 0..200 {
            if revision(&app, &parts) >= start + 3 {
                break;
            }
            app.update();
        }
        assert!(revision(&app, &parts) >= start + 3, "no readbacks arrived");
        let state = *app.world().get::<GripperState>(parts.gripper).unwrap();
        let drawn = Rasterizer { size: SIZE, spikes }.render(&state.to_reference_row());
        let seen = &app
            .world()
            .get::<GripperObservation>(parts.gripper)
            .unwrap()
            .image;
        for channel in [GOAL_CHANNEL, BOX_CHANNEL] {
            let score = iou(seen, &drawn, channel);
            eprintln!(
                "layout {index}, spikes {spikes}, channel {channel}: IoU {score:.3} ({} / {} px lit)",
                seen.lit(channel),
                drawn.lit(channel)
            );
            assert!(
                score >= 0.95,
                "layout {index}, spikes {spikes}, channel {channel}: IoU {score:.3} (camera {} px lit, rasterizer {})",
                seen.lit(channel),
                drawn.lit(channel)
            );
        }
    }
}
