//! What a person does on keyboard or gamepad to drive the gripper.
//!
//! [`ControlAction`]: what a person does with keyboard or gamepad to drive the gripper, as
//! leafwing-input-manager actions (bound in the settings, read into `DeviceInput`). An
//! application's own keys (restart, HUD, ...) are its own action set.

use bevy::prelude::*;
use leafwing_input_manager::prelude::*;
use serde::{Deserialize, Serialize};

/// What a user does with keyboard or gamepad to drive the gripper.
#[derive(
    Actionlike,
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Reflect,
    Serialize,
    Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ControlAction {
    /// Cardinal: forward (option 1).
    Forward,
    /// Cardinal: backward.
    Backward,
    /// Cardinal: sideways towards the gripper's right (+y of the data).
    Right,
    /// Cardinal: sideways towards the gripper's left.
    Left,
    /// Cardinal: turn right (clockwise on screen, positive rotation).
    TurnRight,
    /// Cardinal: turn left.
    TurnLeft,
    /// Cardinal: close the fingers.
    Close,
    /// Cardinal: open the fingers.
    Open,
    /// First offered DoF, positive (W).
    Dof1Plus,
    /// First offered DoF, negative (S).
    Dof1Minus,
    /// Second offered DoF, positive (D).
    Dof2Plus,
    /// Second offered DoF, negative (A).
    Dof2Minus,
    /// Advance to the next DoFs (E).
    NextDofs,
    /// Back to the first DoFs (Q).
    FirstDofs,
    /// Gamepad left stick: forward (y) and sideways (x); the adaptive stick.
    #[actionlike(DualAxis)]
    Stick,
    /// Gamepad right stick x: rotation.
    #[actionlike(Axis)]
    Turn,
    /// Gamepad triggers: right closes, left opens.
    #[actionlike(Axis)]
    Grasp,
}
