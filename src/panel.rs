//! The in-app settings panel with what the original's settings page offered.
//!
//! The in-app settings panel (top right; F2 or its header opens it), with what the
//! original's settings page offered: control option, number of adaptive DoFs, update
//! policy, sign rule, idle switching and its time, model, spikes, observation source.
//! Each row is a button that steps its setting to the next value; changes apply at once
//! ([`SettingsEdit`]), "Save" writes them to the settings file.
//!
//! Plain `bevy_ui` rather than egui: bevy_egui 0.42 turns on `bevy_utils/debug`, which
//! rebuilds all of Bevy for every build cache.

use std::path::PathBuf;

use crate::settings::{CurrentSettings, DemoSettings, Settings};
use adof_core::{SignRule, UpdatePolicy};
use adof_gripper::{ControlOption, ControlSettings, Controller, DeviceInput};
use adof_infer::{LoadSceneModels, SceneModelLocations, SceneModels};
use adof_sim::{InScene, ObservationSettings, ObservationSource, Spikes};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

/// The models the panel steps through (the settings file may name any other): each kind
/// of shipped model per scene, then every shipped model by name.
pub fn model_choices() -> Vec<&'static str> {
    let names = crate::models::BUILT_IN_MODELS
        .iter()
        .map(|model| model.name);
    adof_infer::SCENE_MODEL_KINDS
        .into_iter()
        .chain(names)
        .collect()
}

/// Idle times the panel steps through, seconds.
pub const IDLE_TIMES_S: [f64; 6] = [2.0, 3.0, 5.0, 7.5, 10.0, 15.0];

/// One row of the panel.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanelRow {
    /// Opens and closes the panel.
    Header,
    /// Control option 1-5.
    Option,
    /// Adaptive DoFs offered (1 or 2).
    AdaptiveDofs,
    /// How new DoFs are taken in.
    Policy,
    /// How new DoFs are oriented.
    SignRule,
    /// Idle switching on or off.
    AutoSwitch,
    /// The idle time.
    IdleTime,
    /// The model.
    Model,
    /// Spikes on the boxes.
    Spikes,
    /// Rasterizer or camera.
    Observation,
    /// Writes the settings file.
    Save,
}

const ROWS: [PanelRow; 10] = [
    PanelRow::Option,
    PanelRow::AdaptiveDofs,
    PanelRow::Policy,
    PanelRow::SignRule,
    PanelRow::AutoSwitch,
    PanelRow::IdleTime,
    PanelRow::Model,
    PanelRow::Spikes,
    PanelRow::Observation,
    PanelRow::Save,
];

/// New settings from the panel (or a script): the control plugin, the scene, the model
/// and the observation source follow them.
#[derive(Message, Debug, Clone, PartialEq)]
pub struct SettingsEdit(pub Settings);

/// A request to write the current settings to the panel's file.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SaveSettings;

/// The panel: where "Save" writes, and what it last said.
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct PanelState {
    /// The settings file.
    pub save_to: PathBuf,
    /// Whether the rows are shown.
    pub open: bool,
    /// The result of the last save.
    pub status: String,
}

/// The settings panel and the systems that apply its edits.
#[derive(Debug, Clone)]
pub struct SettingsPanelPlugin {
    /// Where "Save" writes the settings.
    pub save_to: PathBuf,
    /// Draw the panel (off: only [`SettingsEdit`] and [`SaveSettings`] are handled).
    pub ui: bool,
    /// Start with the rows shown.
    pub open: bool,
}

impl Plugin for SettingsPanelPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(PanelState {
            save_to: self.save_to.clone(),
            open: self.open,
            status: String::new(),
        })
        .add_message::<SettingsEdit>()
        .add_message::<SaveSettings>()
        // Edits apply before the frame draws the scene (spikes, arrows, HUD).
        .add_systems(
            Update,
            (apply_edits, save_settings)
                .chain()
                .before(adof_viz::VizSystems::Sprites),
        );
        if self.ui {
            app.add_systems(Startup, spawn_panel).add_systems(
                Update,
                (press_rows, toggle_with_key, show_rows)
                    .chain()
                    .before(apply_edits),
            );
        }
    }
}

