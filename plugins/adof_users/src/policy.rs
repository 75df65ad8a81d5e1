//! The task a simulated user knows, phase by phase, and its intended motion.
//!
//! The task a simulated user knows: take the undelivered box cheapest to line up behind
//! (`choice.rs`; the nearest one for users without [`PolicyConfig::attentive`]),
//! approach it from a graspable side (the spike pointing away from the gripper when
//! spikes are on), move in (attentive users line up again if the box goes off ahead),
//! close the fingers, carry it so that it sits on the goal, open, back off, next box.
//! Each step [`TaskPolicy::intend`] turns what the user sees (the gripper-relative poses
//! and which box is held or delivered) into the intended motion: a 4-D gripper command
//! (forward, sideways, rotation, grasp) in [-1, 1], in the data's gripper frame.

use std::f32::consts::PI;
use std::sync::Arc;

use adof_core::scene::{BOX_SIZES, FINGER_OFFSET_X, FINGER_SIZE, GRIPPER_SIZE};
use adof_data::grasp_approach::HELD_WITHIN_PX;
use adof_sim::frames::Pose2;
use adof_sim::{Completion, GripperState};
use bevy::math::Vec2;
use serde::{Deserialize, Serialize};

use crate::navigate::{
    FINE_TURN_RAD, box_obstacles, escape, grasp_pose, obstacles_from, route, to_world,
};
use crate::people::Intent;
pub use crate::policy_config::{LOOP_GAIN, PolicyConfig};
use crate::way_in::WayIn;

/// Where a grasped box sits in the gripper frame: between the fingers, against the body.
pub const GRASP_POINT: Vec2 = Vec2::new(FINGER_OFFSET_X, 0.0);

/// How far from the grasp point a box between fingers closed on it counts as in the
/// hand, px: where `adof motion` counts a box as held.
pub const IN_HAND_PX: f32 = HELD_WITHIN_PX as f32;

/// The fingers' command that squeezes a held box.
const SQUEEZE_COMMAND: f32 = 0.3;

/// How much wider than the box the fingers may stand and still hold it, px.
const IN_HAND_GAP_PX: f32 = 3.0;

/// Forward command below which the gripper pulls a held box back.
pub const PULLS_BACK_BELOW: f32 = -0.1;

/// Rotation command above which the gripper turns a held box.
pub const TURNS_ABOVE: f32 = 0.1;

/// Whether `command` drags a held box out of fingers that do not press on it: pulled
/// back, only the fingers' grip moves it, and turned it slides out along them (traced:
/// GmP's seed 39 lost its box in a turn in place); pushed, the gripper's body moves it.
pub fn drags_the_box(command: &[f32; 4]) -> bool {
    command[0] < PULLS_BACK_BELOW || command[2].abs() > TURNS_ABOVE
}

/// How far the box being entered may move before the user sees it pushed away, px.
const PUSHED_PX: f32 = 20.0;

/// Steps a user tries to move in before settling: then the fingers close if the box
/// lies between them well enough (within 1.5 line-up tolerances of the grasp), else
/// the gripper lines up again (the DoFs on offer may not reach the last pixels).
const ENTER_PATIENCE_STEPS: u32 = 450;

/// Steps the gripper holds still over the goal before the fingers open.
pub(crate) const SETTLE_STEPS: u32 = 8;

/// What the user is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Lining up behind box `0` at a standoff, fingers opening.
    Approach(usize),
    /// Moving in until the box is between the fingers (an attentive user lines up
    /// again when the box goes off ahead, and after 15 s closes the fingers if the box
    /// lies near enough the grasp, else lines up again).
    Enter(usize),
    /// Closing the fingers until the box is held.
    Grasp(usize),
    /// Carrying the held box onto the goal (the second box: to a point beyond its drop
    /// point, on the side away from the first box).
    Carry(usize),
    /// The second box: moving in from beyond onto its drop point, facing the first box.
    PlaceIn(usize),
    /// Opening the fingers over the goal.
    Release(usize),
    /// Backing straight away from box `0`: the delivered box, or (attentive users) a box
    /// caught between the fingers on the way to another, or before lining up again.
    BackOff(usize),
    /// Both boxes delivered.
    Done,
}

