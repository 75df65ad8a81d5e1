//! The snapshot of a person's device input that the controller reads.
//!
//! Device input: [`DeviceInput`], the plain snapshot of the actions a person has
//! (leafwing-input-manager) that the controller reads. Real devices fill it in
//! [`crate::ControlSystems::ReadDevices`]; simulated users and tests write it directly.

use bevy::prelude::*;
use leafwing_input_manager::prelude::*;

use crate::action::ControlAction;
use crate::option::ControlOption;
use crate::settings::ControlSettings;

/// What the user's device says this frame, independent of the device.
///
/// Held values persist until rewritten; the one-shot requests are latched until the
/// controller takes them, so none is lost or repeated when a frame runs several fixed steps.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Reflect)]
#[reflect(Component)]
pub struct DeviceInput {
    /// The eight cardinal buttons as -1, 0 or +1 per cardinal DoF (option 1).
    pub cardinal_buttons: [f32; 4],
    /// The four DoF buttons as -1, 0 or +1 per offered DoF (options 2 and 4).
    pub dof_buttons: [f32; 2],
    /// Continuous axes in [-1, 1]: forward, sideways, rotation, grasp (options 3 and 5;
    /// option 5 uses the first two as offered DoF 1 and 2).
    pub axes: [f32; 4],
    /// Advance to the next DoFs.
    pub next_dofs: bool,
    /// Return to the first DoFs.
    pub first_dofs: bool,
    /// Select this control option (an application's option keys or panel write it).
    pub select_option: Option<ControlOption>,
}

/// The gamepad's dead zone and snapping: values within `dead_zone` of 0 become 0, values
/// beyond `snap` become +-1 (the original: 0.01 and 0.99).
pub fn shape_axis(value: f32, dead_zone: f32, snap: f32) -> f32 {
    if !value.is_finite() || value.abs() < dead_zone {
        0.0
    } else if value.abs() > snap {
        value.signum()
    } else {
        value.clamp(-1.0, 1.0)
    }
}

fn pair(actions: &ActionState<ControlAction>, plus: ControlAction, minus: ControlAction) -> f32 {
    f32::from(u8::from(actions.pressed(&plus))) - f32::from(u8::from(actions.pressed(&minus)))
}

/// Copies each entity's leafwing [`ActionState`] into its [`DeviceInput`].
pub(crate) fn read_devices(
    settings: Res<ControlSettings>,
    mut devices: Query<(&ActionState<ControlAction>, &mut DeviceInput)>,
) {
    use ControlAction::*;
    let (dead_zone, snap) = (settings.gamepad.dead_zone, settings.gamepad.snap);
    for (actions, mut input) in &mut devices {
        input.cardinal_buttons = [
            pair(actions, Forward, Backward),
            pair(actions, Right, Left),
            pair(actions, TurnRight, TurnLeft),
            pair(actions, Close, Open),
        ];
        input.dof_buttons = [
            pair(actions, Dof1Plus, Dof1Minus),
            pair(actions, Dof2Plus, Dof2Minus),
        ];
        let stick = actions.axis_pair(&Stick);
        input.axes = [
            stick.y,
            stick.x,
            actions.value(&Turn),
            actions.value(&Grasp),
        ]
        .map(|v| shape_axis(v, dead_zone, snap));
        input.next_dofs |= actions.just_pressed(&NextDofs);
        input.first_dofs |= actions.just_pressed(&FirstDofs);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_and_snap() {
        assert_eq!(shape_axis(0.005, 0.01, 0.99), 0.0);
        assert_eq!(shape_axis(-0.995, 0.01, 0.99), -1.0);
        assert_eq!(shape_axis(0.5, 0.01, 0.99), 0.5);
        assert_eq!(shape_axis(f32::NAN, 0.01, 0.99), 0.0);
    }
}
