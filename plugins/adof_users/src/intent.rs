//! The task policy's choices taken from a person's run where it has them.
//!
//! A policy with a person's [`Intent`] ([`TaskPolicy::with_intent`]) takes the boxes in
//! the person's order, grasps each from the person's heading towards it, lines up where
//! the person stood [`adof_data::grasp_approach::LOOK_BACK_PX`] out (so it comes in at
//! the person's angle, not squarely) and lets each box go where the person did. Where the
//! run has no such pose (a box the person never held) the policy chooses as it always does.

use std::sync::Arc;

use adof_sim::GripperState;
use adof_sim::frames::{Pose2, wrap_angle};
use bevy::math::Vec2;

use crate::navigate::{grasp_pose, to_gripper, to_world};
use crate::people::{GraspPoses, Intent};
use crate::policy::{Phase, TaskPolicy, TaskView};

/// How far beyond the person's standoff the gripper may drift while moving in before it
/// lines up again, px.
const WAY_IN_SLACK_PX: f32 = 30.0;

/// Steps a user lines up at the person's standoff before it takes its own way, 20 s.
const APPROACH_PATIENCE_STEPS: u32 = 600;

/// Ways in on the person's way a user that keeps it
/// ([`crate::PolicyConfig::keeps_the_persons_way`]) tries for a box before it takes its
/// own: a person tries a way a few times before changing it.
pub const PERSONS_WAY_TRIES: u8 = 3;

impl TaskPolicy {
    /// This policy taking its choices from `intent` where the run has them.
    pub fn with_intent(mut self, intent: Arc<Intent>) -> Self {
        self.intent = Some(intent);
        self
    }

    /// The person's intent, if the policy follows one.
    pub fn intent(&self) -> Option<&Arc<Intent>> {
        self.intent.as_ref()
    }

    /// Whether the person's way to box `b` was tried and lost (the box pushed off, a grasp
    /// that failed, the person's standoff not reached): the policy takes its own then.
    pub fn persons_way_lost(&self, b: usize) -> bool {
        self.persons_way_lost[b]
    }

    /// The person's grasp of box `b`, if the policy follows a person who held it and the
    /// person's way to it is not lost.
    fn person_grasp(&self, b: usize) -> Option<GraspPoses> {
        let grasp = self.intent.as_ref().and_then(|intent| intent.grasps[b]);
        grasp.filter(|_| !self.persons_way_lost[b])
    }

    /// Before the policy moves to `next`: a box lined up for again after moving in,
    /// grasping or carrying it (pushed off, a failed grasp, a lost box) loses the person's
    /// way to it; a policy that keeps the person's way loses it after moving in only at
    /// the [`PERSONS_WAY_TRIES`]-th time.
    pub(crate) fn note_a_lost_way(&mut self, next: Phase) {
        let again = match (self.phase, next) {
            (
                Phase::Enter(a) | Phase::Grasp(a) | Phase::Carry(a) | Phase::PlaceIn(a),
                Phase::Approach(b),
            ) => a == b,
            _ => false,
        };
        if let (Phase::Approach(b), true) = (next, again) {
            if self.person_grasp(b).is_none() {
                return;
            }
            if self.config.keeps_the_persons_way && matches!(self.phase, Phase::Enter(_)) {
                self.persons_way_tries[b] += 1;
                if self.persons_way_tries[b] < PERSONS_WAY_TRIES {
                    return;
                }
            }
            self.persons_way_lost[b] = true;
        }
    }

    /// Lining up for box `b`: the person's standoff not reached in
    /// [`APPROACH_PATIENCE_STEPS`] (no way there, or none the DoFs give) loses the
    /// person's way to it, and the policy lines up its own way.
    pub(crate) fn keep_patience_with_the_persons_way(&mut self, b: usize) {
        if self.steps_in_phase > APPROACH_PATIENCE_STEPS && self.person_grasp(b).is_some() {
            self.persons_way_lost[b] = true;
            self.steps_in_phase = 0;
        }
    }

    /// The first undelivered box in the person's order, if the person held one.
    pub(crate) fn person_next_box(&self, view: &TaskView) -> Option<usize> {
        let intent = self.intent.as_ref()?;
        intent
            .box_order
            .iter()
            .copied()
            .find(|&b| !view.delivered[b])
    }

    /// The heading (relative) the person grasped box `b` from, if it did.
    pub(crate) fn person_heading(&self, state: &GripperState, b: usize) -> Option<f32> {
        let grasp = self.person_grasp(b)?;
        Some(wrap_angle(state.boxes[b].angle + grasp.close.angle))
    }

    /// Whether the way in to box `b` is the person's (not straight behind the grasp): the
    /// person held it, with a way in, and the person's way to it is not lost.
    pub fn comes_in_as_the_person(&self, b: usize) -> bool {
        self.person_grasp(b).is_some_and(|g| g.way_in.is_some())
    }

    /// Where the gripper lines up before moving in to box `b` at `heading` (relative):
    /// the person's pose towards the box on its way in, or the standoff straight behind
    /// the grasp.
    pub(crate) fn standoff_pose(
        &self,
        state: &GripperState,
        view: &TaskView,
        b: usize,
        heading: f32,
    ) -> Pose2 {
        let box_now = state.boxes[b];
        match self.person_grasp(b).and_then(|g| g.way_in) {
            Some(way_in) => Pose2::new(
                box_now.transform_point(way_in.position),
                wrap_angle(box_now.angle + way_in.angle),
            ),
            None => grasp_pose(state, b, heading, self.standoff_px(state, view, b, heading)),
        }
    }

