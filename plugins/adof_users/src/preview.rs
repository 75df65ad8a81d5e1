//! What a person reads off the arrows: where a command leads, and its gain.
//!
//! What a person reads off the arrows: the pose a command would take the gripper to over
//! the arrows' horizon, and how much closer that pose is to the task phase's goal. A
//! [`CostToGo`] is a cost-to-go in the data's gripper frame (route length around the boxes
//! and spikes to the phase's target, heading error, finger error); [`gain`] previews a
//! command step by step as the arrows draw it and finds its best point.

use adof_core::scene::{
    ARENA_HEIGHT, ARENA_WIDTH, FINGER_OFFSET_X, FINGER_SIZE, FINGER_SPEED, FINGER_TRAVEL,
    ROTATION_SPEED, TRANSLATION_SPEED,
};
use adof_sim::frames::{Pose2, wrap_angle};
use adof_sim::{ARENA_LIMIT, GripperCommand};
use bevy::math::Vec2;

use std::sync::Arc;

pub use crate::field::{FINGER_PX, HEADING_PX_PER_RAD};
use crate::field::{FieldCache, HELD_BOX_HALF_PX, INTRUSION_COST, PUSHING_PX, RouteField};
use crate::follow::PathPull;
use crate::navigate::{Obstacle, distance_to_segment, obstacles_from, route, to_gripper, to_world};
use crate::way_in::WayIn;

/// How far ahead the arrows show a DoF's motion, s (adof_viz: 10 poses, 0.2 s apart).
pub const HORIZON_S: f32 = 2.0;

/// Preview poses over the horizon (as many as the arrows draw).
const PREVIEW_STEPS: usize = 20;

/// Finger closure per second at a full grasp command (0 open, 1 closed).
const CLOSURE_PER_S: f32 = FINGER_SPEED / (FINGER_TRAVEL[1] - FINGER_TRAVEL[0]);

/// How far inside the phase's tolerance a person aims, px and rad: an error at the
/// tolerance's edge still costs this much, so the press that ends the phase gains enough
/// to be worth making (aimed at the edge, the last fraction of a pixel gains too little,
/// and the phase never moves on).
pub const AIM_INSIDE: (f32, f32) = (1.0, 0.02);

/// Depth inside a clearance at which turning still sweeps nothing, px: the clearance
/// holds a box's half diagonal and the open fingers' reach, so only a corner pointing
/// straight at the gripper comes that close.
pub const TURN_FREE_PX: f32 = 5.0;

/// What the current task phase aims for, seen from the gripper now.
#[derive(Debug, Clone, PartialEq)]
pub struct CostToGo {
    /// The point that must reach the target: `None` for the gripper's centre, else a
    /// point that moves with the gripper (a held box), in the gripper frame now.
    pub carried: Option<Vec2>,
    /// The target position of that point and the gripper's target heading (relative).
    pub target: Pose2,
    /// Cost of a radian of heading error, px (0: any heading).
    pub heading_px_per_rad: f32,
    /// What the moving point keeps out of (route and preview), in the gripper frame now.
    pub obstacles: Vec<Obstacle>,
    /// The finger closures the phase accepts, lowest and highest (0 open, 1 closed), if
    /// it cares.
    pub fingers: Option<(f32, f32)>,
    /// Distance and heading error that count as there (the phase moves on within them):
    /// nobody works on an error that does not matter (the cost aims a little inside
    /// them, [`AIM_INSIDE`], so that the press that ends the phase is worth making).
    pub tolerance: (f32, f32),
    /// The gripper's world pose now (for the arena's walls).
    pub gripper: Pose2,
    /// The route lengths around all the obstacles at once ([`CostToGo::with_route_field`]);
    /// without it the route goes round the first obstacle in the way only.
    pub route_field: Option<Arc<RouteField>>,
    /// A pull towards a person's path (users following one with a lambda above 0).
    pub pull: Option<PathPull>,
    /// The line kept while moving in, if the user keeps to it: a preview stops where
    /// the gripper would leave it.
    pub way_in: Option<WayIn>,
    /// Whether squeezing the carried box is worth something only while dragging it
    /// ([`crate::drags_the_box`]; [`crate::PolicyConfig::holds_without_squeezing`]),
    /// rather than always ([`crate::reader::SQUEEZE_PX_PER_S`]).
    pub squeeze_only_to_drag: bool,
}

/// A pose the gripper would reach, relative to where it is now, with its fingers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preview {
    /// The gripper's pose in its frame now.
    pub pose: Pose2,
    /// Finger closure.
    pub fingers: f32,
}

impl Preview {
    /// Where the gripper is now.
    pub fn now(fingers: f32) -> Self {
        Self {
            pose: Pose2::default(),
            fingers,
        }
    }

