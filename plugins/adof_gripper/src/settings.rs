//! The control plugin's settings: option, DoF behaviour and bindings.
//!
//! [`ControlSettings`]: control option, DoF behaviour and key/button bindings, read from
//! and written to a TOML file that may hold other owners' settings too (the application's
//! model choice, its own keys, the study protocol). A bad entry is reported with file, line
//! and field and the default stays in its place; the rest of the file still applies.

use std::collections::BTreeMap;
use std::path::Path;

use adof_core::{SelectorConfig, SignRule, UpdatePolicy};
use bevy::prelude::*;
use leafwing_input_manager::prelude::*;
use serde::{Deserialize, Serialize};

use crate::action::ControlAction;
use crate::option::ControlOption;
use crate::settings_file::{
    SettingsError, SettingsReader, load_settings, parse_settings, write_settings,
};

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

/// Everything the control plugin can be told; `Default` is the original's behaviour.
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Deserialize, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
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
        ];
        let buttons = [
            (Dof1Plus, GamepadButton::DPadUp),
            (Dof1Minus, GamepadButton::DPadDown),
            (Dof2Plus, GamepadButton::DPadRight),
            (Dof2Minus, GamepadButton::DPadLeft),
            (NextDofs, GamepadButton::East),
            (FirstDofs, GamepadButton::West),
        ];
        Self {
            option: ControlOption::default(),
            adaptive_dofs: 2,
            auto_switch: true,
            idle_switch_s: 5.0,
            policy: UpdatePolicy::default(),
            sign_rule: SignRule::default(),
            gamepad: GamepadSettings::default(),
            keys: one_each(keys),
            buttons: one_each(buttons),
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
        let mut map = bindings_map(&self.keys, &self.buttons);
        map.insert_dual_axis(ControlAction::Stick, GamepadStick::LEFT);
        map.insert_axis(ControlAction::Turn, GamepadControlAxis::RIGHT_X);
        map.insert_axis(
            ControlAction::Grasp,
            VirtualAxis::new(GamepadButton::LeftTrigger2, GamepadButton::RightTrigger2),
        );
        map
    }

    /// These settings as a TOML table (the file's top level).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).unwrap_or_default()
    }

    /// These settings as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Writes the settings to `path` atomically, keeping the file's other owners' entries;
    /// the error names the file.
    pub fn save(&self, path: &Path) -> Result<(), adof_data::FileError> {
        write_settings(path, &self.to_table())
    }

    /// Reads settings from `path` as the only owner of the file: every valid entry
    /// applies, every bad or unknown one is reported and keeps its default. A missing or
    /// unreadable file gives the defaults and one error.
    pub fn load(path: &Path) -> (Self, Vec<SettingsError>) {
        load_settings(path, Self::read)
    }

    /// Parses settings `text` (`path` names it in errors) as the only owner of the file.
    pub fn parse(path: &Path, text: &str) -> (Self, Vec<SettingsError>) {
        parse_settings(path, text, Self::read)
    }

    /// Takes this crate's entries from a settings file that other owners read too; what
    /// is left (and the bindings of other actions) stays for them.
    pub fn read(reader: &mut SettingsReader) -> Self {
        let mut settings = Self::default();
        reader.take_into("option", &mut settings.option);
        if reader.take_into("adaptive_dofs", &mut settings.adaptive_dofs)
            && !(1..=2).contains(&settings.adaptive_dofs)
        {
            reader.report(None, "adaptive_dofs", "must be 1 or 2".into());
            settings.adaptive_dofs = 2;
        }
        reader.take_into("auto_switch", &mut settings.auto_switch);
        if reader.take_into("idle_switch_s", &mut settings.idle_switch_s)
            && !(settings.idle_switch_s.is_finite() && settings.idle_switch_s > 0.0)
        {
            reader.report(
                None,
                "idle_switch_s",
                "must be a positive number of seconds".into(),
            );
            settings.idle_switch_s = 5.0;
        }
        reader.take_into("policy", &mut settings.policy);
        reader.take_into("sign_rule", &mut settings.sign_rule);
        if let Some(value) = reader.take("gamepad") {
            read_gamepad(reader, &value, &mut settings.gamepad);
        }
        reader.take_bindings("keys", &mut settings.keys);
        reader.take_bindings("buttons", &mut settings.buttons);
        settings
    }
}

/// Bindings of one input per action, as the settings hold them.
pub fn one_each<A: Ord, T>(pairs: impl IntoIterator<Item = (A, T)>) -> BTreeMap<A, Vec<T>> {
    pairs
        .into_iter()
        .map(|(action, input)| (action, vec![input]))
        .collect()
}

/// The leafwing input map of key and button bindings of any action set.
pub fn bindings_map<A: Actionlike + Copy>(
    keys: &BTreeMap<A, Vec<KeyCode>>,
    buttons: &BTreeMap<A, Vec<GamepadButton>>,
) -> InputMap<A> {
    let mut map = InputMap::default();
    for (action, keys) in keys {
        for key in keys {
            map.insert(*action, *key);
        }
    }
    for (action, buttons) in buttons {
        for button in buttons {
            map.insert(*action, *button);
        }
    }
    map
}

/// The `[gamepad]` table entry by entry: each good value applies, each bad or unknown one
/// is reported at its own line and keeps its default.
fn read_gamepad(reader: &mut SettingsReader, value: &toml::Value, into: &mut GamepadSettings) {
    const SECTION: &str = "gamepad";
    let Some(entries) = value.as_table() else {
        reader.report(None, SECTION, "must be a table: [gamepad]".into());
        return;
    };
    for (name, entry) in entries {
        let (field, default) = match name.as_str() {
            "dead_zone" => (&mut into.dead_zone, GamepadSettings::default().dead_zone),
            "snap" => (&mut into.snap, GamepadSettings::default().snap),
            _ => {
                reader.report(Some(SECTION), name, "unknown setting".into());
                continue;
            }
        };
        reader.read(Some(SECTION), name, entry, field);
        if !(0.0..=1.0).contains(&*field) {
            reader.report(Some(SECTION), name, "must lie between 0 and 1".into());
            *field = default;
        }
    }
    if into.dead_zone >= into.snap {
        reader.report(
            Some(SECTION),
            "snap",
            format!("must be larger than dead_zone ({})", into.dead_zone),
        );
        *into = GamepadSettings::default();
    }
}
