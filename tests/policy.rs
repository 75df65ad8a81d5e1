//! The task policy's choices of box and side.
//!
//! The task policy's choices of box: an attentive user (the arrow readers) gives up a
//! box pushed away on the way in for the other (nobody shoves a box into a wall chasing
//! it); the original policy (`expert`, `novice`) chases it; a box that stays put is
//! entered and grasped; an attentive user backs out of a box dragged between the fingers,
//! backs away when its gripper has kept its place for 15 s, and lines up behind a box near
//! a wall as close as the wall allows, and closes the fingers within 6 px of the grasp;
//! moving in straight (the people users), the other box behind does not pull the arrow
//! reader sideways off the line; a people user squeezes a carried box only to pull it
//! back or turn it, and sees a box still in the hand as held when the touch lets go; a
//! policy with a person's intent comes in on the person's way until it is lost.

use adof_sim::GripperState;
use adof_sim::frames::Pose2;
use adof_users::{Phase, PolicyConfig, TaskPolicy, TaskView};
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

/// Box 0 far ahead, box 1 between the open fingers.
fn box_between_the_fingers() -> GripperState {
    GripperState {
        boxes: [
            Pose2::new(Vec2::new(300.0, 100.0), 0.0),
            Pose2::new(Vec2::new(25.0, 0.0), 0.0),
        ],
        ..state(0.0)
    }
}

/// The gripper `y` px up the arena from its middle, facing right.
fn view_up(y: f32) -> TaskView {
    TaskView {
        gripper: Pose2::new(Vec2::new(0.0, y), 0.0),
        ..view()
    }
}

#[test]
fn a_box_dragged_between_the_fingers_is_backed_out_of() {
    let mut policy = TaskPolicy::new(attentive());
    // The gripper moves sideways and box 1 stays between its fingers: dragged along.
    policy.intend(&box_between_the_fingers(), &view_up(0.0));
    assert!(matches!(policy.phase(), Phase::Approach(_)));
    policy.intend(&box_between_the_fingers(), &view_up(6.0));
    assert!(
        matches!(policy.phase(), Phase::Approach(_)),
        "6 px is not yet seen"
    );
    policy.intend(&box_between_the_fingers(), &view_up(12.0));
    assert_eq!(policy.phase(), Phase::BackOff(1));
    // Backing out, the box stays behind in the world: the line-up goes on.
    let mut left = box_between_the_fingers();
    left.boxes[1].position.x = 100.0;
    policy.intend(&left, &view_up(12.0));
    assert!(matches!(policy.phase(), Phase::Approach(_)));
}

#[test]
fn a_box_between_the_fingers_that_stays_put_or_a_plain_user_is_not_backed_out_of() {
    // The gripper keeps its place: the box between its fingers is not dragged.
    let mut still = TaskPolicy::new(attentive());
    for _ in 0..20 {
        still.intend(&box_between_the_fingers(), &view());
    }
    assert!(matches!(still.phase(), Phase::Approach(_)));
    // The original policy (`expert`, `novice`) does not notice a dragged box.
    let mut plain = TaskPolicy::new(PolicyConfig::default());
    for y in [0.0, 10.0, 20.0, 30.0] {
        plain.intend(&box_between_the_fingers(), &view_up(y));
    }
    assert!(matches!(plain.phase(), Phase::Approach(_)));
}

#[test]
fn a_gripper_kept_in_place_backs_away_from_the_nearest_box_and_looks_again() {
    // Box 0 80 px ahead: 7.5 px short of its standoff, within reach of the fingers.
    let short_of_lined_up = state(80.0);
    let mut policy = TaskPolicy::new(attentive());
    for _ in 0..450 {
        policy.intend(&short_of_lined_up, &view());
    }
    assert_eq!(policy.phase(), Phase::Approach(0), "15 s in place");
    policy.intend(&short_of_lined_up, &view());
    assert_eq!(policy.phase(), Phase::BackOff(0));
    // The plain policy keeps trying.
    let mut plain = TaskPolicy::new(PolicyConfig::default());
    for _ in 0..500 {
        plain.intend(&short_of_lined_up, &view());
    }
    assert_eq!(plain.phase(), Phase::Approach(0));
}

