//! The offered DoFs drawn as arrows of the gripper's future poses.
//!
//! The offered DoFs as arrows (the paper's Figure 2): each DoF is drawn as the gripper's
//! future pose when following it, two poly-lines from the gripper's ends ending in arrow
//! heads; its grasp part as a short arrow on each finger. DoF 1 dark blue, DoF 2 light blue.

use adof_gripper::DofControl;
use adof_sim::constants::{FINGER_OFFSET_X, FINGER_TRAVEL, GRIPPER_SIZE};
use adof_sim::frames::Pose2;
use adof_sim::{Gripper, GripperCommand};
use bevy::prelude::*;

/// Pose updates per arrow; each advances by a fifth of a second of the DoF's motion.
pub const ARROW_STEPS: usize = 10;

/// Colours of the first and second offered DoF.
pub const DOF_COLORS: [Color; 2] = [Color::srgb(0.0, 0.1, 0.55), Color::srgb(0.35, 0.65, 1.0)];

const SUBSTEP_S: f32 = 0.2;
const GRASP_ARROW_PX: f32 = 15.0;

/// The two poly-lines (from the gripper's +y and -y ends) traced by following `dof` (a
/// command-space 4-vector) from `pose`: 11 points each, the first at the gripper.
pub fn dof_arrow_paths(pose: Pose2, dof: [f32; 4]) -> [Vec<Vec2>; 2] {
    let command = GripperCommand(dof);
    let ends = [1.0, -1.0].map(|side| Vec2::new(0.0, side * GRIPPER_SIZE[1] / 2.0));
    let mut paths = [
        vec![pose.transform_point(ends[0])],
        vec![pose.transform_point(ends[1])],
    ];
    let mut running = pose;
    for _ in 0..ARROW_STEPS {
        let velocity = command.world_velocity(&running);
        running.position += velocity.linear * SUBSTEP_S;
        running.angle += velocity.angular * SUBSTEP_S;
        for (path, end) in paths.iter_mut().zip(ends) {
            path.push(running.transform_point(end));
        }
    }
    paths
}

/// Start and end of the grasp arrow on each finger (closing points inwards), if the DoF
/// moves the fingers.
pub fn grasp_arrows(pose: Pose2, dof: [f32; 4]) -> Option<[(Vec2, Vec2); 2]> {
    let grasp = GripperCommand(dof).sanitized()[3];
    (grasp.abs() > 1e-3).then(|| {
        [1.0f32, -1.0].map(|side| {
            let finger = Vec2::new(FINGER_OFFSET_X, side * FINGER_TRAVEL[1]);
            let tip = finger - Vec2::new(0.0, side * grasp * GRASP_ARROW_PX);
            (pose.transform_point(finger), pose.transform_point(tip))
        })
    })
}

pub(crate) fn draw_dof_arrows(
    grippers: Query<(&Transform, &DofControl), With<Gripper>>,
    mut gizmos: Gizmos,
) {
    for (transform, control) in &grippers {
        let pose = Pose2::from_transform(transform);
        let offered = control.offered();
        for (axis, color) in DOF_COLORS.iter().enumerate().take(offered.input_dofs()) {
            let Some(column) = offered.column(axis) else {
                continue;
            };
            let dof: [f32; 4] =
                std::array::from_fn(|i| column.get(i).copied().unwrap_or(0.0) as f32);
            for path in dof_arrow_paths(pose, dof) {
                let (Some(&before), Some(&tip)) =
                    (path.get(path.len().saturating_sub(2)), path.last())
                else {
                    continue;
                };
                if before.distance(tip) > 0.5 {
                    gizmos.linestrip_2d(path.iter().copied(), *color);
                    gizmos.arrow_2d(before, tip, *color).with_tip_length(8.0);
                }
            }
            for (start, end) in grasp_arrows(pose, dof).into_iter().flatten() {
                gizmos.arrow_2d(start, end, *color).with_tip_length(5.0);
            }
        }
    }
}