    /// What a gripper moving in to box `b` aims at, given the `grasp` pose (relative): the
    /// grasp itself, or with [`crate::PolicyConfig::turns_on_the_way_in`] on the person's
    /// way its position at a heading between the grasp's and the person's where the way
    /// in began, the person's by the share of that way still to go (so the gripper holds
    /// the person's angle as it starts and turns as it moves in).
    pub fn moving_in_target(
        &self,
        state: &GripperState,
        view: &TaskView,
        b: usize,
        grasp: Pose2,
    ) -> Pose2 {
        if !self.config.turns_on_the_way_in || !self.comes_in_as_the_person(b) {
            return grasp;
        }
        let began = self.standoff_pose(state, view, b, grasp.angle);
        let way_length = began.position.distance(grasp.position);
        if way_length < f32::EPSILON {
            return grasp;
        }
        let to_go = (grasp.position.length() / way_length).min(1.0);
        let turn_left = wrap_angle(began.angle - grasp.angle);
        Pose2::new(grasp.position, wrap_angle(grasp.angle + to_go * turn_left))
    }

    /// Whether a gripper moving in to box `b` on the person's way in has drifted off it:
    /// further from the grasp than the standoff was, with some slack.
    pub(crate) fn off_the_way_in(&self, target: Pose2) -> bool {
        target.position.length() > self.config.standoff_px + WAY_IN_SLACK_PX
    }

    /// Where the person let box `b` go (relative), if it did within the delivery radius.
    pub(crate) fn person_drop(
        &self,
        state: &GripperState,
        view: &TaskView,
        b: usize,
    ) -> Option<Vec2> {
        let offset = self.intent.as_ref()?.releases[b]?;
        let goal = to_world(view.gripper, state.target);
        Some(to_gripper(view.gripper, goal + offset))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PolicyConfig;

    fn intent() -> Arc<Intent> {
        Arc::new(Intent {
            frame_s: 0.04,
            path: Vec::new(),
            box_order: vec![0],
            grasps: [
                Some(GraspPoses {
                    close: Pose2::default(),
                    way_in: Some(Pose2::new(Vec2::new(-40.0, 10.0), 0.3)),
                }),
                None,
            ],
            releases: [None, None],
        })
    }

    /// The person's way to box 0 after moving in and lining up again `times` times.
    fn lost_after(config: PolicyConfig, times: usize) -> bool {
        let mut policy = TaskPolicy::new(config).with_intent(intent());
        for _ in 0..times {
            policy.phase = Phase::Enter(0);
            policy.note_a_lost_way(Phase::Approach(0));
        }
        policy.persons_way_lost(0)
    }

    #[test]
    fn a_policy_that_keeps_the_persons_way_tries_it_three_times() {
        let primary = PolicyConfig::default();
        assert!(!lost_after(primary, 0));
        assert!(lost_after(primary, 1));
        let keeping = PolicyConfig {
            keeps_the_persons_way: true,
            ..primary
        };
        assert!(!lost_after(keeping, 2));
        assert!(lost_after(keeping, 3));
        // A failed grasp loses it at once either way.
        let mut policy = TaskPolicy::new(keeping).with_intent(intent());
        policy.phase = Phase::Grasp(0);
        policy.note_a_lost_way(Phase::Approach(0));
        assert!(policy.persons_way_lost(0));
    }

    #[test]
    fn moving_in_on_the_persons_way_turns_by_the_share_of_the_way_gone() {
        use adof_core::scene::FINGER_OFFSET_X;
        // The person began moving in 60 px behind the grasp, at 0.3 rad to its heading.
        let began = Pose2::new(Vec2::new(-FINGER_OFFSET_X - 60.0, 0.0), 0.3);
        let mut poses = (*intent()).clone();
        poses.grasps[0] = Some(GraspPoses {
            close: Pose2::default(),
            way_in: Some(began),
        });
        let poses = Arc::new(poses);
        let turning = PolicyConfig {
            turns_on_the_way_in: true,
            ..PolicyConfig::default()
        };
        // The heading aimed at with the gripper `to_go` px from the grasp, straight behind.
        let aimed = |config: PolicyConfig, to_go: f32| {
            let policy = TaskPolicy::new(config).with_intent(poses.clone());
            let state = GripperState {
                boxes: [Pose2::new(Vec2::new(FINGER_OFFSET_X + to_go, 0.0), 0.0); 2],
                ..GripperState::default()
            };
            let view = TaskView::default();
            let grasp = grasp_pose(&state, 0, 0.0, 0.0);
            let target = policy.moving_in_target(&state, &view, 0, grasp);
            assert_eq!(
                target.position, grasp.position,
                "it still drives to the grasp"
            );
            target.angle
        };
        for (to_go, heading) in [(90.0, 0.3), (60.0, 0.3), (30.0, 0.15), (0.0, 0.0)] {
            assert!((aimed(turning, to_go) - heading).abs() < 1e-5, "{to_go} px");
        }
        // The primary aims at the grasp's heading from the first step.
        assert_eq!(aimed(PolicyConfig::default(), 60.0), 0.0);
        // So does a turning user whose way to the box is lost, or who follows nobody.
        let mut lost = TaskPolicy::new(turning).with_intent(poses.clone());
        lost.persons_way_lost[0] = true;
        let state = GripperState {
            boxes: [Pose2::new(Vec2::new(FINGER_OFFSET_X + 60.0, 0.0), 0.0); 2],
            ..GripperState::default()
        };
        let grasp = grasp_pose(&state, 0, 0.0, 0.0);
        let view = TaskView::default();
        assert_eq!(lost.moving_in_target(&state, &view, 0, grasp), grasp);
        let own = TaskPolicy::new(turning);
        assert_eq!(own.moving_in_target(&state, &view, 0, grasp), grasp);
    }
}
