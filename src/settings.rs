//! The application's settings file and its three owners.
//!
//! The application's settings file: the control plugin's part ([`ControlSettings`]), the
//! demo's own part ([`DemoSettings`]: model, observation, spikes, its keys) and the study
//! protocol's `[study]` section, each read by its owner from the one TOML file with the
//! errors naming file, line and field.

use std::collections::BTreeMap;
use std::path::Path;

use adof_gripper::settings_file::{load_settings, merge_settings, parse_settings, write_settings};
use adof_gripper::{ControlSettings, SettingsError, SettingsReader, bindings_map, one_each};
use adof_sim::ObservationSource;
use bevy::prelude::*;
use leafwing_input_manager::prelude::*;
use serde::{Deserialize, Serialize};

/// The settings file's section the study protocol reads (`adof_study::protocol`).
pub const STUDY_SECTION: &str = "study";

/// The demo's own keys and buttons, bound beside the control's in the same `[keys]` and
/// `[buttons]` tables.
#[derive(
    Actionlike,
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Reflect,
    Serialize,
    Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum DemoAction {
    /// Start a new run (R).
    Restart,
    /// Show or hide the HUD (H).
    ToggleHud,
    /// Spikes on or off (P).
    ToggleSpikes,
    /// Select control option 1.
    Option1,
    /// Select control option 2.
    Option2,
    /// Select control option 3.
    Option3,
    /// Select control option 4.
    Option4,
    /// Select control option 5.
    Option5,
}

impl DemoAction {
    /// The option keys in the order of the options.
    pub const OPTIONS: [DemoAction; 5] = [
        DemoAction::Option1,
        DemoAction::Option2,
        DemoAction::Option3,
        DemoAction::Option4,
        DemoAction::Option5,
    ];
}

/// What the demo (and the study) reads from the settings file for itself.
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoSettings {
    /// The model behind the adaptive options: `balanced`, `cnn` or `mlp` (the scene's
    /// shipped model of that kind, switched with the spikes), a shipped model's name, or a
    /// model folder.
    pub model: String,
    /// Who draws the model's observation (`rasterizer` or `camera`).
    pub observation: ObservationSource,
    /// Boxes with spikes at start.
    pub spikes: bool,
    /// Keyboard bindings of the demo's actions.
    pub keys: BTreeMap<DemoAction, Vec<KeyCode>>,
    /// Gamepad button bindings of the demo's actions.
    pub buttons: BTreeMap<DemoAction, Vec<GamepadButton>>,
}

impl Default for DemoSettings {
    fn default() -> Self {
        use DemoAction::*;
        use KeyCode as K;
        let keys = [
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
            (Restart, GamepadButton::Start),
            (ToggleHud, GamepadButton::Select),
        ];
        Self {
            model: adof_infer::DEFAULT_MODEL_SETTING.into(),
            observation: ObservationSource::default(),
            spikes: false,
            keys: one_each(keys),
            buttons: one_each(buttons),
        }
    }
}

impl DemoSettings {
    /// The leafwing input map of the demo's bindings.
    pub fn input_map(&self) -> InputMap<DemoAction> {
        bindings_map(&self.keys, &self.buttons)
    }

    /// Takes the demo's entries from the settings file.
    pub fn read(reader: &mut SettingsReader) -> Self {
        let mut settings = Self::default();
        reader.take_into("model", &mut settings.model);
        reader.take_into("observation", &mut settings.observation);
        reader.take_into("spikes", &mut settings.spikes);
        reader.take_bindings("keys", &mut settings.keys);
        reader.take_bindings("buttons", &mut settings.buttons);
        settings
    }

    /// These settings as a TOML table (the file's top level).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).unwrap_or_default()
    }

    /// These settings as the recorder's host settings (the session line keeps them beside
    /// the control settings).
    pub fn recorded(&self) -> adof_record::HostSettings {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(map)) => adof_record::HostSettings(map),
            _ => adof_record::HostSettings::default(),
        }
    }
}

/// Everything the application reads from its settings file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    /// The control plugin's part.
    pub control: ControlSettings,
    /// The demo's own part.
    pub demo: DemoSettings,
}

impl Settings {
    /// Reads the settings file at `path`: every valid entry applies, every bad or unknown
    /// one is reported and keeps its default. A missing or unreadable file gives the
    /// defaults and one error. The `[study]` section is left to the study protocol.
    pub fn load(path: &Path) -> (Self, Vec<SettingsError>) {
        load_settings(path, Self::read)
    }

    /// Parses settings `text` (`path` names it in errors), as [`Settings::load`].
    pub fn parse(path: &Path, text: &str) -> (Self, Vec<SettingsError>) {
        parse_settings(path, text, Self::read)
    }

    fn read(reader: &mut SettingsReader) -> Self {
        let control = ControlSettings::read(reader);
        let demo = DemoSettings::read(reader);
        // The study protocol reads and checks its own section.
        reader.take(STUDY_SECTION);
        Self { control, demo }
    }

    /// Both parts as one TOML table (the demo's bindings in the same `[keys]` and
    /// `[buttons]` tables as the control's).
    pub fn to_table(&self) -> toml::Table {
        let mut table = self.control.to_table();
        merge_settings(&mut table, self.demo.to_table());
        table
    }

    /// These settings as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(&self.to_table()).unwrap_or_default()
    }

    /// Writes the settings to `path` atomically, keeping the file's `[study]` section
    /// (and anything else no part owns); the error names the file.
    pub fn save(&self, path: &Path) -> Result<(), adof_data::FileError> {
        write_settings(path, &self.to_table())
    }
}

/// The settings in force in an app: the control plugin's and the demo's resources.
#[derive(bevy::ecs::system::SystemParam)]
pub struct CurrentSettings<'w> {
    control: Res<'w, ControlSettings>,
    demo: Res<'w, DemoSettings>,
}

impl CurrentSettings<'_> {
    /// Both parts, as the settings file holds them.
    pub fn get(&self) -> Settings {
        Settings {
            control: self.control.clone(),
            demo: self.demo.clone(),
        }
    }
}
