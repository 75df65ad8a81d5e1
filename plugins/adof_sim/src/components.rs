//! The scene's components: a scene root with its own rapier context, its parts.
//!
//! The scene's components: a [`SimScene`] root that owns one rapier context, its parts
//! and what they carry.

use bevy::prelude::*;
use bevy_rapier2d::prelude::*;

use crate::constants::*;
use crate::state::GripperState;
use crate::task::TaskProgress;

/// The root of one independent scene: it is its own rapier context, so many scenes can
/// run side by side in one app (headless batch runs) without touching each other.
/// Adding it spawns the scene's bodies laid out from `seed`.
#[derive(Component, Debug, Clone, Copy, Reflect)]
#[reflect(Component)]
#[require(
    Name::new("Scene"),
    RapierContextSimulation = scene_context(),
    RapierConfiguration = zero_gravity(),
    Spikes,
    TaskProgress,
    SceneClock
)]
pub struct SimScene {
    /// Seed of the first layout.
    pub seed: u64,
}

/// Whether the boxes carry a spike on their +x side; change it to toggle at run time.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct Spikes(pub bool);

/// Fixed steps simulated since the scene's last reset.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct SceneClock {
    /// Number of physics steps.
    pub steps: u64,
}

/// The entities of a scene, for direct access without searching.
#[derive(Component, Debug, Clone, Copy, Reflect)]
#[reflect(Component)]
pub struct SceneEntities {
    /// The gripper body.
    pub gripper: Entity,
    /// The fingers at the gripper's +y and -y end (world frame).
    pub fingers: [Entity; 2],
    /// The small (20 px) and the large (30 px) box.
    pub boxes: [Entity; 2],
    /// The goal marker.
    pub goal: Entity,
}

/// Links a scene part to its [`SimScene`]; despawning the scene despawns its parts.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, PartialEq)]
#[relationship(relationship_target = SceneParts)]
pub struct InScene(pub Entity);

/// All parts of a scene (the other side of [`InScene`]).
#[derive(Component, Debug, Default, Reflect)]
#[reflect(Component, Default, Debug)]
#[relationship_target(relationship = InScene, linked_spawn)]
pub struct SceneParts(Vec<Entity>);

/// The gripper: a kinematic body driven by [`GripperCommand`] in its own frame.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component)]
#[require(
    GripperCommand,
    GripperState,
    RigidBody::KinematicVelocityBased,
    Velocity,
    KeptInArena
)]
pub struct Gripper;

/// A moving body that is clamped back inside the arena after every step.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component)]
pub struct KeptInArena;

/// The user's command on the four cardinal DoFs, each in [-1, 1]: forward, sideways,
/// rotation (positive turns towards the gripper's +y side, as in the data), grasp (positive
/// closes). Write it every step; zero gives no motion.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Reflect)]
#[reflect(Component)]
pub struct GripperCommand(pub [f32; 4]);

/// The robot-agnostic DoF control (`adof_control`) drives the gripper: v = D u in the
/// four cardinal DoFs (missing values count as zero).
impl adof_control::RobotCommand for GripperCommand {
    fn set_command(&mut self, command: &[f64]) {
        self.0 = std::array::from_fn(|i| command.get(i).copied().unwrap_or(0.0) as f32);
    }
}

/// A finger on a prismatic joint; `side` is +1 for the finger at the gripper's world +y end.
#[derive(Component, Debug, Clone, Copy, Reflect)]
#[reflect(Component)]
#[require(RigidBody::Dynamic, Velocity, KeptInArena)]
pub struct Finger {
    /// +1 or -1: which end of the gripper.
    pub side: f32,
}

/// One of the two boxes; `index` 0 is the small one.
#[derive(Component, Debug, Clone, Copy, Reflect)]
#[reflect(Component)]
#[require(RigidBody::Dynamic, Velocity)]
pub struct SimBox {
    /// 0 for the small box, 1 for the large.
    pub index: usize,
    /// Side length in pixels.
    pub size: f32,
}

/// Floor friction as the original's friction joint: opposes sliding and turning with at
/// most these decelerations, so a pushed box comes to rest.
#[derive(Component, Debug, Clone, Copy, Reflect)]
#[reflect(Component)]
pub struct FloorFriction {
    /// Largest linear deceleration, px/s^2.
    pub linear: f32,
    /// Largest angular deceleration, rad/s^2.
    pub angular: f32,
}

impl FloorFriction {
    /// The original's friction joint for a box of side `size`: the force of a 20 px box
    /// ([`FLOOR_FRICTION_FORCE_N`]) over this box's mass, and a torque that stops a corner
    /// like the centre.
    pub fn for_box(size: f32) -> Self {
        let linear = force_px(FLOOR_FRICTION_FORCE_N) / mass_kg(BOX_DENSITY, size * size);
        Self {
            linear,
            angular: linear / (size / 2.0),
        }
    }
}

/// The goal marker (no collider).
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component)]
pub struct Goal;

/// A static wall just outside the arena.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component)]
pub struct Wall;

fn scene_context() -> RapierContextSimulation {
    let mut context = RapierContextSimulation::default();
    context.integration_parameters.length_unit = PIXELS_PER_METRE;
    context
}

fn zero_gravity() -> RapierConfiguration {
    RapierConfiguration {
        gravity: Vec2::ZERO,
        ..RapierConfiguration::new(PIXELS_PER_METRE)
    }
}
