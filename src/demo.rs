//! The windowed demo: the scene, the five control options, arrows and HUD.
//!
//! The windowed demo: the scene, the five control options, arrows and HUD in an
//! 800 x 600 window. `--exit-after` and `--screenshot` let scripts capture it; the same
//! plugins also run without a window (tests).

use std::path::PathBuf;
use std::time::Duration;

use adof_camera::CameraObservationPlugin;
use adof_core::CompleteDofSet;
use adof_gripper::{
    CardinalSource, ControlOption, ControlPlugin, ControlledScenePlugins, Controller,
    DofSourceSlot, StaticSource, StoredDofSet,
};
use adof_infer::{InferPlugin, InferenceMode, SceneModelLocations};
use adof_sim::SimPlugin;
use adof_sim::constants::{ARENA_HEIGHT, ARENA_WIDTH};
use adof_sim::{ObservationSettings, ObservationSource};

use crate::demo_actions::DemoActionsPlugin;
use crate::panel::SettingsPanelPlugin;
use crate::recording::DemoRecordingPlugin;
use crate::settings::{DemoSettings, Settings};
use adof_viz::{HudHelp, Notices, VizPlugin};
use bevy::app::ScheduleRunnerPlugin;
use bevy::diagnostic::FrameTimeDiagnosticsPlugin;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::settings::{RenderCreation, WgpuSettings};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;

/// Options of `adof demo` (also the defaults of a bare `adof`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct DemoOptions {
    /// Control option 1-5 (default: the settings file's, else 2).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=5))]
    pub option: Option<u8>,
    /// Boxes with spikes (default: the settings file's, else off).
    #[arg(long)]
    pub spikes: bool,
    /// Seed of the first layout.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Settings file (TOML); default `adof.toml` in the current folder if it exists.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Model for the adaptive options: `balanced`, `cnn` or `mlp` (the scene's shipped
    /// model of that kind, switched with the spikes), a shipped name or a folder (both
    /// scenes). Default: the settings file's, else `balanced`.
    #[arg(long, conflicts_with = "dofs")]
    pub model: Option<String>,
    /// A fixed DoF set (JSON) for the adaptive options instead of a model, e.g.
    /// `assets/dofs/static-square.json` (the static PCA of the demonstrations).
    #[arg(long)]
    pub dofs: Option<PathBuf>,
    /// Who draws the model's observation: `rasterizer` (CPU) or `camera` (render to
    /// texture). Default: the settings file's, else the rasterizer.
    #[arg(long, value_parser = crate::observation_parser())]
    pub observation: Option<ObservationSource>,
    /// Start with the settings panel open (F2 toggles it).
    #[arg(long)]
    pub panel: bool,
    /// Closing by itself, with a screenshot.
    #[command(flatten)]
    pub capture: crate::CaptureOptions,
    /// Start recording at once (F3 or the Record button start and stop it).
    #[arg(long)]
    pub record: bool,
    /// Where recordings go (default `recordings`).
    #[arg(long)]
    pub record_to: Option<PathBuf>,
}

/// The scene, control, drawing and the demo's own behaviour.
#[derive(Debug, Clone)]
pub struct DemoPlugin {
    /// The command line.
    pub options: DemoOptions,
    /// Open a window (else: no window, no GPU, a few frames for tests).
    pub windowed: bool,
    /// The recorder with its button (F3); off where the app records on its own (study).
    pub recording: bool,
}

/// A fixed DoF set the demo gives every gripper (`--dofs`), and its name; `None` when it
/// could not be read.
#[derive(Resource, Clone)]
struct DemoDofSet(Option<(String, CompleteDofSet)>);

/// When to take the screenshot and leave.
#[derive(Resource, Debug, Clone)]
struct ExitPlan {
    after: Duration,
    screenshot: Option<PathBuf>,
    stage: ExitStage,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ExitStage {
    Waiting,
    Capturing,
    Captured(u32),
}

impl DemoPlugin {
    fn settings(&self, notices: &mut Vec<String>) -> Settings {
        let mut settings = match self.settings_path() {
            Some(path) => {
                let (settings, errors) = Settings::load(&path);
                notices.extend(errors.iter().map(ToString::to_string));
                settings
            }
            None => Settings::default(),
        };
        if let Some(option) = self.options.option.and_then(ControlOption::from_number) {
            settings.control.option = option;
        }
        let demo = &mut settings.demo;
        if let Some(model) = &self.options.model {
            demo.model = model.clone();
        }
        if let Some(observation) = self.options.observation {
            demo.observation = observation;
        }
        demo.spikes |= self.options.spikes;
        settings
    }

    /// The settings file: `--settings`, else `adof.toml` if it exists.
    fn settings_path(&self) -> Option<PathBuf> {
        crate::settings_file(self.options.settings.as_deref())
    }

    /// The fixed set of `--dofs`, if given.
    fn fixed_dofs(&self, notices: &mut Vec<String>) -> Option<DemoDofSet> {
        let path = self.options.dofs.clone()?;
        Some(match StoredDofSet::load(&path, 4) {
            Ok(set) => DemoDofSet(Some((format!("fixed set {}", path.display()), set))),
            Err(error) => {
                notices.push(format!(
                    "{error}; adaptive options fall back to cardinal DoFs"
                ));
                DemoDofSet(None)
            }
        })
    }

