//! Evaluation episodes: what one runs ([`EpisodeSpec`]) and gives ([`EpisodeResult`]),
//! one alone ([`run_episode`]) or many on worker threads, in lockstep batches
//! ([`run_episodes`]); the same spec always gives the same result, on whatever thread and
//! in whatever batch.

use adof_control::ControlOption;
use adof_infer::SceneModelPaths;
use adof_sim::Completion;
use std::sync::atomic::AtomicUsize;
use std::sync::{Mutex, PoisonError};

use serde::{Deserialize, Serialize};

use crate::UserProfile;
use crate::lockstep::{
    AppKey, LockstepStatistics, ModelLibrary, run_lockstep, run_lockstep_shared,
};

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
}

/// The DoF source of the adaptive options (4, 5) in an episode.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptiveSource {
    /// The scene's models, run inline.
    Models(SceneModelPaths),
    /// An [`crate::OracleSource`]: the user's own intention as the first DoF (the bound).
    Oracle,
}

impl AdaptiveSource {
    /// `oracle`, or a model setting (`cnn`, `mlp`, a name or a folder) under `models_dir`.
    pub fn from_setting(setting: &str, models_dir: &std::path::Path) -> Self {
        match setting {
            "oracle" => Self::Oracle,
            model => Self::Models(SceneModelPaths::from_setting(model, models_dir)),
        }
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
    /// The episode's frames as reference CSV rows (the poses each step began from and
    /// the command it applied, from the second step on), when [`RunSettings`] records
    /// them; empty otherwise. Not a column of the results table.
    #[serde(skip)]
    pub frames: Vec<[f32; 12]>,
}

/// Runs one episode alone in its own app (loading its models).
pub fn run_episode(spec: &EpisodeSpec) -> EpisodeResult {
    let (mut results, _) = run_lockstep(
        std::slice::from_ref(spec),
        1,
        &ModelLibrary::default(),
        &|_| {},
    );
    results.pop().expect("one spec gives one result")
}

/// The fewest episodes an app on one of several threads may run at once (unless
/// `--batch` asks for fewer).
const MIN_SHARED_BATCH: usize = 16;

/// How [`run_episodes`] spreads its work.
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

/// Runs `specs` on worker threads: the episodes that share an app (option, completion,
/// source) are stepped in lockstep, `settings.batch` episodes at a time, in one app per
/// thread that claims the next waiting episode as a scene finishes; models are loaded
/// once into `models`.
/// `on_done` is called as each episode ends. Results come in the order of `specs`, the
/// same whatever the thread count and batch size.
pub fn run_episodes(
    specs: &[EpisodeSpec],
    settings: RunSettings,
    models: &ModelLibrary,
    on_done: &(dyn Fn(&EpisodeResult) + Sync),
) -> Result<(Vec<EpisodeResult>, LockstepStatistics), rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads)
        .build()?;
    let threads = pool.current_num_threads().max(1);
    let mut groups: Vec<(AppKey, Vec<usize>)> = Vec::new();
    for (index, spec) in specs.iter().enumerate() {
        let key = AppKey::of(spec);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(index),
            None => groups.push((key, vec![index])),
        }
    }
    // Per group: its members, their specs, the queue of the next unclaimed one and the
    // settings of its apps. On several threads an app takes at most a quarter of a
    // thread's share at once (but not under 16, whose updates and batched passes cost
    // little more per scene than 64's), so that the episodes still waiting near the end
    // go to whichever thread is free.
    let groups: Vec<(Vec<usize>, Vec<EpisodeSpec>, AtomicUsize, RunSettings)> = groups
        .into_iter()
        .map(|(_, members)| {
            let group_specs = members.iter().map(|&i| specs[i].clone()).collect();
            let batch = match threads {
                1 => settings.batch,
                _ => settings
                    .batch
                    .min(members.len().div_ceil(4 * threads).max(MIN_SHARED_BATCH)),
            };
            let app_settings = RunSettings { batch, ..settings };
            (members, group_specs, AtomicUsize::new(0), app_settings)
        })
        .collect();
    let outcome = Mutex::new((
        vec![None; specs.len()],
        LockstepStatistics {
            threads,
            ..LockstepStatistics::default()
        },
    ));
    // Each worker goes through the groups in order with one app per group, claiming the
    // group's episodes one at a time as its scenes finish, so no worker idles while
    // another still has episodes waiting.
    pool.scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|_| {
                for (members, group_specs, queue, app_settings) in &groups {
                    let (finished, slice_stats) =
                        run_lockstep_shared(group_specs, queue, *app_settings, models, on_done);
                    let mut outcome = outcome.lock().unwrap_or_else(PoisonError::into_inner);
                    outcome.1 = outcome.1.combined(slice_stats);
                    for (index, result) in finished {
                        outcome.0[members[index]] = Some(result);
                    }
                }
            });
        }
    });
    let (results, stats): (Vec<Option<EpisodeResult>>, _) =
        outcome.into_inner().unwrap_or_else(PoisonError::into_inner);
    Ok((results.into_iter().flatten().collect(), stats))
}
