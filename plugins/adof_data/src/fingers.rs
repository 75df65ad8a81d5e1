//! The fingers' closure of every recorded frame, estimated from its commands.
//!
//! The fingers' closure, which the reference format does not record: estimated for each
//! recorded frame from the grasp commands before it and the file's measured frame time,
//! so that models can learn from it what a live scene measures.

use crate::reference_row::{ReferenceRow, Sequence};
use adof_core::scene::{
    BOX_SIZES, FINGER_OFFSET_X, FINGER_SIZE, FINGER_SPEED, FINGER_TRAVEL, GRIPPER_SIZE,
    TRANSLATION_SPEED,
};

/// Nominal frame time of a recording, s (the browser ran at about 30 frames per second).
pub const NOMINAL_FRAME_S: f64 = 1.0 / 30.0;

/// A file's frame time, s, measured on its frames with a pure forward command (the goal's
/// relative x drops by [`TRANSLATION_SPEED`] times the frame time): the median over those
/// frames, `None` without any. The browser's frame time differed between files (about
/// 0.032 to 0.048 s), so the finger estimate needs it.
pub fn estimate_frame_time(sequences: &[Sequence]) -> Option<f64> {
    let mut estimates: Vec<f64> = sequences
        .iter()
        .flat_map(|sequence| sequence.rows.windows(2))
        .filter_map(|pair| {
            let [forward, sideways, rotation, _] = pair[0].command;
            (forward > 0.5 && sideways == 0.0 && rotation == 0.0).then(|| {
                (pair[0].target[0] - pair[1].target[0])
                    / (f64::from(TRANSLATION_SPEED) * forward.min(1.0))
            })
        })
        .filter(|dt| dt.is_finite())
        .collect();
    if estimates.is_empty() {
        return None;
    }
    estimates.sort_by(f64::total_cmp);
    Some(estimates[estimates.len() / 2]).filter(|dt| *dt > 0.0)
}

/// How far a grasp command of 1 closes the fingers in `seconds` (from 0 open to 1
/// closed): [`FINGER_SPEED`] over their travel.
pub fn closure_in(seconds: f64) -> f64 {
    let travel = f64::from(FINGER_TRAVEL[1] - FINGER_TRAVEL[0]);
    f64::from(FINGER_SPEED) * seconds / travel
}

/// The fingers' closure `rows[i].fingers` before each frame's command, from the grasp
/// commands of the frames before it (frames `frame_s` apart): a run starts open, a grasp
/// command of 1 closes the fingers at [`FINGER_SPEED`] over their travel, and closing stops
/// where a box between the fingers holds them ([`closure_limit`]). The format has no finger
/// column: this is what the original's motor did.
pub fn estimate_finger_closure(rows: &mut [ReferenceRow], frame_s: f64) {
    let per_frame = closure_in(frame_s);
    let mut closure: f64 = 0.0;
    for row in rows {
        row.fingers = closure;
        let grasp = row.command[3];
        closure = if grasp > 0.0 {
            (closure + grasp * per_frame).min(closure.max(closure_limit(row)))
        } else {
            (closure + grasp * per_frame).max(0.0)
        };
    }
}

/// The closure of a finger whose centre is `distance` px from the gripper's centre line:
/// 0 at the far end of its travel ([`FINGER_TRAVEL`]), 1 at the near end.
pub fn closure_at(distance: f64) -> f64 {
    let [near, far] = FINGER_TRAVEL.map(f64::from);
    ((far - distance) / (far - near)).clamp(0.0, 1.0)
}

/// The largest closure the boxes of `row` allow: a box between the fingers stops them
/// where they touch its sides (the box pushed to the middle); 1 without one.
pub fn closure_limit(row: &ReferenceRow) -> f64 {
    let far = f64::from(FINGER_TRAVEL[1]);
    let reach_x = f64::from(FINGER_OFFSET_X + FINGER_SIZE[0] / 2.0);
    let finger_half = f64::from(FINGER_SIZE[1]) / 2.0;
    [(row.box1, BOX_SIZES[0]), (row.box2, BOX_SIZES[1])]
        .into_iter()
        .filter_map(|([x, y, angle], side)| {
            // Half the box's extent across the gripper, at its angle.
            let half = f64::from(side) / 2.0 * (angle.cos().abs() + angle.sin().abs());
            let between = x + half > f64::from(GRIPPER_SIZE[0]) / 2.0
                && x - half < reach_x
                && y.abs() < far - finger_half;
            between.then(|| closure_at(half + finger_half))
        })
        .fold(1.0, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame with `command`, the goal `goal_x` ahead and the small box at `box1`.
    fn frame(command: [f64; 4], goal_x: f64, box1: [f64; 3]) -> ReferenceRow {
        ReferenceRow {
            command,
            target: [goal_x, 0.0],
            box1,
            box2: [400.0, 300.0, 0.0],
            fingers: 0.0,
        }
    }

    #[test]
    fn finger_closure_starts_open_follows_the_grasp_and_stops_at_a_held_box() {
        let far = [300.0, 0.0, 0.0];
        let held = [f64::from(FINGER_OFFSET_X), 0.0, 0.0];
        let mut rows: Vec<ReferenceRow> = (0..80)
            .map(|_| frame([0.0, 0.0, 0.0, 1.0], 100.0, far))
            .chain((0..80).map(|_| frame([0.0, 0.0, 0.0, -1.0], 100.0, far)))
            .chain((0..80).map(|_| frame([0.0, 0.0, 0.0, 1.0], 100.0, held)))
            .collect();
        estimate_finger_closure(&mut rows, 0.04);
        // 15 px/s over 30 px: half the travel per second, 0.02 per 0.04 s frame.
        assert_eq!(rows[0].fingers, 0.0);
        assert!(
            (rows[10].fingers - 0.2).abs() < 1e-9,
            "{}",
            rows[10].fingers
        );
        assert_eq!(rows[79].fingers, 1.0);
        assert!(
            (rows[89].fingers - 0.82).abs() < 1e-9,
            "{}",
            rows[89].fingers
        );
        assert_eq!(rows[159].fingers, 0.0);
        // A 20 px box between the fingers stops them at 2/3 of their travel.
        assert!(
            (rows[239].fingers - 2.0 / 3.0).abs() < 1e-9,
            "{}",
            rows[239].fingers
        );
        let turned = frame([0.0; 4], 0.0, [held[0], 0.0, std::f64::consts::FRAC_PI_4]);
        assert!(closure_limit(&turned) < 2.0 / 3.0, "a turned box is wider");
    }

    #[test]
    fn frame_time_is_measured_on_pure_forward_frames() {
        // Forward at 0.8 for 0.045 s frames: the goal comes 1.8 px closer per frame.
        let rows: Vec<ReferenceRow> = (0..20)
            .map(|i| {
                frame(
                    [0.8, 0.0, 0.0, 0.0],
                    300.0 - 1.8 * f64::from(i),
                    [300.0, 0.0, 0.0],
                )
            })
            .collect();
        let turning = Sequence {
            first_line: 30,
            rows: vec![frame([1.0, 0.0, 0.3, 0.0], 50.0, [0.0; 3]); 5],
        };
        let sequences = [
            Sequence {
                first_line: 2,
                rows,
            },
            turning,
        ];
        let dt = estimate_frame_time(&sequences).unwrap();
        assert!((dt - 0.045).abs() < 1e-9, "{dt}");
        assert_eq!(estimate_frame_time(&sequences[1..]), None);
    }
}
