//! Motion statistics that set simulated users' recordings beside people's.
//!
//! How a set of demonstrations moves: the motion statistics that compare simulated users'
//! recordings with people's (share of combined motions, turning in place, speed, when
//! and how the fingers close), computed on reference-format sequences alike.

use serde::Serialize;
use statrs::statistics::Statistics;

use crate::fingers::{NOMINAL_FRAME_S, estimate_frame_time};
use crate::reference_data::{DataFile, MIN_RUN_ROWS};
use adof_core::scene::TRANSLATION_SPEED;

/// A command component counts as given when its magnitude exceeds this (a tenth of a full
/// deflection; people's gamepad files hold exact zeros for a stick at rest, simulated
/// users' small noise stays below it).
pub const ACTIVE_COMPONENT: f64 = 0.1;

/// The motion statistics of a set of files (see [`motion_statistics`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MotionStatistics {
    /// Files read.
    pub files: usize,
    /// Runs (sequences between separator rows).
    pub runs: usize,
    /// Frames in all runs.
    pub frames: usize,
    /// Share of frames with some command (a component above [`ACTIVE_COMPONENT`]).
    pub active_share: f64,
    /// Of the active frames, the share with two or more components given at once.
    pub combined_share: f64,
    /// Of the active frames, the share that turn without translating.
    pub turn_in_place_share: f64,
    /// Mean commanded translation speed over the active frames, px/s (the x-y part of the
    /// command clipped to unit length, times the scene's translation speed).
    pub mean_speed_px_s: f64,
    /// Median over runs of the seconds from a run's start to its first closing command
    /// (`None` when no run closes the fingers).
    pub first_close_s: Option<f64>,
    /// Of the frames that close the fingers, the share that translate at the same time.
    pub close_while_moving_share: f64,
    /// Share of all frames whose finger command is not exactly zero (under the original
    /// label weighting, 5000 on the fingers, any such frame's label is nearly pure grasp).
    pub finger_command_share: f64,
    /// Mean seconds per run (its rows times its file's frame time) over the runs of at
    /// least [`MIN_RUN_ROWS`] rows, the runs a people evaluation makes episodes of (`None`
    /// without any).
    pub run_time_mean_s: Option<f64>,
    /// The standard deviation (n - 1) of those seconds per run (`None` with fewer than two).
    pub run_time_sd_s: Option<f64>,
}

/// The motion statistics of `files`, each file's runs timed by its own frame time
/// ([`estimate_frame_time`], the nominal 1/30 s where it cannot be estimated).
pub fn motion_statistics(files: &[DataFile]) -> MotionStatistics {
    let given = |v: f64| v.abs() > ACTIVE_COMPONENT;
    let (mut runs, mut frames, mut active, mut combined, mut turning) = (0, 0, 0, 0, 0);
    let (mut speed_sum, mut closing, mut closing_moving, mut fingers) = (0.0, 0, 0, 0);
    let (mut first_close, mut run_times) = (Vec::new(), Vec::new());
    for file in files {
        let frame_s = estimate_frame_time(&file.sequences).unwrap_or(NOMINAL_FRAME_S);
        for sequence in &file.sequences {
            runs += 1;
            frames += sequence.rows.len();
            if sequence.rows.len() >= MIN_RUN_ROWS {
                run_times.push(sequence.rows.len() as f64 * frame_s);
            }
            if let Some(index) = sequence
                .rows
                .iter()
                .position(|r| r.command[3] > ACTIVE_COMPONENT)
            {
                first_close.push(index as f64 * frame_s);
            }
            for row in &sequence.rows {
                let [forward, sideways, rotation, grasp] = row.command;
                fingers += usize::from(grasp != 0.0);
                let components = row.command.iter().filter(|&&v| given(v)).count();
                if components == 0 {
                    continue;
                }
                active += 1;
                combined += usize::from(components >= 2);
                let translating = given(forward) || given(sideways);
                turning += usize::from(given(rotation) && !translating);
                speed_sum += forward.hypot(sideways).min(1.0) * f64::from(TRANSLATION_SPEED);
                if grasp > ACTIVE_COMPONENT {
                    closing += 1;
                    closing_moving += usize::from(translating);
                }
            }
        }
    }
    let share = |part: usize, whole: usize| part as f64 / whole.max(1) as f64;
    MotionStatistics {
        files: files.len(),
        runs,
        frames,
        active_share: share(active, frames),
        combined_share: share(combined, active),
        turn_in_place_share: share(turning, active),
        mean_speed_px_s: speed_sum / active.max(1) as f64,
        first_close_s: median(&first_close),
        close_while_moving_share: share(closing_moving, closing),
        finger_command_share: share(fingers, frames),
        run_time_mean_s: (!run_times.is_empty()).then(|| run_times.iter().mean()),
        run_time_sd_s: (run_times.len() >= 2).then(|| run_times.iter().std_dev()),
    }
}

/// The median of `values`, `None` when empty.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some((sorted[n / 2 - 1] + sorted[n / 2]) / 2.0),
    }
}
