//! Running episodes alone or many on worker threads, with the same results.
//!
//! Running episodes: one alone ([`run_episode`]) or many on worker threads, in lockstep
//! batches ([`run_episodes`]); the same spec always gives the same result, on whatever
//! thread and in whatever batch.

use std::sync::atomic::AtomicUsize;
use std::sync::{Mutex, PoisonError};

use crate::episode::{EpisodeResult, EpisodeSource, EpisodeSpec, RunSettings};
use crate::library::ModelLibrary;
use crate::lockstep::{AppKey, LockstepStatistics, run_lockstep, run_lockstep_shared};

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
    let (results, stats) = run_all(&specs, settings, models, (on_done, true))?;
    Ok((results.into_iter().flatten().collect(), stats))
}

/// [`run_episodes`] keeping no result: each goes to `on_done` only (a run that writes its
/// rows as they come keeps its memory flat however many episodes it runs).
pub fn stream_episodes(
    specs: &dyn EpisodeSource,
    settings: RunSettings,
    models: &ModelLibrary,
    on_done: &(dyn Fn(&EpisodeResult) + Sync),
) -> Result<LockstepStatistics, rayon::ThreadPoolBuildError> {
    Ok(run_all(specs, settings, models, (on_done, false))?.1)
}

/// The episodes run on the worker threads, each result kept in its slot if `keep`.
fn run_all(
    specs: &dyn EpisodeSource,
    settings: RunSettings,
    models: &ModelLibrary,
    (on_done, keep): (&(dyn Fn(&EpisodeResult) + Sync), bool),
) -> Result<(Vec<Option<EpisodeResult>>, LockstepStatistics), rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads)
        .build()?;
    let threads = pool.current_num_threads().max(1);
    let mut groups: Vec<(AppKey, Vec<usize>)> = Vec::new();
    for index in 0..specs.count() {
        let key = AppKey::of(&specs.spec(index));
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(index),
            None => groups.push((key, vec![index])),
        }
    }
    // Per group: its members, the queue of the next unclaimed one and the settings of its
    // apps (each spec is made as it is claimed). On several threads an app takes at most a quarter of a
    // thread's share at once (but not under 16, whose updates and batched passes cost
    // little more per scene than 64's), so that the episodes still waiting near the end
    // go to whichever thread is free.
    let groups: Vec<(Vec<usize>, AtomicUsize, RunSettings)> = groups
        .into_iter()
        .map(|(_, members)| {
            let batch = match threads {
                1 => settings.batch,
                _ => settings
                    .batch
                    .min(members.len().div_ceil(4 * threads).max(MIN_SHARED_BATCH)),
            };
            let app_settings = RunSettings { batch, ..settings };
            (members, AtomicUsize::new(0), app_settings)
        })
        .collect();
    let outcome = Mutex::new((
        if keep {
            vec![None; specs.count()]
        } else {
            Vec::new()
        },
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
                for (members, queue, app_settings) in &groups {
                    let (finished, slice_stats) = run_lockstep_shared(
                        (specs, members),
                        queue,
                        *app_settings,
                        models,
                        (on_done, keep),
                    );
                    let mut outcome = outcome.lock().unwrap_or_else(PoisonError::into_inner);
                    outcome.1 = outcome.1.combined(slice_stats);
                    for (index, result) in finished {
                        outcome.0[members[index]] = Some(result);
                    }
                }
            });
        }
    });
    Ok(outcome.into_inner().unwrap_or_else(PoisonError::into_inner))
}
