#![doc = include_str!("../README.md")]

mod actuation;
mod arena;
mod components;
pub mod constants;
pub mod frames;
mod hash;
pub mod headless;
mod layout;
mod link;
mod observation;
mod overlap;
mod progress;
pub mod random_commands;
mod scene;
mod state;
mod task;

use bevy::prelude::*;
use bevy::transform::TransformPlugin;
use bevy_rapier2d::prelude::*;

pub use arena::ARENA_LIMIT;
pub use components::{
    Finger, FloorFriction, Goal, Gripper, GripperCommand, InScene, KeptInArena, SceneClock,
    SceneEntities, SceneParts, SimBox, SimScene, Spikes, Wall,
};
pub use hash::{hash_floats, scene_hash, scene_poses};
pub use layout::{Layout, ResetScene, finger_pose, respawn_scene};
pub use observation::{
    GripperObservation, ObservationRequest, ObservationSettings, ObservationSource,
};
pub use scene::{box_collider, wall_rects};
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
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct StepRate(pub f64);

/// The 2D scene: its systems in `FixedUpdate`, rapier physics (its own, or the host's) and
/// optionally some scenes spawned at startup.
///
/// Inside a host app: add the host's `RapierPhysicsPlugin` (if it has one) before this
/// plugin, which then leaves physics to it; with `step_hz: None` (the default) the host's
/// fixed rate (`Time<Fixed>`, set before or after adding the plugin) is kept and the scene
/// steps at it. An app of the scene alone uses [`SimPlugin::original_rate`].
#[derive(Debug, Clone)]
pub struct SimPlugin {
    /// Physics steps per second. `Some(hz)` sets the app's fixed rate to it (the original
    /// ran at about 30, [`constants::DEFAULT_STEP_HZ`]); `None` keeps the host's fixed rate
    /// and steps the scene at it.
    pub step_hz: Option<f64>,
    /// Add rapier in the fixed schedule, stepping one fixed step per `FixedUpdate`, unless
    /// the host added a `RapierPhysicsPlugin<NoUserData>` already. `false` leaves physics
    /// (its schedule and timestep) to the host in any case.
    pub physics: bool,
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
            step_hz: None,
            physics: true,
            startup_scenes: 1,
            seed: 0,
            spikes: false,
            delivery_radius: DEFAULT_DELIVERY_RADIUS,
            completion: Completion::default(),
        }
    }
}

impl SimPlugin {
    /// The scene as the original ran it, for an app of its own: rapier in the fixed
    /// schedule at [`constants::DEFAULT_STEP_HZ`], which becomes the app's fixed rate.
    pub fn original_rate() -> Self {
        Self {
            step_hz: Some(constants::DEFAULT_STEP_HZ),
            ..default()
        }
    }

    /// [`StepRate`] (and rapier's timestep where the plugin steps rapier): `step_hz`, or
    /// the app's fixed rate as it stands (the default 64 Hz of Bevy's `TimePlugin`, or
    /// the host's).
    fn settle_step_rate(&self, app: &mut App) {
        let step_hz = self.step_hz.unwrap_or_else(|| {
            let timestep = app
                .world()
                .get_resource::<Time<Fixed>>()
                .map_or(Time::<Fixed>::default().timestep(), Time::timestep);
            1.0 / timestep.as_secs_f64()
        });
        app.insert_resource(StepRate(step_hz));
        if app.world().contains_resource::<OwnPhysics>() {
            app.insert_resource(timestep(step_hz));
        }
    }

    /// Whether this plugin steps rapier itself in `app` (else the host does).
    fn owns_physics(&self, app: &App) -> bool {
        self.physics && !app.is_plugin_added::<RapierPhysicsPlugin<NoUserData>>()
    }
}

/// Rapier's fixed timestep for `step_hz` (one substep, as the original).
fn timestep(step_hz: f64) -> TimestepMode {
    TimestepMode::Fixed {
        dt: (1.0 / step_hz) as f32,
        substeps: 1,
    }
}

/// The scene's public components and resources, for inspectors and scenes on disk.
fn register_reflected_types(app: &mut App) {
    app.register_type::<SimScene>()
        .register_type::<Spikes>()
        .register_type::<SceneClock>()
        .register_type::<SceneEntities>()
        .register_type::<Gripper>()
        .register_type::<KeptInArena>()
        .register_type::<GripperCommand>()
        .register_type::<Finger>()
        .register_type::<SimBox>()
        .register_type::<FloorFriction>()
        .register_type::<Goal>()
        .register_type::<Wall>()
        .register_type::<GripperState>()
        .register_type::<DeliveryRadius>()
        .register_type::<Completion>()
        .register_type::<TaskProgress>()
        .register_type::<StepRate>()
        .register_type::<ObservationSettings>()
        .register_type::<InScene>()
        .register_type::<SceneParts>()
        .register_type::<GripperObservation>()
        .register_type::<ObservationRequest>()
        .register_type::<link::AwaitingPhysics>()
        .register_type::<random_commands::RandomCommander>();
}

/// Marks that [`SimPlugin`] added rapier itself (so it also sets rapier's timestep).
#[derive(Resource)]
struct OwnPhysics;

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<TransformPlugin>() {
            app.add_plugins(TransformPlugin);
        }
        if self.owns_physics(app) {
            app.add_plugins(
                RapierPhysicsPlugin::<NoUserData>::default()
                    .with_custom_initialization(
                        RapierContextInitialization::NoAutomaticRapierContext,
                    )
                    .in_fixed_schedule(),
            )
            .insert_resource(OwnPhysics);
        }
        if let Some(step_hz) = self.step_hz {
            app.insert_resource(Time::<Fixed>::from_hz(step_hz));
        }
        // Settled again in `finish`, once the host has set its fixed rate.
        self.settle_step_rate(app);
        register_reflected_types(app);
        app.insert_resource(DeliveryRadius(self.delivery_radius))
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
                    (
                        progress::advance_clock,
                        progress::observe_state,
                        progress::track_task,
                    )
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

    /// The step rate is settled here, after the host's own setup: `step_hz`, or the host's
    /// fixed rate as it stands now.
    fn finish(&self, app: &mut App) {
        self.settle_step_rate(app);
    }
}
