//! Keeping to a person's path: where along it the user is, and what lies ahead.
//!
//! A [`PathFollower`] tracks how far along a person's recorded path ([`Intent::path`]) a
//! simulated user has come: the latest point of the path near the gripper within a few
//! seconds ahead of the last one. It offers a point ahead to steer to (the person's pose
//! at the same time of the run, but never more than [`LEAD_S`] of the path ahead of the
//! user), and says when the user is off the path (the gripper or a box more than
//! [`OFF_PATH_PX`] from where the person had them): a lost path pulls no more, the task
//! policy recovers, and the time counts as time off the person's intent.

use std::sync::Arc;

use adof_sim::frames::{Pose2, wrap_angle};
use bevy::math::Vec2;

use crate::people::{Intent, PathPoint};

/// How far the gripper or a box may be from the person's, px, and still count as on the
/// person's path.
pub const OFF_PATH_PX: f32 = 40.0;

/// How far ahead of the user's point on the path the point it steers to may be, s.
pub const LEAD_S: f32 = 1.0;

/// How far ahead of the last point on the path the user is looked for, s.
const SEARCH_S: f32 = 3.0;

/// Pixels a radian of heading difference counts as when matching poses to the path.
const MATCH_PX_PER_RAD: f32 = 30.0;

/// Pixels the fingers' whole travel counts as when matching poses to the path.
const MATCH_PX_PER_CLOSURE: f32 = 30.0;

/// Points this close to the best match count as equally near, px (the latest is taken,
/// so a person's pause does not hold the user back).
const TIE_PX: f32 = 0.5;

/// Where along a person's path a simulated user is.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFollower {
    intent: Arc<Intent>,
    /// The index of the user's point on the path.
    index: usize,
    /// Whether the user was on the path at the last look.
    on_path: bool,
}

impl PathFollower {
    /// A follower at the start of `intent`'s path.
    pub fn new(intent: Arc<Intent>) -> Self {
        Self {
            intent,
            index: 0,
            on_path: true,
        }
    }

    /// The person's intent.
    pub fn intent(&self) -> &Arc<Intent> {
        &self.intent
    }

    /// Whether the user was on the path at the last [`PathFollower::look`].
    pub fn on_path(&self) -> bool {
        self.on_path
    }

    /// The index of the user's point on the path.
    pub fn index(&self) -> usize {
        self.index
    }

    /// How far `gripper` (world) with its fingers at `fingers` is from path point `k`,
    /// heading and fingers included.
    fn distance(&self, k: usize, gripper: Pose2, fingers: f32) -> f32 {
        let point = &self.intent.path[k];
        point.gripper.position.distance(gripper.position)
            + MATCH_PX_PER_RAD * wrap_angle(point.gripper.angle - gripper.angle).abs()
            + MATCH_PX_PER_CLOSURE * (point.fingers - fingers).abs()
    }

    /// Finds the user's point on the path for a gripper at `gripper` with its fingers at
    /// `fingers` and the boxes at `boxes` (world) `elapsed_s` into the episode; the point
    /// to steer to while on the path: where the person was `anticipate_s` later in its
    /// run (a user who knows the plan acts ahead by its own delay).
    pub fn look(
        &mut self,
        (gripper, fingers, boxes): (Pose2, f32, [Vec2; 2]),
        (elapsed_s, anticipate_s): (f32, f32),
    ) -> Option<PathPoint> {
        let path = &self.intent.path;
        let rows = |s: f32| (s / self.intent.frame_s.max(1e-3)).round() as usize;
        let last = path.len().saturating_sub(1);
        let end = (self.index + rows(SEARCH_S)).min(last);
        let distances: Vec<f32> = (self.index..=end)
            .map(|k| self.distance(k, gripper, fingers))
            .collect();
        let nearest = distances.iter().copied().fold(f32::INFINITY, f32::min);
        if let Some(k) = distances.iter().rposition(|d| *d <= nearest + TIE_PX) {
            self.index += k;
        }
        let here = &path[self.index];
        let boxes_kept = (0..2).all(|b| here.boxes[b].distance(boxes[b]) <= OFF_PATH_PX);
        self.on_path =
            here.gripper.position.distance(gripper.position) <= OFF_PATH_PX && boxes_kept;
        // The person's point at this time of the run, but not behind the user (a user
        // ahead of the person waits there, without the person's command) nor more than
        // the lead ahead of it (a user behind catches up at its own pace).
        let on_time = rows(elapsed_s + anticipate_s);
        let ahead = on_time.clamp(self.index, (self.index + rows(LEAD_S)).min(last));
        let mut point = path[ahead];
        if on_time <= self.index {
            point.command = [0.0, 0.0, 0.0, point.command[3]];
        }
        // At the path's end the person's run is over: the task policy finishes the task.
        (self.on_path && self.index < last).then_some(point)
    }
}