/// The setting after `row`'s one step (the option and spikes as shown, not as stored).
pub fn step(row: PanelRow, settings: &Settings, camera: bool) -> Settings {
    let mut next = settings.clone();
    let (settings, demo) = (&settings.control, &settings.demo);
    let (next_control, next_demo) = (&mut next.control, &mut next.demo);
    match row {
        PanelRow::Option => {
            next_control.option =
                ControlOption::from_number(settings.option.number() % 5 + 1).unwrap_or_default();
        }
        PanelRow::AdaptiveDofs => {
            next_control.adaptive_dofs = 3 - settings.adaptive_dofs.clamp(1, 2);
        }
        PanelRow::Policy => {
            next_control.policy = match settings.policy {
                UpdatePolicy::ApplyAtZeroInput => UpdatePolicy::TrackPermutation,
                UpdatePolicy::TrackPermutation => UpdatePolicy::KeepIndex,
                UpdatePolicy::KeepIndex => UpdatePolicy::Threshold,
                UpdatePolicy::Threshold => UpdatePolicy::ApplyAtZeroInput,
            };
        }
        PanelRow::SignRule => {
            next_control.sign_rule = match settings.sign_rule {
                SignRule::LargestComponentPositive => SignRule::MatchPrevious,
                SignRule::MatchPrevious => SignRule::LargestComponentPositive,
            };
        }
        PanelRow::AutoSwitch => next_control.auto_switch = !settings.auto_switch,
        PanelRow::IdleTime => {
            let at = IDLE_TIMES_S
                .iter()
                .position(|&t| t > settings.idle_switch_s);
            next_control.idle_switch_s = IDLE_TIMES_S[at.unwrap_or(0)];
        }
        PanelRow::Model => {
            let choices = model_choices();
            let at = choices.iter().position(|&m| m == demo.model);
            let next_at = at.map_or(0, |i| (i + 1) % choices.len());
            next_demo.model = choices[next_at].into();
        }
        PanelRow::Spikes => next_demo.spikes = !demo.spikes,
        PanelRow::Observation => {
            next_demo.observation = match demo.observation {
                ObservationSource::Rasterizer if camera => ObservationSource::Camera,
                _ => ObservationSource::Rasterizer,
            };
        }
        PanelRow::Header | PanelRow::Save => {}
    }
    next
}

/// The text of a row.
pub fn row_text(row: PanelRow, settings: &Settings, state: &PanelState) -> String {
    let (settings, demo) = (&settings.control, &settings.demo);
    let policy = match settings.policy {
        UpdatePolicy::ApplyAtZeroInput => "at zero input",
        UpdatePolicy::TrackPermutation => "at once, follow each DoF",
        UpdatePolicy::KeepIndex => "at once, same indices",
        UpdatePolicy::Threshold => "at zero input, or at once past 30 deg",
    };
    let sign = match settings.sign_rule {
        SignRule::LargestComponentPositive => "largest component positive",
        SignRule::MatchPrevious => "match the previous DoF",
    };
    let on = |b: bool| if b { "on" } else { "off" };
    match row {
        PanelRow::Header if state.open => "Settings (F2) -".into(),
        PanelRow::Header => "Settings (F2) +".into(),
        PanelRow::Option => format!("Option {}", settings.option.label()),
        PanelRow::AdaptiveDofs => format!("Adaptive DoFs offered: {}", settings.adaptive_dofs),
        PanelRow::Policy => format!("New DoFs apply {policy}"),
        PanelRow::SignRule => format!("Sign rule: {sign}"),
        PanelRow::AutoSwitch => format!("Idle switch: {}", on(settings.auto_switch)),
        PanelRow::IdleTime => format!("Idle time: {} s", settings.idle_switch_s),
        PanelRow::Model => format!("Model: {}", demo.model),
        PanelRow::Spikes => format!("Spikes: {}", on(demo.spikes)),
        PanelRow::Observation => format!("Observation: {}", demo.observation.name()),
        PanelRow::Save if state.status.is_empty() => {
            format!("Save to {}", state.save_to.display())
        }
        PanelRow::Save => format!("Save ({})", state.status),
    }
}

fn spawn_panel(mut commands: Commands) {
    let row = |row: PanelRow| {
        (
            Button,
            row,
            Node {
                padding: UiRect::axes(Val::Px(6.0), Val::Px(2.0)),
                ..default()
            },
            BackgroundColor(Color::srgba(0.15, 0.15, 0.2, 0.85)),
            children![(
                Text::new(""),
                TextFont {
                    font_size: FontSize::Px(13.0),
                    ..default()
                },
                TextColor(Color::WHITE),
            )],
        )
    };
    commands
        .spawn((
            Name::new("Settings panel"),
            Node {
                position_type: PositionType::Absolute,
                top: Val::Px(8.0),
                right: Val::Px(8.0),
                flex_direction: FlexDirection::Column,
                row_gap: Val::Px(2.0),
                align_items: AlignItems::End,
                ..default()
            },
        ))
        .with_children(|panel| {
            panel.spawn(row(PanelRow::Header));
            for kind in ROWS {
                panel.spawn(row(kind));
            }
        });
}

