//! The DoF control layer on a second robot, the Kinova Jaco, headless.
//!
//! The DoF control layer on a second robot: the Kinova Jaco 2 arm of the `jaco_reach`
//! example (n = 7 in its end effector's space, 7 joints by damped least squares) on a
//! 3-axis joystick (m = 3), headless; the example's user reaches fixed targets with fewer
//! mode switches and in less time adaptively, the same seed giving the same run.

#[path = "../examples/jaco_reach/robot.rs"]
mod robot;

use adof_control::{DofControl, DofInput, ProposedDofs};
use bevy::prelude::*;
use robot::{Effector, JACO_DOFS, JacoPlugin, Scheme, Target, home_pose, oracle_set, remaining};

/// From the arm's home pose: the example's target.
const OFFSET: [f64; JACO_DOFS] = [0.1, 0.1, -0.1, 0.3, -0.2, 0.5, 1.0];

fn jaco_app(scheme: Scheme) -> (App, Entity) {
    let plugin = JacoPlugin {
        scheme,
        target: std::array::from_fn(|i| home_pose()[i] + OFFSET[i]),
    };
    let mut app = robot::jaco_app(plugin, 30.0);
    app.update();
    let robot = app
        .world_mut()
        .query_filtered::<Entity, With<Effector>>()
        .single(app.world())
        .unwrap();
    (app, robot)
}

fn set_input(app: &mut App, robot: Entity, axes: [f32; 3], next: bool) {
    let mut input = app.world_mut().get_mut::<DofInput>(robot).unwrap();
    input.axes = axes.to_vec();
    input.next = next;
}

fn effector(app: &App, robot: Entity) -> [f64; JACO_DOFS] {
    app.world().get::<Effector>(robot).unwrap().0
}

#[test]
fn zero_input_gives_zero_motion_in_both_schemes() {
    for scheme in [Scheme::CardinalModes, Scheme::Adaptive] {
        let (mut app, robot) = jaco_app(scheme);
        let before = effector(&app, robot);
        set_input(&mut app, robot, [0.0; 3], false);
        for _ in 0..30 {
            app.update();
        }
        assert_eq!(effector(&app, robot), before, "{scheme:?}");
        // And an input moves it.
        set_input(&mut app, robot, [1.0, 0.0, 0.0], false);
        app.update();
        assert_ne!(effector(&app, robot), before, "{scheme:?}");
    }
}

#[test]
fn cycling_the_cardinal_modes_reaches_all_seven_dofs() {
    let (mut app, robot) = jaco_app(Scheme::CardinalModes);
    let mut reached = [false; JACO_DOFS];
    let mut modes = Vec::new();
    for press in 0..4 {
        set_input(&mut app, robot, [0.0; 3], press > 0);
        app.update();
        let control = app.world().get::<DofControl>(robot).unwrap();
        assert_eq!((control.robot_dofs(), control.input_dofs()), (JACO_DOFS, 3));
        modes.push(control.mode());
        let offered = control.offered();
        for axis in 0..3 {
            let column = offered.column(axis).unwrap();
            for (dof, value) in column.iter().enumerate() {
                reached[dof] |= value.abs() > 0.5;
            }
        }
    }
    assert_eq!(modes, [0, 1, 2, 0], "translation, wrist, finger, back");
    assert!(reached.iter().all(|&r| r), "{reached:?}");
    assert_eq!(
        app.world()
            .get::<DofControl>(robot)
            .unwrap()
            .mode_switches(),
        3
    );
}

