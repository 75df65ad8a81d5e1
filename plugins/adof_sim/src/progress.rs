//! Each fixed step's clock, gripper state and task progress after physics.
//!
//! Each fixed step's bookkeeping after physics: the scene clock, the gripper's
//! [`GripperState`] and the task's progress with its messages.

use bevy::prelude::*;
use bevy_rapier2d::parry::math::Pose;
use bevy_rapier2d::parry::query::distance;
use bevy_rapier2d::prelude::Collider;

use crate::components::{GripperCommand, SceneClock, SceneEntities};
use crate::frames::Pose2;
use crate::state::GripperState;
use crate::task::{
    BoxDelivered, BoxGrasped, BoxReleased, Completion, DeliveryRadius, EpisodeComplete, TOUCH_PX,
    TaskProgress,
};

pub(crate) fn observe_state(
    scenes: Query<&SceneEntities>,
    transforms: Query<&Transform>,
    mut grippers: Query<(&GripperCommand, &mut GripperState)>,
) {
    for parts in &scenes {
        let pose = |e: Entity| transforms.get(e).map(Pose2::from_transform);
        let (Ok(gripper), Ok(goal), Ok(small), Ok(large), Ok(first), Ok(second)) = (
            pose(parts.gripper),
            pose(parts.goal),
            pose(parts.boxes[0]),
            pose(parts.boxes[1]),
            pose(parts.fingers[0]),
            pose(parts.fingers[1]),
        ) else {
            continue;
        };
        if let Ok((command, mut state)) = grippers.get_mut(parts.gripper) {
            *state = GripperState::from_world(command.0, gripper, goal.position, [small, large])
                .with_fingers(gripper, [first, second]);
        }
    }
}

pub(crate) fn advance_clock(mut clocks: Query<&mut SceneClock>) {
    for mut clock in &mut clocks {
        clock.steps += 1;
    }
}

/// Messages `track_task` may send.
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct TaskMessages<'w> {
    grasped: MessageWriter<'w, BoxGrasped>,
    released: MessageWriter<'w, BoxReleased>,
    delivered: MessageWriter<'w, BoxDelivered>,
    complete: MessageWriter<'w, EpisodeComplete>,
}

pub(crate) fn track_task(
    radius: Res<DeliveryRadius>,
    completion: Res<Completion>,
    mut scenes: Query<(Entity, &SceneEntities, &SceneClock, &mut TaskProgress)>,
    bodies: Query<(&Transform, &Collider)>,
    transforms: Query<&Transform>,
    mut messages: TaskMessages,
) {
    for (scene, parts, clock, mut progress) in &mut scenes {
        let Ok(goal) = transforms.get(parts.goal) else {
            continue;
        };
        let mut next = *progress;
        for (box_index, &entity) in parts.boxes.iter().enumerate() {
            let Ok((transform, shape)) = bodies.get(entity) else {
                continue;
            };
            // Measured on the shapes rather than taken from contact events, which a
            // resting box stops receiving while the fingers open.
            let held = parts.fingers.iter().all(|&f| {
                bodies.get(f).is_ok_and(|(finger, finger_shape)| {
                    gap(transform, shape, finger, finger_shape) <= TOUCH_PX
                })
            });
            let near = transform
                .translation
                .truncate()
                .distance(goal.translation.truncate())
                <= radius.0;
            next.held[box_index] = held;
            next.delivered[box_index] = near && !held;
            next.done[box_index] = match *completion {
                Completion::EachDelivered => progress.done[box_index] || next.delivered[box_index],
                Completion::BothAtOnce => next.delivered[box_index],
            };
            if held && !progress.held[box_index] {
                messages.grasped.write(BoxGrasped { scene, box_index });
            }
            if !held && progress.held[box_index] {
                messages.released.write(BoxReleased { scene, box_index });
            }
            if next.delivered[box_index] && !progress.delivered[box_index] {
                messages.delivered.write(BoxDelivered { scene, box_index });
            }
        }
        if next.completed_at.is_none() && next.done.iter().all(|&d| d) {
            next.completed_at = Some(clock.steps);
            messages.complete.write(EpisodeComplete {
                scene,
                steps: clock.steps,
            });
        }
        progress.set_if_neq(next);
    }
}

/// The distance between two colliders' shapes at their transforms (0 when they overlap).
fn gap(a: &Transform, a_shape: &Collider, b: &Transform, b_shape: &Collider) -> f32 {
    let pose = |t: &Transform| Pose::new(t.translation.truncate(), t.rotation.to_scaled_axis().z);
    distance(&pose(a), &*a_shape.raw, &pose(b), &*b_shape.raw).unwrap_or(f32::INFINITY)
}
