//! How demonstrations come to a grasp, and where the box lies as it closes.
//!
//! How demonstrations come to a grasp: where the box lies as the fingers start to close on
//! it (for grasps that held), and how the gripper stood towards it earlier on the way,
//! [`LOOK_BACK_PX`] from the grasp point (the simulated users' standoff). People's files
//! and simulated users' recordings are measured alike, from the poses and commands alone.

use serde::Serialize;

use crate::fingers::{NOMINAL_FRAME_S, estimate_frame_time};
use crate::motion::{ACTIVE_COMPONENT, median};
use crate::reference_data::DataFile;
use crate::reference_data::ReferenceRow;
use adof_core::scene::{BOX_SIZES, FINGER_OFFSET_X, FINGER_SIZE, GRIPPER_SIZE};

/// How far from the grasp point the way in is looked at, px.
pub const LOOK_BACK_PX: f64 = 65.0;

/// How far the goal must have moved in the gripper's frame after the fingers start to
/// close (the gripper moved or turned) with the box still at the grasp point for the
/// grasp to count as held, px.
pub const CARRIED_PX: f64 = 20.0;

/// How long after the close that must happen, s.
const CARRIED_WITHIN_S: f64 = 10.0;

/// How far from the grasp point a held box lies, px.
pub const HELD_WITHIN_PX: f64 = 12.0;

/// Finger closure (estimated from the commands, 0 open to 1 closed) below which a close
/// command starts a grasp rather than squeezing a held box again (holding the larger box
/// leaves them half closed).
const OPEN_BELOW: f64 = 0.25;

/// Half the gap between the open fingers' inner faces, px.
const OPEN_HALF_GAP_PX: f64 = 30.0;

/// The grasp figures of a set of files (see [`grasp_approach`]); medians are `None` when
/// no grasp counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GraspApproach {
    /// Grasps that held.
    pub grasps: usize,
    /// Median distance of the box from the grasp point as the fingers began to close, px.
    pub close_offset_px: Option<f64>,
    /// Median sideways offset of the box then, px.
    pub close_lateral_px: Option<f64>,
    /// Median bearing of the box from the grasp point where it was last
    /// [`LOOK_BACK_PX`] away before the close, degrees (0: straight ahead).
    pub bearing_deg: Option<f64>,
    /// Median angle there between the gripper and the box's nearest side, degrees (the
    /// box's angle to the gripper modulo a quarter turn).
    pub side_angle_deg: Option<f64>,
    /// Median seconds from there to the close.
    pub move_in_s: Option<f64>,
}

/// One grasp that held: the box's offset from the grasp point at the close, and the way
/// in, when the box lay [`LOOK_BACK_PX`] away earlier in the run.
struct Grasp {
    offset: [f64; 2],
    way_in: Option<WayIn>,
}

/// Where the gripper stood [`LOOK_BACK_PX`] from the grasp point before a grasp.
struct WayIn {
    bearing_deg: f64,
    side_angle_deg: f64,
    move_in_s: f64,
}

/// The box (index, pose) lying between the open fingers in `row`, if one does.
fn box_between_fingers(row: &ReferenceRow) -> Option<(usize, [f64; 3])> {
    let body = f64::from(GRIPPER_SIZE[0]) / 2.0;
    [row.box1, row.box2]
        .into_iter()
        .enumerate()
        .find(|(b, pose)| {
            let reach = body + f64::from(FINGER_SIZE[0]) + f64::from(BOX_SIZES[*b]) / 2.0;
            pose[0] > body && pose[0] < reach && pose[1].abs() < OPEN_HALF_GAP_PX
        })
}

/// Box `b`'s pose in `row`.
fn box_pose(row: &ReferenceRow, b: usize) -> [f64; 3] {
    if b == 0 { row.box1 } else { row.box2 }
}

/// Box `b`'s offset from the grasp point in `row`.
fn from_grasp_point(row: &ReferenceRow, b: usize) -> [f64; 2] {
    let [x, y, _] = box_pose(row, b);
    [x - f64::from(FINGER_OFFSET_X), y]
}

/// `angle` wrapped into a quarter turn around 0.
fn off_a_side(angle: f64) -> f64 {
    let quarter = std::f64::consts::FRAC_PI_2;
    (angle + quarter / 2.0).rem_euclid(quarter) - quarter / 2.0
}

/// A grasp that held in one run, by row index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeldGrasp {
    /// The row on which the fingers began to close.
    pub close_row: usize,
    /// The box held (0 small, 1 large).
    pub box_index: usize,
    /// The last row before it where the box lay [`LOOK_BACK_PX`] or more from the grasp
    /// point, if one did (the way in).
    pub way_in_row: Option<usize>,
}

