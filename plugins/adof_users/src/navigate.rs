//! Getting around the boxes and walls without pushing things.
//!
//! Getting around without pushing things: the boxes as obstacles with the clearance the
//! gripper needs, a route (the goal, or a point beside the first obstacle in the way),
//! the way out when a box is too close to turn, the arena's walls, and the choice of the
//! side a box is grasped from. Everything is in the data's gripper frame (+x towards the
//! fingers) except the arena, which is given by the gripper's world pose.

use std::f32::consts::FRAC_PI_2;

use adof_core::scene::{BOX_SIZES, FINGER_OFFSET_X, FINGER_SIZE, GRIPPER_SIZE, SPIKE_SIZE};
use adof_sim::frames::{Pose2, wrap_angle};
use adof_sim::{ARENA_LIMIT, GripperState};
use bevy::math::Vec2;

/// How far from its centre the gripper reaches (the open finger tips), px.
pub const GRIPPER_REACH_PX: f32 = 60.0;

/// Heading error below which the gripper may turn next to a box (small corrections).
pub const FINE_TURN_RAD: f32 = 0.3;

/// A disc the gripper's centre must keep out of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre in the gripper frame.
    pub position: Vec2,
    /// Distance the gripper's centre keeps from it.
    pub clearance: f32,
}

impl Obstacle {
    /// How deep `point` lies inside the clearance, px (0 outside).
    pub fn depth_at(&self, point: Vec2) -> f32 {
        (self.clearance - self.position.distance(point)).max(0.0)
    }
}

/// The distance from `point` to the segment from `start` to `end`.
pub fn distance_to_segment(point: Vec2, start: Vec2, end: Vec2) -> f32 {
    let way = end - start;
    let along = ((point - start).dot(way) / way.length_squared().max(1e-6)).clamp(0.0, 1.0);
    point.distance(start + way * along)
}

/// Box `b` as obstacles (the box, and its spike's tip when spikes are on), each with the
/// gripper's reach added to its own radius.
pub fn box_obstacles(state: &GripperState, b: usize, spikes: bool) -> Vec<Obstacle> {
    let pose = state.boxes[b];
    let half = BOX_SIZES[b] / 2.0;
    let mut discs = vec![Obstacle {
        position: pose.position,
        clearance: half * std::f32::consts::SQRT_2 + GRIPPER_REACH_PX,
    }];
    if spikes {
        discs.push(Obstacle {
            position: pose.position + Vec2::from_angle(pose.angle) * (half + SPIKE_SIZE[0] * 0.7),
            clearance: SPIKE_SIZE[0] * 0.3 + GRIPPER_REACH_PX,
        });
    }
    discs
}

/// The way out when the gripper is inside an obstacle's clearance: a unit direction away
/// from all of them it is inside (and from the walls), `None` when it is clear.
pub fn escape(obstacles: &[Obstacle], gripper: Pose2) -> Option<Vec2> {
    let mut away = Vec2::ZERO;
    for o in obstacles {
        let depth = o.clearance - o.position.length();
        if depth > 0.0 {
            away -= o.position.normalize_or(Vec2::NEG_X) * (1.0 + depth / o.clearance);
        }
    }
    if away == Vec2::ZERO {
        return None;
    }
    // Do not back into a wall: drop the part of the way out that leads outside.
    let world = to_world(gripper, away * GRIPPER_SIZE[1]);
    if !inside_arena(world, 0.0) {
        let inward = to_gripper(gripper, world.clamp(-ARENA_LIMIT, ARENA_LIMIT)) + away * 0.2;
        return Some(inward.normalize_or(away.normalize()));
    }
    Some(away.normalize())
}

