//! `adof motion`: how demonstrations move, one line per file or folder.
//!
//! `adof motion`: how demonstrations move, one line per given file or folder (people's
//! reference files beside simulated users' `adof eval --record` folders): share of frames
//! with input, of combined motions, of turning in place, mean commanded speed, when the
//! fingers first close and whether they close while moving; then how each set comes to
//! its grasps (where the box lies as the fingers close, how the way in stood towards it)
//! and, for each set after the first, the Kolmogorov-Smirnov distance of its off-side
//! angles on the way in from the first set's.

use std::path::PathBuf;

use adof_data::grasp_approach::{
    CARRIED_PX, GraspApproach, LOOK_BACK_PX, grasp_approach_and_side_angles,
};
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
    /// The Kolmogorov-Smirnov distance of its off-side angles on the way in from the
    /// first set's (none for the first set, or without a way in on either side).
    pub side_angle_ks: Option<f64>,
    /// Share of those angles under [`SQUARE_DEG`]: the grasps that came in squarely (none
    /// without a way in).
    pub square_share: Option<f64>,
}

/// An off-side angle on the way in below which a grasp counts as coming in squarely,
/// degrees.
pub const SQUARE_DEG: f64 = 5.0;

/// The share of `angles` under [`SQUARE_DEG`]; `None` if there are none.
pub fn square_share(angles: &[f64]) -> Option<f64> {
    (!angles.is_empty())
        .then(|| angles.iter().filter(|&&a| a < SQUARE_DEG).count() as f64 / angles.len() as f64)
}

/// The figures of each path; an error names the file, line and column that do not read.
pub fn motion_reports(paths: &[PathBuf]) -> AppResult<Vec<MotionReport>> {
    let mut first_angles: Option<Vec<f64>> = None;
    let mut reports = Vec::new();
    for path in paths {
        let files = read_paths(std::slice::from_ref(path))?;
        if files.is_empty() {
            return Err(AppError::Input(format!("{}: no CSV files", path.display())));
        }
        let (grasps, angles) = grasp_approach_and_side_angles(&files);
        let square = square_share(&angles);
        let side_angle_ks = match &first_angles {
            Some(first) => ks_distance(first, &angles),
            None => {
                first_angles = Some(angles);
                None
            }
        };
        reports.push(MotionReport {
            path: path.clone(),
            statistics: motion_statistics(&files),
            grasps,
            side_angle_ks,
            square_share: square,
        });
    }
    Ok(reports)
}

/// The two-sample Kolmogorov-Smirnov distance of `a` and `b`: the largest gap between
/// their empirical distribution functions (0 the same, 1 apart); `None` if either is
/// empty.
pub fn ks_distance(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let sorted = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let (a, b) = (sorted(a), sorted(b));
    let (mut i, mut j, mut gap) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        gap = gap.max((i as f64 / a.len() as f64 - j as f64 / b.len() as f64).abs());
    }
    Some(gap)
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
        "{:<44} {:>5} {:>6} {:>8} {:>7} {:>9} {:>8} {:>9} {:>11} {:>12} {:>8} {:>12}",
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
        "fingers",
        "s/run (SD)"
    );
    for report in &reports {
        let s = &report.statistics;
        println!(
            "{:<44} {:>5} {:>6} {:>8} {:>6.1}% {:>8.1}% {:>7.1}% {:>9.1} {:>11} {:>11.1}% {:>7.1}% {:>12}",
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
            100.0 * s.finger_command_share,
            match (s.run_time_mean_s, s.run_time_sd_s) {
                (Some(mean), Some(sd)) => format!("{mean:.1} ({sd:.1})"),
                (Some(mean), None) => format!("{mean:.1}"),
                _ => "-".into(),
            }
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
        "{:<44} {:>7} {:>11} {:>10} {:>12} {:>13} {:>10} {:>12} {:>9}",
        "set",
        "grasps",
        "offset px",
        "sideways",
        "bearing deg",
        "off side deg",
        "move in s",
        "KS vs first",
        "square %"
    );
    let figure = |value: Option<f64>| value.map_or("-".into(), |v| format!("{v:.1}"));
    for report in reports {
        let g = &report.grasps;
        println!(
            "{:<44} {:>7} {:>11} {:>10} {:>12} {:>13} {:>10} {:>12} {:>9}",
            report.path.display().to_string(),
            g.grasps,
            figure(g.close_offset_px),
            figure(g.close_lateral_px),
            figure(g.bearing_deg),
            figure(g.side_angle_deg),
            figure(g.move_in_s),
            report
                .side_angle_ks
                .map_or("-".into(), |d| format!("{d:.3}")),
            figure(report.square_share.map(|s| 100.0 * s))
        );
    }
}
