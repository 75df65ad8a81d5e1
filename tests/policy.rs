//! The task policy's choices of box: an attentive user (the arrow readers) gives up a
//! box pushed away on the way in for the other (nobody shoves a box into a wall chasing
//! it); the original policy (`expert`, `novice`) chases it; a box that stays put is
//! entered and grasped.

use adof_eval::{Phase, PolicyConfig, TaskPolicy, TaskView};
use adof_sim::GripperState;
use adof_sim::frames::Pose2;
use bevy::math::Vec2;

/// The gripper `x` px right of the arena's middle, facing right, fingers open, no spikes.
fn view_at(x: f32) -> TaskView {
    TaskView {
        finger_gap_px: 75.0,
        gripper: Pose2::new(Vec2::new(x, 0.0), 0.0),
        ..TaskView::default()
    }
}

fn view() -> TaskView {
    view_at(0.0)
}

/// Box 0 at `ahead` px straight ahead (its standoff where the gripper is when `ahead` is
/// the grasp distance plus the standoff), box 1 200 px to the side.
fn state(ahead: f32) -> GripperState {
    GripperState {
        command: [0.0; 4],
        target: Vec2::new(-200.0, 0.0),
        boxes: [
            Pose2::new(Vec2::new(ahead, 0.0), 0.0),
            Pose2::new(Vec2::new(0.0, 200.0), 0.0),
        ],
        fingers: 0.0,
    }
}

/// The grasp point plus the default standoff: box 0 lined up.
const LINED_UP: f32 = adof_core::scene::FINGER_OFFSET_X + 65.0;

fn attentive() -> PolicyConfig {
    PolicyConfig {
        attentive: true,
        ..PolicyConfig::default()
    }
}

#[test]
fn a_box_pushed_away_on_the_way_in_is_given_up_for_the_other() {
    let mut policy = TaskPolicy::new(attentive());
    policy.intend(&state(LINED_UP), &view());
    assert_eq!(policy.phase(), Phase::Enter(0), "lined up behind box 0");
    // Moving in, the box goes off ahead by 30 px: pushed.
    policy.intend(&state(LINED_UP + 30.0), &view());
    assert_eq!(policy.phase(), Phase::Approach(0));
    policy.intend(&state(LINED_UP + 30.0), &view());
    assert_eq!(
        policy.phase(),
        Phase::Approach(1),
        "the other box is taken now"
    );
}

#[test]
fn a_box_that_stays_put_is_entered_and_grasped() {
    let mut policy = TaskPolicy::new(attentive());
    policy.intend(&state(LINED_UP), &view());
    // Moving in by 40 px: the box stays where it was, 40 px closer in the gripper frame.
    policy.intend(&state(LINED_UP - 40.0), &view_at(40.0));
    assert_eq!(policy.phase(), Phase::Enter(0));
    let grasp = adof_core::scene::FINGER_OFFSET_X + 1.0;
    policy.intend(&state(grasp), &view_at(LINED_UP - grasp));
    assert_eq!(policy.phase(), Phase::Grasp(0));
}
