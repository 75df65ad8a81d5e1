//! `adof eval`: seeded episodes of simulated users for each control option.
//!
//! `adof eval`: simulated users drive the scene headless over seeded episodes for each
//! control option; one CSV row per episode, a summary per option, and paired t-tests of
//! each adaptive option against option 2 on the same seeds. Episodes run on worker
//! threads, many in lockstep per app with the model batched over them
//! ([`adof_eval::run_episodes`]); each goes through the same steps as alone, so the
//! results do not depend on the thread count or the batch size. `--shard I/N` runs every
//! N-th episode from the I-th, and
//! `adof eval-merge` (`merge`) joins the shards' folders into one report.

use crate::error::{AppError, AppResult};

pub mod journal;
mod lambda;
mod merge;
pub mod people;
mod plan;
mod progress;
mod recordings;
mod report;
mod run;
mod signals;

use std::path::PathBuf;

use adof_core::UpdatePolicy;
use adof_eval::{AdaptiveSource, EpisodeResult, EpisodeSpec, LockstepStatistics};
use serde::{Deserialize, Serialize};

pub use lambda::{CurvePoint, LambdaCurveOptions, curve_point, run_lambda_curve};
pub use merge::{MergeOptions, merge_dirs, pool_dirs, run_merge};
pub use plan::EpisodePlan;
pub use progress::{Progress, duration};
pub use recordings::write_frames;
pub use report::{
    EvalSummary, OptionSummary, PEOPLE_COLUMNS, PairedComparison, Throughput, UserSummary,
    episode_columns, parse_csv, plot_times, print_summary, read_csv, summarize, write_csv,
};
pub use run::{resident_mib, run_eval, run_specs, write_outputs};

/// The scene an evaluation runs (`--scene`; `run.json` holds its name).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneChoice {
    /// Two boxes without spikes.
    Square,
    /// Each box with a spike on one side (graspable from the other).
    Spikes,
}

impl SceneChoice {
    /// Whether its boxes carry spikes.
    pub fn spikes(self) -> bool {
        self == Self::Spikes
    }

    /// Its name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Self::Square => "square",
            Self::Spikes => "spikes",
        }
    }
}

impl std::fmt::Display for SceneChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The completion rules' names, as `--completion` takes them.
const COMPLETIONS: [&str; 2] = ["each-delivered", "both-at-once"];

