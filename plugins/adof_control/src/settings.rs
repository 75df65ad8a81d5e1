//! [`ControlSettings`]: control option, DoF behaviour and key/button bindings, read from
//! and written to a TOML file. A bad entry is reported with file, line and field and the
//! default stays in its place; the rest of the file still applies.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use adof_core::{SelectorConfig, SignRule, UpdatePolicy};
use adof_sim::ObservationSource;
use bevy::prelude::*;
use leafwing_input_manager::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::action::ControlAction;
use crate::option::ControlOption;

/// The gamepad's dead zone and snapping of the original (a table that sets only one of
/// them keeps the other's default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GamepadSettings {
    /// Axis values with a smaller magnitude read as 0.
    pub dead_zone: f32,
    /// Axis values with a larger magnitude read as +-1.
    pub snap: f32,
}

impl Default for GamepadSettings {
    fn default() -> Self {
        Self {
            dead_zone: 0.01,
            snap: 0.99,
        }
    }
}

/// Sections of the settings file that belong to the application, not to the control
/// settings: parsing skips them and saving keeps them.
pub const APP_SECTIONS: [&str; 1] = ["study"];

/// The 1-based line where `key = ...` is set inside `[section]` (top level for `None`) of a
/// settings file's `text`; 0 if not found. For error messages about the file.
pub fn settings_line(text: &str, section: Option<&str>, key: &str) -> usize {
    line_of(text, section, key)
}

/// The 1-based line a TOML parse `error` in `text` points at, 0 if it has no place.
pub fn toml_error_line(text: &str, error: &toml::de::Error) -> usize {
    error.span().map_or(0, |span| line_at(text, span.start))
}

/// Everything the control plugin can be told; `Default` is the original's behaviour.
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlSettings {
    /// The control option at start.
    pub option: ControlOption,
    /// Offered DoFs in the adaptive options (1 or 2).
    pub adaptive_dofs: usize,
    /// Whether the offered DoFs switch after an idle time.
    pub auto_switch: bool,
    /// The idle time before a switch, seconds.
    pub idle_switch_s: f64,
    /// How new DoFs from the source are taken in.
    pub policy: UpdatePolicy,
    /// How new DoFs are oriented.
    pub sign_rule: SignRule,
    /// Gamepad axis shaping.
    pub gamepad: GamepadSettings,
    /// Keyboard bindings per action.
    pub keys: BTreeMap<ControlAction, Vec<KeyCode>>,
    /// Gamepad button bindings per action.
    pub buttons: BTreeMap<ControlAction, Vec<GamepadButton>>,
    /// The model behind the adaptive options: `cnn` or `mlp` (the scene's shipped model of
    /// that kind, switched with the spikes), a shipped model's name, or a model folder.
    pub model: String,
    /// Who draws the model's observation (`rasterizer` or `camera`).
    pub observation: ObservationSource,
    /// Boxes with spikes at start.
    pub spikes: bool,
}

impl Default for ControlSettings {
    fn default() -> Self {
        use ControlAction::*;
        use KeyCode as K;
        let keys = [
            (Forward, K::ArrowUp),
            (Backward, K::ArrowDown),
            (Right, K::ArrowRight),
            (Left, K::ArrowLeft),
            (TurnRight, K::KeyL),
            (TurnLeft, K::KeyJ),
            (Close, K::KeyI),
            (Open, K::KeyK),
            (Dof1Plus, K::KeyW),
            (Dof1Minus, K::KeyS),
            (Dof2Plus, K::KeyD),
            (Dof2Minus, K::KeyA),
            (NextDofs, K::KeyE),
            (FirstDofs, K::KeyQ),
            (Restart, K::KeyR),
            (ToggleHud, K::KeyH),
            (ToggleSpikes, K::KeyP),
            (Option1, K::Digit1),
            (Option2, K::Digit2),
            (Option3, K::Digit3),
            (Option4, K::Digit4),
            (Option5, K::Digit5),
        ];
        let buttons = [
            (Dof1Plus, GamepadButton::DPadUp),
            (Dof1Minus, GamepadButton::DPadDown),
            (Dof2Plus, GamepadButton::DPadRight),
            (Dof2Minus, GamepadButton::DPadLeft),
            (NextDofs, GamepadButton::East),
            (FirstDofs, GamepadButton::West),
            (Restart, GamepadButton::Start),
            (ToggleHud, GamepadButton::Select),
        ];
        Self {
            option: ControlOption::default(),
            adaptive_dofs: 2,
            auto_switch: true,
            idle_switch_s: 5.0,
            policy: UpdatePolicy::default(),
            sign_rule: SignRule::default(),
            gamepad: GamepadSettings::default(),
            keys: keys.into_iter().map(|(a, k)| (a, vec![k])).collect(),
            buttons: buttons.into_iter().map(|(a, b)| (a, vec![b])).collect(),
            model: "cnn".into(),
            observation: ObservationSource::default(),
            spikes: false,
        }
    }
}

