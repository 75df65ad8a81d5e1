//! The task phase's goal as a cost-to-go, for users who read the arrows.
//!
//! The task phase's goal as a cost-to-go ([`CostToGo`]) for users who read the arrows: the
//! same targets [`TaskPolicy::intend`] steers to (standoff, grasp, drop point, ...), the
//! same boxes and spikes to go round, and the fingers' state the phase wants.

use adof_core::scene::GRIPPER_SIZE;
use adof_sim::GripperState;
use adof_sim::frames::Pose2;
use bevy::math::Vec2;

use crate::navigate::{Obstacle, box_obstacles, grasp_pose};
use crate::policy::{Phase, SETTLE_STEPS, TaskPolicy, TaskView};
use crate::preview::{CostToGo, HEADING_PX_PER_RAD};
use crate::way_in::WayIn;

impl TaskPolicy {
    /// What the current phase aims for, seen from the gripper now (call after
    /// [`TaskPolicy::intend`], which moves the phase on); `None` when the task is done.
    pub fn goal(&self, state: &GripperState, view: &TaskView) -> Option<CostToGo> {
        let c = self.config;
        let gripper_goal = |target: Pose2, obstacles, fingers, tolerance| CostToGo {
            carried: None,
            target,
            heading_px_per_rad: HEADING_PX_PER_RAD,
            obstacles,
            fingers,
            tolerance,
            gripper: view.gripper,
            route_field: None,
            pull: None,
            way_in: None,
            squeeze_only_to_drag: false,
        };
        let line_up = (c.line_up_px, c.line_up_rad);
        let exact = (0.0, 0.0);
        let stay = Pose2::default();
        let goal = match self.phase() {
            Phase::Approach(b) => {
                let heading = self.side_heading(state, view, b);
                let mut obstacles = box_obstacles(state, 1 - b, view.spikes);
                obstacles.extend(box_obstacles(state, b, view.spikes));
                gripper_goal(
                    self.standoff_pose(state, view, b, heading),
                    obstacles,
                    Some((0.0, 0.0)),
                    line_up,
                )
            }
            Phase::Enter(b) => {
                let grasp = grasp_pose(state, b, self.side_heading(state, view, b), 0.0);
                // The person's own way in need not be straight: no line then.
                let keeps_line = c.stays_on_the_line && !self.comes_in_as_the_person(b);
                CostToGo {
                    way_in: keeps_line.then_some(WayIn { grasp }),
                    ..gripper_goal(
                        self.moving_in_target(state, view, b, grasp),
                        self.in_the_way_in(state, view, b),
                        Some((0.0, 0.0)),
                        (self.grasp_tolerance_px(), c.line_up_rad),
                    )
                }
            }
            Phase::Grasp(_) => gripper_goal(stay, Vec::new(), Some((1.0, 1.0)), exact),
            Phase::Carry(b) | Phase::PlaceIn(b) => {
                let aim = if self.phase() == Phase::PlaceIn(b) {
                    Pose2::new(self.drop_point(state, view, b), 0.0)
                } else {
                    self.carry_aim(state, view, b)
                };
                let other = 1 - b;
                let obstacles = if view.delivered[other] {
                    Vec::new()
                } else {
                    box_obstacles(state, other, view.spikes)
                };
                CostToGo {
                    carried: Some(state.boxes[b].position),
                    target: aim,
                    heading_px_per_rad: HEADING_PX_PER_RAD / 2.0,
                    obstacles,
                    // Opening would drop the box: the fingers may only close further.
                    fingers: Some((state.fingers, 1.0)),
                    tolerance: (c.release_px, c.line_up_rad),
                    gripper: view.gripper,
                    route_field: None,
                    pull: None,
                    way_in: None,
                    squeeze_only_to_drag: c.holds_without_squeezing,
                }
            }
            Phase::Release(_) if self.steps_in_phase <= SETTLE_STEPS => {
                gripper_goal(stay, Vec::new(), None, exact)
            }
            Phase::Release(_) => gripper_goal(stay, Vec::new(), Some((0.0, 0.0)), exact),
            Phase::BackOff(b) => {
                let behind = state.boxes[b].position - Vec2::X * (GRIPPER_SIZE[1] + 10.0);
                gripper_goal(Pose2::new(behind, 0.0), Vec::new(), None, exact)
            }
            Phase::Done => return None,
        };
        Some(goal)
    }

    /// The other box's obstacles that the cost of moving in to box `b` counts: all of
    /// them, or with [`crate::PolicyConfig::straight_way_in`] none, as the policy's own
    /// move in is straight (the standoff was chosen clear of them).
    fn in_the_way_in(&self, state: &GripperState, view: &TaskView, b: usize) -> Vec<Obstacle> {
        if self.config.straight_way_in {
            Vec::new()
        } else {
            box_obstacles(state, 1 - b, view.spikes)
        }
    }
}
