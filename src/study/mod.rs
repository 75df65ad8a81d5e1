//! `adof study` and `adof study-report`: the paper's user study protocol.
//!
//! `adof study`: the paper's user study protocol, with a person at the window or a
//! simulated participant headless, and `adof study-report`, the analysis over all
//! participants.

use crate::error::{AppError, AppResult};

pub mod report;

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use adof_gripper::{ControlOption, ControlPlugin};
use adof_infer::{InferPlugin, InferenceMode, SceneModelLocations};
use adof_record::RecordPlugin;
use adof_sim::headless::headless_app;
use adof_sim::{ObservationSettings, SimPlugin};
use adof_users::{SimulatedUserPlugin, UserProfile};
use bevy::prelude::*;

use crate::settings::Settings;
use adof_study::plugin::{Study, StudyPlugin, StudyStage};
use adof_study::protocol::{StudyProtocol, seed_of};
use adof_study::results::ParticipantRecord;
use adof_study::simulated::SimulatedParticipantPlugin;

pub use report::{ReportOptions, run_report};

/// The sub-folder of a participant's folder that holds the recorded runs.
pub const RECORDINGS_FOLDER: &str = "recordings";

/// Options of `adof study`.
#[derive(clap::Args, Debug, Clone)]
pub struct StudyOptions {
    /// The participant's ID (a code, not a name: it names the results folder).
    #[arg(long)]
    pub participant: String,
    /// Where the participants' folders go.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Settings file (TOML): control settings and the `[study]` protocol; default
    /// `adof.toml` if it exists.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// A simulated participant instead of a person: a user preset of `adof eval`.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(adof_users::UserProfile::PRESETS))]
    pub simulated: Option<String>,
    /// Without a window (needs --simulated).
    #[arg(long, requires = "simulated")]
    pub headless: bool,
    /// Seed of the first method and the layouts (default: drawn from the participant ID).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Closing by itself, with a screenshot (scripts; the results so far are kept).
    #[command(flatten)]
    pub capture: crate::CaptureOptions,
}

impl StudyOptions {
    fn settings_path(&self) -> Option<PathBuf> {
        crate::settings_file(self.settings.as_deref())
    }
}

/// Checks the ID: letters, digits, `-` and `_` only (it becomes a folder name).
fn check_participant(id: &str) -> AppResult<()> {
    let valid = !id.is_empty()
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if valid {
        Ok(())
    } else {
        Err(AppError::Arguments(format!(
            "participant ID {id:?}: use letters, digits, - and _ only (an ID, not a name)"
        )))
    }
}

/// The participant's new folder; an existing one is never written over.
fn participant_folder(out: &Path, id: &str) -> AppResult<PathBuf> {
    let folder = out.join(id);
    if folder.exists() {
        return Err(AppError::Arguments(format!(
            "{} exists: participant {id} already has results (choose another ID)",
            folder.display()
        )));
    }
    adof_data::files::create_folder(&folder)?;
    Ok(folder)
}

/// The study resource for `options`, with its protocol and settings.
fn prepare(options: &StudyOptions) -> AppResult<(Study, Settings, Vec<String>)> {
    check_participant(&options.participant)?;
    let simulated = match &options.simulated {
        Some(name) => Some(
            UserProfile::named(name)
                .map_err(|e| AppError::Arguments(format!("--simulated: {e}")))?,
        ),
        None => None,
    };
    let (settings, protocol, notices) = match options.settings_path() {
        Some(path) => {
            let (settings, errors) = Settings::load(&path);
            let protocol = StudyProtocol::load(&path)?;
            (
                settings,
                protocol,
                errors.iter().map(ToString::to_string).collect(),
            )
        }
        None => (Settings::default(), StudyProtocol::default(), Vec::new()),
    };
    let seed = options
        .seed
        .unwrap_or_else(|| seed_of(&options.participant));
    let (first, plan) = protocol.plan(seed);
    let folder = participant_folder(&options.out, &options.participant)?;
    let record = ParticipantRecord {
        participant: options.participant.clone(),
        simulated: simulated.as_ref().map(|p| p.name.clone()),
        first_option: protocol.methods[first],
        protocol,
        started_unix_s: SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64()),
        finished: false,
        ratings: Vec::new(),
    };
    let mut settings = settings;
    settings.control.option = ControlOption::from_number(plan[0].option).unwrap_or_default();
    Ok((
        Study::new(record, plan, simulated, folder),
        settings,
        notices,
    ))
}

