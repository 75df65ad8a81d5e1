//! A learned intent: the mean command other people gave in a similar state.
//!
//! [`LearnedIntent`] holds the rows of some people's recorded runs (never those of the
//! person a user serves) as pairs of a state's features and the command given there,
//! each row also mirrored across the gripper's forward axis (the task is symmetric). For
//! a state it gives the mean (or, [`Summary::Median`], the median) command of the
//! [`LearnedIntent::neighbours`] rows whose features lie nearest: what those people
//! tended to do there. The features are the
//! original's 8 polar features of goal and boxes ([`GripperState::polar_features`]) and
//! the fingers' closure, so any layout can be run, not only a recorded one. Only rows
//! with input count: when to give none is the hands' part ([`crate::Hands`]), the same
//! on every device, and rows at rest would shrink every mean towards 0. A user with
//! a learned intent ([`crate::SimulatedUser::with_learned_intent`]) weighs it against the
//! task's cost-to-go by its path weight (lambda), as a user following a person weighs the
//! person's path.
//!
//! It is a nearest-neighbour regression, not a network: it needs no training, gives the
//! same answer on every machine, and answers the question first asked of a learned intent
//! (does intent taken from other people make a user move like a new person?).

use std::path::PathBuf;

use adof_data::reference_data::{DataError, ReferenceRow, read_paths};
use adof_sim::GripperState;
use serde::{Deserialize, Serialize};

use crate::hands::PEOPLE_DEAD_ZONE;
use crate::nearest::NearestPoints;

/// Features of a state: the 8 polar features and the fingers' closure.
pub const FEATURES: usize = 9;

/// Rows of neighbours whose commands are summarised by [`LearnedIntent::from_paths`]
/// ([`LearnedIntent::from_rows`] takes any number).
pub const DEFAULT_NEIGHBOURS: usize = 20;

/// Every this many rows of a recorded run [`LearnedIntent::from_paths`] keeps one
/// (consecutive frames, 0.02-0.04 s apart, are nearly the same state).
pub const DEFAULT_ROW_STEP: usize = 4;

/// How the neighbours' commands become one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Summary {
    /// Each component's mean: what those people did on average.
    #[default]
    Mean,
    /// Each component's median: exactly 0 where most of them left that component alone,
    /// as people leave a control at exactly 0 (a mean of sparse commands is rarely 0).
    Median,
}

impl Summary {
    /// The names `--learned-summary` takes.
    pub const NAMES: [&str; 2] = ["mean", "median"];

    /// The summary named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "mean" => Some(Self::Mean),
            "median" => Some(Self::Median),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mean => "mean",
            Self::Median => "median",
        }
    }
}

/// The typical command of the nearest recorded states.
#[derive(Clone, PartialEq)]
pub struct LearnedIntent {
    /// Each row's features and command.
    rows: NearestPoints<FEATURES, [f32; 4]>,
    neighbours: usize,
    summary: Summary,
    sources: Vec<PathBuf>,
}

impl LearnedIntent {
    /// The intent of the people's runs under `paths` (reference CSV files or folders):
    /// every [`DEFAULT_ROW_STEP`]-th row of each run and its mirror, averaged over
    /// [`DEFAULT_NEIGHBOURS`] neighbours.
    pub fn from_paths(paths: &[PathBuf]) -> Result<Self, DataError> {
        let files = read_paths(paths)?;
        let rows = files
            .iter()
            .flat_map(|f| &f.sequences)
            .flat_map(|s| s.rows.iter().step_by(DEFAULT_ROW_STEP));
        let mut intent = Self::from_rows(rows, DEFAULT_NEIGHBOURS);
        intent.sources = paths.to_vec();
        Ok(intent)
    }

