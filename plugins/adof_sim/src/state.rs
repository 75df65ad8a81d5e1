//! What a learner or a recorder sees of the gripper each step.
//!
//! [`GripperState`]: what a learner or a recorder sees each step, in the dataset's format
//! (the last command, the goal and box poses relative to the gripper), the fingers'
//! closure, and the 8 polar features of the original's small model.

use adof_data::fingers::closure_at;
use adof_data::reference_data::ReferenceRow;
use bevy::prelude::*;

use crate::frames::{Pose2, mirror};

/// The gripper-relative state of a scene, updated after every physics step. Positions in
/// pixels and angles in radians in the dataset's gripper frame (+x towards the fingers,
/// +y sideways as recorded, positive angles towards +y).
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Reflect)]
#[reflect(Component)]
pub struct GripperState {
    /// The command given during the last step.
    pub command: [f32; 4],
    /// Goal position relative to the gripper.
    pub target: Vec2,
    /// Small and large box poses relative to the gripper.
    pub boxes: [Pose2; 2],
    /// How far the fingers are closed, 0 (open) to 1 (closed) (`finger_closure`).
    pub fingers: f32,
}

impl GripperState {
    /// The state from world poses (gripper, goal position, boxes) and a command.
    pub fn from_world(command: [f32; 4], gripper: Pose2, goal: Vec2, boxes: [Pose2; 2]) -> Self {
        Self {
            command,
            target: mirror(gripper.relative(&Pose2::new(goal, gripper.angle))).position,
            boxes: boxes.map(|b| mirror(gripper.relative(&b))),
            fingers: 0.0,
        }
    }

    /// The state with the fingers' closure measured from their poses.
    pub fn with_fingers(self, gripper: Pose2, fingers: [Pose2; 2]) -> Self {
        Self {
            fingers: finger_closure(gripper, fingers),
            ..self
        }
    }

    /// The 12 numbers of the reference format, in column order.
    pub fn to_row(&self) -> [f32; 12] {
        let [a, b] = self.boxes;
        let [c0, c1, c2, c3] = self.command;
        [
            c0,
            c1,
            c2,
            c3,
            self.target.x,
            self.target.y,
            a.position.x,
            a.position.y,
            a.angle,
            b.position.x,
            b.position.y,
            b.angle,
        ]
    }

    /// As a [`ReferenceRow`] (for recording and comparison with the data).
    pub fn to_reference_row(&self) -> ReferenceRow {
        ReferenceRow {
            fingers: f64::from(self.fingers),
            ..ReferenceRow::from_array(self.to_row().map(f64::from))
        }
    }

    /// The original's 8 features: 10 / distance and bearing / pi of the goal and each box,
    /// then each box's relative rotation / pi. Distances below 1 px count as 1 px.
    pub fn polar_features(&self) -> [f32; 8] {
        self.to_reference_row().polar_features().map(|v| v as f32)
    }
}

/// The fingers' mean closure ([`closure_at`] of each finger's distance from the
/// gripper's centre line).
pub fn finger_closure(gripper: Pose2, fingers: [Pose2; 2]) -> f32 {
    let closure = |finger: Pose2| closure_at(f64::from(gripper.relative(&finger).position.y.abs()));
    ((closure(fingers[0]) + closure(fingers[1])) / 2.0) as f32
}