/// Runs `adof study`.
pub fn run_study(options: &StudyOptions) -> AppResult<()> {
    // Before the participant's folder is made: a windowed study without a display ends here.
    #[cfg(feature = "window")]
    if !options.headless {
        crate::display::require_display("the windowed study")?;
    }
    let (study, settings, notices) = prepare(options)?;
    for notice in &notices {
        eprintln!("adof: {notice}");
    }
    let folder = study.folder.clone();
    println!(
        "participant {}: {} runs, first method option {}, results in {}",
        study.record.participant,
        study.plan.len(),
        study.record.first_option,
        folder.display()
    );
    if options.headless {
        let study = run_headless(study, settings);
        for result in &study.results {
            println!(
                "run {:>2} option {} {}: {} in {:.1} s, {} mode switches",
                result.run,
                result.option,
                if result.spikes { "spikes" } else { "square" },
                if result.success { "done" } else { "time up" },
                result.time_s,
                result.mode_switches
            );
        }
        return study
            .error
            .map_or(Ok(()), |error| Err(AppError::Study(error)));
    }
    run_windowed(study, settings, options)
}

/// The headless app of the simulated participant `options` name (its folder is made), as
/// `adof study --headless` runs it, before its first update.
pub fn headless_study_app(options: &StudyOptions) -> AppResult<App> {
    let (study, settings, _) = prepare(options)?;
    Ok(study_app(study, settings))
}

/// Runs the study in a headless app with the simulated participant until it is done.
pub fn run_headless(study: Study, settings: Settings) -> Study {
    let mut app = study_app(study, settings);
    while app.world().resource::<Study>().stage != StudyStage::Done {
        app.update();
    }
    app.world_mut()
        .remove_resource::<Study>()
        .expect("the study resource")
}

/// The headless app of `study`: scene, control, simulated participant, models inline,
/// recorder and the study's own systems.
fn study_app(study: Study, settings: Settings) -> App {
    let models = SceneModelLocations::from_setting(&settings.demo.model, &crate::models::catalog());
    let recorded = settings.demo.recorded();
    let folder = study.folder.join(RECORDINGS_FOLDER);
    let plugins = (
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings.control),
        SimulatedUserPlugin,
        InferPlugin {
            models,
            loaded: None,
            observation: ObservationSettings::default(),
            attach_to_grippers: true,
            mode: InferenceMode::Inline,
        },
        RecordPlugin {
            folder,
            restart_on_start: false,
            ..default()
        },
        StudyPlugin,
        SimulatedParticipantPlugin,
    );
    let mut app = headless_app(plugins, 1);
    app.insert_resource(study).insert_resource(recorded);
    app
}

#[cfg(feature = "window")]
fn run_windowed(study: Study, settings: Settings, options: &StudyOptions) -> AppResult<()> {
    let folder = study.folder.join(RECORDINGS_FOLDER);
    let demo = crate::demo::DemoOptions {
        option: Some(settings.control.option.number()),
        settings: options.settings_path(),
        capture: options.capture.clone(),
        ..default()
    };
    let mut app = App::new();
    app.add_plugins(crate::demo::DemoPlugin {
        options: demo,
        windowed: true,
        recording: false,
    })
    .add_plugins((
        RecordPlugin {
            folder,
            restart_on_start: false,
            ..default()
        },
        StudyPlugin,
        SimulatedParticipantPlugin,
        adof_study::screen::StudyScreenPlugin,
    ))
    .add_systems(
        FixedUpdate,
        hold_demo_requests.in_set(adof_study::plugin::StudySystems::HoldRequests),
    )
    .insert_resource(study);
    match app.run() {
        AppExit::Success => Ok(()),
        AppExit::Error(code) => Err(AppError::Unavailable(format!(
            "the study ended with error {code}"
        ))),
    }
}

/// While the study runs, the participant cannot restart or switch the spikes.
#[cfg(feature = "window")]
fn hold_demo_requests(mut requests: Query<&mut crate::demo_actions::DemoRequests>) {
    for mut requests in &mut requests {
        if *requests != crate::demo_actions::DemoRequests::default() {
            *requests = crate::demo_actions::DemoRequests::default();
        }
    }
}

#[cfg(not(feature = "window"))]
fn run_windowed(_: Study, _: Settings, _: &StudyOptions) -> AppResult<()> {
    Err(AppError::Unavailable(
        "built without the `window` feature: run a simulated participant with --headless".into(),
    ))
}
