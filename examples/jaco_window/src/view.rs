//! The arm, its target and its offered DoFs drawn in 3D, with a HUD line.
//!
//! The arm's links as cylinders between its joints' frames and the joints as spheres,
//! placed each frame from the joint angles; the target pose as a box with its axes;
//! at the end effector one arrow per joystick axis for the translation its DoF drives
//! and a ring about the axis it turns the tool about; the HUD line names the scheme,
//! the mode, the switches and the reaches. The robot's base frame is z-up, Bevy's y-up:
//! [`to_view`] turns one into the other.

use adof_arm::nalgebra::{Isometry3, UnitQuaternion, Vector3};
use adof_control::DofControl;
use adof_core::cardinal::KINOVA_JACO_MODE_NAMES;
use bevy::color::palettes::css::{AQUA, FUCHSIA, ORANGE};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;

use crate::Reaches;
use crate::robot::{Arm, Effector, Target};

/// Colours of the joystick's axes 1, 2 and 3 (the poses' own axes are red, green, blue).
const AXIS_COLORS: [Srgba; 3] = [ORANGE, FUCHSIA, AQUA];

/// Length of an arrow for a DoF of full translation, m.
const ARROW_M: f32 = 0.2;

/// Radius of the ring for a DoF of full rotation, m.
const RING_M: f32 = 0.07;

/// A DoF's share of translation, rotation or grasp below which it is not drawn.
const SHOWN_SHARE: f32 = 0.05;

/// Half the fingers' opening when fully open, as drawn, m.
const FINGERS_OPEN_M: f32 = 0.03;

/// Link and joint radii, m.
const LINK_RADIUS_M: f32 = 0.03;

/// Draws the arm of [`crate::robot::JacoPlugin`], its target and its offered DoFs.
pub struct ArmViewPlugin;

impl Plugin for ArmViewPlugin {
    fn build(&self, app: &mut App) {
        // After `Startup`, where the robot is spawned.
        app.add_systems(PostStartup, spawn_view).add_systems(
            Update,
            (place_links, place_target, draw_offered_dofs, update_hud),
        );
    }
}

/// A point of the robot's base frame (z up) in Bevy's (y up).
pub fn to_view(p: Vector3<f64>) -> Vec3 {
    Vec3::new(p.x as f32, p.z as f32, -p.y as f32)
}

/// A rotation of the robot's base frame in Bevy's.
fn rotation_to_view(r: UnitQuaternion<f64>) -> Quat {
    Quat::from_scaled_axis(to_view(r.scaled_axis()))
}

/// The segment from joint frame `0` to the next (the last ends at the tool).
#[derive(Component)]
struct Link(usize);

/// The sphere at joint frame `0`.
#[derive(Component)]
struct JointBall(usize);

/// The box at the target pose.
#[derive(Component)]
struct TargetBox;

/// The HUD line.
#[derive(Component)]
struct HudLine;

fn spawn_view(
    arm: Single<&Arm>,
    mut gizmo_configs: ResMut<GizmoConfigStore>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    // The DoFs in front of the links, in lines that read at a glance.
    let (gizmos, _) = gizmo_configs.config_mut::<DefaultGizmoConfigGroup>();
    gizmos.depth_bias = -1.0;
    gizmos.line.width = 3.0;
    commands.spawn((
        Camera3d::default(),
        // Tony McMapface, the default, needs Bevy's `tonemapping_luts` (KTX2 and zstd).
        Tonemapping::ReinhardLuminance,
        Transform::from_xyz(0.8, 0.75, 0.9).looking_at(Vec3::new(0.0, 0.4, -0.1), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 6000.0,
            ..default()
        },
        Transform::from_xyz(2.0, 4.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 400.0,
        ..default()
    });
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(1.6, 0.02, 1.6))),
        MeshMaterial3d(materials.add(Color::srgb(0.55, 0.45, 0.35))),
        Transform::from_xyz(0.0, -0.01, 0.0),
    ));
    let link_mesh = meshes.add(Cylinder::new(LINK_RADIUS_M, 1.0));
    let joint_mesh = meshes.add(Sphere::new(LINK_RADIUS_M * 1.4));
    let link_material = materials.add(Color::srgb(0.2, 0.22, 0.25));
    let joint_material = materials.add(Color::srgb(0.75, 0.75, 0.8));
    for i in 0..=arm.chain.len() {
        commands.spawn((
            Link(i),
            Mesh3d(link_mesh.clone()),
            MeshMaterial3d(link_material.clone()),
            Transform::default(),
        ));
        commands.spawn((
            JointBall(i),
            Mesh3d(joint_mesh.clone()),
            MeshMaterial3d(joint_material.clone()),
            Transform::default(),
        ));
    }
    commands.spawn((
        TargetBox,
        Mesh3d(meshes.add(Cuboid::new(0.05, 0.05, 0.05))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgba(0.2, 0.8, 0.3, 0.6),
            alpha_mode: AlphaMode::Blend,
            ..default()
        })),
        Transform::default(),
    ));
    commands.spawn((
        HudLine,
        Text::new(""),
        TextFont {
            font_size: FontSize::Px(16.0),
            ..default()
        },
        Node {
            position_type: PositionType::Absolute,
            top: Val::Px(10.0),
            left: Val::Px(12.0),
            ..default()
        },
    ));
}

