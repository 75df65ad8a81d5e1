//! Scene layouts: seeded, from a recorded row, and the event that applies one.
//!
//! Scene layouts: the original's seeded random placement, placement from a recorded row,
//! and the [`ResetScene`] event that moves a scene's bodies to a layout.

use adof_data::reference_data::ReferenceRow;
use bevy::prelude::*;
use bevy_rapier2d::prelude::Velocity;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::components::{Finger, GripperCommand, SceneClock, SceneEntities, SimScene, Spikes};
use crate::constants::{ARENA_HEIGHT, ARENA_WIDTH};
use crate::constants::{FINGER_OFFSET_X, FINGER_TRAVEL};
use crate::frames::{Pose2, mirror};
use crate::task::TaskProgress;

/// Where the goal, the gripper and the boxes are, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Layout {
    /// Gripper pose.
    pub gripper: Pose2,
    /// Small and large box poses.
    pub boxes: [Pose2; 2],
    /// Goal position.
    pub goal: Vec2,
}

impl Layout {
    /// The original's distribution: every position uniform in the middle three fifths of
    /// each arena axis, gripper and box angles uniform; overlaps are not prevented.
    /// The same seed always gives the same layout.
    pub fn random(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let half = Vec2::new(ARENA_WIDTH, ARENA_HEIGHT) * 0.3;
        let position = |rng: &mut ChaCha8Rng| {
            Vec2::new(
                rng.random_range(-half.x..=half.x),
                rng.random_range(-half.y..=half.y),
            )
        };
        let goal = position(&mut rng);
        let gripper_position = position(&mut rng);
        let gripper = Pose2::new(
            gripper_position,
            rng.random_range(-std::f32::consts::PI..std::f32::consts::PI),
        );
        let random_box = |rng: &mut ChaCha8Rng| {
            let p = position(rng);
            Pose2::new(
                p,
                rng.random_range(-std::f32::consts::PI..std::f32::consts::PI),
            )
        };
        let boxes = [random_box(&mut rng), random_box(&mut rng)];
        Self {
            gripper,
            boxes,
            goal,
        }
    }

    /// The layout whose poses relative to a gripper at `gripper` match a recorded row.
    pub fn from_reference_row(row: &ReferenceRow, gripper: Pose2) -> Self {
        let relative = |x: f64, y: f64, angle: f64| {
            mirror(Pose2::new(Vec2::new(x as f32, y as f32), angle as f32))
        };
        let place = |local: Pose2| {
            Pose2::new(
                gripper.transform_point(local.position),
                gripper.angle + local.angle,
            )
        };
        let [tx, ty] = row.target;
        let [ax, ay, aa] = row.box1;
        let [bx, by, ba] = row.box2;
        Self {
            gripper,
            boxes: [place(relative(ax, ay, aa)), place(relative(bx, by, ba))],
            goal: place(relative(tx, ty, 0.0)).position,
        }
    }
}

/// Moves every body of scene `entity` to `layout`, stops them, opens the fingers, clears
/// the command, the task progress and the clock.
#[derive(EntityEvent, Debug, Clone, Copy)]
pub struct ResetScene {
    /// The [`SimScene`] to reset.
    pub entity: Entity,
    /// Where to put everything.
    pub layout: Layout,
}

/// Replaces `scene` by a new one with `seed` and `spikes`: a fresh physics world, laid out
/// from the seed. Unlike [`ResetScene`], nothing carries over from earlier play (rapier's
/// contact caches, sleep state and solver order), so a run started this way replays
/// exactly in another app.
pub fn respawn_scene(commands: &mut Commands, scene: Entity, seed: u64, spikes: bool) {
    commands.entity(scene).despawn();
    commands.spawn((SimScene { seed }, Spikes(spikes)));
}

pub(crate) fn reset_scene(
    reset: On<ResetScene>,
    mut scenes: Query<(&SceneEntities, &mut TaskProgress, &mut SceneClock)>,
    mut bodies: Query<(&mut Transform, Option<&mut Velocity>)>,
    mut commands_query: Query<&mut GripperCommand>,
    fingers: Query<&Finger>,
) -> Result {
    let (parts, mut progress, mut clock) = scenes.get_mut(reset.entity)?;
    let layout = reset.layout;
    let mut place = |entity: Entity, pose: Pose2| -> Result {
        let (mut transform, velocity) = bodies.get_mut(entity)?;
        *transform = pose.to_transform(transform.translation.z);
        if let Some(mut velocity) = velocity {
            *velocity = Velocity::zero();
        }
        Ok(())
    };
    place(parts.gripper, layout.gripper)?;
    for finger in parts.fingers {
        place(
            finger,
            finger_pose(layout.gripper, fingers.get(finger)?.side),
        )?;
    }
    for (entity, pose) in parts.boxes.iter().zip(layout.boxes) {
        place(*entity, pose)?;
    }
    place(parts.goal, Pose2::new(layout.goal, 0.0))?;
    *commands_query.get_mut(parts.gripper)? = GripperCommand::default();
    *progress = TaskProgress::default();
    *clock = SceneClock::default();
    Ok(())
}

/// Where an open finger sits for a gripper at `gripper_pose`.
pub fn finger_pose(gripper_pose: Pose2, side: f32) -> Pose2 {
    let local = Vec2::new(FINGER_OFFSET_X, side * FINGER_TRAVEL[1]);
    Pose2::new(gripper_pose.transform_point(local), gripper_pose.angle)
}
