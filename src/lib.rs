//! The adof application: command line, windowed demo, tools, over the crates.
//!
//! The adof application: command line, the windowed demo, benchmarks and data tools,
//! training and scoring models, built on the reusable crates under `plugins/`.

#![warn(missing_docs)]

pub mod bench;
pub mod cli;
pub mod crossval;
pub mod crossval_report;
#[cfg(feature = "window")]
pub mod demo;
pub mod demo_actions;
#[cfg(feature = "window")]
pub mod display;
pub mod dofs;
pub mod error;
pub mod eval;
pub mod fuzz;
pub mod models;
pub mod motion;
pub mod new_person;
#[cfg(feature = "window")]
pub mod panel;
pub mod plot;
#[cfg(feature = "window")]
pub mod recording;
pub mod replay;
pub mod score;
pub mod settings;
pub mod study;
pub mod train;
pub mod version;

use std::path::{Path, PathBuf};

use crate::error::{AppError, AppResult};

/// The settings file: `given` (`--settings`), else `adof.toml` in the current folder if it
/// exists.
pub fn settings_file(given: Option<&Path>) -> Option<PathBuf> {
    given.map(Path::to_path_buf).or_else(|| {
        let default = PathBuf::from("adof.toml");
        default.is_file().then_some(default)
    })
}

/// `--exit-after` and `--screenshot`: a window that closes by itself (scripts, docs).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CaptureOptions {
    /// Close the window after this many seconds.
    #[arg(long, value_parser = parse_seconds)]
    pub exit_after: Option<f64>,
    /// Save a screenshot (PNG) just before closing (with --exit-after).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
}

/// Prints `value` as one line of JSON (what every `--json` flag prints).
pub fn print_json(value: &impl serde::Serialize) -> AppResult<()> {
    let json = serde_json::to_string(value)
        .map_err(|e| AppError::File(adof_data::FileError::unwritable(Path::new("stdout"), e)))?;
    println!("{json}");
    Ok(())
}

/// The longest `--exit-after`, s (about 115 days; beyond, the window would never close).
pub const MAX_EXIT_AFTER_S: f64 = 1e7;

/// A number of seconds for `--exit-after`: finite, from 0 to [`MAX_EXIT_AFTER_S`].
pub fn parse_seconds(text: &str) -> AppResult<f64> {
    seconds_within(text, 0.0, MAX_EXIT_AFTER_S, "a time to wait")
}

/// The longest `--time-limit` of an episode, scene seconds (about 11 days; beyond, a stuck
/// episode would hold its worker for good).
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// An episode's `--time-limit`: finite, above 0 and at most [`MAX_TIME_LIMIT_S`].
pub fn parse_time_limit(text: &str) -> AppResult<f64> {
    let seconds = seconds_within(text, 0.0, MAX_TIME_LIMIT_S, "an episode's time limit")?;
    if seconds > 0.0 {
        Ok(seconds)
    } else {
        Err(AppError::Arguments(format!(
            "{text} s is not an episode's time limit (above 0)"
        )))
    }
}

/// `text` as seconds from `low` to `high` (finite); the error names `what` it is for.
fn seconds_within(text: &str, low: f64, high: f64, what: &str) -> AppResult<f64> {
    let seconds: f64 = text
        .parse()
        .map_err(|_| AppError::Arguments(format!("`{text}` is not a number of seconds")))?;
    if seconds.is_finite() && (low..=high).contains(&seconds) {
        Ok(seconds)
    } else {
        Err(AppError::Arguments(format!(
            "{text} s is not {what} ({low} to {high} s)"
        )))
    }
}

/// `--observation`'s parser: clap checks the choice and lists `rasterizer` and `camera`
/// (the settings file's spelling) when it is wrong.
pub fn observation_parser()
-> impl clap::builder::TypedValueParser<Value = adof_sim::ObservationSource> {
    use adof_sim::ObservationSource;
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(["rasterizer", "camera"]).map(|name| {
        match name.as_str() {
            "camera" => ObservationSource::Camera,
            _ => ObservationSource::Rasterizer,
        }
    })
}
