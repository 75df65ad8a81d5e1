//! What one evaluation episode runs and gives, and how many share the work.
//!
//! Evaluation episodes: what one runs ([`EpisodeSpec`]) and gives ([`EpisodeResult`]),
//! and how a run of many spreads its work ([`RunSettings`]).

use adof_core::UpdatePolicy;
use adof_gripper::ControlOption;
#[cfg(feature = "models")]
use adof_infer::SceneModelLocations;
use adof_sim::{Completion, Layout};

use serde::{Deserialize, Serialize};

use adof_users::{LearnedIntent, PersonRun, UserProfile};

/// What one episode runs.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSpec {
    /// The control option under test.
    pub option: ControlOption,
    /// The simulated user.
    pub user: UserProfile,
    /// Seed of the layout and of the user's noise.
    pub seed: u64,
    /// Boxes with spikes.
    pub spikes: bool,
    /// Scene seconds before the episode counts as failed.
    pub time_limit_s: f64,
    /// Where the adaptive options' DoFs come from.
    pub source: AdaptiveSource,
    /// What completes the run.
    pub completion: Completion,
    /// How the adaptive options take in new DoFs.
    pub update_policy: UpdatePolicy,
    /// A person's recorded run to start from and follow (`None`: the layout of `seed`).
    pub person: Option<PersonRun>,
    /// An intent learned from other people ([`SimulatedUser::with_learned_intent`]): the
    /// user follows it instead of the person's run, which then only lays out the scene.
    ///
    /// [`SimulatedUser::with_learned_intent`]: adof_users::SimulatedUser::with_learned_intent
    pub learned_intent: Option<std::sync::Arc<LearnedIntent>>,
    /// With a person's run: the task asks only for the boxes the person held in it and
    /// that do not lie delivered as it starts
    /// ([`adof_users::people::Intent::task_boxes`]), so a run the person ended after one
    /// box is done after that box (needs [`Completion::EachDelivered`]).
    pub persons_task: bool,
}

/// Episodes made one at a time, so that a long run need not hold every spec at once.
pub trait EpisodeSource: Sync {
    /// How many episodes.
    fn count(&self) -> usize;
    /// Episode `index` (below [`EpisodeSource::count`]).
    fn spec(&self, index: usize) -> EpisodeSpec;
}

impl EpisodeSpec {
    /// The layout the episode starts from: the seed's, or the person's recorded first row
    /// with its boxes moved clear of the gripper where the row overlaps them
    /// ([`Layout::with_boxes_clear_of_the_gripper`]).
    pub fn layout(&self) -> Layout {
        self.person.as_ref().map_or_else(
            || Layout::random(self.seed),
            |p| p.layout.with_boxes_clear_of_the_gripper(self.spikes),
        )
    }
}

impl EpisodeSource for &[EpisodeSpec] {
    fn count(&self) -> usize {
        self.len()
    }

    fn spec(&self, index: usize) -> EpisodeSpec {
        self[index].clone()
    }
}

/// The DoF source of the adaptive options (4, 5) in an episode.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptiveSource {
    /// The scene's models, run inline (the `models` feature).
    #[cfg(feature = "models")]
    Models(SceneModelLocations),
    /// An [`adof_users::OracleSource`]: the user's own intention as the first DoF (the bound).
    Oracle,
    /// An [`adof_users::OracleSource`] that offers the cardinal axes, the one along which
    /// most of the user's intention lies first: the bound of adaptive DoFs that only pair
    /// the cardinal axes anew.
    CardinalOracle,
}

#[cfg(feature = "models")]
impl AdaptiveSource {
    /// `oracle`, `oracle-cardinal`, or a model setting (`balanced`, `cnn`, `mlp`, a name or
    /// a folder) in `catalog`.
    pub fn from_setting(setting: &str, catalog: &adof_infer::ModelCatalog) -> Self {
        match setting {
            "oracle" => Self::Oracle,
            "oracle-cardinal" => Self::CardinalOracle,
            model => Self::Models(SceneModelLocations::from_setting(model, catalog)),
        }
    }
}

/// A task phase [`EpisodeResult`] gives figures for: its name, as `adof eval` prints
/// it, and its columns in `episodes.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimedPhase {
    /// The phase's name.
    pub name: &'static str,
    /// The column of the seconds spent in it.
    pub time_column: &'static str,
    /// The column of the mode switches made in it.
    pub switches_column: &'static str,
}

/// The task phases [`EpisodeResult`] gives the time and mode switches of; `Carry` holds
/// `PlaceIn` too.
pub const TIMED_PHASES: [TimedPhase; 6] = [
    TimedPhase {
        name: "Approach",
        time_column: "approach_s",
        switches_column: "approach_switches",
    },
    TimedPhase {
        name: "Enter",
        time_column: "enter_s",
        switches_column: "enter_switches",
    },
    TimedPhase {
        name: "Grasp",
        time_column: "grasp_s",
        switches_column: "grasp_switches",
    },
    TimedPhase {
        name: "Carry",
        time_column: "carry_s",
        switches_column: "carry_switches",
    },
    TimedPhase {
        name: "Release",
        time_column: "release_s",
        switches_column: "release_switches",
    },
    TimedPhase {
        name: "BackOff",
        time_column: "back_off_s",
        switches_column: "back_off_switches",
    },
];

