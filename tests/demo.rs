//! The windowed app's plugins run a few frames without a window or GPU.
//!
//! The windowed app's plugins build and run a few frames without a window or GPU, and the
//! arrows trace the motion a DoF would command; `--exit-after` takes only times a window can
//! wait.

use adof::demo::{DemoOptions, DemoPlugin};
use adof_gripper::{Controller, DofControl, DofSourceSlot};
use adof_sim::frames::Pose2;
use adof_sim::{Gripper, SimBox};
use adof_viz::{ARROW_STEPS, Hud, Notices, dof_arrow_paths, grasp_arrows};
use bevy::prelude::*;

fn demo_app(options: DemoOptions) -> App {
    let mut app = App::new();
    app.add_plugins(DemoPlugin {
        options,
        windowed: false,
        recording: true,
    });
    // One fixed step per frame, whatever the wall clock says.
    app.insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app.finish();
    app.cleanup();
    for _ in 0..5 {
        app.update();
    }
    app
}

/// Runs frames (a little real time each, for the inference worker) until `done`, for at
/// most 30 s of wall clock (generous: a hang fails instead of blocking the run).
fn run_until(app: &mut App, done: impl Fn(&mut World) -> bool) {
    let start = std::time::Instant::now();
    while !done(app.world_mut()) {
        assert!(start.elapsed().as_secs() < 30, "not reached in 30 s");
        app.update();
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// The gripper's controller, the number of DoFs its inputs drive and its source's name.
fn the_gripper(world: &mut World) -> (Controller, usize, String) {
    let (controller, control, source) = world
        .query::<(&Controller, &DofControl, &DofSourceSlot)>()
        .single(world)
        .unwrap();
    (controller.clone(), control.input_dofs(), source.0.name())
}

#[test]
fn demo_plugins_run_headless_with_sprites_hud_and_the_shipped_model() {
    let _turn = crate::common::async_pool_turn();
    let mut app = demo_app(DemoOptions {
        option: Some(4),
        ..default()
    });
    let world = app.world_mut();
    assert_eq!(
        world
            .query_filtered::<&Sprite, With<SimBox>>()
            .iter(world)
            .count(),
        2
    );
    assert_eq!(
        world
            .query_filtered::<&Sprite, With<Gripper>>()
            .iter(world)
            .count(),
        1
    );
    let hud = world
        .query_filtered::<&Text, With<Hud>>()
        .single(world)
        .unwrap();
    assert!(hud.0.contains("Option 4"), "{}", hud.0);
    assert_eq!(the_gripper(world).2, "model square-balanced");
    // The model's DoFs replace the cardinal ones.
    run_until(&mut app, |world| {
        the_gripper(world).0.adaptive_set() != &adof_core::cardinal::planar_gripper()
    });
    let world = app.world_mut();
    assert!(
        world.resource::<Notices>().0.is_empty(),
        "{:?}",
        world.resource::<Notices>().0
    );
}

#[test]
fn a_missing_dof_file_falls_back_to_cardinal_and_says_so() {
    let _turn = crate::common::async_pool_turn();
    let mut app = demo_app(DemoOptions {
        option: Some(4),
        dofs: Some("/nonexistent/dofs.json".into()),
        ..default()
    });
    let notices = app.world().resource::<Notices>().0.clone();
    assert!(
        notices
            .iter()
            .any(|n| n.contains("/nonexistent/dofs.json") && n.contains("cardinal")),
        "{notices:?}"
    );
    let world = app.world_mut();
    let (controller, _, source) = the_gripper(world);
    assert_eq!(source, "cardinal");
    assert_eq!(
        controller.adaptive_set(),
        &adof_core::cardinal::planar_gripper()
    );
    let hud = world
        .query_filtered::<&Text, With<Hud>>()
        .single(world)
        .unwrap();
    assert!(hud.0.contains("fall back to cardinal"), "{}", hud.0);
}

#[test]
fn a_missing_model_falls_back_to_cardinal_and_says_so_on_screen() {
    let _turn = crate::common::async_pool_turn();
    let mut app = demo_app(DemoOptions {
        option: Some(5),
        model: Some("/nonexistent/model".into()),
        ..default()
    });
    run_until(&mut app, |world| {
        world.resource::<Notices>().0.iter().any(|n| {
            n.contains("/nonexistent/model") && n.contains("falling back to cardinal DoFs")
        })
    });
    app.update();
    let world = app.world_mut();
    let (controller, _, source) = the_gripper(world);
    assert_eq!(source, "cardinal (no model)");
    assert_eq!(
        controller.adaptive_set(),
        &adof_core::cardinal::planar_gripper()
    );
    let hud = world
        .query_filtered::<&Text, With<Hud>>()
        .single(world)
        .unwrap();
    assert!(hud.0.contains("/nonexistent/model"), "{}", hud.0);
}

#[test]
fn arrows_follow_the_dof() {
    let pose = Pose2::new(Vec2::new(10.0, 20.0), 0.0);
    // Forward: both lines go straight along +x, 2 s at 50 px/s.
    let [a, b] = dof_arrow_paths(pose, [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(a.len(), ARROW_STEPS + 1);
    assert!((a.last().unwrap().x - a[0].x - 100.0).abs() < 1e-3);
    assert!((b.last().unwrap().y - b[0].y).abs() < 1e-3);
    // Turning right (positive rotation) is clockwise on screen: the +y end moves to +x.
    let [top, bottom] = dof_arrow_paths(pose, [0.0, 0.0, 1.0, 0.0]);
    assert!(top.last().unwrap().x > top[0].x && bottom.last().unwrap().x < bottom[0].x);
    // Grasp only: no translation, arrows on the fingers pointing inwards.
    let [still, _] = dof_arrow_paths(pose, [0.0, 0.0, 0.0, 1.0]);
    assert!(still.iter().all(|p| p.distance(still[0]) < 1e-4));
    let fingers = grasp_arrows(pose, [0.0, 0.0, 0.0, 1.0]).unwrap();
    for (start, end) in fingers {
        assert!((end.y - pose.position.y).abs() < (start.y - pose.position.y).abs());
    }
    assert!(grasp_arrows(pose, [1.0, 0.0, 0.0, 0.0]).is_none());
}

#[test]
fn panel_edits_apply_at_once_and_save_to_the_settings_file() {
    use adof::panel::{PanelState, SaveSettings, SettingsEdit};
    use adof::settings::Settings;
    use adof_gripper::{ControlOption, ControlSettings};
    let _turn = crate::common::async_pool_turn();
    let folder = crate::common::scratch_dir("panel");
    let file = folder.join("adof.toml");
    let mut app = demo_app(DemoOptions {
        option: Some(4),
        settings: Some(file.clone()),
        ..default()
    });
    let mut edited = Settings {
        control: app.world().resource::<ControlSettings>().clone(),
        demo: app
            .world()
            .resource::<adof::settings::DemoSettings>()
            .clone(),
    };
    edited.control.option = ControlOption::AdaptiveStick;
    edited.control.adaptive_dofs = 1;
    edited.demo.model = "mlp".into();
    edited.demo.spikes = true;
    app.world_mut().write_message(SettingsEdit(edited.clone()));
    run_until(&mut app, |world| {
        let (controller, input_dofs, source) = the_gripper(world);
        controller.option() == ControlOption::AdaptiveStick
            && input_dofs == 1
            && source == "model spikes-mlp"
    });
    let world = app.world_mut();
    let spikes = world.query::<&adof_sim::Spikes>().single(world).unwrap();
    assert!(spikes.0);
    app.world_mut().write_message(SaveSettings);
    app.update();
    assert_eq!(app.world().resource::<PanelState>().status, "saved");
    let (saved, errors) = Settings::load(&file);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(saved, edited);
}

#[test]
fn panel_rows_step_through_every_value_and_come_back() {
    use adof::panel::{PanelRow, step};
    let start = adof::settings::Settings::default();
    for (row, cycle) in [
        (PanelRow::Option, 5),
        (PanelRow::AdaptiveDofs, 2),
        (PanelRow::Policy, 4),
        (PanelRow::SignRule, 2),
        (PanelRow::AutoSwitch, 2),
        (PanelRow::Model, adof::panel::model_choices().len()),
        (PanelRow::Spikes, 2),
        (PanelRow::Observation, 2),
    ] {
        let mut settings = start.clone();
        for n in 1..=cycle {
            settings = step(row, &settings, true);
            assert_eq!(settings == start, n == cycle, "{row:?} after {n} steps");
        }
    }
    // Without a camera the observation stays with the rasterizer.
    let stepped = step(PanelRow::Observation, &start, false);
    assert_eq!(stepped.demo.observation, start.demo.observation);
    // Idle times run through the list and wrap around.
    let mut idle = start.clone();
    let mut seen = Vec::new();
    for _ in 0..adof::panel::IDLE_TIMES_S.len() {
        idle = step(PanelRow::IdleTime, &idle, true);
        seen.push(idle.control.idle_switch_s);
    }
    // From the default 5 s: each longer time in turn, then the shortest, back to 5 s.
    assert_eq!(start.control.idle_switch_s, 5.0);
    assert_eq!(seen, [7.5, 10.0, 15.0, 2.0, 3.0, 5.0]);
}

#[test]
fn f3_starts_and_stops_recording_and_the_status_line_says_so() {
    use adof_record::Recorder;
    use bevy::input::ButtonState;
    use bevy::input::keyboard::{Key, KeyboardInput};
    let _turn = crate::common::async_pool_turn();
    let dir = crate::common::scratch_dir("demo-record");
    let mut app = demo_app(DemoOptions {
        option: Some(2),
        record_to: Some(dir.clone()),
        ..default()
    });
    let press = |app: &mut App, state: ButtonState| {
        app.world_mut().write_message(KeyboardInput {
            key_code: KeyCode::F3,
            logical_key: Key::F3,
            state,
            text: None,
            repeat: false,
            window: Entity::PLACEHOLDER,
        });
        app.update();
    };
    press(&mut app, ButtonState::Pressed);
    press(&mut app, ButtonState::Released);
    for _ in 0..10 {
        app.update();
    }
    let recorder = app.world().resource::<Recorder>();
    assert!(recorder.is_recording());
    assert!(recorder.status_line().unwrap().starts_with("REC session-"));
    let (runs, rows) = recorder.progress().unwrap();
    assert_eq!(runs, 1);
    assert!(rows >= 9, "{rows} rows");
    press(&mut app, ButtonState::Pressed);
    press(&mut app, ButtonState::Released);
    let recorder = app.world().resource::<Recorder>();
    assert!(!recorder.is_recording());
    assert_eq!(recorder.saved().len(), 2);
    assert!(recorder.status_line().unwrap().starts_with("saved "));
    for file in recorder.saved() {
        assert!(file.starts_with(&dir) && file.is_file(), "{file:?}");
    }
    // The session line keeps the control's settings and the demo's own beside them.
    let log = recorder
        .saved()
        .iter()
        .find(|f| f.extension().is_some_and(|e| e == "jsonl"));
    let session = adof_record::read_log(log.unwrap()).unwrap();
    let settings = &session.session.settings;
    assert_eq!(settings["option"], "cardinal_pairs", "{settings}");
    assert_eq!(
        settings["model"],
        adof_infer::DEFAULT_MODEL_SETTING,
        "{settings}"
    );
    assert_eq!(settings["keys"]["restart"][0], "KeyR", "{settings}");
    assert_eq!(settings["keys"]["dof1_plus"][0], "KeyW", "{settings}");
}

#[test]
fn exit_after_takes_only_a_time_a_window_can_wait() {
    use adof::cli::{Cli, Command};
    use clap::Parser;
    let exit_after = |value: &str| {
        let argument = format!("--exit-after={value}");
        Cli::try_parse_from(["adof", "demo", &argument]).map(|cli| match cli.command {
            Some(Command::Demo(options)) => options.capture.exit_after,
            _ => None,
        })
    };
    assert_eq!(exit_after("2.5").unwrap(), Some(2.5));
    assert_eq!(exit_after("0").unwrap(), Some(0.0));
    // Beyond these, `Duration::from_secs_f64` panicked when the window opened.
    for bad in ["1e300", "-1", "inf", "NaN", "soon"] {
        let error = exit_after(bad).unwrap_err().to_string();
        assert!(error.contains("--exit-after"), "{bad}: {error}");
    }
}

#[test]
fn a_missing_display_is_a_clear_error_before_the_window_opens() {
    use adof::display::check_display;
    use std::ffi::OsString;
    let none = check_display("the demo", |_| None).unwrap_err();
    assert!(
        matches!(none, adof::error::AppError::NoDisplay(_)),
        "{none:?}"
    );
    let none = none.to_string();
    for needed in [
        "the demo",
        "DISPLAY",
        "WAYLAND_DISPLAY",
        "xvfb-run",
        "--headless",
    ] {
        assert!(none.contains(needed), "{needed}: {none}");
    }
    // An empty variable is no display either.
    assert!(check_display("the demo", |_| Some(OsString::new())).is_err());
    for name in adof::display::DISPLAY_VARIABLES {
        let only = |asked: &str| (asked == name).then(|| OsString::from(":99"));
        assert!(check_display("the demo", only).is_ok(), "{name}");
    }
}

#[test]
fn the_windowed_commands_exit_with_code_2_and_the_ways_out_without_a_display() {
    for args in [
        &["demo", "--exit-after", "1"][..],
        &["study", "--participant", "nobody"][..],
    ] {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_adof"));
        command.args(args);
        for name in adof::display::DISPLAY_VARIABLES {
            command.env_remove(name);
        }
        let output = command.output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("needs a display"), "{args:?}: {stderr}");
        assert!(stderr.contains("xvfb-run"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// The demo app's systems (scene, control, models, arrows, HUD, panel, recording) are
/// ordered wherever two touch the same data.
#[test]
fn the_demo_schedules_have_no_ambiguities_among_adofs_systems() {
    let app = demo_app(DemoOptions::default());
    let data = crate::common::adof_data(&app);
    crate::common::assert_schedules_ordered(&app, &data);
}