/// The base's origin, each joint's frame origin and the tool, in Bevy's frame.
fn joint_points(arm: &Arm) -> Vec<Vec3> {
    let mut points = vec![Vec3::ZERO];
    points.extend(
        arm.chain
            .frames(&arm.q)
            .iter()
            .map(|f: &Isometry3<f64>| to_view(f.translation.vector)),
    );
    points
}

fn place_links(
    arm: Single<&Arm>,
    mut links: Query<(&Link, &mut Transform), Without<JointBall>>,
    mut balls: Query<(&JointBall, &mut Transform), Without<Link>>,
) {
    let points = joint_points(&arm);
    for (Link(i), mut transform) in &mut links {
        let (start, end) = (points[*i], points[*i + 1]);
        let along = end - start;
        *transform = Transform::from_translation((start + end) / 2.0)
            .with_rotation(Quat::from_rotation_arc(
                Vec3::Y,
                along.normalize_or(Vec3::Y),
            ))
            .with_scale(Vec3::new(1.0, along.length().max(1e-4), 1.0));
    }
    for (JointBall(i), mut transform) in &mut balls {
        transform.translation = points[*i + 1];
    }
}

fn place_target(
    arm: Single<&Arm>,
    target: Single<&Target>,
    mut boxes: Query<&mut Transform, With<TargetBox>>,
    mut gizmos: Gizmos,
) {
    let pose = target.0;
    let turn = UnitQuaternion::from_scaled_axis(Vector3::new(pose[3], pose[4], pose[5]));
    let rotation = rotation_to_view(turn * arm.start_rotation);
    let at = to_view(Vector3::new(pose[0], pose[1], pose[2]));
    let placed = Transform::from_translation(at).with_rotation(rotation);
    for mut transform in &mut boxes {
        *transform = placed;
    }
    gizmos.axes(placed, 0.08);
}

/// One arrow (translation), one ring (rotation) and the fingers' sign (grasp) per
/// joystick axis at the tool, and the fingers as two strokes as far apart as they are open.
fn draw_offered_dofs(robot: Single<(&Arm, &Effector, &DofControl)>, mut gizmos: Gizmos) {
    let (arm, effector, control) = *robot;
    let tool = arm.chain.forward(&arm.q);
    let at = to_view(tool.translation.vector);
    let turn = rotation_to_view(tool.rotation);
    gizmos.axes(Transform::from_translation(at).with_rotation(turn), 0.06);
    let (across, ahead) = (turn * Vec3::X, turn * Vec3::Z);
    let open = (1.0 - effector.0[6] as f32) * FINGERS_OPEN_M + 0.005;
    for side in [-1.0, 1.0] {
        let root = at + across * open * side;
        gizmos.line(root, root + ahead * 0.06, Color::WHITE);
    }
    let offered = control.offered();
    for (axis, color) in AXIS_COLORS.iter().enumerate() {
        let Some(dof) = offered.column(axis) else {
            continue;
        };
        let linear = to_view(Vector3::new(dof[0], dof[1], dof[2]));
        let angular = to_view(Vector3::new(dof[3], dof[4], dof[5]));
        if linear.length() > SHOWN_SHARE {
            gizmos.arrow(at, at + linear * ARROW_M, *color);
        }
        if angular.length() > SHOWN_SHARE {
            let normal = Dir3::new(angular).unwrap_or(Dir3::Y);
            let ring = Isometry3d::new(at, Quat::from_rotation_arc(Vec3::Z, *normal));
            gizmos.circle(ring, RING_M * angular.length(), *color);
            gizmos.arrow(at, at + angular * RING_M * 1.5, *color);
        }
        if (dof[6] as f32).abs() > SHOWN_SHARE {
            // Closing (+) draws the strokes' ends together, opening (-) apart.
            let tip = at + ahead * 0.09;
            let spread = across * 0.03 * (1.0 - dof[6].signum() as f32);
            gizmos.line(
                tip - spread - across * 0.01,
                tip + spread + across * 0.01,
                *color,
            );
        }
    }
}

fn update_hud(
    robot: Single<(&DofControl, &Effector)>,
    reaches: Res<Reaches>,
    time: Res<Time>,
    mut hud: Single<&mut Text, With<HudLine>>,
) {
    let (control, effector) = *robot;
    let scheme = if control.is_adaptive() {
        "Adaptive: the oracle's DoFs, the first towards the target".to_string()
    } else {
        let mode = control.mode();
        format!(
            "Cardinal modes: mode {} of 3, {}",
            mode + 1,
            KINOVA_JACO_MODE_NAMES.get(mode).unwrap_or(&"?")
        )
    };
    let line = format!(
        "Kinova Jaco 2 on a 3-axis joystick. {scheme}\n\
         {} switches, {} targets reached, fingers {:.0} % closed, {:.1} s\n\
         axis 1 orange, 2 pink, 3 cyan: arrow translation, ring rotation, bar grasp; \
         green box: the target",
        control.mode_switches(),
        reaches.done,
        effector.0[6] * 100.0,
        time.elapsed_secs(),
    );
    // Laid out again only when the line changes (the clock moves it ten times a second).
    if hud.0 != line {
        hud.0 = line;
    }
}