    /// The observation source: the camera needs the renderer (a window here), else the
    /// rasterizer draws, with a notice.
    fn observation_settings(
        &self,
        settings: &DemoSettings,
        notices: &mut Vec<String>,
    ) -> ObservationSettings {
        let mut source = settings.observation;
        if source == ObservationSource::Camera && !self.windowed {
            notices.push("camera observations need the renderer; the rasterizer draws them".into());
            source = ObservationSource::Rasterizer;
        }
        ObservationSettings {
            source,
            ..default()
        }
    }
}

impl Plugin for DemoPlugin {
    fn build(&self, app: &mut App) {
        let title = "adof: adaptive DoF mapping".to_string();
        if self.windowed {
            app.add_plugins(DefaultPlugins.set(WindowPlugin {
                primary_window: Some(Window {
                    title,
                    resolution: (ARENA_WIDTH as u32, ARENA_HEIGHT as u32).into(),
                    resizable: false,
                    ..default()
                }),
                ..default()
            }));
        } else {
            app.add_plugins((
                DefaultPlugins
                    .set(WindowPlugin {
                        primary_window: None,
                        exit_condition: ExitCondition::DontExit,
                        ..default()
                    })
                    .set(RenderPlugin {
                        render_creation: RenderCreation::Automatic(Box::new(WgpuSettings {
                            backends: None,
                            ..default()
                        })),
                        ..default()
                    })
                    .disable::<WinitPlugin>(),
                ScheduleRunnerPlugin::default(),
            ));
        }
        let mut notices = Vec::new();
        let settings = self.settings(&mut notices);
        let fixed = self.fixed_dofs(&mut notices);
        let observation = self.observation_settings(&settings.demo, &mut notices);
        let model_paths =
            SceneModelLocations::from_setting(&settings.demo.model, &crate::models::catalog());
        if self.windowed {
            // Also when the rasterizer draws: the panel can switch to the camera.
            app.add_plugins(CameraObservationPlugin::default());
        }
        // Before the recorder: a session started in the first frame records them too.
        app.insert_resource(settings.demo.recorded())
            .insert_resource(settings.demo.clone())
            .insert_resource(help())
            // After the frame's edits (the panel's, in `Update`).
            .add_systems(
                PostUpdate,
                record_demo_settings.run_if(resource_changed::<DemoSettings>),
            );
        if self.recording {
            app.add_plugins(DemoRecordingPlugin {
                folder: self
                    .options
                    .record_to
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("recordings")),
                start: self.options.record,
                ui: true,
            });
        }
        app.add_plugins(SettingsPanelPlugin {
            save_to: self
                .settings_path()
                .unwrap_or_else(|| PathBuf::from("adof.toml")),
            ui: true,
            open: self.options.panel,
        });
        for notice in &notices {
            warn!("{notice}");
        }
        app.add_plugins((
            FrameTimeDiagnosticsPlugin::default(),
            ControlledScenePlugins {
                sim: SimPlugin {
                    seed: self.options.seed,
                    spikes: settings.demo.spikes,
                    ..SimPlugin::original_rate()
                },
                control: ControlPlugin {
                    settings: settings.control,
                    devices: true,
                },
            },
            DemoActionsPlugin { devices: true },
            VizPlugin { camera: true },
        ))
        .insert_resource(Notices(notices));
        match fixed {
            Some(dofs) => {
                app.insert_resource(dofs).add_observer(give_fixed_dofs);
            }
            None => {
                app.add_plugins(InferPlugin {
                    models: model_paths,
                    loaded: None,
                    observation,
                    attach_to_grippers: true,
                    mode: InferenceMode::Background,
                });
            }
        }
        if let Some(seconds) = self.options.capture.exit_after {
            app.insert_resource(ExitPlan {
                after: Duration::from_secs_f64(seconds.max(0.0)),
                screenshot: self.options.capture.screenshot.clone(),
                stage: ExitStage::Waiting,
            })
            .add_systems(Update, exit_when_due);
        }
    }
}

/// The HUD's keyboard help: the control's keys, then the demo's own.
fn help() -> HudHelp {
    let control = HudHelp::default().0;
    HudHelp(format!(
        "{control}\n1-5 control option, P spikes, R new run, H HUD."
    ))
}

/// A recording's session line keeps the demo's settings in use (model, observation).
fn record_demo_settings(settings: Res<DemoSettings>, mut host: ResMut<adof_record::HostSettings>) {
    *host = settings.recorded();
}

fn give_fixed_dofs(add: On<Add, Controller>, dofs: Res<DemoDofSet>, mut commands: Commands) {
    let source: Box<adof_gripper::GripperDofSource> = match &dofs.0 {
        Some((name, set)) => Box::new(StaticSource::new(name.clone(), set.clone())),
        None => Box::new(CardinalSource),
    };
    commands.entity(add.entity).insert(DofSourceSlot(source));
}

fn exit_when_due(
    time: Res<Time<Real>>,
    mut plan: ResMut<ExitPlan>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
) {
    if time.elapsed() < plan.after {
        return;
    }
    match (plan.stage, plan.screenshot.clone()) {
        (ExitStage::Waiting, Some(path)) => {
            plan.stage = ExitStage::Capturing;
            commands
                .spawn(Screenshot::primary_window())
                .observe(save_to_disk(path))
                .observe(|_: On<ScreenshotCaptured>, mut plan: ResMut<ExitPlan>| {
                    plan.stage = ExitStage::Captured(0);
                });
        }
        (ExitStage::Capturing, _) => {}
        // A few frames for the file to be written.
        (ExitStage::Captured(frames), _) if frames < 3 => {
            plan.stage = ExitStage::Captured(frames + 1);
        }
        _ => {
            exit.write(AppExit::Success);
        }
    }
}
