//! Task progress: a box is *held* while it touches both fingers, *delivered* while its
//! centre is within the delivery radius of the goal and it is not held; the episode is
//! complete when both boxes are delivered at once. Changes are sent as messages.

use bevy::prelude::*;
use bevy_rapier2d::prelude::CollidingEntities;

use crate::scene::{SceneClock, SceneEntities};

/// Default delivery radius: the goal's radius (10 px) plus half the large box (15 px), so
/// a delivered box covers the goal marker's centre region.
pub const DEFAULT_DELIVERY_RADIUS: f32 = 25.0;

/// How far a box centre may be from the goal to count as delivered, px.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct DeliveryRadius(pub f32);

impl Default for DeliveryRadius {
    fn default() -> Self {
        Self(DEFAULT_DELIVERY_RADIUS)
    }
}

/// Per-scene progress towards the goal.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TaskProgress {
    /// Whether each box is held between both fingers.
    pub held: [bool; 2],
    /// Whether each box is delivered.
    pub delivered: [bool; 2],
    /// Step at which both boxes were first delivered together.
    pub completed_at: Option<u64>,
}

/// A box became held between both fingers.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxGrasped {
    /// The scene.
    pub scene: Entity,
    /// 0 small, 1 large.
    pub box_index: usize,
}

/// A held box was let go.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxReleased {
    /// The scene.
    pub scene: Entity,
    /// 0 small, 1 large.
    pub box_index: usize,
}

/// A box came to rest at the goal (not held, centre within the delivery radius).
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxDelivered {
    /// The scene.
    pub scene: Entity,
    /// 0 small, 1 large.
    pub box_index: usize,
}

/// Both boxes are delivered: the episode is complete.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeComplete {
    /// The scene.
    pub scene: Entity,
    /// Physics steps from the reset to completion.
    pub steps: u64,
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
    mut scenes: Query<(Entity, &SceneEntities, &SceneClock, &mut TaskProgress)>,
    boxes: Query<(&Transform, &CollidingEntities)>,
    transforms: Query<&Transform>,
    mut messages: TaskMessages,
) {
    for (scene, parts, clock, mut progress) in &mut scenes {
        let Ok(goal) = transforms.get(parts.goal) else {
            continue;
        };
        let mut next = *progress;
        for (box_index, &entity) in parts.boxes.iter().enumerate() {
            let Ok((transform, touching)) = boxes.get(entity) else {
                continue;
            };
            let held = parts.fingers.iter().all(|&f| touching.contains(f));
            let near = transform
                .translation
                .truncate()
                .distance(goal.translation.truncate())
                <= radius.0;
            next.held[box_index] = held;
            next.delivered[box_index] = near && !held;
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
        if next.completed_at.is_none() && next.delivered.iter().all(|&d| d) {
            next.completed_at = Some(clock.steps);
            messages.complete.write(EpisodeComplete {
                scene,
                steps: clock.steps,
            });
        }
        progress.set_if_neq(next);
    }
}
