//! The cardinal DoF sets of the 2D gripper and the Kinova Jaco.
//!
//! The cardinal DoF sets of the paper: the 4-DoF planar gripper of the 2D study and the
//! 7-DoF Kinova Jaco with its 3-axis joystick modes (Figure 3).

use crate::{CompleteDofSet, ModeSet};

/// Names of the planar gripper's DoFs, in command order.
pub const PLANAR_GRIPPER_DOFS: [&str; 4] = ["forward", "sideways", "rotation", "grasp"];

/// Names of the Kinova Jaco's Cartesian DoFs, in the order of its joystick modes.
pub const KINOVA_JACO_DOFS: [&str; 7] = ["x", "y", "z", "roll", "pitch", "yaw", "fingers"];

/// Names of the Kinova Jaco's joystick modes, in cycling order.
pub const KINOVA_JACO_MODE_NAMES: [&str; 3] = ["translation", "wrist", "finger"];

/// Axes of the Jaco's joystick: deflect forward/back, left/right, twist.
pub const KINOVA_JACO_JOYSTICK_AXES: usize = 3;

/// The 2D gripper's cardinal set: forward, sideways, rotation, grasp.
pub fn planar_gripper() -> CompleteDofSet {
    CompleteDofSet::identity(PLANAR_GRIPPER_DOFS.len())
}

/// The 2D study's standard control: 4 buttons (2 DoFs) over the pairs (forward, sideways)
/// and (rotation, grasp).
pub fn planar_gripper_pairs() -> ModeSet {
    ModeSet::new(&planar_gripper(), 2)
}

/// The Kinova Jaco's cardinal modes on its 3-axis joystick: translation (x, y, z), wrist
/// (roll, pitch, yaw) and finger (fingers on the first axis, the other two idle).
pub fn kinova_jaco_modes() -> ModeSet {
    ModeSet::new(
        &CompleteDofSet::identity(KINOVA_JACO_DOFS.len()),
        KINOVA_JACO_JOYSTICK_AXES,
    )
}