    /// This preview `dt` seconds further along `command` (the scene's actuation,
    /// [`GripperCommand::sanitized`]; rotation towards data +y).
    pub fn advance(self, command: [f32; 4], dt: f32) -> Self {
        let [forward, sideways, rotation, grasp] = GripperCommand(command).sanitized();
        let velocity = Vec2::new(forward, sideways) * TRANSLATION_SPEED;
        let turn = rotation * ROTATION_SPEED * dt;
        let heading = self.pose.angle + turn / 2.0;
        Self {
            pose: Pose2::new(
                self.pose.position + Vec2::from_angle(heading).rotate(velocity) * dt,
                self.pose.angle + turn,
            ),
            fingers: (self.fingers + grasp * CLOSURE_PER_S * dt).clamp(0.0, 1.0),
        }
    }
}

impl CostToGo {
    /// A goal for the gripper's centre at `target` (its frame now), nothing in the way,
    /// any fingers, no tolerance; the gripper at `gripper` in the world.
    pub fn towards(target: Pose2, gripper: Pose2) -> Self {
        Self {
            carried: None,
            target,
            heading_px_per_rad: HEADING_PX_PER_RAD,
            obstacles: Vec::new(),
            fingers: None,
            tolerance: (0.0, 0.0),
            gripper,
            route_field: None,
            pull: None,
            way_in: None,
            squeeze_only_to_drag: false,
        }
    }

    /// Where the moving point is at `preview`, in the gripper frame now.
    fn point(&self, preview: &Preview) -> Vec2 {
        preview
            .pose
            .transform_point(self.carried.unwrap_or(Vec2::ZERO))
    }

    /// `preview` with the gripper kept inside the arena, as the scene keeps it (a gripper
    /// at a wall slides along it), and its fingers kept from opening into a wall (a
    /// finger against a wall stays where it is), coming from `before`.
    fn inside_arena(&self, before: &Preview, preview: Preview) -> Preview {
        let world = to_world(self.gripper, preview.pose.position);
        let kept = world.clamp(-ARENA_LIMIT, ARENA_LIMIT);
        let pose = Pose2::new(to_gripper(self.gripper, kept), preview.pose.angle);
        // Only opening fingers can meet a wall (the room is checked only then).
        let fingers = if preview.fingers < before.fingers {
            preview
                .fingers
                .max(self.finger_room(pose).min(before.fingers))
        } else {
            preview.fingers
        };
        Preview { pose, fingers }
    }

    /// The lowest finger closure the walls leave room for with the gripper at `pose`
    /// (gripper frame now): each finger's outer corners stay inside the canvas.
    fn finger_room(&self, pose: Pose2) -> f32 {
        let [near, far] = FINGER_TRAVEL;
        let canvas = Vec2::new(ARENA_WIDTH, ARENA_HEIGHT) / 2.0;
        let mut widest = far;
        for side in [-1.0, 1.0] {
            for ahead in [-1.0, 1.0] {
                // A corner at offset d from the centre line, as an affine map of d.
                let corner = |d: f32| {
                    let local = Vec2::new(
                        FINGER_OFFSET_X + ahead * FINGER_SIZE[0] / 2.0,
                        side * (d + FINGER_SIZE[1] / 2.0),
                    );
                    to_world(self.gripper, pose.transform_point(local))
                };
                let base = corner(0.0);
                let along = corner(1.0) - base;
                for k in 0..2 {
                    let limit = if along[k] > 0.0 {
                        canvas[k]
                    } else {
                        -canvas[k]
                    };
                    if along[k].abs() > 1e-6 {
                        widest = widest.min((limit - base[k]) / along[k]);
                    }
                }
            }
        }
        ((far - widest.max(near)) / (far - near)).clamp(0.0, 1.0)
    }

    /// How deep the moving point at `preview` lies inside the obstacles' clearances, px.
    /// A clearance that holds the target (a grasp next to the other box, a drop point
    /// beside it) reaches no closer than the straight way from here to the target, as
    /// [`route`] takes that way past it: the point may come as close as the way in needs.
    fn intrusion(&self, preview: &Preview) -> f32 {
        let point = self.point(preview);
        let start = self.point(&Preview::now(preview.fingers));
        let target = self.target.position;
        self.obstacles
            .iter()
            .map(|o| {
                let clearance = if o.position.distance(target) < o.clearance {
                    o.clearance
                        .min(distance_to_segment(o.position, start, target))
                } else {
                    o.clearance
                };
                Obstacle { clearance, ..*o }.depth_at(point)
            })
            .sum()
    }

