//! The scene's entities: a [`SimScene`] root that owns one rapier context, and the bundle
//! functions that spawn its gripper, fingers, boxes, goal and walls.

use bevy::prelude::*;
use bevy_rapier2d::prelude::*;

use crate::constants::*;
use crate::frames::Pose2;
use crate::layout::Layout;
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
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = SceneParts)]
pub struct InScene(pub Entity);

/// All parts of a scene (the other side of [`InScene`]).
#[derive(Component, Debug, Default)]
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

fn density_per_px2(kg_per_m2: f32) -> ColliderMassProperties {
    ColliderMassProperties::Density(mass_kg(kg_per_m2, 1.0))
}

/// A part of `scene`. Its physics body is created later, by [`crate::link`], in a fixed
/// order.
fn part(scene: Entity) -> impl Bundle {
    InScene(scene)
}

/// `transform` with the matching `GlobalTransform` (parts are top-level entities).
/// bevy_rapier creates a body at its `GlobalTransform`; without it a part spawned after
/// the frame's transform propagation would start at the origin for a step, and the
/// physics world would depend on when in the frame the scene was spawned.
fn placed(transform: Transform) -> (Transform, GlobalTransform) {
    (transform, GlobalTransform::from(transform))
}

/// The gripper at `pose`.
pub fn gripper(scene: Entity, pose: Pose2) -> impl Bundle {
    (
        Name::new("Gripper"),
        Gripper,
        part(scene),
        Collider::cuboid(GRIPPER_SIZE[0] / 2.0, GRIPPER_SIZE[1] / 2.0),
        placed(pose.to_transform(2.0)),
    )
}

/// The finger on `side` of `gripper`, open, placed for the gripper at `gripper_pose`.
pub fn finger(scene: Entity, gripper: Entity, gripper_pose: Pose2, side: f32) -> impl Bundle {
    let [near, far] = FINGER_TRAVEL;
    let limits = if side > 0.0 {
        [near, far]
    } else {
        [-far, -near]
    };
    let mut joint = PrismaticJointBuilder::new(Vec2::Y)
        .local_anchor1(Vec2::new(FINGER_OFFSET_X, 0.0))
        .local_anchor2(Vec2::ZERO)
        .limits(limits)
        .motor_velocity(0.0, FINGER_MOTOR_GAIN)
        .motor_max_force(force_px(FINGER_MOTOR_FORCE_N))
        .build();
    // As Box2D's default: the finger does not collide with its own gripper.
    joint.set_contacts_enabled(false);
    (
        Name::new("Finger"),
        Finger { side },
        part(scene),
        Collider::cuboid(FINGER_SIZE[0] / 2.0, FINGER_SIZE[1] / 2.0),
        density_per_px2(BOX_DENSITY),
        // A finger must follow its motor at any speed; it never sleeps.
        Sleeping::disabled(),
        ImpulseJoint::new(gripper, joint),
        placed(finger_pose(gripper_pose, side).to_transform(2.0)),
    )
}

/// Where an open finger sits for a gripper at `gripper_pose`.
pub fn finger_pose(gripper_pose: Pose2, side: f32) -> Pose2 {
    let local = Vec2::new(FINGER_OFFSET_X, side * FINGER_TRAVEL[1]);
    Pose2::new(gripper_pose.transform_point(local), gripper_pose.angle)
}

/// The collider of a box, with or without its spike.
pub fn box_collider(size: f32, spiked: bool) -> Collider {
    let body = Collider::cuboid(size / 2.0, size / 2.0);
    if !spiked {
        return body;
    }
    let spike = Collider::cuboid(SPIKE_SIZE[0] / 2.0, SPIKE_SIZE[1] / 2.0);
    Collider::compound(vec![
        (Vec2::ZERO, 0.0, body),
        (Vec2::new(size / 2.0 + SPIKE_SIZE[0] / 2.0, 0.0), 0.0, spike),
    ])
}

/// Box `index` (0 small, 1 large) at `pose`.
pub fn sim_box(scene: Entity, index: usize, pose: Pose2, spiked: bool) -> impl Bundle {
    let size = BOX_SIZES[index];
    (
        Name::new(if index == 0 { "Small box" } else { "Large box" }),
        SimBox { index, size },
        part(scene),
        box_collider(size, spiked),
        density_per_px2(BOX_DENSITY),
        Friction::coefficient(BOX_FRICTION),
        Restitution::coefficient(BOX_RESTITUTION),
        Sleeping {
            normalized_linear_threshold: SLEEP_LINEAR_THRESHOLD,
            angular_threshold: SLEEP_ANGULAR_THRESHOLD,
            sleeping: false,
        },
        FloorFriction::for_box(size),
        placed(pose.to_transform(1.0)),
    )
}

/// The goal marker at `position`.
pub fn goal(scene: Entity, position: Vec2) -> impl Bundle {
    (
        Name::new("Goal"),
        Goal,
        InScene(scene),
        placed(Pose2::new(position, 0.0).to_transform(0.0)),
    )
}

/// Centres and half extents of the four walls just outside the arena.
pub fn wall_rects() -> [(Vec2, Vec2); 4] {
    let half = Vec2::new(ARENA_WIDTH, ARENA_HEIGHT) / 2.0;
    let t = WALL_THICKNESS / 2.0;
    let horizontal = Vec2::new(half.x + WALL_THICKNESS, t);
    let vertical = Vec2::new(t, half.y + WALL_THICKNESS);
    [
        (Vec2::new(0.0, half.y + t), horizontal),
        (Vec2::new(0.0, -half.y - t), horizontal),
        (Vec2::new(half.x + t, 0.0), vertical),
        (Vec2::new(-half.x - t, 0.0), vertical),
    ]
}

/// The four static walls, as colliders without a body (cheapest for rapier and bevy_rapier).
pub fn walls(scene: Entity) -> [impl Bundle; 4] {
    wall_rects().map(|(centre, half_size)| {
        (
            Name::new("Wall"),
            Wall,
            part(scene),
            Collider::cuboid(half_size.x, half_size.y),
            placed(Transform::from_translation(centre.extend(0.0))),
        )
    })
}

/// Observer: fills a new [`SimScene`] with its bodies, laid out from its seed.
pub(crate) fn populate_scene(
    add: On<Add, SimScene>,
    scenes: Query<(&SimScene, &Spikes)>,
    mut commands: Commands,
) -> Result {
    let scene = add.entity;
    let (sim_scene, spikes) = scenes.get(scene)?;
    let layout = Layout::random(sim_scene.seed);
    let gripper_id = commands.spawn(gripper(scene, layout.gripper)).id();
    let fingers = [1.0, -1.0].map(|side| {
        commands
            .spawn(finger(scene, gripper_id, layout.gripper, side))
            .id()
    });
    let boxes = [0, 1].map(|i| {
        commands
            .spawn(sim_box(scene, i, layout.boxes[i], spikes.0))
            .id()
    });
    let goal_id = commands.spawn(goal(scene, layout.goal)).id();
    for wall in walls(scene) {
        commands.spawn(wall);
    }
    commands.entity(scene).insert((
        SceneEntities {
            gripper: gripper_id,
            fingers,
            boxes,
            goal: goal_id,
        },
        crate::link::AwaitingPhysics,
    ));
    Ok(())
}