    /// The intent of the rows with input among `rows` (each also mirrored), averaged
    /// over `neighbours` rows; the people's dead zone of 0.1 is applied to the recorded
    /// commands first (their sticks' drift is no input).
    pub fn from_rows<'a>(
        rows: impl IntoIterator<Item = &'a ReferenceRow>,
        neighbours: usize,
    ) -> Self {
        let mut points = Vec::new();
        for row in rows {
            let row = row.with_dead_zone(f64::from(PEOPLE_DEAD_ZONE));
            if row.command.iter().all(|v| *v == 0.0) {
                continue;
            }
            for row in [row, row.mirrored()] {
                points.push((features_of_row(&row), row.command.map(|v| v as f32)));
            }
        }
        Self {
            rows: NearestPoints::new(points),
            neighbours: neighbours.max(1),
            summary: Summary::Mean,
            sources: Vec::new(),
        }
    }

    /// This intent with the neighbours' commands summarised by `summary`.
    pub fn with_summary(self, summary: Summary) -> Self {
        Self { summary, ..self }
    }

    /// How the neighbours' commands are summarised.
    pub fn summary(&self) -> Summary {
        self.summary
    }

    /// How many rows (mirrors included) it holds.
    pub fn rows(&self) -> usize {
        self.rows.len()
    }

    /// How many nearest rows' commands it averages.
    pub fn neighbours(&self) -> usize {
        self.neighbours
    }

    /// The files or folders it was read from (none when built from rows).
    pub fn sources(&self) -> &[PathBuf] {
        &self.sources
    }

    /// The command of the rows nearest to `state`, summarised (zero when it holds none).
    pub fn command(&self, state: &GripperState) -> [f32; 4] {
        let mut nearest = self
            .rows
            .nearest(&features_of_row(&state.to_reference_row()), self.neighbours);
        let n = nearest.len();
        if n == 0 {
            return [0.0; 4];
        }
        std::array::from_fn(|k| match self.summary {
            Summary::Mean => nearest.iter().map(|c| c[k]).sum::<f32>() / n as f32,
            Summary::Median => {
                nearest.sort_by(|a, b| a[k].total_cmp(&b[k]));
                (nearest[(n - 1) / 2][k] + nearest[n / 2][k]) / 2.0
            }
        })
    }
}

impl std::fmt::Debug for LearnedIntent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedIntent")
            .field("rows", &self.rows())
            .field("neighbours", &self.neighbours)
            .field("summary", &self.summary)
            .field("sources", &self.sources)
            .finish()
    }
}

/// The features of a recorded row (or a live state's, [`GripperState::to_reference_row`]):
/// its polar features and the fingers' closure.
fn features_of_row(row: &ReferenceRow) -> [f32; FEATURES] {
    let mut features = [0.0; FEATURES];
    for (f, v) in features.iter_mut().zip(row.polar_features()) {
        *f = v as f32;
    }
    features[8] = row.fingers as f32;
    features
}

#[cfg(test)]
mod tests {
    use super::*;
    use adof_sim::frames::Pose2;
    use bevy::math::Vec2;

    fn row(command: [f64; 4], box1_y: f64) -> ReferenceRow {
        ReferenceRow {
            command,
            target: [200.0, 0.0],
            box1: [80.0, box1_y, 0.0],
            box2: [-150.0, 40.0, 0.3],
            fingers: 0.0,
        }
    }

    #[test]
    fn gives_the_mean_of_the_nearest_rows_and_their_mirrors() {
        let rows = [
            row([1.0, 0.5, 0.0, 0.0], 30.0),
            row([0.0, 0.0, 0.0, -1.0], 300.0),
            row([0.0; 4], 30.0),
        ];
        let intent = LearnedIntent::from_rows(&rows, 1);
        assert_eq!(intent.rows(), 4);
        let state = |y: f32| GripperState {
            target: Vec2::new(200.0, 0.0),
            boxes: [
                Pose2::new(Vec2::new(80.0, y), 0.0),
                Pose2::new(Vec2::new(-150.0, 40.0), 0.3),
            ],
            ..GripperState::default()
        };
        assert_eq!(intent.command(&state(31.0)), [1.0, 0.5, 0.0, 0.0]);
        // The far box's mirror lies near the box mirrored: the sideways part flips.
        let mirrored = state(-31.0);
        let mirrored = GripperState {
            boxes: [
                mirrored.boxes[0],
                Pose2::new(Vec2::new(-150.0, -40.0), -0.3),
            ],
            ..mirrored
        };
        assert_eq!(intent.command(&mirrored), [1.0, -0.5, 0.0, 0.0]);
        let two = LearnedIntent::from_rows(&rows, 4);
        assert_eq!(two.command(&state(31.0)), [0.5, 0.0, 0.0, -0.5]);
        // The median keeps the exact zeros most neighbours gave.
        let three = [
            row([0.0, 0.0, 0.0, 1.0], 30.0),
            row([0.8, 0.0, 0.0, 0.0], 30.0),
        ];
        let median = LearnedIntent::from_rows(&[rows[0], three[0], three[1]], 3)
            .with_summary(Summary::Median);
        assert_eq!(median.command(&state(31.0)), [0.8, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn drift_below_the_dead_zone_is_no_command() {
        let intent = LearnedIntent::from_rows(&[row([0.05, -0.08, 0.5, 0.0], 30.0)], 1);
        let state = GripperState {
            target: Vec2::new(200.0, 0.0),
            boxes: [
                Pose2::new(Vec2::new(80.0, 30.0), 0.0),
                Pose2::new(Vec2::new(-150.0, 40.0), 0.3),
            ],
            ..GripperState::default()
        };
        assert_eq!(intent.command(&state), [0.0, 0.0, 0.5, 0.0]);
    }
}
