//! Commands turned into motion before each physics step.
//!
//! Turning the command into motion before each physics step: gripper velocity, finger
//! motors, floor friction on the boxes, and the spike colliders.

use bevy::prelude::*;
use bevy_rapier2d::prelude::*;

use crate::components::{
    Finger, FloorFriction, Gripper, GripperCommand, SceneEntities, SimBox, Spikes,
};
use crate::constants::{FINGER_MOTOR_GAIN, FINGER_SPEED, ROTATION_SPEED, TRANSLATION_SPEED};
use crate::frames::Pose2;
use crate::scene::box_collider;

impl GripperCommand {
    /// The command made safe: non-finite values become 0, each value is clamped to [-1, 1],
    /// and the forward/sideways part is clipped to unit length, as in the original.
    pub fn sanitized(&self) -> [f32; 4] {
        let mut c = self.0.map(|v| {
            if v.is_finite() {
                v.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        });
        let length = Vec2::new(c[0], c[1]).length();
        if length > 1.0 {
            c[0] /= length;
            c[1] /= length;
        }
        c
    }

    /// The gripper's world velocity for this command at `pose`: translation is in the
    /// gripper frame (data +y is world -y), positive rotation turns towards data +y.
    pub fn world_velocity(&self, pose: &Pose2) -> Velocity {
        let [forward, sideways, rotation, _] = self.sanitized();
        let local = Vec2::new(forward, -sideways) * TRANSLATION_SPEED;
        Velocity {
            linear: Vec2::from_angle(pose.angle).rotate(local),
            angular: -rotation * ROTATION_SPEED,
        }
    }
}

impl Finger {
    /// The motor speed along the joint axis for a grasp command in [-1, 1]: closing
    /// (positive) moves the finger towards the gripper's centre line.
    pub fn motor_velocity(&self, grasp: f32) -> f32 {
        -self.side * grasp * FINGER_SPEED
    }
}

pub(crate) fn drive_gripper(
    mut grippers: Query<(&GripperCommand, &Transform, &mut Velocity), With<Gripper>>,
) {
    for (command, transform, mut velocity) in &mut grippers {
        let target = command.world_velocity(&Pose2::from_transform(transform));
        velocity.set_if_neq(target);
    }
}

pub(crate) fn drive_fingers(
    scenes: Query<&SceneEntities>,
    commands: Query<&GripperCommand>,
    mut fingers: Query<(&Finger, &mut ImpulseJoint)>,
) {
    for parts in &scenes {
        let Ok(command) = commands.get(parts.gripper) else {
            continue;
        };
        let grasp = command.sanitized()[3];
        for entity in parts.fingers {
            let Ok((finger, mut joint)) = fingers.get_mut(entity) else {
                continue;
            };
            let target = finger.motor_velocity(grasp);
            let current = match &joint.data {
                TypedJoint::PrismaticJoint(prismatic) => prismatic.motor().map(|m| m.target_vel),
                _ => None,
            };
            if current != Some(target)
                && let TypedJoint::PrismaticJoint(prismatic) = &mut joint.data
            {
                prismatic.set_motor_velocity(target, FINGER_MOTOR_GAIN);
            }
        }
    }
}

impl FloorFriction {
    /// `velocity` after `dt` seconds of floor friction alone: each part loses at most its
    /// deceleration times `dt` and stops rather than reversing.
    pub fn slow_down(&self, velocity: Velocity, dt: f32) -> Velocity {
        let speed = velocity.linear.length();
        let linear = if speed <= self.linear * dt {
            Vec2::ZERO
        } else {
            velocity.linear * (1.0 - self.linear * dt / speed)
        };
        let spin = velocity.angular.abs();
        let angular = if spin <= self.angular * dt {
            0.0
        } else {
            velocity.angular * (1.0 - self.angular * dt / spin)
        };
        Velocity { linear, angular }
    }
}

pub(crate) fn apply_floor_friction(
    time: Res<Time>,
    mut boxes: Query<(&FloorFriction, &mut Velocity)>,
) {
    let dt = time.delta_secs();
    for (friction, mut velocity) in &mut boxes {
        if velocity.linear != Vec2::ZERO || velocity.angular != 0.0 {
            *velocity = friction.slow_down(*velocity, dt);
        }
    }
}

pub(crate) fn apply_spikes(
    scenes: Query<(&Spikes, &SceneEntities), Changed<Spikes>>,
    mut boxes: Query<(&SimBox, &mut Collider)>,
) {
    for (spikes, parts) in &scenes {
        for entity in parts.boxes {
            if let Ok((sim_box, mut collider)) = boxes.get_mut(entity) {
                *collider = box_collider(sim_box.size, spikes.0);
            }
        }
    }
}
