//! The benchmark's baseline: the same scene directly on rapier2d.
//!
//! The benchmark's baseline: the same scene built directly on rapier2d, without Bevy,
//! driven by the same command, finger, friction and arena rules as the plugins.

use adof_sim::constants::*;
use adof_sim::frames::Pose2;
use adof_sim::{
    ARENA_LIMIT, Finger, FloorFriction, GripperCommand, Layout, finger_pose, wall_rects,
};
use bevy::math::Vec2;
use bevy_rapier2d::prelude::Velocity;
use bevy_rapier2d::rapier::prelude::*;

/// One scene as plain rapier sets: gripper, two fingers on prismatic joints, two boxes
/// and four wall colliders.
pub struct RawScene {
    world: PhysicsWorld,
    gripper: RigidBodyHandle,
    fingers: [(RigidBodyHandle, ImpulseJointHandle, Finger); 2],
    boxes: [(RigidBodyHandle, FloorFriction); 2],
    dt: f32,
}

fn pose_of(body: &RigidBody) -> Pose2 {
    Pose2::new(body.translation(), body.rotation().angle())
}

fn body_at(builder: RigidBodyBuilder, pose: Pose2) -> RigidBodyBuilder {
    builder.translation(pose.position).rotation(pose.angle)
}

impl RawScene {
    /// The scene at `layout`, stepped at `step_hz`.
    pub fn new(layout: &Layout, step_hz: f64) -> Self {
        let dt = (1.0 / step_hz) as f32;
        let mut world = PhysicsWorld::new();
        world.gravity = Vec2::ZERO;
        world.integration_parameters.dt = dt;
        world.integration_parameters.length_unit = PIXELS_PER_METRE;
        let density = mass_kg(BOX_DENSITY, 1.0);

        let (gripper, _) = world.insert(
            body_at(RigidBodyBuilder::kinematic_velocity_based(), layout.gripper),
            ColliderBuilder::cuboid(GRIPPER_SIZE[0] / 2.0, GRIPPER_SIZE[1] / 2.0),
        );
        let fingers = [1.0_f32, -1.0].map(|side| {
            let (body, _) = world.insert(
                body_at(
                    RigidBodyBuilder::dynamic(),
                    finger_pose(layout.gripper, side),
                )
                .can_sleep(false),
                ColliderBuilder::cuboid(FINGER_SIZE[0] / 2.0, FINGER_SIZE[1] / 2.0)
                    .density(density),
            );
            let [near, far] = FINGER_TRAVEL;
            let limits = if side > 0.0 {
                [near, far]
            } else {
                [-far, -near]
            };
            let joint = PrismaticJointBuilder::new(Vec2::Y)
                .local_anchor1(Vec2::new(FINGER_OFFSET_X, 0.0))
                .limits(limits)
                .motor_velocity(0.0, FINGER_MOTOR_GAIN)
                .motor_max_force(force_px(FINGER_MOTOR_FORCE_N))
                .contacts_enabled(false);
            let handle = world.impulse_joints.insert(gripper, body, joint, true);
            (body, handle, Finger { side })
        });
        let boxes = [0, 1].map(|index| {
            let size = BOX_SIZES[index];
            let (body, _) = world.insert(
                body_at(RigidBodyBuilder::dynamic(), layout.boxes[index]),
                ColliderBuilder::cuboid(size / 2.0, size / 2.0)
                    .density(density)
                    .friction(BOX_FRICTION)
                    .restitution(BOX_RESTITUTION),
            );
            let activation = world.bodies[body].activation_mut();
            activation.normalized_linear_threshold = SLEEP_LINEAR_THRESHOLD;
            activation.angular_threshold = SLEEP_ANGULAR_THRESHOLD;
            (body, FloorFriction::for_box(size))
        });
        for (centre, extent) in wall_rects() {
            world
                .colliders
                .insert(ColliderBuilder::cuboid(extent.x, extent.y).translation(centre));
        }
        Self {
            world,
            gripper,
            fingers,
            boxes,
            dt,
        }
    }

    /// One physics step under `command`, with the plugins' rules before and after it.
    /// Bodies and joints are borrowed mutably only to change them: rapier treats every
    /// mutable borrow as a user change and does extra work for it in the next step.
    pub fn step(&mut self, command: &GripperCommand) {
        let world = &mut self.world;
        let gripper = &world.bodies[self.gripper];
        let velocity = command.world_velocity(&pose_of(gripper));
        if gripper.linvel() != velocity.linear || gripper.angvel() != velocity.angular {
            let gripper = &mut world.bodies[self.gripper];
            gripper.set_linvel(velocity.linear, true);
            gripper.set_angvel(velocity.angular, true);
        }
        let grasp = command.sanitized()[3];
        for (_, joint, finger) in &self.fingers {
            let target = finger.motor_velocity(grasp);
            let current = world
                .impulse_joints
                .get(*joint)
                .and_then(|j| j.data.motor(JointAxis::LinX));
            if current.map(|m| m.target_vel) != Some(target)
                && let Some(joint) = world.impulse_joints.get_mut(*joint, true)
            {
                joint
                    .data
                    .set_motor_velocity(JointAxis::LinX, target, FINGER_MOTOR_GAIN);
            }
        }
        for (handle, friction) in &self.boxes {
            let body = &world.bodies[*handle];
            let before = Velocity {
                linear: body.linvel(),
                angular: body.angvel(),
            };
            if before.linear != Vec2::ZERO || before.angular != 0.0 {
                let after = friction.slow_down(before, self.dt);
                let body = &mut world.bodies[*handle];
                body.set_linvel(after.linear, false);
                body.set_angvel(after.angular, false);
            }
        }
        world.step();
        let moving = [self.gripper, self.fingers[0].0, self.fingers[1].0];
        for handle in moving.into_iter().chain(self.boxes.iter().map(|b| b.0)) {
            let position = world.bodies[handle].translation();
            let clamped = position.clamp(-ARENA_LIMIT, ARENA_LIMIT);
            if clamped != position {
                world.bodies[handle].set_translation(clamped, false);
            }
        }
    }

    /// The poses of gripper, fingers and boxes (the order of `adof_sim::scene_poses`).
    pub fn poses(&self) -> [Pose2; 5] {
        let pose = |h: RigidBodyHandle| pose_of(&self.world.bodies[h]);
        [
            pose(self.gripper),
            pose(self.fingers[0].0),
            pose(self.fingers[1].0),
            pose(self.boxes[0].0),
            pose(self.boxes[1].0),
        ]
    }
}