/// The grippers and their scenes, whose option and spikes the panel shows and sets.
#[derive(SystemParam)]
pub struct InUse<'w, 's> {
    grippers: Query<
        'w,
        's,
        (
            &'static Controller,
            &'static mut DeviceInput,
            &'static InScene,
        ),
    >,
    scenes: Query<'w, 's, &'static mut Spikes>,
}

impl InUse<'_, '_> {
    /// The settings with the option and spikes in use (the first gripper's).
    fn shown(&self, settings: Settings) -> Settings {
        let mut shown = settings;
        if let Some((controller, _, in_scene)) = self.grippers.iter().next() {
            shown.control.option = controller.option();
            shown.demo.spikes = self.scenes.get(in_scene.0).is_ok_and(|s| s.0);
        }
        shown
    }
}

fn press_rows(
    rows: Query<(&Interaction, &PanelRow), Changed<Interaction>>,
    settings: CurrentSettings,
    camera: Option<Res<adof_camera::ObservationLayer>>,
    in_use: InUse,
    mut state: ResMut<PanelState>,
    mut edits: MessageWriter<SettingsEdit>,
    mut saves: MessageWriter<SaveSettings>,
) {
    for (interaction, row) in &rows {
        if *interaction != Interaction::Pressed {
            continue;
        }
        match row {
            PanelRow::Header => state.open = !state.open,
            PanelRow::Save => {
                saves.write(SaveSettings);
            }
            _ => {
                let shown = in_use.shown(settings.get());
                edits.write(SettingsEdit(step(*row, &shown, camera.is_some())));
            }
        }
    }
}

fn toggle_with_key(keys: Res<ButtonInput<KeyCode>>, mut state: ResMut<PanelState>) {
    if keys.just_pressed(KeyCode::F2) {
        state.open = !state.open;
    }
}

fn show_rows(
    settings: CurrentSettings,
    state: Res<PanelState>,
    in_use: InUse,
    mut rows: Query<(&PanelRow, &Children, &mut Node)>,
    mut texts: Query<&mut Text>,
) {
    let shown = in_use.shown(settings.get());
    for (row, children, mut node) in &mut rows {
        let display = if state.open || *row == PanelRow::Header {
            Display::Flex
        } else {
            Display::None
        };
        if node.display != display {
            node.display = display;
        }
        if let Some(mut text) = children.first().and_then(|c| texts.get_mut(*c).ok()) {
            let wanted = row_text(*row, &shown, &state);
            if text.0 != wanted {
                text.0 = wanted;
            }
        }
    }
}

/// Applies each [`SettingsEdit`]: the option and spikes to every gripper's scene, a new
/// model to the model sources, the observation source, the rest to the control plugin.
pub fn apply_edits(
    mut edits: MessageReader<SettingsEdit>,
    mut control: ResMut<ControlSettings>,
    mut demo: ResMut<DemoSettings>,
    observation: Option<ResMut<ObservationSettings>>,
    models: Option<Res<SceneModels>>,
    mut in_use: InUse,
    mut commands: Commands,
) {
    let Some(SettingsEdit(edited)) = edits.read().last().cloned() else {
        return;
    };
    let shown = in_use.shown(Settings {
        control: control.clone(),
        demo: demo.clone(),
    });
    let InUse { grippers, scenes } = &mut in_use;
    let Settings {
        control: edited_control,
        demo: edited,
    } = edited;
    for (_, mut input, in_scene) in grippers.iter_mut() {
        if edited_control.option != shown.control.option {
            input.select_option = Some(edited_control.option);
        }
        if edited.spikes != shown.demo.spikes
            && let Ok(mut spikes) = scenes.get_mut(in_scene.0)
        {
            spikes.0 = edited.spikes;
        }
    }
    if edited.model != demo.model && models.is_some() {
        commands.trigger(LoadSceneModels(SceneModelLocations::from_setting(
            &edited.model,
            &crate::models::catalog(),
        )));
    }
    if let Some(mut observation) = observation
        && observation.source != edited.observation
    {
        observation.source = edited.observation;
    }
    *control = edited_control;
    *demo = edited;
}

fn save_settings(
    mut saves: MessageReader<SaveSettings>,
    settings: CurrentSettings,
    mut state: ResMut<PanelState>,
) {
    if saves.read().count() == 0 {
        return;
    }
    state.status = match settings.get().save(&state.save_to) {
        Ok(()) => "saved".into(),
        Err(error) => format!("failed: {error}"),
    };
    match state.status.as_str() {
        "saved" => info!("settings saved to {}", state.save_to.display()),
        failure => warn!(
            "settings not saved to {}: {failure}",
            state.save_to.display()
        ),
    }
}