/// The index in [`TIMED_PHASES`] of `phase` (`None` for `Done`).
pub(crate) fn timed_phase(phase: adof_users::Phase) -> Option<usize> {
    use adof_users::Phase;
    match phase {
        Phase::Approach(_) => Some(0),
        Phase::Enter(_) => Some(1),
        Phase::Grasp(_) => Some(2),
        Phase::Carry(_) | Phase::PlaceIn(_) => Some(3),
        Phase::Release(_) => Some(4),
        Phase::BackOff(_) => Some(5),
        Phase::Done => None,
    }
}

impl EpisodeResult {
    /// The seconds spent in each of [`TIMED_PHASES`].
    pub fn phase_times_s(&self) -> [f64; 6] {
        [
            self.approach_s,
            self.enter_s,
            self.grasp_s,
            self.carry_s,
            self.release_s,
            self.back_off_s,
        ]
    }

    /// The mode switches made in each of [`TIMED_PHASES`].
    pub fn phase_switches(&self) -> [u64; 6] {
        [
            self.approach_switches,
            self.enter_switches,
            self.grasp_switches,
            self.carry_switches,
            self.release_switches,
            self.back_off_switches,
        ]
    }
}

/// What one episode gave (a CSV row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// Control option 1-5.
    pub option: u8,
    /// The user preset.
    pub user: String,
    /// The seed.
    pub seed: u64,
    /// Both boxes delivered within the time limit.
    pub success: bool,
    /// Scene seconds to completion (the time limit when it failed).
    pub time_s: f64,
    /// Scene seconds until a box first lay on the goal, if one did.
    pub first_delivery_s: Option<f64>,
    /// Mode switches (idle switches and E/Q).
    pub mode_switches: u64,
    /// Share of the time without input.
    pub idle_share: f64,
    /// Button presses (an input going from released to pressed).
    pub button_presses: u64,
    /// Distance the gripper travelled, px.
    pub path_length_px: f64,
    /// The user's phase when the episode ended (for a failure: where it got stuck).
    pub final_phase: String,
    /// Share of the steps on which every offered DoF lay within 15 degrees of a cardinal
    /// axis (its largest component at least cos 15 degrees): 1 for the standard
    /// options, and for adaptive DoFs that only pair the cardinal axes anew.
    pub cardinal_dof_share: f64,
    /// Scene seconds the user spent lining up ([`adof_users::Phase::Approach`]).
    pub approach_s: f64,
    /// Seconds moving in ([`adof_users::Phase::Enter`]).
    pub enter_s: f64,
    /// Seconds closing the fingers ([`adof_users::Phase::Grasp`]).
    pub grasp_s: f64,
    /// Seconds carrying a box ([`adof_users::Phase::Carry`] and [`adof_users::Phase::PlaceIn`]).
    pub carry_s: f64,
    /// Seconds letting go ([`adof_users::Phase::Release`]).
    pub release_s: f64,
    /// Seconds backing away ([`adof_users::Phase::BackOff`]).
    pub back_off_s: f64,
    /// Mode switches (idle switches and E/Q) while lining up.
    pub approach_switches: u64,
    /// Mode switches while moving in.
    pub enter_switches: u64,
    /// Mode switches while closing the fingers.
    pub grasp_switches: u64,
    /// Mode switches while carrying a box.
    pub carry_switches: u64,
    /// Mode switches while letting go.
    pub release_switches: u64,
    /// Mode switches while backing away.
    pub back_off_switches: u64,
    /// The episode's frames as reference CSV rows (the poses each step began from and
    /// the command it applied, from the second step on), when [`RunSettings`] records
    /// them; empty otherwise. Not a column of the results table.
    #[serde(skip)]
    pub frames: Vec<[f32; 12]>,
    /// The person's file the episode started from and followed (people runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Which run of that file (from 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequence: Option<usize>,
    /// Seconds the user spent off the person's path (more than
    /// [`adof_users::follow::OFF_PATH_PX`] from it, or a box that far from the person's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub off_intent_s: Option<f64>,
    /// Share of the time spent without input before an idle mode switch (people runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch_wait_share: Option<f64>,
    /// Share of the steps with a DoF input (DoF buttons or stick) that press the first
    /// offered DoF at least as much as the second (people runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_dof_share: Option<f64>,
}

/// How [`crate::run_episodes`] spreads its work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSettings {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Episodes stepped together in one app (at least 1).
    pub batch: usize,
    /// Keep each episode's frames in its result ([`EpisodeResult::frames`]).
    pub record_frames: bool,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            threads: 0,
            batch: 64,
            record_frames: false,
        }
    }
}
