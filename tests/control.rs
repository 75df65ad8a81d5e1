//! The control options and the DoF state machine, headless.
//!
//! The control options and the DoF state machine, headless: a test writes `DeviceInput`
//! (or presses keys through leafwing) and reads the gripper command.

use std::sync::{Arc, Mutex};

use adof_core::{CompleteDofSet, Covariance, DMatrix, DofSelector, SignRule, UpdatePolicy};
use adof_gripper::{
    ControlOption, ControlPlugin, ControlSettings, DeviceInput, DofControl, DofSource,
    DofSourceSlot, StaticSource,
};
use adof_sim::{GripperCommand, SceneEntities, SimPlugin};
use bevy::prelude::*;

use crate::common::*;

fn control_app(settings: ControlSettings) -> (App, SceneEntities) {
    let mut app = app((
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
    ));
    let (_, parts) = first_scene(&mut app);
    (app, parts)
}

fn with_option(option: ControlOption) -> ControlSettings {
    ControlSettings {
        option,
        ..default()
    }
}

fn set_input(app: &mut App, parts: &SceneEntities, edit: impl FnOnce(&mut DeviceInput)) {
    edit(
        &mut app
            .world_mut()
            .get_mut::<DeviceInput>(parts.gripper)
            .unwrap(),
    );
}

fn gripper_command(app: &App, parts: &SceneEntities) -> [f32; 4] {
    app.world().get::<GripperCommand>(parts.gripper).unwrap().0
}

/// The gripper's DoF state machine (every option of the 2D gripper runs one).
fn selector(app: &App, parts: &SceneEntities) -> DofSelector {
    app.world()
        .get::<DofControl>(parts.gripper)
        .and_then(DofControl::selector)
        .unwrap()
        .clone()
}

/// A skewed but valid DoF set, so adaptive DoFs differ from the cardinal ones.
fn skewed_set() -> CompleteDofSet {
    let s = DMatrix::from_row_slice(
        4,
        4,
        &[
            4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0,
        ],
    );
    Covariance::new(s)
        .unwrap()
        .dof_set(SignRule::default(), None)
}

fn as_command(v: impl IntoIterator<Item = f64>) -> Vec<f32> {
    v.into_iter().map(|x| x as f32).collect()
}

/// An option, how the test presses its inputs, and the command that must follow.
type OptionCase = (ControlOption, fn(&mut DeviceInput), [f32; 4]);

#[test]
fn each_option_commands_the_right_vector_and_zero_input_stops() {
    let cases: [OptionCase; 4] = [
        (
            ControlOption::CardinalButtons,
            |i| i.cardinal_buttons = [0.0, 1.0, 0.0, -1.0],
            [0.0, 1.0, 0.0, -1.0],
        ),
        (
            ControlOption::CardinalPairs,
            |i| i.dof_buttons = [0.0, -1.0],
            [0.0, -1.0, 0.0, 0.0],
        ),
        (
            ControlOption::Gamepad,
            |i| i.axes = [0.5, -0.25, 0.75, 1.0],
            [0.5, -0.25, 0.75, 1.0],
        ),
        // Adaptive with the cardinal source: the first DoF is "forward".
        (
            ControlOption::AdaptiveButtons,
            |i| i.dof_buttons = [1.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
        ),
    ];
    for (option, press, expected) in cases {
        let (mut app, parts) = control_app(with_option(option));
        let start = pose(&app, parts.gripper);
        set_input(&mut app, &parts, press);
        step(&mut app, 10);
        assert_eq!(gripper_command(&app, &parts), expected, "{option:?}");
        let moved = pose(&app, parts.gripper);
        assert_ne!(moved, start, "{option:?}: the gripper did not move");
        set_input(&mut app, &parts, |i| *i = DeviceInput::default());
        step(&mut app, 1);
        assert_eq!(gripper_command(&app, &parts), [0.0; 4], "{option:?}");
        let stopped = pose(&app, parts.gripper);
        step(&mut app, 10);
        assert_eq!(
            pose(&app, parts.gripper),
            stopped,
            "{option:?}: moved at zero input"
        );
    }
}

#[test]
fn adaptive_options_drive_the_sources_dofs() {
    let set = skewed_set();
    for option in [ControlOption::AdaptiveButtons, ControlOption::AdaptiveStick] {
        let (mut app, parts) = control_app(with_option(option));
        app.world_mut()
            .entity_mut(parts.gripper)
            .insert(DofSourceSlot(Box::new(StaticSource::new(
                "test",
                set.clone(),
            ))));
        step(&mut app, 2);
        set_input(&mut app, &parts, |i| {
            i.dof_buttons = [0.0, 1.0];
            i.axes = [0.0, 0.5, 0.0, 0.0];
        });
        step(&mut app, 1);
        let scale = if option == ControlOption::AdaptiveStick {
            0.5
        } else {
            1.0
        };
        let expected = as_command(set.dof(1).unwrap().iter().map(|v| v * scale));
        let command = gripper_command(&app, &parts);
        for (a, b) in command.iter().zip(&expected) {
            assert!(
                (a - b).abs() < 1e-6,
                "{option:?}: {command:?} vs {expected:?}"
            );
        }
    }
}

#[test]
fn idle_switch_happens_after_the_idle_time_and_not_before() {
    let (mut app, parts) = control_app(with_option(ControlOption::CardinalPairs));
    // 30 Hz: 4.67 s of idling.
    step(&mut app, 140);
    assert_eq!(selector(&app, &parts).chosen(), [0, 1]);
    // Past 5 s.
    step(&mut app, 15);
    let after = selector(&app, &parts);
    assert_eq!(after.chosen(), [2, 3]);
    assert_eq!(after.mode_switches(), 1);
    // Input restarts the timer: 4 s, a press, 4 s: no switch.
    step(&mut app, 120);
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 1);
    set_input(&mut app, &parts, |i| i.dof_buttons = [0.0, 0.0]);
    step(&mut app, 120);
    assert_eq!(selector(&app, &parts).chosen(), [2, 3]);
    // Rotation on the first button now.
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 1);
    assert_eq!(gripper_command(&app, &parts), [0.0, 0.0, 1.0, 0.0]);
}

