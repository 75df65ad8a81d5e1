//! `adof motion`: how demonstrations move, one line per file or folder.
//!
//! `adof motion`: how demonstrations move, one line per given file or folder (people's
//! reference files beside simulated users' `adof eval --record` folders): share of frames
//! with input, of combined motions, of turning in place, mean commanded speed, when the
//! fingers first close and whether they close while moving; then how each set comes to
//! its grasps (where the box lies as the fingers close, how the way in stood towards it).

use std::path::PathBuf;

use adof_data::grasp_approach::{CARRIED_PX, GraspApproach, LOOK_BACK_PX, grasp_approach};
use adof_data::motion::{ACTIVE_COMPONENT, MotionStatistics, motion_statistics};
use adof_data::reference_data::read_paths;
use serde::Serialize;

use crate::error::{AppError, AppResult};

/// Options of `adof motion`.
#[derive(clap::Args, Debug, Clone)]
pub struct MotionOptions {
    /// CSV files or folders (read recursively) in the reference format; each is one set.
    #[arg(required = true, num_args = 1..)]
    pub paths: Vec<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One set's figures, as `adof motion --json` prints them.
#[derive(Debug, Clone, Serialize)]
pub struct MotionReport {
    /// The file or folder.
    pub path: PathBuf,
    /// Its figures.
    pub statistics: MotionStatistics,
    /// How it comes to its grasps.
    pub grasps: GraspApproach,
}

/// The figures of each path; an error names the file, line and column that do not read.
pub fn motion_reports(paths: &[PathBuf]) -> AppResult<Vec<MotionReport>> {
    paths
        .iter()
        .map(|path| {
            let files = read_paths(std::slice::from_ref(path))?;
            if files.is_empty() {
                return Err(AppError::Input(format!("{}: no CSV files", path.display())));
            }
            Ok(MotionReport {
                path: path.clone(),
                statistics: motion_statistics(&files),
                grasps: grasp_approach(&files),
            })
        })
        .collect()
}

/// Runs `adof motion`.
pub fn run_motion(options: &MotionOptions) -> AppResult<()> {
    let reports = motion_reports(&options.paths)?;
    if options.json {
        return crate::print_json(&reports);
    }
    println!(
        "a component counts as given above {ACTIVE_COMPONENT}; shares of frames with input, but `input` and `fingers` (any finger command) of all frames"
    );
    println!(
        "{:<44} {:>5} {:>6} {:>8} {:>7} {:>9} {:>8} {:>9} {:>11} {:>12} {:>8}",
        "set",
        "files",
        "runs",
        "frames",
        "input",
        "combined",
        "turning",
        "px/s",
        "1st close s",
        "close moving",
        "fingers"
    );
    for report in &reports {
        let s = &report.statistics;
        println!(
            "{:<44} {:>5} {:>6} {:>8} {:>6.1}% {:>8.1}% {:>7.1}% {:>9.1} {:>11} {:>11.1}% {:>7.1}%",
            report.path.display().to_string(),
            s.files,
            s.runs,
            s.frames,
            100.0 * s.active_share,
            100.0 * s.combined_share,
            100.0 * s.turn_in_place_share,
            s.mean_speed_px_s,
            s.first_close_s.map_or("-".into(), |t| format!("{t:.1}")),
            100.0 * s.close_while_moving_share,
            100.0 * s.finger_command_share
        );
    }
    print_grasps(&reports);
    Ok(())
}

/// The grasp table of `adof motion`: medians over the grasps that held.
fn print_grasps(reports: &[MotionReport]) {
    println!(
        "grasps that held (a box between the fingers as they start to close, still there once the goal has moved {CARRIED_PX} px in the gripper's frame), medians; the way in {LOOK_BACK_PX} px from the grasp point"
    );
    println!(
        "{:<44} {:>7} {:>11} {:>10} {:>12} {:>13} {:>10}",
        "set", "grasps", "offset px", "sideways", "bearing deg", "off side deg", "move in s"
    );
    let figure = |value: Option<f64>| value.map_or("-".into(), |v| format!("{v:.1}"));
    for report in reports {
        let g = &report.grasps;
        println!(
            "{:<44} {:>7} {:>11} {:>10} {:>12} {:>13} {:>10}",
            report.path.display().to_string(),
            g.grasps,
            figure(g.close_offset_px),
            figure(g.close_lateral_px),
            figure(g.bearing_deg),
            figure(g.side_angle_deg),
            figure(g.move_in_s)
        );
    }
}
