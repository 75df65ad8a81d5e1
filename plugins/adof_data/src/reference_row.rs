//! The reference format's columns, one frame, and a run of frames.
//!
//! The rows of the reference CSV format: its columns, one frame ([`ReferenceRow`]) and a
//! run of frames between separator rows ([`Sequence`]).

/// Column names of the reference format, in order.
pub const COLUMNS: [&str; 12] = [
    "gripperX",
    "gripperY",
    "gripperRot",
    "gripperGrasp",
    "targetX",
    "targetY",
    "box1X",
    "box1Y",
    "box1Rot",
    "box2X",
    "box2Y",
    "box2Rot",
];

/// One frame's line in the reference format: its 12 values, comma-separated, in
/// [`COLUMNS`] order (what the study's recorder and `adof eval --record` write).
pub fn csv_line(values: &[f32; 12]) -> String {
    let fields: Vec<String> = values.iter().map(f32::to_string).collect();
    fields.join(",")
}

/// The sign each command component (forward, sideways, rotation, grasp) takes under the
/// mirror across the gripper's forward axis ([`ReferenceRow::mirrored`]).
pub const MIRROR_SIGNS: [f64; 4] = [1.0, -1.0, -1.0, 1.0];

/// One frame: the user's command on the four cardinal DoFs and the poses of goal and boxes
/// relative to the gripper (pixels, gripper frame; angles in radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceRow {
    /// Forward, sideways, rotation, grasp, each in [-1, 1].
    pub command: [f64; 4],
    /// Goal position relative to the gripper.
    pub target: [f64; 2],
    /// Small box (20 px): x, y, angle relative to the gripper.
    pub box1: [f64; 3],
    /// Large box (30 px): x, y, angle relative to the gripper.
    pub box2: [f64; 3],
    /// How far the fingers are closed, 0 (open) to 1 (closed): not a column of the format.
    /// The reader estimates it from the grasp commands before the row
    /// ([`crate::fingers::estimate_finger_closure`]); a live scene measures it.
    pub fingers: f64,
}

impl ReferenceRow {
    /// The 12 values in column order.
    pub fn to_array(&self) -> [f64; 12] {
        let [c0, c1, c2, c3] = self.command;
        let [tx, ty] = self.target;
        let [a0, a1, a2] = self.box1;
        let [b0, b1, b2] = self.box2;
        [c0, c1, c2, c3, tx, ty, a0, a1, a2, b0, b1, b2]
    }

    /// Builds a row from 12 values in column order.
    pub fn from_array(v: [f64; 12]) -> Self {
        Self {
            command: [v[0], v[1], v[2], v[3]],
            target: [v[4], v[5]],
            box1: [v[6], v[7], v[8]],
            box2: [v[9], v[10], v[11]],
            fingers: 0.0,
        }
    }

    /// The original's 8 features: 10 / distance and bearing / pi of the goal and each box,
    /// then each box's relative rotation / pi. Distances below 1 px count as 1 px.
    pub fn polar_features(&self) -> [f64; 8] {
        use std::f64::consts::PI;
        let polar = |x: f64, y: f64| [10.0 / x.hypot(y).max(1.0), y.atan2(x) / PI];
        let [t0, t1] = polar(self.target[0], self.target[1]);
        let [a0, a1] = polar(self.box1[0], self.box1[1]);
        let [b0, b1] = polar(self.box2[0], self.box2[1]);
        [t0, t1, a0, a1, b0, b1, self.box1[2] / PI, self.box2[2] / PI]
    }

    /// The row with each stick component of the command (forward, sideways, rotation) of
    /// magnitude below `dead_zone` set to 0: a gamepad stick resting off centre (drift) is
    /// no input. The grasp (the triggers, which do not drift), the poses and the fingers'
    /// closure, which the recorded commands moved, stay as they are.
    pub fn with_dead_zone(&self, dead_zone: f64) -> Self {
        let mut command = self.command;
        for value in &mut command[..3] {
            if value.abs() < dead_zone {
                *value = 0.0;
            }
        }
        Self { command, ..*self }
    }

    /// The row mirrored across the gripper's forward axis (y -> -y): the goal's and boxes'
    /// y and angles negated, and the command's sideways and rotation parts. The task is
    /// symmetric under this mirror (spikes included: a spike along a box's +x mirrors with
    /// the box); mirroring twice gives the row back exactly.
    pub fn mirrored(&self) -> Self {
        let flip = |p: [f64; 3]| [p[0], -p[1], -p[2]];
        Self {
            command: std::array::from_fn(|i| MIRROR_SIGNS[i] * self.command[i]),
            target: [self.target[0], -self.target[1]],
            box1: flip(self.box1),
            box2: flip(self.box2),
            fingers: self.fingers,
        }
    }

    /// Whether the user gave input in this frame (rows without input carry no label).
    pub fn is_labelled(&self) -> bool {
        self.command.iter().any(|&c| c != 0.0)
    }
}

/// The fewest rows a recorded run needs to count as a run of a person's (a start and one
/// step): shorter ones are left out of people runs and of the people's time per run.
pub const MIN_RUN_ROWS: usize = 2;

/// A run between two separator rows: consecutive frames, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sequence {
    /// 1-based line number of the first row in the file.
    pub first_line: usize,
    /// The frames.
    pub rows: Vec<ReferenceRow>,
}