impl ControlSettings {
    /// The DoF state machine's settings for `input_dofs` inputs.
    pub fn selector_config(&self, input_dofs: usize) -> SelectorConfig {
        SelectorConfig {
            input_dofs,
            idle_switch_s: self.auto_switch.then_some(self.idle_switch_s),
            policy: self.policy,
            sign_rule: self.sign_rule,
        }
    }

    /// The leafwing input map of these bindings, with the gamepad axes of the original:
    /// left stick forward/sideways, right stick x rotation, triggers grasp.
    pub fn input_map(&self) -> InputMap<ControlAction> {
        let mut map = InputMap::default();
        for (action, keys) in &self.keys {
            for key in keys {
                map.insert(*action, *key);
            }
        }
        for (action, buttons) in &self.buttons {
            for button in buttons {
                map.insert(*action, *button);
            }
        }
        map.insert_dual_axis(ControlAction::Stick, GamepadStick::LEFT);
        map.insert_axis(ControlAction::Turn, GamepadControlAxis::RIGHT_X);
        map.insert_axis(
            ControlAction::Grasp,
            VirtualAxis::new(GamepadButton::LeftTrigger2, GamepadButton::RightTrigger2),
        );
        map
    }

    /// These settings as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Writes the settings to `path` atomically, keeping the application's own sections
    /// ([`APP_SECTIONS`]) of the file there; the error names the file.
    pub fn save(&self, path: &Path) -> Result<(), adof_core::FileError> {
        let mut text = self.to_toml();
        let existing = std::fs::read_to_string(path).unwrap_or_default();
        if let Ok(table) = existing.parse::<toml::Table>() {
            let kept: toml::Table = table
                .into_iter()
                .filter(|(key, _)| APP_SECTIONS.contains(&key.as_str()))
                .collect();
            if !kept.is_empty() {
                text.push('\n');
                text.push_str(&toml::to_string_pretty(&kept).unwrap_or_default());
            }
        }
        adof_core::files::write_atomically(path, text.as_bytes())
    }

    /// Reads settings from `path`: every valid entry applies, every bad one is reported
    /// and keeps its default. A missing or unreadable file gives the defaults and one error.
    pub fn load(path: &Path) -> (Self, Vec<SettingsError>) {
        match std::fs::read_to_string(path) {
            Ok(text) => Self::parse(path, &text),
            Err(error) => (
                Self::default(),
                vec![SettingsError::new(
                    path,
                    0,
                    "",
                    format!("cannot read: {error}"),
                )],
            ),
        }
    }

    /// Parses settings `text` (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> (Self, Vec<SettingsError>) {
        let mut settings = Self::default();
        let mut errors = Vec::new();
        let table: toml::Table = match text.parse() {
            Ok(table) => table,
            Err(error) => {
                let line = toml_error_line(text, &error);
                let message = error.message().to_string();
                return (settings, vec![SettingsError::new(path, line, "", message)]);
            }
        };
        let mut reader = EntryReader {
            path,
            text,
            errors: &mut errors,
        };
        for (key, value) in &table {
            match key.as_str() {
                "option" => reader.read(None, key, value, &mut settings.option),
                "adaptive_dofs" => {
                    reader.read(None, key, value, &mut settings.adaptive_dofs);
                    if !(1..=2).contains(&settings.adaptive_dofs) {
                        reader.report(None, key, "must be 1 or 2".into());
                        settings.adaptive_dofs = 2;
                    }
                }
                "auto_switch" => reader.read(None, key, value, &mut settings.auto_switch),
                "idle_switch_s" => {
                    reader.read(None, key, value, &mut settings.idle_switch_s);
                    if !(settings.idle_switch_s.is_finite() && settings.idle_switch_s > 0.0) {
                        reader.report(None, key, "must be a positive number of seconds".into());
                        settings.idle_switch_s = 5.0;
                    }
                }
                "policy" => reader.read(None, key, value, &mut settings.policy),
                "sign_rule" => reader.read(None, key, value, &mut settings.sign_rule),
                "gamepad" => reader.read_gamepad(value, &mut settings.gamepad),
                "keys" => reader.read_bindings(key, value, &mut settings.keys),
                "buttons" => reader.read_bindings(key, value, &mut settings.buttons),
                "model" => reader.read(None, key, value, &mut settings.model),
                "observation" => reader.read(None, key, value, &mut settings.observation),
                "spikes" => reader.read(None, key, value, &mut settings.spikes),
                // Read by the application (e.g. the study protocol), not by this crate.
                _ if APP_SECTIONS.contains(&key.as_str()) => {}
                _ => reader.report(None, key, "unknown setting".into()),
            }
        }
        (settings, errors)
    }
}