/// Options of `adof eval`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalOptions {
    /// The scene.
    #[arg(long, value_enum, default_value_t = SceneChoice::Square)]
    pub scene: SceneChoice,
    /// Control options to compare, e.g. `2,4`.
    #[arg(long, value_delimiter = ',', default_value = "2,4")]
    pub options: Vec<u8>,
    /// Simulated users, e.g. `expert,novice`: presets (`expert`, `novice`, and
    /// `arrow-expert`, `arrow-novice`, who read the arrows), or `people:PATH` (one episode
    /// per recorded run under PATH, started from its layout, with the primary people user;
    /// `people:PATH@LAMBDA` for another path weight; `--episodes` does not apply).
    #[arg(long, value_delimiter = ',', default_value = "expert", value_parser = people::user_setting)]
    pub users: Vec<String>,
    /// People users' hands: seconds without input after each change of task phase (a
    /// person planning the next move; the presets do not pause).
    #[arg(long, default_value_t = 0.0, value_parser = parse_share_or_seconds)]
    pub phase_pause: f32,
    /// People users' hands: forward, sideways and rotation commands below this share of
    /// the largest of them are given as 0 (0 to 1).
    #[arg(long, default_value_t = 0.0, value_parser = parse_share_or_seconds)]
    pub single_axis: f32,
    /// People users hold a box with the fingers at 0, squeezing only to pull it back or
    /// turn it (named `people-hold`; the primary user squeezes all through the carry).
    #[arg(long)]
    pub hold_without_squeezing: bool,
    /// People users try the person's way in again after it failed (the box pushed off,
    /// not getting in), up to 3 times, before they take their own (named `people-keep`;
    /// the primary user gives it up at the first).
    #[arg(long)]
    pub keep_the_persons_way: bool,
    /// People users turn as they move in on the person's way: from the person's heading
    /// where the way in began to the grasp's, by the share of the way gone (named
    /// `people-turn`; the primary user aims at the grasp's heading from the first step).
    #[arg(long)]
    pub turn_on_the_way_in: bool,
    /// People runs ask for both boxes whatever the person did, as before 2026-12-24 (by
    /// default a person's run asks only for the boxes the person held in it, both where
    /// the person held none, so a run the person ended after one box ends after it).
    #[arg(long = "both-boxes", action = clap::ArgAction::SetFalse)]
    pub persons_task: bool,
    /// People users take their intent from these people's runs (reference CSV files or
    /// folders, e.g. the other demonstrators of the scene): the mean command they gave in
    /// the nearest recorded states, weighed by the path weight, instead of the run's own
    /// person, whose run then only lays out the scene (named `people-learned`; it must
    /// not be among them).
    #[arg(long, value_delimiter = ',')]
    pub learned_intent: Vec<PathBuf>,
    /// How the learned intent summarises the nearest rows' commands: `mean`, or `median`
    /// (exactly 0 where most of them left a component at 0; named `people-learned-median`).
    #[arg(long, default_value = "mean", value_parser = clap::builder::PossibleValuesParser::new(adof_users::learned::Summary::NAMES))]
    pub learned_summary: String,
    /// Episodes per option and user (seeds `seed`, `seed + 1`, ...).
    #[arg(long, default_value_t = 20)]
    pub episodes: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scene seconds before an episode counts as failed (above 0, at most 1e6).
    #[arg(long, default_value_t = 120.0, value_parser = crate::parse_time_limit)]
    pub time_limit: f64,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Episodes stepped together in one app, their model requests answered in one forward
    /// pass a step (the results do not depend on it).
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub batch: u64,
    /// DoF source of the adaptive options: a model (`balanced`, `cnn`, `mlp`, a name or a
    /// folder),
    /// `oracle` (the simulated user's own intention as the first DoF: the bound) or
    /// `oracle-cardinal` (the cardinal axes, the one most of the intention lies along
    /// first: the bound of DoFs that only pair the cardinal axes anew).
    #[arg(long, default_value = adof_infer::DEFAULT_MODEL_SETTING)]
    pub model: String,
    /// What completes a run: `each-delivered` (each box brought to the goal once) or
    /// `both-at-once` (both boxes on the goal together).
    #[arg(long, default_value = "each-delivered", value_parser = clap::builder::PossibleValuesParser::new(COMPLETIONS))]
    pub completion: String,
    /// How the adaptive options take in new DoFs: `at-zero-input` (the original's
    /// default: new DoFs only while no input is given), `track-permutation` or
    /// `keep-index` (at once, during input too).
    #[arg(long, default_value = "at-zero-input", value_parser = clap::builder::PossibleValuesParser::new(UpdatePolicy::NAMES))]
    pub update_policy: String,
    /// Run only the episodes `I`, `I + N`, `I + 2N`, ... of the full list (`I/N`, I from 0),
    /// for runs spread over several machines; join the folders with `adof eval-merge`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Folder for `episodes.csv`, `summary.json`, `run.json` and `times.png`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Folder for each episode's frames in the reference CSV format (what `adof score`,
    /// `adof train` and `adof motion` read), one file per episode:
    /// `SCENE-optionN-USER-seedS.csv`.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Go on with the run in `--out`: check that its `run.json` is this command's and run
    /// only the episodes its `episodes.csv.partial` (or `episodes.csv`) does not hold yet
    /// (with nothing there, the run starts).
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Without a terminal (a batch log), write a progress line every this many seconds
    /// (0: none); on a terminal a bar is drawn instead.
    #[arg(long, default_value_t = 30.0, value_parser = parse_share_or_seconds)]
    pub log_every: f32,
}

impl Default for EvalOptions {
    /// The options of a bare `adof eval`: the command line's own defaults.
    fn default() -> Self {
        use clap::{Args, FromArgMatches};
        let matches = Self::augment_args(clap::Command::new("eval")).get_matches_from(["eval"]);
        Self::from_arg_matches(&matches).expect("the defaults parse")
    }
}

/// One slice of a run: the episodes whose index modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, from 0.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

