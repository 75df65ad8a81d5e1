//! adof_sim: the paper's 2D scene (a gripper with two fingers, two boxes with optional
//! spikes, a goal, four walls) as Bevy plugins on rapier2d, the same with a window or
//! headless.
//!
//! Add [`SimPlugin`] and spawn [`SimScene`]s (or let the plugin spawn them); write each
//! gripper's [`GripperCommand`] in [`SimSystems::Input`]; read [`GripperState`] and the
//! task messages after [`SimSystems::Observe`]. Every scene is its own rapier context, so
//! many run side by side in one app.
#![warn(missing_docs)]

mod actuation;
mod arena;
pub mod constants;
pub mod frames;
mod hash;
pub mod headless;
mod layout;
mod link;
mod observation;
pub mod random_commands;
mod scene;
mod state;
mod task;

use bevy::prelude::*;
use bevy::transform::TransformPlugin;
use bevy_rapier2d::prelude::*;

pub use arena::ARENA_LIMIT;
pub use hash::{hash_floats, scene_hash, scene_poses};
pub use layout::{Layout, ResetScene, respawn_scene};
pub use observation::{
    GripperObservation, ObservationRequest, ObservationSettings, ObservationSource,
};
pub use scene::{
    Finger, FloorFriction, Goal, Gripper, GripperCommand, InScene, KeptInArena, SceneClock,
    SceneEntities, SceneParts, SimBox, SimScene, Spikes, Wall, box_collider, finger_pose,
    wall_rects,
};
pub use state::GripperState;
pub use task::{
    BoxDelivered, BoxGrasped, BoxReleased, Completion, DEFAULT_DELIVERY_RADIUS, DeliveryRadius,
    EpisodeComplete, TaskProgress,
};

/// The names most users need.
pub mod prelude {
    pub use crate::{
        EpisodeComplete, Gripper, GripperCommand, GripperState, Layout, ResetScene, SceneEntities,
        SimPlugin, SimScene, SimSystems, Spikes, TaskProgress,
    };
}

/// Ordering of the scene's work inside `FixedUpdate`, around rapier's sets.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimSystems {
    /// Write each gripper's [`GripperCommand`] here (devices, simulated users, tests).
    Input,
    /// Commands become velocities and motors; floor friction; spike colliders; bodies of
    /// new scenes are created (in a fixed order).
    Actuate,
    /// After the physics step: bodies are clamped inside the arena.
    Constrain,
    /// [`GripperState`], task progress and the scene clock are updated.
    Observe,
}

/// The physics step rate the [`SimPlugin`] was built with, steps per second, as given
/// (`Time<Fixed>` keeps whole nanoseconds and cannot give 30 Hz back exactly; a replay
/// needs the very rate to step rapier with the same f32 step).
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct StepRate(pub f64);

/// The 2D scene: rapier physics in `FixedUpdate` at a fixed rate, the scene's systems, and
/// optionally some scenes spawned at startup.
#[derive(Debug, Clone)]
pub struct SimPlugin {
    /// Physics steps per second (the original ran at about 30).
    pub step_hz: f64,
    /// Scenes spawned at startup, with seeds `seed`, `seed + 1`, ...
    pub startup_scenes: usize,
    /// Seed of the first startup scene.
    pub seed: u64,
    /// Whether the startup scenes' boxes carry spikes.
    pub spikes: bool,
    /// Delivery radius around the goal, px.
    pub delivery_radius: f32,
    /// When a run is complete.
    pub completion: Completion,
}

impl Default for SimPlugin {
    fn default() -> Self {
        Self {
            step_hz: constants::DEFAULT_STEP_HZ,
            startup_scenes: 1,
            seed: 0,
            spikes: false,
            delivery_radius: DEFAULT_DELIVERY_RADIUS,
            completion: Completion::default(),
        }
    }
}

impl SimPlugin {
    /// No scenes at startup: the app spawns its own [`SimScene`]s.
    pub fn without_scenes() -> Self {
        Self {
            startup_scenes: 0,
            ..default()
        }
    }
}

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<TransformPlugin>() {
            app.add_plugins(TransformPlugin);
        }
        app.add_plugins(
            RapierPhysicsPlugin::<NoUserData>::default()
                .with_custom_initialization(RapierContextInitialization::NoAutomaticRapierContext)
                .in_fixed_schedule(),
        )
        .insert_resource(TimestepMode::Fixed {
            dt: (1.0 / self.step_hz) as f32,
            substeps: 1,
        })
        .insert_resource(Time::<Fixed>::from_hz(self.step_hz))
        .insert_resource(StepRate(self.step_hz))
        .insert_resource(DeliveryRadius(self.delivery_radius))
        .insert_resource(self.completion)
        .add_message::<BoxGrasped>()
        .add_message::<BoxReleased>()
        .add_message::<BoxDelivered>()
        .add_message::<EpisodeComplete>()
        .add_observer(scene::populate_scene)
        .add_observer(layout::reset_scene)
        .configure_sets(
            FixedUpdate,
            (SimSystems::Input, SimSystems::Actuate)
                .chain()
                .before(PhysicsSet::SyncBackend),
        )
        .configure_sets(
            FixedUpdate,
            (SimSystems::Constrain, SimSystems::Observe)
                .chain()
                .after(PhysicsSet::Writeback),
        )
        .add_systems(
            FixedUpdate,
            (
                (
                    actuation::apply_spikes,
                    actuation::drive_gripper,
                    actuation::drive_fingers,
                    actuation::apply_floor_friction,
                    link::create_bodies_in_order
                        .run_if(any_with_component::<link::AwaitingPhysics>),
                )
                    .chain()
                    .in_set(SimSystems::Actuate),
                arena::keep_inside_arena.in_set(SimSystems::Constrain),
                (task::advance_clock, state::observe_state, task::track_task)
                    .chain()
                    .in_set(SimSystems::Observe),
            ),
        );
        let (count, seed, spikes) = (self.startup_scenes, self.seed, self.spikes);
        if count > 0 {
            app.add_systems(Startup, move |mut commands: Commands| {
                for i in 0..count as u64 {
                    commands.spawn((SimScene { seed: seed + i }, Spikes(spikes)));
                }
            });
        }
    }
}