struct EntryReader<'a> {
    path: &'a Path,
    text: &'a str,
    errors: &'a mut Vec<SettingsError>,
}

impl EntryReader<'_> {
    fn report(&mut self, section: Option<&str>, key: &str, message: String) {
        let line = line_of(self.text, section, key);
        let field = section.map_or(key.to_string(), |s| format!("{s}.{key}"));
        self.errors
            .push(SettingsError::new(self.path, line, &field, message));
    }

    fn read<T: DeserializeOwned>(
        &mut self,
        section: Option<&str>,
        key: &str,
        value: &toml::Value,
        into: &mut T,
    ) {
        match value.clone().try_into::<T>() {
            Ok(parsed) => *into = parsed,
            Err(error) => self.report(section, key, error.message().to_string()),
        }
    }

    /// The `[gamepad]` table entry by entry: each good value applies, each bad or unknown
    /// one is reported at its own line and keeps its default.
    fn read_gamepad(&mut self, value: &toml::Value, into: &mut GamepadSettings) {
        const SECTION: &str = "gamepad";
        let Some(entries) = value.as_table() else {
            self.report(None, SECTION, "must be a table: [gamepad]".into());
            return;
        };
        for (name, entry) in entries {
            let (field, default) = match name.as_str() {
                "dead_zone" => (&mut into.dead_zone, GamepadSettings::default().dead_zone),
                "snap" => (&mut into.snap, GamepadSettings::default().snap),
                _ => {
                    self.report(Some(SECTION), name, "unknown setting".into());
                    continue;
                }
            };
            self.read(Some(SECTION), name, entry, field);
            if !(0.0..=1.0).contains(&*field) {
                self.report(Some(SECTION), name, "must lie between 0 and 1".into());
                *field = default;
            }
        }
        if into.dead_zone >= into.snap {
            self.report(
                Some(SECTION),
                "snap",
                format!("must be larger than dead_zone ({})", into.dead_zone),
            );
            *into = GamepadSettings::default();
        }
    }

    fn read_bindings<T: DeserializeOwned>(
        &mut self,
        section: &str,
        value: &toml::Value,
        into: &mut BTreeMap<ControlAction, Vec<T>>,
    ) {
        let Some(entries) = value.as_table() else {
            self.report(None, section, "must be a table of action = [inputs]".into());
            return;
        };
        for (name, inputs) in entries {
            let action = toml::Value::String(name.clone()).try_into::<ControlAction>();
            let Ok(action) = action else {
                self.report(Some(section), name, "unknown action".into());
                continue;
            };
            let mut parsed: Vec<T> = Vec::new();
            self.read(Some(section), name, inputs, &mut parsed);
            if !parsed.is_empty() || inputs.as_array().is_some_and(|a| a.is_empty()) {
                into.insert(action, parsed);
            }
        }
    }
}

/// The 1-based line where `key` is set (inside the table `section` if given), 0 if not
/// found, from the spans of toml's own parse: tables written as `[section]`, as dotted keys
/// (`section.key = ...`) or inline (`section = { key = ... }`) are all found.
fn line_of(text: &str, section: Option<&str>, key: &str) -> usize {
    let Ok(document) = toml::de::DeTable::parse(text) else {
        return 0;
    };
    let top = document.get_ref();
    let table = match section {
        None => Some(top),
        Some(name) => top.get(name).and_then(|value| value.get_ref().as_table()),
    };
    table
        .and_then(|table| table.get_key_value(key))
        .map_or(0, |(key, _)| line_at(text, key.span().start))
}

/// The 1-based line of byte `offset` in `text`.
fn line_at(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A settings entry that could not be used.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsError {
    /// The settings file.
    pub file: PathBuf,
    /// 1-based line, 0 if unknown.
    pub line: usize,
    /// The field, e.g. `keys.dof1_plus`; empty for the whole file.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl SettingsError {
    fn new(file: &Path, line: usize, field: &str, message: String) -> Self {
        Self {
            file: file.to_path_buf(),
            line,
            field: field.to_string(),
            message,
        }
    }
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if !self.field.is_empty() {
            write!(f, ", {}", self.field)?;
        }
        write!(f, ": {} (default kept)", self.message.trim())
    }
}
