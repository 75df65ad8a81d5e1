//! The line a gripper keeps while it moves in to a box.
//!
//! Moving in, the policy counts the gripper knocked off its line once the grasp lies more
//! than [`OFF_LINE_PX`] to its side or [`OFF_LINE_RAD`] off its heading, and lines up
//! again. A user who knows this ([`crate::PolicyConfig::stays_on_the_line`]) reads the
//! arrows with a [`WayIn`]: a press counts only up to where it would leave the line.

use adof_core::scene::FINGER_SIZE;
use adof_sim::frames::Pose2;

/// Sideways offset of the grasp past which moving in starts again from the standoff, px.
pub const OFF_LINE_PX: f32 = FINGER_SIZE[1];

/// Heading error past which moving in starts again from the standoff, rad.
pub const OFF_LINE_RAD: f32 = 0.3;

/// Share of the limits a person keeps inside: nobody steers to the very edge.
pub const KEPT_INSIDE: f32 = 0.8;

/// The line to a grasp, as a reader of the arrows keeps to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WayIn {
    /// The grasp pose, in the gripper frame now.
    pub grasp: Pose2,
}

impl WayIn {
    /// How far off the line the gripper at `pose` (its frame now) is, as a share of the
    /// kept limits: above 1 it has left the line.
    pub fn off_line(&self, pose: Pose2) -> f32 {
        let grasp = pose.relative(&self.grasp);
        let sideways = grasp.position.y.abs() / (KEPT_INSIDE * OFF_LINE_PX);
        let heading = grasp.angle.abs() / (KEPT_INSIDE * OFF_LINE_RAD);
        sideways.max(heading)
    }

    /// Whether the policy counts a gripper whose grasp lies at `grasp` (its own frame)
    /// knocked off the line.
    pub fn knocked_off(grasp: Pose2) -> bool {
        grasp.position.y.abs() > OFF_LINE_PX || grasp.angle.abs() > OFF_LINE_RAD
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::math::Vec2;

    #[test]
    fn off_line_measures_the_kept_share_of_either_limit() {
        let way = WayIn {
            grasp: Pose2::new(Vec2::new(60.0, 0.0), 0.0),
        };
        assert!(way.off_line(Pose2::default()) < 1e-6);
        let aside = Pose2::new(Vec2::new(20.0, -KEPT_INSIDE * OFF_LINE_PX), 0.0);
        assert!((way.off_line(aside) - 1.0).abs() < 1e-4);
        // Turned at the grasp itself (away from it, turning also moves the grasp aside).
        let turned = Pose2::new(Vec2::new(60.0, 0.0), 0.5 * KEPT_INSIDE * OFF_LINE_RAD);
        assert!((way.off_line(turned) - 0.5).abs() < 1e-4);
        assert!(WayIn::knocked_off(Pose2::new(Vec2::ZERO, -0.31)));
        assert!(!WayIn::knocked_off(Pose2::new(Vec2::new(50.0, 14.0), 0.29)));
    }
}
