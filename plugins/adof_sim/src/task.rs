//! Task progress: a box is *held* while it touches both fingers (within [`TOUCH_PX`]), *delivered* while its
//! centre is within the delivery radius of the goal and it is not held; the episode is
//! complete when both boxes have been delivered ([`Completion::EachDelivered`], the
//! default) or are delivered at once ([`Completion::BothAtOnce`]). Changes are sent as
//! messages.

use bevy::prelude::*;
use bevy_rapier2d::parry::math::Pose;
use bevy_rapier2d::parry::query::distance;
use bevy_rapier2d::prelude::Collider;

use crate::scene::{SceneClock, SceneEntities};

/// A box counts as touching a finger up to this gap between their shapes, px.
pub const TOUCH_PX: f32 = 1.0;

/// Default delivery radius: the goal's radius (10 px) plus half the large box (15 px), so
/// a delivered box covers the goal marker's centre region.
pub const DEFAULT_DELIVERY_RADIUS: f32 = 25.0;

/// How far a box centre may be from the goal to count as delivered, px.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct DeliveryRadius(pub f32);

impl Default for DeliveryRadius {
    fn default() -> Self {
        Self(DEFAULT_DELIVERY_RADIUS)
    }
}

/// When a run is complete.
#[derive(
    Resource,
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    Reflect,
)]
#[reflect(Resource)]
#[serde(rename_all = "kebab-case")]
pub enum Completion {
    /// Each box has been delivered once since the reset (pushing it off the goal later
    /// does not undo it): the user brings one box, then the other.
    #[default]
    EachDelivered,
    /// Both boxes lie on the goal at the same time (a packing task on top: the second
    /// box must be placed without pushing the first off).
    BothAtOnce,
}

impl Completion {
    /// The rule by its settings name (`each-delivered`, `both-at-once`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "each-delivered" => Some(Self::EachDelivered),
            "both-at-once" => Some(Self::BothAtOnce),
            _ => None,
        }
    }
}

/// Per-scene progress towards the goal.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct TaskProgress {
    /// Whether each box is held between both fingers.
    pub held: [bool; 2],
    /// Whether each box is delivered (on the goal, not held) now.
    pub delivered: [bool; 2],
    /// Whether each box counts as done under the [`Completion`] rule: delivered at some
    /// time since the reset, or delivered now.
    pub done: [bool; 2],
    /// Step at which the run became complete (both boxes done).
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

/// Both boxes are done (see [`Completion`]): the episode is complete.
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
