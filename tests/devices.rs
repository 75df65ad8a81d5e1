//! Real-device paths through leafwing-input-manager, headless.
//!
//! Real-device paths through leafwing-input-manager, headless: pressed keys and injected
//! gamepad axes reach `DeviceInput` and the gripper command.

use adof::demo_actions::{DemoActionsPlugin, DemoRequests};
use adof_gripper::{ControlOption, ControlPlugin, ControlSettings, DeviceInput};
use adof_sim::{GripperCommand, SceneEntities, SimPlugin};
use bevy::input::InputPlugin;
use bevy::input::gamepad::{GamepadConnection, GamepadConnectionEvent};
use bevy::prelude::*;
use leafwing_input_manager::prelude::*;

use crate::common::*;

/// The scene and the control plugin on real devices, with the demo's own keys when
/// `demo_keys`.
fn devices_app(option: ControlOption, demo_keys: bool) -> (App, SceneEntities) {
    let settings = ControlSettings {
        option,
        ..default()
    };
    let control = ControlPlugin {
        settings,
        devices: true,
    };
    let mut app = if demo_keys {
        app((
            InputPlugin,
            SimPlugin::original_rate(),
            control,
            DemoActionsPlugin { devices: true },
        ))
    } else {
        app((InputPlugin, SimPlugin::original_rate(), control))
    };
    let (_, parts) = first_scene(&mut app);
    (app, parts)
}

fn device_app(option: ControlOption) -> (App, SceneEntities) {
    devices_app(option, true)
}

fn command_of(app: &App, parts: &SceneEntities) -> [f32; 4] {
    app.world().get::<GripperCommand>(parts.gripper).unwrap().0
}

#[test]
fn keys_drive_the_cardinal_pairs_and_e_switches() {
    let (mut app, parts) = device_app(ControlOption::CardinalPairs);
    KeyCode::KeyW.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(
        app.world()
            .get::<DeviceInput>(parts.gripper)
            .unwrap()
            .dof_buttons,
        [1.0, 0.0]
    );
    assert_eq!(command_of(&app, &parts), [1.0, 0.0, 0.0, 0.0]);
    KeyCode::KeyW.release(app.world_mut());
    KeyCode::KeyA.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [0.0, -1.0, 0.0, 0.0]);
    KeyCode::KeyA.release(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [0.0; 4]);
    // E: the next pair (rotation, grasp); one press is one switch however long it is held.
    let switches = |app: &App| {
        app.world()
            .get::<adof_control::DofControl>(parts.gripper)
            .unwrap()
            .mode_switches()
    };
    assert_eq!(switches(&app), 0);
    KeyCode::KeyE.press(app.world_mut());
    step(&mut app, 3);
    assert_eq!(switches(&app), 1, "held for 3 steps, E switches once");
    KeyCode::KeyE.release(app.world_mut());
    KeyCode::KeyD.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(switches(&app), 1);
}

#[test]
fn eight_cardinal_keys_drive_option_one() {
    let (mut app, parts) = device_app(ControlOption::CardinalButtons);
    KeyCode::ArrowUp.press(app.world_mut());
    KeyCode::KeyL.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [1.0, 0.0, 1.0, 0.0]);
    // Digit 2 switches to the cardinal pairs: the arrow keys and L no longer move it.
    KeyCode::Digit2.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [0.0; 4]);
}

#[test]
fn continuous_options_also_work_on_the_keyboard() {
    let (mut app, parts) = device_app(ControlOption::Gamepad);
    KeyCode::ArrowRight.press(app.world_mut());
    KeyCode::KeyI.press(app.world_mut());
    step(&mut app, 1);
    assert_eq!(command_of(&app, &parts), [0.0, 1.0, 0.0, 1.0]);
    KeyCode::ArrowRight.release(app.world_mut());
    KeyCode::KeyI.release(app.world_mut());
    KeyCode::Digit5.press(app.world_mut());
    KeyCode::KeyW.press(app.world_mut());
    step(&mut app, 2);
    // Option 5 with the cardinal source: DoF 1 is forward.
    assert_eq!(command_of(&app, &parts), [1.0, 0.0, 0.0, 0.0]);
}

/// The demo's keys (P spikes, R new run, the digits) are the demo's: with them the scene
/// and option follow, with the control plugin alone the same keys do nothing.
#[test]
fn the_demos_keys_work_through_its_own_plugin_and_not_the_controls() {
    for demo_keys in [true, false] {
        let (mut app, parts) = devices_app(ControlOption::CardinalButtons, demo_keys);
        let scene = app
            .world()
            .get::<adof_sim::InScene>(parts.gripper)
            .unwrap()
            .0;
        let seed = app.world().get::<adof_sim::SimScene>(scene).unwrap().seed;
        for key in [KeyCode::KeyP, KeyCode::KeyR, KeyCode::Digit4] {
            key.press(app.world_mut());
        }
        step(&mut app, 2);
        let (_, parts) = first_scene(&mut app);
        let world = app.world();
        let spikes = world.get::<adof_sim::Spikes>(scene).unwrap().0;
        let new_seed = world.get::<adof_sim::SimScene>(scene).unwrap().seed;
        let controller = world
            .get::<adof_gripper::Controller>(parts.gripper)
            .unwrap();
        let expected_option = if demo_keys {
            ControlOption::AdaptiveButtons
        } else {
            ControlOption::CardinalButtons
        };
        assert_eq!(spikes, demo_keys, "P with demo keys {demo_keys}");
        assert_eq!(
            new_seed == seed + 1,
            demo_keys,
            "R with demo keys {demo_keys}"
        );
        assert_eq!(controller.option(), expected_option);
        if demo_keys {
            let requests = world.get::<DemoRequests>(parts.gripper).unwrap();
            assert_eq!(
                *requests,
                DemoRequests::default(),
                "each request counts once"
            );
        }
    }
}

fn connect_gamepad(app: &mut App) {
    let gamepad = app.world_mut().spawn_empty().id();
    app.world_mut()
        .resource_mut::<Messages<GamepadConnectionEvent>>()
        .write(GamepadConnectionEvent {
            gamepad,
            connection: GamepadConnection::Connected {
                name: "TestController".into(),
                vendor_id: None,
                product_id: None,
            },
        });
    step(app, 2);
}

#[test]
fn gamepad_sticks_and_triggers_with_dead_zone_and_snap() {
    let (mut app, parts) = device_app(ControlOption::Gamepad);
    connect_gamepad(&mut app);
    GamepadControlAxis::LEFT_Y.set_value(app.world_mut(), 0.5);
    GamepadControlAxis::LEFT_X.set_value(app.world_mut(), 0.995);
    GamepadControlAxis::RIGHT_X.set_value(app.world_mut(), 0.005);
    step(&mut app, 2);
    let axes = app.world().get::<DeviceInput>(parts.gripper).unwrap().axes;
    assert!((axes[0] - 0.5).abs() < 1e-6, "{axes:?}");
    assert_eq!(axes[1], 1.0, "beyond 0.99 snaps to 1: {axes:?}");
    assert_eq!(axes[2], 0.0, "inside the dead zone: {axes:?}");
    let command = command_of(&app, &parts);
    assert!(
        (command[0] - 0.5).abs() < 1e-6 && command[1] == 1.0,
        "{command:?}"
    );
    GamepadControlAxis::LEFT_Y.set_value(app.world_mut(), 0.0);
    GamepadControlAxis::LEFT_X.set_value(app.world_mut(), 0.0);
    step(&mut app, 2);
    assert_eq!(command_of(&app, &parts), [0.0; 4]);
}