/// Parses `I/N` with `I < N`.
pub fn parse_shard(text: &str) -> AppResult<Shard> {
    let (index, count) = text
        .split_once('/')
        .ok_or_else(|| AppError::Arguments(format!("`{text}`: a shard is I/N, e.g. 0/4")))?;
    let number = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| AppError::Arguments(format!("`{text}`: `{s}` is not a whole number")))
    };
    let shard = Shard {
        index: number(index)?,
        count: number(count)?,
    };
    if shard.count == 0 || shard.index >= shard.count {
        return Err(AppError::Arguments(format!(
            "`{text}`: I must be below N (0/4 ... 3/4)"
        )));
    }
    Ok(shard)
}

/// What a run was (written as `run.json`, so shards can be checked when merged).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// The scene.
    pub scene: SceneChoice,
    /// The options compared.
    pub options: Vec<u8>,
    /// The user presets.
    pub users: Vec<String>,
    /// Episodes per option and user.
    pub episodes: u64,
    /// The first seed.
    pub seed: u64,
    /// Scene seconds per episode.
    pub time_limit_s: f64,
    /// The adaptive options' DoF source.
    pub model: String,
    /// What completes a run.
    pub completion: String,
    /// How the adaptive options take in new DoFs (absent in folders written before
    /// the setting existed: the default).
    #[serde(default = "default_update_policy")]
    pub update_policy: String,
    /// The slice this folder holds (`None`: the whole run).
    pub shard: Option<Shard>,
    /// The hash of the scene's model files ([`adof_learn::ModelLocation::content_hash`]; none for the
    /// oracle), so that only shards run on the same model merge, wherever it was read from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_hash: Option<String>,
    /// For runs with people users: the path weight (lambda) of the primary prediction,
    /// fixed before any run ([`adof_users::PRIMARY_PATH_WEIGHT`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub primary_path_weight: Option<f32>,
    /// For runs with people users: their hands.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub people_hands: Option<adof_users::Hands>,
    /// For runs with people users: whether they hold without squeezing
    /// (`--hold-without-squeezing`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub people_hold_without_squeezing: bool,
    /// For runs with people users: whether they keep the person's way in
    /// (`--keep-the-persons-way`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub people_keep_the_persons_way: bool,
    /// For runs with people users: whether they turn as they move in on the person's way
    /// (`--turn-on-the-way-in`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub people_turn_on_the_way_in: bool,
    /// For runs with people users: whether a run asks only for the boxes the person held
    /// (the default; `--both-boxes` asks for both, and runs before 2026-12-24 did).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub people_persons_task: bool,
    /// For runs with people users: where their learned intent was read from
    /// (`--learned-intent`; none: they follow the person of each run).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub people_learned_intent: Vec<PathBuf>,
    /// For runs with a learned intent: how it summarises the nearest rows (`mean`,
    /// `median`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub people_learned_summary: Option<adof_users::learned::Summary>,
    /// For runs with people users: the episodes per option of each user, in the order of
    /// `users` (the recorded runs under its path; a preset has `episodes`), so that
    /// `adof eval-merge` can name an episode a shard lacks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub user_episodes: Vec<u64>,
}

impl RunInfo {
    /// The habits of the run's people users.
    pub fn people_habits(&self) -> people::PeopleHabits {
        people::PeopleHabits {
            holds: self.people_hold_without_squeezing,
            keeps_way: self.people_keep_the_persons_way,
            turns_on_the_way_in: self.people_turn_on_the_way_in,
        }
    }

    /// The run `options` describe.
    pub fn of(options: &EvalOptions) -> Self {
        Self {
            scene: options.scene,
            options: options.options.clone(),
            users: options.users.clone(),
            episodes: options.episodes,
            seed: options.seed,
            time_limit_s: options.time_limit,
            model: options.model.clone(),
            completion: options.completion.clone(),
            update_policy: options.update_policy.clone(),
            shard: options.shard,
            model_hash: scene_model(options).map(|location| location.content_hash()),
            primary_path_weight: has_people(options).then_some(adof_users::PRIMARY_PATH_WEIGHT),
            people_hands: has_people(options).then(|| people_hands(options)),
            people_hold_without_squeezing: has_people(options) && options.hold_without_squeezing,
            people_keep_the_persons_way: has_people(options) && options.keep_the_persons_way,
            people_turn_on_the_way_in: has_people(options) && options.turn_on_the_way_in,
            people_persons_task: has_people(options) && options.persons_task,
            people_learned_intent: options.learned_intent.clone(),
            people_learned_summary: (!options.learned_intent.is_empty())
                .then(|| adof_users::learned::Summary::from_name(&options.learned_summary))
                .flatten(),
            user_episodes: Vec::new(),
        }
    }
}

