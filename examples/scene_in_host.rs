//! The scene and its control options inside a host with its own physics.
//!
//! The 2D scene and its control options inside a host app that brings its own rapier, its
//! own fixed rate (50 Hz) and its own loop: the plugins keep all three. The host drives the
//! gripper through the control layer (option 3, the gamepad's four axes) for two scene
//! seconds and prints where it went. Headless; `cargo run --example scene_in_host`.

use adof_gripper::{
    ControlOption, ControlPlugin, ControlSettings, ControlledScenePlugins, DeviceInput,
};
use adof_sim::headless::use_single_threaded_executors;
use adof_sim::{Gripper, SimPlugin, StepRate};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_rapier2d::prelude::{NoUserData, RapierPhysicsPlugin, TimestepMode};

/// The host's own fixed rate, steps per second.
const HOST_HZ: f64 = 50.0;

fn main() {
    let mut app = App::new();
    // The host: its plugins, its physics, its fixed rate, its time steps.
    app.add_plugins(MinimalPlugins)
        .insert_resource(Time::<Fixed>::from_hz(HOST_HZ))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .insert_resource(TimestepMode::Fixed {
            dt: (1.0 / HOST_HZ) as f32,
            substeps: 1,
        })
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    // The scene and the control options, without devices: the host writes DeviceInput.
    let settings = ControlSettings {
        option: ControlOption::Gamepad,
        ..default()
    };
    app.add_plugins(ControlledScenePlugins {
        sim: SimPlugin {
            seed: 3,
            ..default()
        },
        control: ControlPlugin::headless(settings),
    })
    .add_systems(
        FixedUpdate,
        drive_forward_and_turn.in_set(adof_gripper::ControlSystems::DeviceInput),
    );
    use_single_threaded_executors(&mut app);
    app.finish();
    app.cleanup();

    let steps = (2.0 * HOST_HZ) as usize;
    for _ in 0..=steps {
        app.update();
    }
    let rate = app.world().resource::<StepRate>().0;
    let mut grippers = app
        .world_mut()
        .query_filtered::<&Transform, With<Gripper>>();
    for transform in grippers.iter(app.world()) {
        let (_, _, angle) = transform.rotation.to_euler(EulerRot::XYZ);
        println!(
            "after {steps} steps at {rate} Hz: gripper at ({:.1}, {:.1}) px, {:.2} rad",
            transform.translation.x, transform.translation.y, angle
        );
    }
}

/// Forward at 80 % while turning left at 30 %.
fn drive_forward_and_turn(mut inputs: Query<&mut DeviceInput>) {
    for mut input in &mut inputs {
        input.axes = [0.8, 0.0, 0.3, 0.0];
    }
}