#[test]
fn the_adaptive_sources_first_dof_points_at_the_target() {
    let (mut app, robot) = jaco_app(Scheme::Adaptive);
    // At zero input the controller takes the oracle's set in.
    set_input(&mut app, robot, [0.0; 3], false);
    app.update();
    app.update();
    let left = {
        let world = app.world();
        remaining(
            world.get::<Effector>(robot).unwrap(),
            world.get::<Target>(robot).unwrap(),
        )
    };
    let direction = left.normalize();
    let proposed = oracle_set(&left).unwrap();
    let first = proposed.matrix().column(0).into_owned();
    assert!((first.dot(&direction) - 1.0).abs() < 1e-12, "{first}");
    let offered = app.world().get::<DofControl>(robot).unwrap().offered();
    let axis = offered.column(0).unwrap();
    assert!(
        (axis.dot(&direction).abs() - 1.0).abs() < 1e-9,
        "the first offered DoF {axis} against {direction}"
    );
    // The plugin emptied the proposal it took.
    assert!(app.world().get::<ProposedDofs>(robot).unwrap().0.is_none());
    // One axis along it brings the effector straight to the target.
    let sign = axis.dot(&direction).signum() as f32;
    set_input(&mut app, robot, [sign, 0.0, 0.0], false);
    let before = remaining(
        app.world().get::<Effector>(robot).unwrap(),
        app.world().get::<Target>(robot).unwrap(),
    )
    .norm();
    for _ in 0..10 {
        app.update();
    }
    let after = remaining(
        app.world().get::<Effector>(robot).unwrap(),
        app.world().get::<Target>(robot).unwrap(),
    );
    assert!(after.norm() < before - 0.3, "{before} -> {}", after.norm());
    // The arm follows the twist by damped least squares: on the line within a degree.
    assert!(
        (after.normalize().dot(&direction) - 1.0).abs() < 1.5e-4,
        "still on the line: {}",
        after.normalize().dot(&direction)
    );
}

#[test]
fn a_gripper_model_is_refused_for_the_jaco_naming_its_spec_file() {
    let dir = crate::common::shipped("square-cnn");
    let location = adof_learn::ModelLocation::Folder(dir.clone());
    let error = adof_learn::TrainedModel::load_for_robot(&location, JACO_DOFS).unwrap_err();
    let adof_learn::ModelError::OtherRobot {
        path,
        model_dofs,
        robot_dofs,
    } = &error
    else {
        panic!("{error}");
    };
    assert_eq!((*model_dofs, *robot_dofs), (4, JACO_DOFS));
    assert_eq!(path, &dir.join(adof_learn::inference::SPEC_FILE));
    assert!(error.to_string().contains("model.json"), "{error}");
    // The gripper's own n loads it.
    assert!(adof_learn::TrainedModel::load_for_robot(&location, 4).is_ok());
}

#[test]
fn the_oracle_reaches_seeded_targets_without_switching_and_runs_repeat() {
    use robot::reach;
    let target = |offset: [f64; JACO_DOFS]| std::array::from_fn(|i| home_pose()[i] + offset[i]);
    let targets = [
        target(OFFSET),
        target([-0.05, 0.08, 0.05, -0.2, 0.1, -0.3, 1.0]),
        // A target of `jaco_reach -- --episodes` and `jaco_window`, drawn again alike.
        robot::seeded_target(3),
    ];
    assert_eq!(robot::seeded_target(3), robot::seeded_target(3));
    assert_ne!(robot::seeded_target(3), robot::seeded_target(4));
    for (seed, goal) in targets.into_iter().enumerate() {
        let cardinal = reach(Scheme::CardinalModes, goal, seed as u64, 0.0);
        let adaptive = reach(Scheme::Adaptive, goal, seed as u64, 0.0);
        let (Some(modes), Some(none)) = (cardinal.1, adaptive.1) else {
            panic!("both reach target {seed}: {cardinal:?} {adaptive:?}");
        };
        assert!(modes >= 2 && none == 0, "{cardinal:?} {adaptive:?}");
        assert!(adaptive.0 < cardinal.0, "{cardinal:?} {adaptive:?}");
        // The same seed, the same run.
        assert_eq!(
            reach(Scheme::CardinalModes, goal, seed as u64, 0.0),
            cardinal
        );
    }
}