    /// The cost-to-go at `preview`: route length of the moving point to the target
    /// around the obstacles, heading error, finger error, and how deep it lies inside a
    /// clearance. Turning does not count while the gripper starts inside a clearance
    /// (the open fingers would sweep the box): the heading error is then the larger of
    /// now and the preview.
    pub fn cost(&self, preview: &Preview, start_inside: bool) -> f32 {
        let point = self.point(preview);
        let here = Pose2::new(to_world(self.gripper, point), self.gripper.angle);
        let within_px = (self.tolerance.0 - AIM_INSIDE.0).max(0.0);
        let within_rad = (self.tolerance.1 - AIM_INSIDE.1).max(0.0);
        let route_px = match &self.route_field {
            Some(field) => field.length(here.position),
            None => {
                let goal = self.target.position - point;
                let waypoint = route(goal, &obstacles_from(&self.obstacles, point), here);
                waypoint.length() + (goal - waypoint).length()
            }
        };
        let length = (route_px - within_px).max(0.0);
        let mut heading = wrap_angle(self.target.angle - preview.pose.angle).abs();
        if start_inside {
            heading = heading.max(wrap_angle(self.target.angle).abs());
        }
        let heading = (heading - within_rad).max(0.0);
        let fingers = self.fingers.map_or(0.0, |(low, high)| {
            (low - preview.fingers).max(preview.fingers - high).max(0.0)
        });
        let pull = self
            .pull
            .map_or(0.0, |pull| pull.cost(preview.pose, preview.fingers));
        length
            + heading * self.heading_px_per_rad
            + fingers * FINGER_PX
            + INTRUSION_COST * self.intrusion(preview)
            + pull
    }

    /// Whether the gripper at `now` lies so deep inside a clearance that turning would
    /// sweep a box (past [`TURN_FREE_PX`]).
    fn starts_inside(&self, now: &Preview) -> bool {
        self.intrusion(now) > TURN_FREE_PX
    }

    /// The cost-to-go where the gripper is now, with its fingers at `fingers`.
    pub fn cost_now(&self, fingers: f32) -> f32 {
        let now = Preview::now(fingers);
        self.cost(&now, self.starts_inside(&now))
    }
}

/// How far pressing a command gets towards a goal: the best point along its preview.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gain {
    /// Cost-to-go now less the cost at the best point of the preview, px.
    pub px: f32,
    /// Time at full speed to that point, s.
    pub time_s: f32,
    /// Cost-to-go left there, px (0: the phase's target within its tolerance).
    pub left_px: f32,
}

impl Gain {
    /// Progress per second on the way to the best point, at full speed.
    pub fn rate(&self) -> f32 {
        self.px / self.time_s.max(PREVIEW_STEP_S)
    }
}

/// Time between preview poses, s.
const PREVIEW_STEP_S: f32 = HORIZON_S / PREVIEW_STEPS as f32;

/// How much closer to `goal` `command` (a gripper command at full speed) gets the gripper
/// at the best point along the arrows' horizon, and when: the preview stops where the
/// moving point would go deeper into a clearance past [`PUSHING_PX`] (it would push a
/// box there) or leave the goal's [`WayIn`]; the walls stop the gripper as the scene's
/// do. No gain (`px` 0) when no point of the preview is better than now.
pub fn gain(goal: &CostToGo, fingers: f32, command: [f32; 4]) -> Gain {
    let now = Preview::now(fingers);
    // What the last accepted preview pose measured, carried to the next step.
    let mut reached_intrusion = goal.intrusion(&now);
    let mut reached_off_line = goal.way_in.map_or(0.0, |way| way.off_line(now.pose));
    let start_inside = goal.starts_inside(&now);
    let start_cost = goal.cost(&now, start_inside);
    let mut best = Gain {
        px: 0.0,
        time_s: 0.0,
        left_px: start_cost,
    };
    let mut reached = now;
    for k in 1..=PREVIEW_STEPS {
        let next = goal.inside_arena(&reached, reached.advance(command, PREVIEW_STEP_S));
        let deeper = goal.intrusion(&next);
        let blocked = deeper > reached_intrusion + 1e-3 && deeper > PUSHING_PX;
        let off = goal.way_in.map_or(0.0, |way| way.off_line(next.pose));
        let off_line = off > 1.0 && off > reached_off_line;
        if blocked || off_line {
            break;
        }
        (reached, reached_intrusion, reached_off_line) = (next, deeper, off);
        let left_px = goal.cost(&reached, start_inside);
        let px = start_cost - left_px;
        if px > best.px {
            best = Gain {
                px,
                time_s: k as f32 * PREVIEW_STEP_S,
                left_px,
            };
        }
    }
    best
}

impl CostToGo {
    /// This goal with its [`RouteField`] (from `cache`, built anew only when the target
    /// or an obstacle moved): the moving point's way in the world, inside the walls.
    pub fn with_route_field(mut self, cache: &mut FieldCache) -> Self {
        let world = |local: Vec2| to_world(self.gripper, local);
        let obstacles: Vec<Obstacle> = self
            .obstacles
            .iter()
            .map(|o| Obstacle {
                position: world(o.position),
                ..*o
            })
            .collect();
        // A held box goes as far as the walls let it (the gripper behind it stays inside
        // the arena's limit).
        let bound = match self.carried {
            None => ARENA_LIMIT,
            Some(_) => Vec2::new(ARENA_WIDTH, ARENA_HEIGHT) / 2.0 - Vec2::splat(HELD_BOX_HALF_PX),
        };
        self.route_field = Some(cache.field(world(self.target.position), &obstacles, bound));
        self
    }
}
