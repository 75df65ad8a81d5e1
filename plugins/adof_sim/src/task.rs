//! Task progress: when a box is held, delivered, and the run complete.
//!
//! Task progress: a box is *held* while it touches both fingers (within [`TOUCH_PX`]), *delivered* while its
//! centre is within the delivery radius of the goal and it is not held; the episode is
//! complete when both boxes have been delivered ([`Completion::EachDelivered`], the
//! default) or are delivered at once ([`Completion::BothAtOnce`]). Changes are sent as
//! messages.

use bevy::prelude::*;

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

impl TaskProgress {
    /// The progress at the start of a task that asks only for the boxes `asked` marks:
    /// the others count as done from the start. Under [`Completion::EachDelivered`] a box
    /// once done stays done, so the run completes when the asked boxes are delivered.
    pub fn asking_for(asked: [bool; 2]) -> Self {
        Self {
            done: asked.map(|a| !a),
            ..Self::default()
        }
    }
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