#[test]
fn a_box_whose_graspable_side_faces_a_near_wall_is_lined_up_behind_as_the_wall_allows() {
    // The gripper against the left wall, facing right; the spiked box 0 points right
    // (graspable from the wall's side) 50 px of standoff ahead of it, box 1 delivered.
    let wall = -adof_sim::ARENA_LIMIT.x + 1.0;
    let view = TaskView {
        spikes: true,
        delivered: [false, true],
        ..view_at(wall)
    };
    let at_short_standoff = state(adof_core::scene::FINGER_OFFSET_X + 50.0);
    let mut policy = TaskPolicy::new(attentive());
    policy.intend(&at_short_standoff, &view);
    assert_eq!(policy.phase(), Phase::Enter(0), "the wall leaves 50 px");
    // The original policy waits for its full 65 px, which lie inside the wall.
    let mut plain = TaskPolicy::new(PolicyConfig::default());
    plain.intend(&at_short_standoff, &view);
    plain.intend(&at_short_standoff, &view);
    assert_eq!(plain.phase(), Phase::Approach(0));
}

#[test]
fn an_attentive_user_closes_the_fingers_once_the_box_lies_well_between_them() {
    // 5 px short of the grasp: within the line-up tolerance (6 px), not within half of it.
    let short = adof_core::scene::FINGER_OFFSET_X + 5.0;
    let moved_in = view_at(LINED_UP - short);
    let mut attentive_user = TaskPolicy::new(attentive());
    let mut plain = TaskPolicy::new(PolicyConfig::default());
    for policy in [&mut attentive_user, &mut plain] {
        policy.intend(&state(LINED_UP), &view());
        assert_eq!(policy.phase(), Phase::Enter(0));
        policy.intend(&state(short), &moved_in);
    }
    assert_eq!(attentive_user.phase(), Phase::Grasp(0));
    assert_eq!(
        plain.phase(),
        Phase::Enter(0),
        "the original policy moves in to 3 px"
    );
}

/// Box 0 lined up 83 px ahead, spike away; box 1 behind the gripper's side with its spike
/// reaching forward past the gripper's back (a people run's layout, GmP, where the arrow
/// reader moving in drifted sideways and lined up again for 300 s).
fn beside_a_spike() -> (GripperState, TaskView) {
    let state = GripperState {
        command: [0.0; 4],
        target: Vec2::new(150.0, 100.0),
        boxes: [
            Pose2::new(Vec2::new(83.4, 0.0), -0.01),
            Pose2::new(Vec2::new(-29.6, 66.8), 0.09),
        ],
        fingers: 0.0,
    };
    let view = TaskView {
        spikes: true,
        ..view()
    };
    (state, view)
}

/// The policy lined up and moving in to box 0 of [`beside_a_spike`] (the phase's goal
/// read with box 1 where it lies).
fn moving_in(straight_way_in: bool) -> (TaskPolicy, GripperState, TaskView) {
    let (state, view) = beside_a_spike();
    let mut policy = TaskPolicy::new(PolicyConfig {
        straight_way_in,
        ..attentive()
    });
    // Lined up with box 1 out of the way (so box 0 is the one taken); the goal is then
    // read with box 1 where it lies.
    let mut far = state;
    far.boxes[1].position.y = 400.0;
    policy.intend(&far, &view);
    assert_eq!(policy.phase(), Phase::Enter(0));
    (policy, state, view)
}

