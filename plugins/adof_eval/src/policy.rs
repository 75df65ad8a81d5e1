//! The task a simulated user knows: take the nearest undelivered box, approach it from a
//! graspable side (the spike pointing away from the gripper when spikes are on), close
//! the fingers, carry it so that it sits on the goal, open, back off, next box. Each step
//! [`TaskPolicy::intend`] turns what the user sees (the gripper-relative poses and which
//! box is held or delivered) into the intended motion: a 4-D gripper command (forward,
//! sideways, rotation, grasp) in [-1, 1], in the data's gripper frame.

use std::f32::consts::{FRAC_PI_2, PI};

use adof_core::scene::{FINGER_OFFSET_X, FINGER_SIZE, GRIPPER_SIZE};
use adof_sim::GripperState;
use adof_sim::frames::{Pose2, wrap_angle};
use bevy::math::Vec2;
use serde::{Deserialize, Serialize};

/// Where a grasped box sits in the gripper frame: between the fingers, against the body.
pub const GRASP_POINT: Vec2 = Vec2::new(FINGER_OFFSET_X, 0.0);

/// How far beyond its drop point the second box is brought before it moves in, px.
const BEYOND_PX: f32 = 70.0;

/// Steps the gripper holds still over the goal before the fingers open.
const SETTLE_STEPS: u32 = 8;

/// What the user is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Lining up behind box `0` at a standoff, fingers opening.
    Approach(usize),
    /// Moving in until the box is between the fingers.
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
    /// Backing away from the delivered box.
    BackOff(usize),
    /// Both boxes delivered.
    Done,
}

/// Gains and tolerances of the policy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PolicyConfig {
    /// Command per pixel of position error (saturates at 1).
    pub position_gain: f32,
    /// Command per radian of heading error.
    pub heading_gain: f32,
    /// Distance behind the grasp point where the approach lines up, px.
    pub standoff_px: f32,
    /// Position tolerance to move on from the standoff, px.
    pub line_up_px: f32,
    /// Heading tolerance to move on, rad.
    pub line_up_rad: f32,
    /// Box-to-goal distance at which the box is let go, px.
    pub release_px: f32,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.08,
            heading_gain: 2.5,
            standoff_px: 45.0,
            line_up_px: 6.0,
            line_up_rad: 0.12,
            release_px: 4.0,
        }
    }
}

