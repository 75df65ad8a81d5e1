//! The README's snippet: the 2D scene and its control options in a headless host.
//!
//! Kept equal to the README's "Using the plugins" block by a test; `cargo run --example
//! minimal`.

use std::time::Duration;

use adof_gripper::prelude::*;
use adof_sim::prelude::*;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

/// Scene time per update.
const STEP: Duration = Duration::from_millis(20);

fn main() {
    let settings = ControlSettings {
        option: ControlOption::Gamepad,
        ..default()
    };
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        ControlledScenePlugins::default().set(ControlPlugin::headless(settings)),
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(STEP))
    .add_systems(FixedUpdate, drive.in_set(ControlSystems::DeviceInput));
    for _ in 0..100 {
        app.update();
    }
    for state in app.world_mut().query::<&GripperState>().iter(app.world()) {
        println!("after 2 s the goal is at {} from the gripper", state.target);
    }
}

/// Forward at 80 % while turning left at 30 %, as a gamepad would.
fn drive(mut inputs: Query<&mut DeviceInput>) {
    for mut input in &mut inputs {
        input.axes = [0.8, 0.0, 0.3, 0.0];
    }
}
