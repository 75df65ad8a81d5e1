//! Where a held box goes: its drop point, and the aim on the way there.
//!
//! Both boxes must lie within the delivery radius of the goal at once, so the first goes a
//! little past the goal and the second beside it; with
//! [`adof_sim::Completion::BothAtOnce`] the second comes in from beyond its drop point,
//! facing the first. A policy following a person lets a box go where the person did.

use adof_sim::Completion;
use adof_sim::GripperState;
use adof_sim::frames::Pose2;
use bevy::math::Vec2;

use crate::policy::{GRASP_POINT, TaskPolicy, TaskView};

/// How far beyond its drop point the second box is brought before it moves in, px.
const BEYOND_PX: f32 = 70.0;

impl TaskPolicy {
    /// Where box `b` goes: both boxes must lie within the delivery radius of the goal at
    /// once, so the first goes a little past the goal (seen from the gripper), and the
    /// second on the other side of the goal, far enough from the first that the finger
    /// tips (15 px past the held box's centre) stay clear of it.
    /// A policy following a person lets the box go where the person did.
    pub(crate) fn drop_point(&self, state: &GripperState, view: &TaskView, b: usize) -> Vec2 {
        const FIRST_PAST_PX: f32 = 10.0;
        const SPACING_PX: f32 = 36.0;
        const SECOND_WITHIN_PX: f32 = 20.0;
        let other = state.boxes[1 - b].position;
        if !Self::placing_beside(view, b) {
            if let Some(drop) = self.person_drop(state, view, b) {
                return drop;
            }
            return state.target + state.target.normalize_or(Vec2::X) * FIRST_PAST_PX;
        }
        let away = (state.target - other).normalize_or(Vec2::X);
        let spaced = other + away * SPACING_PX;
        state.target + (spaced - state.target).clamp_length_max(SECOND_WITHIN_PX)
    }

    /// Where the held box `b` is carried to and the gripper's heading on the way
    /// (relative): to its drop point facing the goal (the box rides ahead of the
    /// gripper; straight on once the goal is near), or, when it goes beside the delivered
    /// box, to a point beyond the drop point facing the other box.
    pub(crate) fn carry_aim(&self, state: &GripperState, view: &TaskView, b: usize) -> Pose2 {
        let drop = self.drop_point(state, view, b);
        if Self::placing_beside(view, b) {
            let away = (state.target - state.boxes[1 - b].position).normalize_or(Vec2::X);
            return Pose2::new(drop + away * BEYOND_PX, (-away).to_angle());
        }
        let turn = if state.target.length() > 2.0 * GRASP_POINT.x {
            state.target.y.atan2(state.target.x)
        } else {
            0.0
        };
        Pose2::new(drop, turn)
    }

    /// Whether box `b` must be placed beside the other, already delivered, box.
    pub(crate) fn placing_beside(view: &TaskView, b: usize) -> bool {
        view.completion == Completion::BothAtOnce && view.delivered[1 - b]
    }
}