/// The task policy of one simulated user.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPolicy {
    pub(crate) config: PolicyConfig,
    pub(crate) phase: Phase,
    /// Steps spent in the current phase.
    pub(crate) steps_in_phase: u32,
    /// The box being approached and the side chosen for it (an index into
    /// [`grasp_headings`]), kept while it stays good enough.
    pub(crate) side: Option<(usize, usize)>,
    /// Where (world) the box being entered lay when the gripper began to move in.
    entered_at: Option<Vec2>,
    /// The box last pushed away on the way in (until a box is held).
    pub(crate) pushed: Option<usize>,
    /// Where (world) each box lay when it was first seen between the fingers while
    /// lining up or moving in (attentive users).
    pub(crate) caught_at: [Option<Vec2>; 2],
    /// The gripper's world pose when it last moved away and the steps it has kept in place since
    /// (attentive users).
    pub(crate) still: (Pose2, u32),
    /// The person's run whose choices the policy takes ([`TaskPolicy::with_intent`]).
    pub(crate) intent: Option<Arc<Intent>>,
    /// Per box, whether the person's way to it was tried and lost (the box pushed off, a
    /// grasp that failed, no way to the person's standoff): the policy's own way then.
    pub(crate) persons_way_lost: [bool; 2],
    /// Per box, the ways in on the person's way that ended in lining up again.
    pub(crate) persons_way_tries: [u8; 2],
}

/// What the user sees besides the poses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskView {
    /// Whether each box is held.
    pub held: [bool; 2],
    /// Whether each box is delivered.
    pub delivered: [bool; 2],
    /// Whether the boxes carry spikes.
    pub spikes: bool,
    /// Distance between the two fingers' centres, px (75 fully open, 15 closed).
    pub finger_gap_px: f32,
    /// The gripper's world pose (where it is in the arena, as anyone sees on screen).
    pub gripper: Pose2,
    /// What completes the run (with [`Completion::BothAtOnce`] the second box must be
    /// placed beside the first without pushing it off).
    pub completion: Completion,
}

/// Finger gap above which the fingers count as open (nobody presses "open" then).
pub const OPEN_GAP_PX: f32 = 70.0;