/// The grasps that held in `rows` (one run, frames `frame_s` apart), in order: each close
/// command with a box between the open fingers that still lies within 12 px of the grasp
/// point once the gripper has moved or turned [`CARRIED_PX`] within 10 s.
pub fn held_grasps(rows: &[ReferenceRow], frame_s: f64) -> Vec<HeldGrasp> {
    let window = (CARRIED_WITHIN_S / frame_s).round().max(1.0) as usize;
    let closes = |row: &ReferenceRow| row.command[3] > ACTIVE_COMPONENT;
    (1..rows.len())
        .filter(|&t| closes(&rows[t]) && !closes(&rows[t - 1]) && rows[t].fingers < OPEN_BELOW)
        .filter_map(|t| {
            let (b, _) = box_between_fingers(&rows[t])?;
            let start = rows[t].target;
            let carried = rows[t..]
                .iter()
                .take(window)
                .find(|r| (r.target[0] - start[0]).hypot(r.target[1] - start[1]) >= CARRIED_PX)?;
            let [dx, dy] = from_grasp_point(carried, b);
            if dx.hypot(dy) > HELD_WITHIN_PX {
                return None;
            }
            let way_in_row = (0..t).rev().find(|&s| {
                let [x, y] = from_grasp_point(&rows[s], b);
                x.hypot(y) >= LOOK_BACK_PX
            });
            Some(HeldGrasp {
                close_row: t,
                box_index: b,
                way_in_row,
            })
        })
        .collect()
}

/// The grasps that held in `rows` (one run) with their figures.
fn grasps_of(rows: &[ReferenceRow], frame_s: f64) -> Vec<Grasp> {
    held_grasps(rows, frame_s)
        .into_iter()
        .map(|grasp| {
            let (t, b) = (grasp.close_row, grasp.box_index);
            let way_in = grasp.way_in_row.map(|s| {
                let [x, y] = from_grasp_point(&rows[s], b);
                let side = off_a_side(box_pose(&rows[s], b)[2]);
                WayIn {
                    bearing_deg: y.atan2(x).abs().to_degrees(),
                    side_angle_deg: side.abs().to_degrees(),
                    move_in_s: (t - s) as f64 * frame_s,
                }
            });
            Grasp {
                offset: from_grasp_point(&rows[t], b),
                way_in,
            }
        })
        .collect()
}

/// The grasps that held in the runs of `files`, each file timed by its own frame time.
fn grasps_in(files: &[DataFile]) -> Vec<Grasp> {
    let mut grasps = Vec::new();
    for file in files {
        let frame_s = estimate_frame_time(&file.sequences).unwrap_or(NOMINAL_FRAME_S);
        for sequence in &file.sequences {
            grasps.extend(grasps_of(&sequence.rows, frame_s));
        }
    }
    grasps
}

/// How the runs of `files` come to their grasps: each close command (a finger command
/// above [`ACTIVE_COMPONENT`] after one without, the fingers still nearly open) with a box between the open fingers
/// that still lies within 12 px of the grasp point once the gripper has moved or turned
/// [`CARRIED_PX`] (within 10 s) counts as a grasp that held. Each file is timed by its
/// own frame time.
pub fn grasp_approach(files: &[DataFile]) -> GraspApproach {
    grasp_approach_and_side_angles(files).0
}

/// [`grasp_approach`] and the distribution behind its median off-side angle: the angle
/// between the gripper and the box's nearest side on the way in ([`LOOK_BACK_PX`] out) of
/// every grasp that held and had one, degrees, in the order of the grasps (one pass over
/// the runs for both).
pub fn grasp_approach_and_side_angles(files: &[DataFile]) -> (GraspApproach, Vec<f64>) {
    let grasps = grasps_in(files);
    let angles = grasps
        .iter()
        .filter_map(|g| g.way_in.as_ref().map(|w| w.side_angle_deg))
        .collect();
    (summarise(&grasps), angles)
}

/// The medians of `grasps`.
fn summarise(grasps: &[Grasp]) -> GraspApproach {
    let of = |f: &dyn Fn(&Grasp) -> Option<f64>| {
        median(&grasps.iter().filter_map(f).collect::<Vec<_>>())
    };
    GraspApproach {
        grasps: grasps.len(),
        close_offset_px: of(&|g| Some(g.offset[0].hypot(g.offset[1]))),
        close_lateral_px: of(&|g| Some(g.offset[1].abs())),
        bearing_deg: of(&|g| g.way_in.as_ref().map(|w| w.bearing_deg)),
        side_angle_deg: of(&|g| g.way_in.as_ref().map(|w| w.side_angle_deg)),
        move_in_s: of(&|g| g.way_in.as_ref().map(|w| w.move_in_s)),
    }
}
