//! Spawning the scene: its gripper, fingers, boxes, goal and walls.
//!
//! Spawning the scene: the bundle functions of its gripper, fingers, boxes, goal and
//! walls, and the observer that populates a new [`SimScene`].

use bevy::prelude::*;
use bevy_rapier2d::prelude::*;

use crate::components::*;
use crate::constants::*;
use crate::frames::Pose2;
use crate::layout::{Layout, finger_pose};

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