impl TaskPolicy {
    /// A policy at the start of an episode (it picks its first box at the first step).
    pub fn new(config: PolicyConfig) -> Self {
        Self {
            config,
            phase: Phase::Done,
            steps_in_phase: 0,
            side: None,
            entered_at: None,
            pushed: None,
            caught_at: [None; 2],
            still: (Pose2::default(), 0),
            intent: None,
            persons_way_lost: [false; 2],
            persons_way_tries: [0; 2],
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// A command that moves the gripper to `pose` (given in its own frame), turning first
    /// when the heading is far off.
    fn drive_to(&self, pose: Pose2, grasp: f32) -> [f32; 4] {
        let c = self.config;
        let turn = (pose.angle * c.heading_gain).clamp(-1.0, 1.0);
        // Translate less while the heading is far off, so the fingers do not sweep the box.
        let settle = (1.0 - pose.angle.abs() / (PI / 4.0)).clamp(0.2, 1.0);
        let motion = (pose.position * c.position_gain).clamp_length_max(1.0) * settle;
        [motion.x, motion.y, turn, grasp]
    }

    /// Moves the held box by `offset` while turning by `turn`, with [`Self::grip`].
    fn carry(&self, offset: Vec2, turn: f32) -> [f32; 4] {
        let [f, s, r, _] = self.drive_to(Pose2::new(offset, turn), 0.0);
        [f, s, r, self.grip(&[f, s, r, 0.0])]
    }

    /// The fingers' command on a held box while the gripper gives `command`: a squeeze,
    /// unless the fingers hold without ([`PolicyConfig::holds_without_squeezing`]) and
    /// the motion does not drag the box out ([`drags_the_box`]).
    fn grip(&self, command: &[f32; 4]) -> f32 {
        if !self.config.holds_without_squeezing || drags_the_box(command) {
            SQUEEZE_COMMAND
        } else {
            0.0
        }
    }

    /// `view` as this user sees it: with [`PolicyConfig::holds_without_squeezing`] a box
    /// also counts as held while it lies within [`IN_HAND_PX`] of the grasp point and
    /// the fingers stand closed on it. Fingers given 0 press on nothing and drift a pixel
    /// off the box, so the scene's touch test lets go of a box still in the hand.
    fn as_seen(&self, state: &GripperState, view: &TaskView) -> TaskView {
        if !self.config.holds_without_squeezing {
            return *view;
        }
        let in_hand = |b: usize| {
            let closed_on = view.finger_gap_px <= BOX_SIZES[b] + FINGER_SIZE[1] + IN_HAND_GAP_PX;
            closed_on && state.boxes[b].position.distance(GRASP_POINT) < IN_HAND_PX
        };
        TaskView {
            held: [view.held[0] || in_hand(0), view.held[1] || in_hand(1)],
            ..*view
        }
    }

    /// "Open" while the fingers are not fully open.
    fn open_command(view: &TaskView) -> f32 {
        if view.finger_gap_px < OPEN_GAP_PX {
            -1.0
        } else {
            0.0
        }
    }

    pub(crate) fn enter(&mut self, phase: Phase) {
        if phase != self.phase {
            self.note_a_lost_way(phase);
            self.phase = phase;
            self.steps_in_phase = 0;
        }
    }

    /// The intended motion for this step (and the phase moves on where it is done).
    pub fn intend(&mut self, state: &GripperState, view: &TaskView) -> [f32; 4] {
        let view = &self.as_seen(state, view);
        self.steps_in_phase += 1;
        let c = self.config;
        // A held box ends the memory of a push. While nothing is held, the user goes for
        // the undelivered box cheapest to take (it may change as boxes are pushed); with
        // both delivered it rests.
        if view.held.contains(&true) {
            self.pushed = None;
        }
        let next = self.next_box(state, view);
        match self.phase {
            Phase::Approach(b) | Phase::Enter(b) | Phase::Grasp(b)
                if next != Some(b) && !view.held.contains(&true) =>
            {
                match next {
                    Some(n) => self.enter(Phase::Approach(n)),
                    None => self.enter(Phase::Done),
                }
            }
            Phase::Done => {
                if let Some(n) = next {
                    self.enter(Phase::Approach(n));
                }
            }
            _ => {}
        }
        if c.attentive {
            self.leave_a_dragged_box(state, view);
            self.back_away_when_stuck(state, view);
        }
        match self.phase {
            Phase::Approach(b) => {
                self.keep_patience_with_the_persons_way(b);
                let open = Self::open_command(view);
                let heading = self.choose_side(state, view, b);
                let standoff = self.standoff_pose(state, view, b, heading);
                // The standoff keeps every box's clearance, so the gripper may turn there
                // and the final stretch is a straight move in.
                let mut obstacles = box_obstacles(state, 1 - b, view.spikes);
                obstacles.extend(box_obstacles(state, b, view.spikes));
                if standoff.angle.abs() > FINE_TURN_RAD {
                    // Turn only where the fingers sweep nothing: first move clear.
                    if let Some(away) = escape(&obstacles, view.gripper) {
                        return [away.x, away.y, 0.0, open];
                    }
                }
                if standoff.position.length() < c.line_up_px && standoff.angle.abs() < c.line_up_rad
                {
                    self.entered_at = Some(to_world(view.gripper, state.boxes[b].position));
                    self.enter(Phase::Enter(b));
                }
                let waypoint = route(standoff.position, &obstacles, view.gripper);
                self.drive_to(Pose2::new(waypoint, standoff.angle), open)
            }
            Phase::Enter(b) => {
                let open = Self::open_command(view);
                let target = grasp_pose(state, b, self.side_heading(state, view, b), 0.0);
                let error = target.position.length();
                let waited = c.attentive && self.steps_in_phase > ENTER_PATIENCE_STEPS;
                let at = to_world(view.gripper, state.boxes[b].position);
                let pushed =
                    c.attentive && self.entered_at.is_some_and(|p| p.distance(at) > PUSHED_PX);
                if pushed {
                    // The box moves off ahead of the gripper (pushed, or the other box
                    // in the way pushes it): stop, line up again, perhaps on the other.
                    self.pushed = Some(b);
                    self.enter(Phase::Approach(b));
                    return [0.0, 0.0, 0.0, open];
                }
                if error < self.grasp_tolerance_px() || (waited && error < c.line_up_px * 1.5) {
                    self.enter(Phase::Grasp(b));
                } else if waited {
                    // Not getting in: back out and line up again.
                    self.enter(Phase::Approach(b));
                } else if self.comes_in_as_the_person(b) {
                    // The person's way in need not be straight: only drifting off it counts.
                    if self.off_the_way_in(target) {
                        self.enter(Phase::Approach(b));
                    }
                } else if WayIn::knocked_off(target) {
                    // Knocked off the line: line up again.
                    self.enter(Phase::Approach(b));
                }
                self.drive_to(self.moving_in_target(state, view, b, target), open)
            }
            Phase::Grasp(b) => {
                if view.held[b] {
                    self.enter(Phase::Carry(b));
                } else if self.steps_in_phase > 90 {
                    self.enter(Phase::Approach(b));
                }
                [0.0, 0.0, 0.0, 1.0]
            }
            Phase::Carry(b) => {
                if !view.held[b] {
                    self.enter(Phase::Approach(b));
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let aim = self.carry_aim(state, view, b);
                let other = 1 - b;
                let to_aim = aim.position - state.boxes[b].position;
                if Self::placing_beside(view, b) {
                    // Come in from beyond, so that neither the box nor the wide gripper
                    // sweeps the first box off the goal.
                    if to_aim.length() < 2.0 * c.line_up_px && aim.angle.abs() < c.line_up_rad {
                        self.enter(Phase::PlaceIn(b));
                    }
                    return self.carry(to_aim, aim.angle);
                }
                if to_aim.length() < c.release_px {
                    self.enter(Phase::Release(b));
                }
                // Go round the other box unless it is done (it may lie on the goal then).
                let obstacles = if view.delivered[other] {
                    Vec::new()
                } else {
                    box_obstacles(state, other, view.spikes)
                };
                let held_at = state.boxes[b].position;
                let way = route(
                    aim.position - held_at,
                    &obstacles_from(&obstacles, held_at),
                    view.gripper,
                );
                self.carry(way, aim.angle)
            }
            Phase::PlaceIn(b) => {
                if !view.held[b] {
                    self.enter(Phase::Approach(b));
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let to_drop = self.drop_point(state, view, b) - state.boxes[b].position;
                if to_drop.length() < c.release_px {
                    self.enter(Phase::Release(b));
                }
                self.carry(to_drop, 0.0)
            }
            Phase::Release(b) => {
                // Hold still first, so the box does not slide on when the fingers open.
                if self.steps_in_phase <= SETTLE_STEPS {
                    return [0.0, 0.0, 0.0, self.grip(&[0.0; 4])];
                }
                if !view.held[b] && self.steps_in_phase > SETTLE_STEPS + 10 {
                    self.enter(Phase::BackOff(b));
                }
                [0.0, 0.0, 0.0, -1.0]
            }
            Phase::BackOff(b) => {
                let clear = state.boxes[b].position.length() > GRIPPER_SIZE[1];
                if clear || self.steps_in_phase > 60 {
                    match self.next_box(state, view) {
                        Some(n) => self.enter(Phase::Approach(n)),
                        None => self.enter(Phase::Done),
                    }
                }
                [-1.0, 0.0, 0.0, 0.0]
            }
            Phase::Done => [0.0; 4],
        }
    }
}
