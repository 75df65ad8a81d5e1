//! The keyboard as the Jaco's 3-axis joystick, for a person at the window.
//!
//! W / S deflect axis 1, D / A axis 2, E / Q axis 3 (full deflection while held); Space
//! asks for the next mode (cardinal) or the next DoFs (adaptive), Backspace for the first.

use adof_control::{DofControlSystems, DofInput};
use bevy::prelude::*;

/// A person drives the arm from the keyboard, in `FixedUpdate` where the control reads
/// its input.
pub struct KeyboardJoystickPlugin;

impl Plugin for KeyboardJoystickPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ModeKeys>()
            .add_systems(Update, latch_mode_keys)
            .add_systems(FixedUpdate, keys_to_input.in_set(DofControlSystems::Input));
    }
}

/// The keys of each axis: towards +1, towards -1.
const AXIS_KEYS: [(KeyCode, KeyCode); 3] = [
    (KeyCode::KeyW, KeyCode::KeyS),
    (KeyCode::KeyD, KeyCode::KeyA),
    (KeyCode::KeyE, KeyCode::KeyQ),
];

/// Mode requests pressed since the last fixed step (a frame may run no fixed step, or
/// several, so a press is kept until one takes it).
#[derive(Resource, Default)]
struct ModeKeys {
    next: bool,
    first: bool,
}

fn latch_mode_keys(keys: Res<ButtonInput<KeyCode>>, mut latched: ResMut<ModeKeys>) {
    latched.next |= keys.just_pressed(KeyCode::Space);
    latched.first |= keys.just_pressed(KeyCode::Backspace);
}

fn keys_to_input(
    keys: Res<ButtonInput<KeyCode>>,
    mut latched: ResMut<ModeKeys>,
    mut inputs: Query<&mut DofInput>,
) {
    let axes: Vec<f32> = AXIS_KEYS
        .iter()
        .map(|&(up, down)| f32::from(keys.pressed(up)) - f32::from(keys.pressed(down)))
        .collect();
    for mut input in &mut inputs {
        input.axes = axes.clone();
        input.next = latched.next;
        input.first = latched.first;
    }
    *latched = ModeKeys::default();
}