/// A pull towards a person's path in a [`crate::preview::CostToGo`]: `weight` (the user's
/// lambda) pixels of cost per pixel of deviation from the person's pose ahead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPull {
    /// The person's pose to steer to, in the data's gripper frame now.
    pub pose: Pose2,
    /// The person's finger closure there.
    pub fingers: f32,
    /// Pixels of cost-to-go per pixel of deviation (lambda).
    pub weight: f32,
}

impl PathPull {
    /// The pull towards `point` for a gripper at `gripper` (world), with `weight`.
    pub fn towards(point: &PathPoint, gripper: Pose2, weight: f32) -> Self {
        Self {
            pose: adof_sim::frames::mirror(gripper.relative(&point.gripper)),
            fingers: point.fingers,
            weight,
        }
    }

    /// The pull towards where `command` would take the gripper (fingers at `fingers`)
    /// in [`LEAD_S`] from here, with `weight`: a learned intent's command as a pose ahead.
    pub fn along(command: [f32; 4], fingers: f32, weight: f32) -> Self {
        use adof_core::scene::{ROTATION_SPEED, TRANSLATION_SPEED};
        let [forward, sideways, rotation, grasp] = command;
        let reach = TRANSLATION_SPEED * LEAD_S;
        let closing = adof_data::fingers::closure_in(f64::from(LEAD_S)) as f32;
        Self {
            pose: Pose2::new(
                Vec2::new(forward * reach, sideways * reach),
                rotation * ROTATION_SPEED * LEAD_S,
            ),
            fingers: (fingers + grasp * closing).clamp(0.0, 1.0),
            weight,
        }
    }

    /// The cost of deviating from the person at `pose` with the fingers at `fingers`:
    /// distance, heading and finger error, as the task's cost-to-go weighs them.
    pub fn cost(&self, pose: Pose2, fingers: f32) -> f32 {
        use crate::field::{FINGER_PX, HEADING_PX_PER_RAD};
        let deviation = pose.position.distance(self.pose.position)
            + HEADING_PX_PER_RAD * wrap_angle(self.pose.angle - pose.angle).abs()
            + FINGER_PX * (fingers - self.fingers).abs();
        self.weight * deviation
    }
}

/// The gamepad command that keeps to the person's path at `point` for a gripper at
/// `gripper` (world): the person's own command there plus the policy's gains on the
/// distance and heading still to go (each component in [-1, 1]).
pub fn track(point: &PathPoint, gripper: Pose2, config: &crate::PolicyConfig) -> [f32; 4] {
    let error = adof_sim::frames::mirror(gripper.relative(&point.gripper));
    let [forward, sideways, rotation, grasp] = point.command;
    [
        forward + error.position.x * config.position_gain,
        sideways + error.position.y * config.position_gain,
        rotation + error.angle * config.heading_gain,
        grasp,
    ]
    .map(|v| v.clamp(-1.0, 1.0))
}

/// The command that minimises the squared distance to `task` plus `weight` times the
/// squared distance to `learned` among those that make at least the task's progress
/// (`u . task >= task . task`): the [`blend`], moved back along `task` where it would
/// give less of it. People's ways shape the command only where they cost the task
/// nothing; a learned mean command against the task's (people went straight for a box
/// the policy lines up behind) leaves the task's part whole instead of cancelling it,
/// where the plain blend would stop the user there for good. A task at rest stays so.
pub fn keep_progress(task: [f32; 4], learned: [f32; 4], weight: f32) -> [f32; 4] {
    let dot = |a: &[f32; 4], b: &[f32; 4]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f32>();
    let wanted = dot(&task, &task);
    if wanted < 1e-6 {
        return task;
    }
    let mixed = blend(task, learned, weight);
    let short = (wanted - dot(&mixed, &task)).max(0.0) / wanted;
    std::array::from_fn(|k| (mixed[k] + short * task[k]).clamp(-1.0, 1.0))
}

/// The command that minimises the squared distance to `task` plus `weight` times the
/// squared distance to `path`: the two mixed in the ratio 1 : weight.
pub fn blend(task: [f32; 4], path: [f32; 4], weight: f32) -> [f32; 4] {
    std::array::from_fn(|k| (task[k] + weight * path[k]) / (1.0 + weight))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_learned_command_keeps_the_tasks_progress_whole() {
        // Against the task: the task's part stays whole, the learned sideways part is
        // taken as the blend gives it.
        let against = keep_progress([1.0, 0.0, 0.0, 0.0], [-1.0, 0.6, 0.0, 0.0], 1.0);
        assert!((against[0] - 1.0).abs() < 1e-6, "{against:?}");
        assert!((against[1] - 0.3).abs() < 1e-6, "{against:?}");
        // Along the task: the plain blend.
        let along = [0.5, 0.0, 0.0, 0.0];
        let faster = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(keep_progress(along, faster, 1.0), blend(along, faster, 1.0));
        // A task at rest stays at rest.
        assert_eq!(keep_progress([0.0; 4], [1.0, 0.2, 0.0, 0.0], 3.0), [0.0; 4]);
    }
}
