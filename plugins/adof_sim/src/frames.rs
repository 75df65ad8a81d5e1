//! The dataset's canvas frame against Bevy's world frame, and poses.
//!
//! Frames: the dataset's canvas frame (origin top-left, y down, clockwise-positive angles)
//! against Bevy's world frame (origin at the arena centre, y up, counter-clockwise angles).
//!
//! Mirroring y flips the sign of every angle and of every sideways coordinate, so the
//! gripper's frame in the data (+x towards the fingers, +y sideways, positive rotation
//! towards +y) is the world gripper frame with y negated.

use bevy::math::{Vec2, Vec3};
use bevy::prelude::{Quat, Reflect, Transform};

use crate::constants::{ARENA_HEIGHT, ARENA_WIDTH};

/// A 2D pose: position and angle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Reflect)]
pub struct Pose2 {
    /// Position.
    pub position: Vec2,
    /// Angle in radians.
    pub angle: f32,
}

impl Pose2 {
    /// A pose from its parts.
    pub fn new(position: Vec2, angle: f32) -> Self {
        Self { position, angle }
    }

    /// The pose held by a 2D transform (rotation about z).
    pub fn from_transform(transform: &Transform) -> Self {
        let (axis_z, _, _) = transform.rotation.to_euler(bevy::math::EulerRot::ZYX);
        Self::new(transform.translation.truncate(), axis_z)
    }

    /// A transform at this pose, keeping `z` for drawing order.
    pub fn to_transform(self, z: f32) -> Transform {
        Transform::from_translation(Vec3::new(self.position.x, self.position.y, z))
            .with_rotation(Quat::from_rotation_z(self.angle))
    }

    /// `other` expressed in this pose's frame.
    pub fn relative(&self, other: &Pose2) -> Pose2 {
        let offset = Vec2::from_angle(-self.angle).rotate(other.position - self.position);
        Pose2::new(offset, wrap_angle(other.angle - self.angle))
    }

    /// A point given in this pose's frame, in the parent frame.
    pub fn transform_point(&self, local: Vec2) -> Vec2 {
        self.position + Vec2::from_angle(self.angle).rotate(local)
    }
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(angle: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// A canvas pose (pixels from the top-left, y down, clockwise angle) in the world frame.
pub fn canvas_to_world(canvas: Pose2) -> Pose2 {
    Pose2::new(
        Vec2::new(
            canvas.position.x - ARENA_WIDTH / 2.0,
            ARENA_HEIGHT / 2.0 - canvas.position.y,
        ),
        -canvas.angle,
    )
}

/// A world pose in canvas coordinates (inverse of [`canvas_to_world`]).
pub fn world_to_canvas(world: Pose2) -> Pose2 {
    Pose2::new(
        Vec2::new(
            world.position.x + ARENA_WIDTH / 2.0,
            ARENA_HEIGHT / 2.0 - world.position.y,
        ),
        -world.angle,
    )
}

/// A pose relative to the gripper in the world's gripper frame, as the dataset writes it
/// (y and angle mirrored). Its own inverse.
pub fn mirror(relative: Pose2) -> Pose2 {
    Pose2::new(
        Vec2::new(relative.position.x, -relative.position.y),
        wrap_angle(-relative.angle),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canvas_round_trip_and_mirroring() {
        let canvas = Pose2::new(Vec2::new(100.0, 50.0), 0.3);
        let world = canvas_to_world(canvas);
        assert_eq!(world.position, Vec2::new(-300.0, 250.0));
        let back = world_to_canvas(world);
        assert!((back.position - canvas.position).length() < 1e-4);
        assert!((back.angle - canvas.angle).abs() < 1e-6);
        // A point below the gripper on the canvas (canvas +y) is at world -y.
        let gripper = canvas_to_world(Pose2::new(Vec2::new(400.0, 300.0), 0.0));
        let below = canvas_to_world(Pose2::new(Vec2::new(400.0, 310.0), 0.0));
        assert_eq!(
            mirror(gripper.relative(&below)).position,
            Vec2::new(0.0, 10.0)
        );
    }

    #[test]
    fn wrap_angle_stays_in_half_open_interval() {
        use std::f32::consts::PI;
        for k in -20..20 {
            let a = wrap_angle(k as f32 * 0.7);
            assert!(a > -PI && a <= PI + 1e-6, "{a}");
        }
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
    }
}
