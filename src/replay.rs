//! `adof replay`: a recorded session played back and its poses checked.
//!
//! `adof replay FILE`: plays a recorded session log back, in the window or headless, and
//! checks that the recorded poses are reproduced.

use std::path::PathBuf;

use adof_record::{ReplayTolerance, read_log, replay_headless};

use crate::error::{AppError, AppResult};

/// Options of `adof replay`.
#[derive(clap::Args, Debug, Clone)]
pub struct ReplayOptions {
    /// The session log (`NAME.jsonl`, written next to `NAME.csv`).
    pub file: PathBuf,
    /// Replay without a window, as fast as possible.
    #[arg(long)]
    pub headless: bool,
    /// Largest position difference that counts as reproduced, px.
    #[arg(long, default_value_t = ReplayTolerance::default().position_px)]
    pub tolerance_px: f32,
    /// Largest angle difference that counts as reproduced, rad.
    #[arg(long, default_value_t = ReplayTolerance::default().angle_rad)]
    pub tolerance_rad: f32,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `adof replay`: exits with an error when a pose was not reproduced.
pub fn run_replay(options: &ReplayOptions) -> AppResult<()> {
    if options.file.extension().is_some_and(|e| e == "csv") {
        return Err(AppError::Arguments(format!(
            "{}: a reference CSV holds only relative poses; replay its session log (.jsonl)",
            options.file.display()
        )));
    }
    let session = read_log(&options.file)?;
    let tolerance = ReplayTolerance {
        position_px: options.tolerance_px,
        angle_rad: options.tolerance_rad,
    };
    if !session.ended {
        eprintln!(
            "note: {} has no end line (an interrupted session); replaying what it holds",
            options.file.display()
        );
    }
    let report = if options.headless {
        replay_headless(&session, tolerance)
    } else {
        replay_in_window(session, tolerance)?
    };
    if options.json {
        crate::print_json(&report)?;
    } else {
        println!("{}", report.summary());
    }
    if report.reproduced() {
        Ok(())
    } else {
        Err(AppError::Replay(format!(
            "{}: {}",
            options.file.display(),
            report.summary()
        )))
    }
}

#[cfg(feature = "window")]
fn replay_in_window(
    session: adof_record::RecordedSession,
    tolerance: ReplayTolerance,
) -> AppResult<adof_record::ReplayReport> {
    use adof_record::{ReplayPlugin, ReplayReport};
    crate::display::require_display("the windowed replay")?;
    use bevy::prelude::*;

    let step_hz = adof_sim::constants::DEFAULT_STEP_HZ;
    if (session.session.step_hz - step_hz).abs() > 1e-9 {
        return Err(AppError::Arguments(format!(
            "recorded at {} steps per second, the window runs {step_hz}: use --headless",
            session.session.step_hz
        )));
    }
    let first = session.runs.first().map(|r| &r.header);
    let options = crate::demo::DemoOptions {
        option: first.map(|r| r.option),
        spikes: first.is_some_and(|r| r.spikes),
        seed: first.map_or(0, |r| r.seed),
        ..default()
    };
    let finished = std::sync::Arc::new(std::sync::Mutex::new(None));
    let store = finished.clone();
    let mut app = App::new();
    app.add_plugins((
        crate::demo::DemoPlugin {
            options,
            windowed: true,
            recording: false,
        },
        ReplayPlugin { session, tolerance },
    ))
    .add_systems(
        Update,
        move |report: Res<ReplayReport>, mut exit: MessageWriter<AppExit>| {
            if report.done {
                *store
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(report.clone());
                exit.write(AppExit::Success);
            }
        },
    );
    app.run();
    let report = finished
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .take();
    report.ok_or_else(|| {
        AppError::Unavailable("the window was closed before the replay ended".into())
    })
}

#[cfg(not(feature = "window"))]
fn replay_in_window(
    _: adof_record::RecordedSession,
    _: ReplayTolerance,
) -> AppResult<adof_record::ReplayReport> {
    Err(AppError::Unavailable(
        "built without the `window` feature: use --headless".into(),
    ))
}
