//! The settings file, read by its owners, with errors at their lines.
//!
//! The settings file: the control plugin's part read alone and beside the application's
//! (its model choice, its own keys, the study's section), errors naming file, line and
//! field, round trips through TOML, and saving that keeps what other owners wrote.

use std::path::Path;

use adof::settings::{DemoAction, Settings};
use adof_core::{SignRule, UpdatePolicy};
use adof_gripper::{ControlAction, ControlOption, ControlSettings};
use bevy::prelude::*;

/// Asserts that some error's text starts with each of `expected` (file, line and field).
fn assert_reported(errors: &[impl ToString], expected: &[&str]) -> Vec<String> {
    let described: Vec<String> = errors.iter().map(ToString::to_string).collect();
    for expected in expected {
        assert!(
            described.iter().any(|d| d.starts_with(expected)),
            "{expected} in {described:?}"
        );
    }
    described
}

#[test]
fn control_settings_round_trip_through_toml() {
    let mut settings = ControlSettings {
        option: ControlOption::AdaptiveStick,
        adaptive_dofs: 1,
        auto_switch: false,
        idle_switch_s: 3.5,
        policy: UpdatePolicy::TrackPermutation,
        sign_rule: SignRule::MatchPrevious,
        ..default()
    };
    settings
        .keys
        .insert(ControlAction::Dof1Plus, vec![KeyCode::KeyU, KeyCode::Space]);
    let text = settings.to_toml();
    let (parsed, errors) = ControlSettings::parse(Path::new("adof.toml"), &text);
    assert!(errors.is_empty(), "{errors:?}\n{text}");
    assert_eq!(parsed, settings);
}

#[test]
fn settings_spell_values_in_snake_case_and_read_the_older_spelling() {
    let settings = ControlSettings {
        option: ControlOption::AdaptiveButtons,
        policy: UpdatePolicy::KeepIndex,
        sign_rule: SignRule::MatchPrevious,
        ..default()
    };
    let text = Settings {
        control: settings.clone(),
        ..default()
    }
    .to_toml();
    for value in [
        "option = \"adaptive_buttons\"",
        "policy = \"keep_index\"",
        "sign_rule = \"match_previous\"",
        "observation = \"rasterizer\"",
    ] {
        assert!(text.contains(value), "{value} in\n{text}");
    }
    // Files written before the change (CamelCase names) still read.
    let older =
        "option = \"AdaptiveButtons\"\npolicy = \"KeepIndex\"\nsign_rule = \"MatchPrevious\"\n";
    let (parsed, errors) = ControlSettings::parse(Path::new("old.toml"), older);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(
        (parsed.option, parsed.policy, parsed.sign_rule),
        (settings.option, settings.policy, settings.sign_rule)
    );
}

#[test]
fn lines_come_from_tomls_spans_for_every_way_of_writing_a_table() {
    // A dotted key, an inline table and a table header: each error names its own line.
    let text = "spikes = true\ngamepad.snap = \"x\"\nkeys = { dof1_plus = [\"NotAKey\"] }\n\n[buttons]\n# a comment\nfly = [\"South\"]\n";
    let (_, errors) = Settings::parse(Path::new("ways.toml"), text);
    assert_reported(
        &errors,
        &[
            "ways.toml:2, gamepad.snap:",
            "ways.toml:3, keys.dof1_plus:",
            "ways.toml:7, buttons.fly: unknown action",
        ],
    );
}

#[test]
fn broken_settings_are_reported_and_defaults_stay() {
    let text = "option = \"adaptive_buttons\"\nidle_switch_s = \"soon\"\n\n[keys]\ndof1_plus = [\"KeyU\"]\nfly = [\"KeyF\"]\ndof2_plus = [\"NotAKey\"]\n";
    let (settings, errors) = ControlSettings::parse(Path::new("my.toml"), text);
    // The good entries apply.
    assert_eq!(settings.option, ControlOption::AdaptiveButtons);
    assert_eq!(settings.keys[&ControlAction::Dof1Plus], [KeyCode::KeyU]);
    // The bad ones keep their defaults and are reported with file, line and field.
    let defaults = ControlSettings::default();
    assert_eq!(settings.idle_switch_s, defaults.idle_switch_s);
    assert_eq!(
        settings.keys[&ControlAction::Dof2Plus],
        defaults.keys[&ControlAction::Dof2Plus]
    );
    let described = assert_reported(
        &errors,
        &[
            "my.toml:6, keys.fly: unknown action",
            "my.toml:7, keys.dof2_plus:",
        ],
    );
    assert_eq!(errors.len(), 3, "{described:?}");
    assert!(
        described[0].starts_with("my.toml:2, idle_switch_s:"),
        "{described:?}"
    );

    let (_, syntax) = ControlSettings::parse(Path::new("my.toml"), "spikes = true\noption = \n");
    assert_eq!(syntax.len(), 1);
    assert_eq!(syntax[0].line, 2, "{:?}", syntax[0]);
    let (fallback, missing) = ControlSettings::load(Path::new("/nonexistent/adof.toml"));
    assert_eq!(fallback, defaults);
    assert!(missing[0].to_string().contains("/nonexistent/adof.toml"));
}