#[test]
fn moving_in_straight_the_other_box_behind_does_not_pull_the_reader_sideways() {
    use adof_users::preview::gain;
    let forward = [1.0, 0.0, 0.0, 0.0];
    let sideways = [[0.0, 1.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
    let best_sideways = |policy: &TaskPolicy, state: &GripperState, view: &TaskView| {
        let goal = policy.goal(state, view).unwrap();
        let side = sideways.map(|c| gain(&goal, 0.0, c).rate());
        (gain(&goal, 0.0, forward).rate(), side[0].max(side[1]))
    };
    // The presets' cost counts the spike's clearance: sliding out of it pays better than
    // moving in (77 against 60 px/s), the drift that ends in lining up again.
    let (policy, state, view) = moving_in(false);
    assert!(!policy.goal(&state, &view).unwrap().obstacles.is_empty());
    let (ahead, aside) = best_sideways(&policy, &state, &view);
    // The people users' straight way in: the other box is no obstacle, forward is best.
    let (policy, state, view) = moving_in(true);
    assert!(policy.goal(&state, &view).unwrap().obstacles.is_empty());
    let (straight_ahead, straight_aside) = best_sideways(&policy, &state, &view);
    assert!(
        straight_ahead > 2.0 * straight_aside,
        "forward {straight_ahead} against sideways {straight_aside}"
    );
    assert!(
        aside > ahead,
        "with the clearance counted, sideways {aside} against forward {ahead}"
    );
}

/// A policy carrying box 0 (closed on at the grasp point) towards a goal at `goal`.
fn carrying(config: PolicyConfig, goal: Vec2) -> (TaskPolicy, GripperState, TaskView) {
    let mut policy = TaskPolicy::new(config);
    let at_grasp = adof_core::scene::FINGER_OFFSET_X + 1.0;
    policy.intend(&state(LINED_UP), &view());
    policy.intend(&state(at_grasp), &view_at(LINED_UP - at_grasp));
    assert_eq!(policy.phase(), Phase::Grasp(0));
    let held = TaskView {
        held: [true, false],
        finger_gap_px: 35.0,
        ..view_at(LINED_UP - at_grasp)
    };
    let carried = GripperState {
        target: goal,
        ..state(at_grasp)
    };
    policy.intend(&carried, &held);
    assert_eq!(policy.phase(), Phase::Carry(0));
    (policy, carried, held)
}

fn holding_without_squeezing() -> PolicyConfig {
    PolicyConfig {
        holds_without_squeezing: true,
        ..attentive()
    }
}

#[test]
fn a_people_user_squeezes_a_carried_box_only_to_pull_or_turn_it() {
    let ahead = Vec2::new(200.0, 0.0);
    let behind = Vec2::new(-60.0, 0.0);
    for (config, pushing_squeeze) in [(holding_without_squeezing(), 0.0), (attentive(), 0.3)] {
        let (mut policy, state, view) = carrying(config, ahead);
        let pushing = policy.intend(&state, &view);
        assert!(pushing[0] > 0.5, "{pushing:?}");
        assert_eq!(pushing[3], pushing_squeeze, "{config:?}");
        let (mut policy, state, view) = carrying(config, behind);
        let pulling = policy.intend(&state, &view);
        assert!(pulling[0] < adof_users::PULLS_BACK_BELOW, "{pulling:?}");
        assert_eq!(pulling[3], 0.3, "pulled back, the fingers must grip");
        // A goal off to the side: the carry turns, and a turned box slides out unless
        // gripped.
        let (mut policy, state, view) = carrying(config, Vec2::new(0.0, 200.0));
        let turning = policy.intend(&state, &view);
        assert!(turning[2].abs() > adof_users::TURNS_ABOVE, "{turning:?}");
        assert_eq!(turning[3], 0.3, "turned, the fingers must grip");
    }
    assert!(adof_users::drags_the_box(&[-0.5, 0.0, 0.0, 0.0]));
    assert!(adof_users::drags_the_box(&[0.5, 0.0, -0.5, 0.0]));
    assert!(!adof_users::drags_the_box(&[0.5, 0.9, 0.05, 0.0]));
}

#[test]
fn a_people_user_sees_a_box_still_in_the_hand_as_held_when_the_touch_lets_go() {
    let goal = Vec2::new(200.0, 0.0);
    for (config, next) in [
        (holding_without_squeezing(), Phase::Carry(0)),
        (attentive(), Phase::Approach(0)),
    ] {
        let (mut policy, state, view) = carrying(config, goal);
        // The fingers stand closed on the 20 px box (a pixel off it): the touch is gone.
        let loose = TaskView {
            held: [false, false],
            finger_gap_px: 36.0,
            ..view
        };
        policy.intend(&state, &loose);
        assert_eq!(policy.phase(), next, "{config:?}");
    }
    // Slid out past IN_HAND_PX, or the fingers opened: it is lined up for anew.
    for (offset, gap) in [(adof_users::IN_HAND_PX + 1.0, 36.0), (0.0, 50.0)] {
        let (mut policy, state, view) = carrying(holding_without_squeezing(), goal);
        let moved = GripperState {
            boxes: [
                Pose2::new(state.boxes[0].position + Vec2::new(offset, 0.0), 0.0),
                state.boxes[1],
            ],
            ..state
        };
        let loose = TaskView {
            held: [false, false],
            finger_gap_px: gap,
            ..view
        };
        policy.intend(&moved, &loose);
        assert_eq!(
            policy.phase(),
            Phase::Approach(0),
            "{offset} px out, gap {gap}"
        );
    }
}

#[test]
fn a_policy_with_a_persons_intent_comes_in_as_the_person_until_the_way_is_lost() {
    let runs = adof_users::person_runs(&crate::common::fixture("square")).unwrap();
    let (run, b) = runs
        .iter()
        .find_map(|run| {
            let b = (0..2).find(|&b| run.intent.grasps[b].is_some_and(|g| g.way_in.is_some()));
            b.map(|b| (run, b))
        })
        .expect("a fixture run in which the person came in to a box");
    let following = TaskPolicy::new(PolicyConfig::default()).with_intent(run.intent.clone());
    assert!(following.comes_in_as_the_person(b));
    assert!(!following.persons_way_lost(b));
    // Without the person's intent the way in is the policy's own, straight behind.
    let own = TaskPolicy::new(PolicyConfig::default());
    assert!(!own.comes_in_as_the_person(b));
    assert!(!own.persons_way_lost(b));
}