/// The next point on the way to `goal`: `goal` itself when the straight line keeps every
/// clearance, else a point beside the first obstacle in the way, on the side the line
/// already passes (or the other side when that one lies outside the arena).
pub fn route(goal: Vec2, obstacles: &[Obstacle], gripper: Pose2) -> Vec2 {
    let length = goal.length();
    if length < 1e-3 {
        return goal;
    }
    let along = goal / length;
    let blocking = obstacles
        .iter()
        .filter_map(|o| {
            let t = o.position.dot(along);
            let miss = (o.position - along * t).length();
            // Only what lies between here and the goal, not what the goal itself touches.
            let reaches_goal = o.position.distance(goal) < o.clearance;
            (t > 0.0 && t < length && miss < o.clearance && !reaches_goal).then_some((t, o))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let Some((t, o)) = blocking else {
        return goal;
    };
    let passing = o.position - along * t;
    let side = (-passing).normalize_or(along.perp());
    let beside = |side: Vec2| o.position + side * o.clearance * 1.2;
    let preferred = beside(side);
    if inside_arena(to_world(gripper, preferred), 0.0) {
        preferred
    } else {
        beside(-side)
    }
}

/// A point of the data's gripper frame in the world (the data frame mirrors y).
pub fn to_world(gripper: Pose2, local: Vec2) -> Vec2 {
    gripper.transform_point(Vec2::new(local.x, -local.y))
}

/// A world point in the data's gripper frame.
pub fn to_gripper(gripper: Pose2, world: Vec2) -> Vec2 {
    let local = Vec2::from_angle(-gripper.angle).rotate(world - gripper.position);
    Vec2::new(local.x, -local.y)
}

/// Whether a world point lies at least `margin` inside where the gripper's centre may go.
pub fn inside_arena(world: Vec2, margin: f32) -> bool {
    world.abs().cmple(ARENA_LIMIT - Vec2::splat(margin)).all()
}

/// Whether box `b` lies between the fingers, `gap_px` apart (their centres): its centre
/// within their length and inside their inner faces. The gripper drags such a box along
/// when it moves sideways or turns; only backing straight out leaves it behind.
pub fn between_fingers(state: &GripperState, b: usize, gap_px: f32) -> bool {
    let at = state.boxes[b].position;
    let body = GRIPPER_SIZE[0] / 2.0;
    let inner = gap_px / 2.0 - FINGER_SIZE[1] / 2.0;
    at.x > body && at.x < body + FINGER_SIZE[0] + BOX_SIZES[b] / 2.0 && at.y.abs() < inner
}

/// A side box `b` can be grasped from: the gripper heading (relative) that holds it and
/// the pose (gripper frame) at `behind` px behind the grasp.
pub fn grasp_pose(state: &GripperState, b: usize, heading: f32, behind: f32) -> Pose2 {
    let along = Vec2::from_angle(heading);
    Pose2::new(
        state.boxes[b].position - along * (FINGER_OFFSET_X + behind),
        heading,
    )
}

/// The headings (relative) from which box `b` can be grasped: any quarter turn of the
/// box, or with spikes only the one with the spike ahead.
pub fn grasp_headings(state: &GripperState, b: usize, spikes: bool) -> Vec<f32> {
    let angle = state.boxes[b].angle;
    let turns = if spikes { 1 } else { 4 };
    (0..turns)
        .map(|k| wrap_angle(angle + k as f32 * FRAC_PI_2))
        .collect()
}

/// How costly lining up behind box `b` at `heading` is: the distance to the standoff, the
/// turn, and large penalties when the standoff lies outside the arena or the other box is
/// in the way of the final approach.
pub fn approach_cost(
    state: &GripperState,
    b: usize,
    heading: f32,
    standoff: f32,
    gripper: Pose2,
) -> f32 {
    let start = grasp_pose(state, b, heading, standoff);
    let mut cost = start.position.length() + 60.0 * heading.abs();
    if !inside_arena(to_world(gripper, start.position), 5.0) {
        cost += 1000.0;
    }
    let other = state.boxes[1 - b].position;
    let grasp = grasp_pose(state, b, heading, 0.0).position;
    if distance_to_segment(other, start.position, grasp) < GRIPPER_SIZE[1] / 2.0 + BOX_SIZES[1] {
        cost += 300.0;
    }
    cost
}

/// `obstacles` seen from `origin` (so a route can be planned for another point than the
/// gripper's centre, such as a held box).
pub fn obstacles_from(obstacles: &[Obstacle], origin: Vec2) -> Vec<Obstacle> {
    obstacles
        .iter()
        .map(|o| Obstacle {
            position: o.position - origin,
            ..*o
        })
        .collect()
}