/// The task policy of one simulated user.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPolicy {
    config: PolicyConfig,
    phase: Phase,
    /// Steps spent in the current phase.
    steps_in_phase: u32,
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
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The box the user wants next: the nearest undelivered one.
    fn next_box(state: &GripperState, view: &TaskView) -> Option<usize> {
        (0..2).filter(|&b| !view.delivered[b]).min_by(|&a, &b| {
            let d = |i: usize| state.boxes[i].position.length();
            d(a).total_cmp(&d(b))
        })
    }

    /// The heading error to grasp box `b`: the box's relative angle brought to the nearest
    /// graspable orientation (any quarter turn; with spikes, the one with the spike ahead).
    fn heading_error(state: &GripperState, b: usize, spikes: bool) -> f32 {
        let angle = state.boxes[b].angle;
        if spikes {
            wrap_angle(angle)
        } else {
            wrap_angle(angle - (angle / FRAC_PI_2).round() * FRAC_PI_2)
        }
    }

    /// Where the gripper should be to hold box `b` (in the gripper frame): the pose whose
    /// grasp point is the box centre, turned by the heading error, backed off by `behind`.
    fn grasp_pose(state: &GripperState, b: usize, spikes: bool, behind: f32) -> Pose2 {
        let heading = Self::heading_error(state, b, spikes);
        let along = Vec2::from_angle(heading);
        Pose2::new(
            state.boxes[b].position - along * (GRASP_POINT.x + behind),
            heading,
        )
    }

    /// Where box `b` goes: both boxes must lie within the delivery radius of the goal at
    /// once, so the first goes a little past the goal (seen from the gripper), and the
    /// second on the other side of the goal, far enough from the first that the finger
    /// tips (15 px past the held box's centre) stay clear of it.
    fn drop_point(state: &GripperState, view: &TaskView, b: usize) -> Vec2 {
        const FIRST_PAST_PX: f32 = 10.0;
        const SPACING_PX: f32 = 36.0;
        const SECOND_WITHIN_PX: f32 = 20.0;
        let other = state.boxes[1 - b].position;
        if !view.delivered[1 - b] {
            return state.target + state.target.normalize_or(Vec2::X) * FIRST_PAST_PX;
        }
        let away = (state.target - other).normalize_or(Vec2::X);
        let spaced = other + away * SPACING_PX;
        state.target + (spaced - state.target).clamp_length_max(SECOND_WITHIN_PX)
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

    /// Moves the held box by `offset` while turning by `turn`, keeping the fingers closed.
    fn carry(&self, offset: Vec2, turn: f32) -> [f32; 4] {
        let [f, s, r, _] = self.drive_to(Pose2::new(offset, turn), 0.0);
        [f, s, r, 0.3]
    }

    fn enter(&mut self, phase: Phase) {
        if phase != self.phase {
            self.phase = phase;
            self.steps_in_phase = 0;
        }
    }

    /// The intended motion for this step (and the phase moves on where it is done).
    pub fn intend(&mut self, state: &GripperState, view: &TaskView) -> [f32; 4] {
        self.steps_in_phase += 1;
        let c = self.config;
        // While nothing is held, the user goes for the nearest undelivered box (it may
        // change as boxes are pushed); with both delivered it rests.
        let next = Self::next_box(state, view);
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
        match self.phase {
            Phase::Approach(b) => {
                let open = if view.finger_gap_px < OPEN_GAP_PX {
                    -1.0
                } else {
                    0.0
                };
                let to_box = state.boxes[b].position;
                let bearing = to_box.y.atan2(to_box.x);
                if bearing.abs() > 1.0 {
                    // The box is beside or behind: turn towards it, stepping away if it
                    // is close (so the body does not push it along).
                    let away = if to_box.length() < 60.0 {
                        -to_box.normalize_or_zero() * 0.6
                    } else {
                        Vec2::ZERO
                    };
                    return [away.x, away.y, bearing.signum(), open];
                }
                let mut target = Self::grasp_pose(state, b, view.spikes, c.standoff_px);
                target.position = detour(target.position, to_box);
                if target.position.length() < c.line_up_px && target.angle.abs() < c.line_up_rad {
                    self.enter(Phase::Enter(b));
                }
                self.drive_to(target, open)
            }
            Phase::Enter(b) => {
                let open = if view.finger_gap_px < OPEN_GAP_PX {
                    -1.0
                } else {
                    0.0
                };
                let target = Self::grasp_pose(state, b, view.spikes, 0.0);
                if target.position.length() < c.line_up_px / 2.0 {
                    self.enter(Phase::Grasp(b));
                } else if target.position.y.abs() > FINGER_SIZE[1] || target.angle.abs() > 0.3 {
                    // Knocked off the line: line up again.
                    self.enter(Phase::Approach(b));
                }
                self.drive_to(target, open)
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
                let drop = Self::drop_point(state, view, b);
                let other = 1 - b;
                if view.delivered[other] {
                    // Come in from beyond, so that neither the box nor the wide gripper
                    // sweeps the first box off the goal.
                    let away = (state.target - state.boxes[other].position).normalize_or(Vec2::X);
                    let beyond = drop + away * BEYOND_PX;
                    let to_beyond = beyond - state.boxes[b].position;
                    let facing = (-away).to_angle();
                    if to_beyond.length() < 2.0 * c.line_up_px && facing.abs() < c.line_up_rad {
                        self.enter(Phase::PlaceIn(b));
                    }
                    return self.carry(to_beyond, facing);
                }
                let to_goal = drop - state.boxes[b].position;
                if to_goal.length() < c.release_px {
                    self.enter(Phase::Release(b));
                }
                // Face the goal while carrying: the box rides ahead of the gripper.
                let bearing = state.target.y.atan2(state.target.x);
                let turn = if state.target.length() > 2.0 * GRASP_POINT.x {
                    bearing
                } else {
                    0.0
                };
                self.carry(to_goal, turn)
            }
            Phase::PlaceIn(b) => {
                if !view.held[b] {
                    self.enter(Phase::Approach(b));
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let to_drop = Self::drop_point(state, view, b) - state.boxes[b].position;
                if to_drop.length() < c.release_px {
                    self.enter(Phase::Release(b));
                }
                self.carry(to_drop, 0.0)
            }
            Phase::Release(b) => {
                // Hold still first, so the box does not slide on when the fingers open.
                if self.steps_in_phase <= SETTLE_STEPS {
                    return [0.0, 0.0, 0.0, 0.3];
                }
                if !view.held[b] && self.steps_in_phase > SETTLE_STEPS + 10 {
                    self.enter(Phase::BackOff(b));
                }
                [0.0, 0.0, 0.0, -1.0]
            }
            Phase::BackOff(b) => {
                let clear = state.boxes[b].position.length() > GRIPPER_SIZE[1];
                if clear || self.steps_in_phase > 60 {
                    match Self::next_box(state, view) {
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

/// The next point on the way to `goal` (gripper frame) that keeps clear of the box at
/// `obstacle`: the goal itself when the straight line passes at a safe distance, else a
/// point beside the box on the goal's side.
fn detour(goal: Vec2, obstacle: Vec2) -> Vec2 {
    const CLEARANCE: f32 = 45.0;
    let length = goal.length();
    if length < 1e-3 {
        return goal;
    }
    let along = goal / length;
    let t = obstacle.dot(along);
    let closest = along * t;
    let miss = (obstacle - closest).length();
    if t <= 0.0 || t >= length || miss >= CLEARANCE {
        return goal;
    }
    // Go round on the side the line already passes.
    let side = (closest - obstacle).normalize_or(along.perp());
    obstacle + side * CLEARANCE * 1.5
}
