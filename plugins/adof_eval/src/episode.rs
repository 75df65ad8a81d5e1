//! Evaluation episodes: what one runs ([`EpisodeSpec`]) and gives ([`EpisodeResult`]),
//! one alone ([`run_episode`]) or many on worker threads, in lockstep batches
//! ([`run_episodes`]); the same spec always gives the same result, on whatever thread and
//! in whatever batch.

use adof_control::ControlOption;
use adof_infer::SceneModelPaths;
use adof_sim::Completion;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::UserProfile;
use crate::lockstep::{AppKey, LockstepStatistics, ModelLibrary, run_lockstep};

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

/// How [`run_episodes`] spreads its work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSettings {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Episodes stepped together in one app (at least 1).
    pub batch: usize,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            threads: 0,
            batch: 64,
        }
    }
}

/// Runs `specs` on worker threads: the episodes that share an app (option, completion,
/// source) are split into one slice per thread, each slice stepped in lockstep in its own
/// app, `settings.batch` episodes at a time; models are loaded once into `models`.
/// `on_done` is called as each episode ends. Results come in the order of `specs`, the
/// same whatever the thread count and batch size.
pub fn run_episodes(
    specs: &[EpisodeSpec],
    settings: RunSettings,
    models: &ModelLibrary,
    on_done: &(dyn Fn(&EpisodeResult) + Sync),
) -> Result<(Vec<EpisodeResult>, LockstepStatistics), String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads)
        .build()
        .map_err(|e| format!("worker threads: {e}"))?;
    let threads = pool.current_num_threads().max(1);
    let mut groups: Vec<(AppKey, Vec<usize>)> = Vec::new();
    for (index, spec) in specs.iter().enumerate() {
        let key = AppKey::of(spec);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(index),
            None => groups.push((key, vec![index])),
        }
    }
    let slices: Vec<Vec<usize>> = groups
        .into_iter()
        .flat_map(|(_, members)| {
            let per_slice = members.len().div_ceil(threads);
            members
                .chunks(per_slice.max(1))
                .map(<[usize]>::to_vec)
                .collect::<Vec<_>>()
        })
        .collect();
    let runs: Vec<(Vec<usize>, Vec<EpisodeResult>, LockstepStatistics)> = pool.install(|| {
        slices
            .into_par_iter()
            .with_max_len(1)
            .map(|slice| {
                let slice_specs: Vec<EpisodeSpec> =
                    slice.iter().map(|&i| specs[i].clone()).collect();
                let (results, stats) = run_lockstep(&slice_specs, settings.batch, models, on_done);
                (slice, results, stats)
            })
            .collect()
    });
    let mut results: Vec<Option<EpisodeResult>> = vec![None; specs.len()];
    let mut stats = LockstepStatistics {
        threads,
        ..LockstepStatistics::default()
    };
    for (slice, slice_results, slice_stats) in runs {
        stats = stats.combined(slice_stats);
        for (index, result) in slice.into_iter().zip(slice_results) {
            results[index] = Some(result);
        }
    }
    Ok((results.into_iter().flatten().collect(), stats))
}