#[test]
fn next_and_first_keys_switch_at_once() {
    let mut settings = with_option(ControlOption::AdaptiveButtons);
    settings.adaptive_dofs = 1;
    let (mut app, parts) = control_app(settings);
    set_input(&mut app, &parts, |i| i.next_dofs = true);
    step(&mut app, 1);
    assert_eq!(selector(&app, &parts).chosen(), [1]);
    set_input(&mut app, &parts, |i| i.next_dofs = true);
    step(&mut app, 1);
    assert_eq!(selector(&app, &parts).chosen(), [2]);
    set_input(&mut app, &parts, |i| i.first_dofs = true);
    step(&mut app, 1);
    let state = selector(&app, &parts);
    assert_eq!(state.chosen(), [0]);
    assert_eq!(state.mode_switches(), 3);
    // The requests were taken, not repeated.
    step(&mut app, 1);
    assert_eq!(selector(&app, &parts).mode_switches(), 3);
}

#[test]
fn first_idle_switch_after_adaptive_input_returns_to_the_first_dofs() {
    let mut settings = with_option(ControlOption::AdaptiveButtons);
    settings.adaptive_dofs = 1;
    let (mut app, parts) = control_app(settings);
    set_input(&mut app, &parts, |i| i.next_dofs = true);
    step(&mut app, 1);
    set_input(&mut app, &parts, |i| i.next_dofs = true);
    step(&mut app, 1);
    assert_eq!(selector(&app, &parts).chosen(), [2]);
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 5);
    set_input(&mut app, &parts, |i| i.dof_buttons = [0.0, 0.0]);
    step(&mut app, 155);
    assert_eq!(selector(&app, &parts).chosen(), [0]);
    // Without input in between the next switch advances.
    step(&mut app, 155);
    assert_eq!(selector(&app, &parts).chosen(), [1]);
}

/// A source the test feeds by hand.
struct ManualSource(Arc<Mutex<Option<CompleteDofSet>>>);

impl DofSource<adof_gripper::SourceInput<'_>> for ManualSource {
    fn name(&self) -> String {
        "manual".into()
    }
    fn poll(&mut self, _input: &adof_gripper::SourceInput) -> Option<CompleteDofSet> {
        self.0.lock().unwrap().take()
    }
}

#[test]
fn input_freezes_the_dofs_and_zero_input_releases_them() {
    let (mut app, parts) = control_app(with_option(ControlOption::AdaptiveButtons));
    let inbox = Arc::new(Mutex::new(None));
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(DofSourceSlot(Box::new(ManualSource(inbox.clone()))));
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 3);
    assert_eq!(gripper_command(&app, &parts), [1.0, 0.0, 0.0, 0.0]);
    // New DoFs arrive while the button is held: the motion does not change under the user.
    let new = skewed_set();
    *inbox.lock().unwrap() = Some(new.clone());
    step(&mut app, 5);
    assert_eq!(gripper_command(&app, &parts), [1.0, 0.0, 0.0, 0.0]);
    assert!(selector(&app, &parts).has_pending());
    // Released: the new DoFs apply; pressed again: the button follows the new first DoF.
    set_input(&mut app, &parts, |i| i.dof_buttons = [0.0, 0.0]);
    step(&mut app, 1);
    assert_eq!(gripper_command(&app, &parts), [0.0; 4]);
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 1);
    let expected = as_command(new.dof(0).unwrap().iter().copied());
    let command = gripper_command(&app, &parts);
    for (a, b) in command.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-6, "{command:?} vs {expected:?}");
    }
}

#[test]
fn keep_index_policy_applies_new_dofs_during_input() {
    let mut settings = with_option(ControlOption::AdaptiveButtons);
    settings.policy = UpdatePolicy::KeepIndex;
    let (mut app, parts) = control_app(settings);
    let inbox = Arc::new(Mutex::new(None));
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(DofSourceSlot(Box::new(ManualSource(inbox.clone()))));
    set_input(&mut app, &parts, |i| i.dof_buttons = [1.0, 0.0]);
    step(&mut app, 2);
    let new = skewed_set();
    *inbox.lock().unwrap() = Some(new.clone());
    step(&mut app, 1);
    // The held button now drives the new set's first DoF, not the old cardinal one.
    let expected = as_command(new.dof(0).unwrap().iter().copied());
    let command = gripper_command(&app, &parts);
    assert!(
        expected[1].abs() > 0.1,
        "the new DoF is not cardinal: {expected:?}"
    );
    for (a, b) in command.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-6, "{command:?} vs {expected:?}");
    }
}