/// Whether `options` run people users.
fn has_people(options: &EvalOptions) -> bool {
    options
        .users
        .iter()
        .any(|u| u.starts_with(people::PEOPLE_PREFIX))
}

/// The hands of `options`' people users: the people's dead zone of 0.1, the pause and
/// single-axis share given.
pub fn people_hands(options: &EvalOptions) -> adof_users::Hands {
    adof_users::Hands {
        dead_zone: adof_users::PEOPLE_DEAD_ZONE,
        single_axis: options.single_axis,
        phase_pause_s: options.phase_pause,
    }
}

/// A number 0 or above (seconds, or a share up to 1 where that is what it is).
fn parse_share_or_seconds(text: &str) -> Result<f32, String> {
    text.trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite() && *v >= 0.0)
        .ok_or_else(|| format!("`{text}` is not a number 0 or above"))
}

fn default_update_policy() -> String {
    UpdatePolicy::default().name().to_string()
}

/// Where the model of `options`' scene is read from (none for the oracle).
pub fn scene_model(options: &EvalOptions) -> Option<adof_infer::ModelLocation> {
    match AdaptiveSource::from_setting(&options.model, &crate::models::catalog()) {
        AdaptiveSource::Models(locations) if options.scene.spikes() => Some(locations.spikes),
        AdaptiveSource::Models(locations) => Some(locations.square),
        AdaptiveSource::Oracle | AdaptiveSource::CardinalOracle => None,
    }
}

/// The episodes `options` asks for, in a fixed order (only its shard's, with `--shard`).
pub fn episode_specs(options: &EvalOptions) -> AppResult<Vec<EpisodeSpec>> {
    Ok(EpisodePlan::of(options)?.specs())
}

/// What a run of episodes gave: the results in the order of the specs, and how fast.
#[derive(Debug, Clone)]
pub struct EpisodeRun {
    /// One result per spec, in order.
    pub results: Vec<EpisodeResult>,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Episodes stepped together per app.
    pub batch: usize,
    /// Model folders read from disk.
    pub model_loads: usize,
    /// Scene steps, threads and batched model requests.
    pub stats: LockstepStatistics,
}

impl EpisodeRun {
    /// The run's throughput figures.
    pub fn throughput(&self) -> Throughput {
        throughput_of(
            self.results.len(),
            self.wall_s,
            self.batch,
            self.model_loads,
            self.stats,
        )
    }
}

/// The throughput of `episodes` run in `wall_s` seconds, `batch` at most per app, with
/// `model_loads` folders read and the runner's `stats`.
pub(crate) fn throughput_of(
    episodes: usize,
    wall_s: f64,
    batch: usize,
    model_loads: usize,
    stats: LockstepStatistics,
) -> Throughput {
    Throughput {
        episodes,
        wall_s,
        episodes_per_minute: episodes as f64 / wall_s.max(1e-9) * 60.0,
        threads: stats.threads,
        batch,
        scene_steps: stats.scene_steps,
        scene_steps_per_s: stats.scene_steps as f64 / wall_s.max(1e-9),
        model_loads,
        forward_passes: stats.inference.batches,
        mean_forward_batch: share(stats.inference.inputs, stats.inference.batches),
        reused_encoding_share: share(stats.inference.reused_encodings, stats.inference.inputs),
        kept_episodes: 0,
        resident_mib: None,
    }
}

/// `part / whole`, 0 when `whole` is 0.
fn share(part: u64, whole: u64) -> f64 {
    if whole > 0 {
        part as f64 / whole as f64
    } else {
        0.0
    }
}