#[test]
fn a_gamepad_table_may_set_one_value_and_bad_values_are_reported_at_their_line() {
    // The README's advice for a drifting pad: only the dead zone.
    let text = "option = \"Gamepad\"\n\n[gamepad]\ndead_zone = 0.2\n";
    let (settings, errors) = ControlSettings::parse(Path::new("pad.toml"), text);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(settings.gamepad.dead_zone, 0.2);
    assert_eq!(
        settings.gamepad.snap,
        ControlSettings::default().gamepad.snap
    );

    let text = "[gamepad]\ndead_zone = 0.1\nsnap = \"high\"\ndrift = 3\n";
    let (settings, errors) = ControlSettings::parse(Path::new("pad.toml"), text);
    assert_eq!(settings.gamepad.dead_zone, 0.1, "the good value applies");
    let described = assert_reported(
        &errors,
        &[
            "pad.toml:4, gamepad.drift: unknown",
            "pad.toml:3, gamepad.snap:",
        ],
    );
    assert_eq!(errors.len(), 2, "{described:?}");

    let (settings, errors) =
        ControlSettings::parse(Path::new("pad.toml"), "[gamepad]\ndead_zone = 1.5\n");
    assert_eq!(settings.gamepad, ControlSettings::default().gamepad);
    assert!(
        errors[0]
            .to_string()
            .starts_with("pad.toml:2, gamepad.dead_zone: must lie")
    );
}

#[test]
fn the_applications_settings_round_trip_with_both_owners_keys_in_one_table() {
    let mut settings = Settings::default();
    settings.control.option = ControlOption::AdaptiveStick;
    settings
        .control
        .keys
        .insert(ControlAction::Dof1Plus, vec![KeyCode::KeyU]);
    settings.demo.model = "spikes-mlp".into();
    settings.demo.spikes = true;
    settings
        .demo
        .keys
        .insert(DemoAction::Restart, vec![KeyCode::KeyT]);
    let text = settings.to_toml();
    assert_eq!(text.matches("[keys]").count(), 1, "{text}");
    assert!(text.contains("restart = [\"KeyT\"]"), "{text}");
    assert!(text.contains("dof1_plus = [\"KeyU\"]"), "{text}");
    let (parsed, errors) = Settings::parse(Path::new("adof.toml"), &text);
    assert!(errors.is_empty(), "{errors:?}\n{text}");
    assert_eq!(parsed, settings);
}

/// Each owner takes its own entries; what none of them knows is reported once, at its
/// line. The control plugin alone (a host without the demo) reports the demo's entries.
#[test]
fn each_owner_reads_its_entries_and_the_rest_is_reported_once() {
    let text = "model = \"mlp\"\noption = \"adaptive_buttons\"\nspikes = true\ncolour = 3\n\n[keys]\ndof1_plus = [\"KeyU\"]\nrestart = [\"KeyT\"]\nfly = [\"KeyF\"]\n\n[study]\nruns = 4\n";
    let (settings, errors) = Settings::parse(Path::new("app.toml"), text);
    assert_eq!(settings.demo.model, "mlp");
    assert!(settings.demo.spikes);
    assert_eq!(settings.demo.keys[&DemoAction::Restart], [KeyCode::KeyT]);
    assert_eq!(settings.control.option, ControlOption::AdaptiveButtons);
    assert_eq!(
        settings.control.keys[&ControlAction::Dof1Plus],
        [KeyCode::KeyU]
    );
    let described: Vec<String> = errors.iter().map(ToString::to_string).collect();
    assert_eq!(
        described,
        [
            "app.toml:4, colour: unknown setting (default kept)",
            "app.toml:9, keys.fly: unknown action (default kept)",
        ]
    );

    let (control, errors) = ControlSettings::parse(Path::new("app.toml"), text);
    assert_eq!(
        control, settings.control,
        "the control's own entries still apply"
    );
    assert_reported(
        &errors,
        &[
            "app.toml:1, model: unknown setting",
            "app.toml:3, spikes: unknown setting",
            "app.toml:8, keys.restart: unknown action",
            "app.toml:9, keys.fly: unknown action",
            "app.toml:11, study: unknown setting",
        ],
    );
    let lines: Vec<usize> = errors.iter().map(|e| e.line).collect();
    assert!(lines.is_sorted(), "in the order of their lines: {lines:?}");
}

/// Saving writes both owners' entries and keeps what belongs to neither (the study's
/// section); a control-only host saving into the same file keeps the demo's entries.
#[test]
fn saving_keeps_the_other_owners_entries() {
    let dir = crate::common::scratch_dir("settings-save");
    let path = dir.join("adof.toml");
    std::fs::write(&path, "model = \"mlp\"\n\n[study]\nruns = 4\n").unwrap();
    let (mut settings, errors) = Settings::load(&path);
    assert!(errors.is_empty(), "{errors:?}");
    settings.control.idle_switch_s = 7.5;
    settings.save(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("[study]") && text.contains("runs = 4"),
        "{text}"
    );
    assert_eq!(Settings::load(&path).0, settings);

    let control = ControlSettings {
        adaptive_dofs: 1,
        ..default()
    };
    control.save(&path).unwrap();
    let (again, _) = Settings::load(&path);
    assert_eq!(again.control, control);
    assert_eq!(again.demo.model, "mlp", "the demo's entries are kept");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("runs = 4"), "{text}");
}
