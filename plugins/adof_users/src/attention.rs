//! What an attentive user notices besides the task's steps.
//!
//! What an attentive user (the arrow readers' task policy) notices besides the task's
//! steps: a box dragged along between the fingers, a gripper that has stayed in place with
//! no input helping, a standoff the walls leave too little room for, and a box between the
//! fingers well enough to close them on.

use adof_sim::GripperState;
use adof_sim::frames::wrap_angle;

use crate::navigate::{between_fingers, grasp_pose, inside_arena, to_world};
use crate::policy::{Phase, TaskPolicy, TaskView};

/// How far a box between the fingers may move along with the gripper before the user
/// sees it dragged, px.
const DRAGGED_PX: f32 = 10.0;

/// How far the gripper may move, px and rad, and still count as kept in place.
const STILL_PX: f32 = 5.0;
/// See [`STILL_PX`].
const STILL_RAD: f32 = 0.1;

/// Steps the gripper may keep in place, no offered input helping, before the user backs
/// away from the nearest box and looks again.
const STUCK_STEPS: u32 = 450;

/// The shortest standoff an attentive user lines up at when the walls leave no room for
/// the full one, px: the open finger tips still clear the larger box, so moving in from
/// there turns nothing.
const SHORTEST_STANDOFF_PX: f32 = 35.0;

impl TaskPolicy {
    /// How close to the grasp pose the gripper moves in before the fingers close, px: for
    /// an attentive user the line-up tolerance (6 px; the box then lies well between the
    /// fingers, which centre it as they close: 15-20 px of room each side), for the
    /// original policy half of it.
    pub(crate) fn grasp_tolerance_px(&self) -> f32 {
        if self.config.attentive {
            self.config.line_up_px
        } else {
            self.config.line_up_px / 2.0
        }
    }

    /// A box between the fingers that moves along with the gripper while it lines up (any
    /// box) or moves in (the other box) is being dragged: the user backs straight out of
    /// it first. A box the gripper only passes by, which stays where it is, is left alone.
    pub(crate) fn leave_a_dragged_box(&mut self, state: &GripperState, view: &TaskView) {
        for k in 0..2 {
            let watched = match self.phase {
                Phase::Approach(_) => true,
                Phase::Enter(b) => k != b,
                _ => false,
            };
            if !watched || !between_fingers(state, k, view.finger_gap_px) {
                self.caught_at[k] = None;
                continue;
            }
            let at = to_world(view.gripper, state.boxes[k].position);
            if self.caught_at[k].get_or_insert(at).distance(at) > DRAGGED_PX {
                self.caught_at[k] = None;
                self.enter(Phase::BackOff(k));
                return;
            }
        }
    }

    /// A gripper kept in place for [`STUCK_STEPS`] before its box is held (no offered input
    /// helps: a hollow between two boxes, a box against a wall) backs away from the
    /// nearest box, so that the user looks again from elsewhere.
    pub(crate) fn back_away_when_stuck(&mut self, state: &GripperState, view: &TaskView) {
        let (at, steps) = &mut self.still;
        let moved = at.position.distance(view.gripper.position) > STILL_PX
            || wrap_angle(at.angle - view.gripper.angle).abs() > STILL_RAD;
        if moved {
            self.still = (view.gripper, 0);
            return;
        }
        *steps += 1;
        let lining_up = matches!(self.phase, Phase::Approach(_) | Phase::Enter(_));
        if lining_up && *steps > STUCK_STEPS {
            self.still.1 = 0;
            let distance = |k: usize| state.boxes[k].position.length();
            let nearest = if distance(0) < distance(1) { 0 } else { 1 };
            self.enter(Phase::BackOff(nearest));
        }
    }

    /// How far behind the grasp of box `b` at `heading` the gripper lines up: the
    /// configured standoff, or for an attentive user whose standoff lies outside the
    /// arena the longest that fits, down to [`SHORTEST_STANDOFF_PX`] (a box near a wall
    /// whose graspable side faces it is lined up behind, not given up).
    pub(crate) fn standoff_px(
        &self,
        state: &GripperState,
        view: &TaskView,
        b: usize,
        heading: f32,
    ) -> f32 {
        let full = self.config.standoff_px;
        if !self.config.attentive {
            return full;
        }
        let fits = |behind: f32| {
            let at = grasp_pose(state, b, heading, behind).position;
            inside_arena(to_world(view.gripper, at), 0.0)
        };
        (0..)
            .map(|k| full - 5.0 * k as f32)
            .take_while(|&behind| behind >= SHORTEST_STANDOFF_PX)
            .find(|&behind| fits(behind))
            .unwrap_or(full)
    }
}
