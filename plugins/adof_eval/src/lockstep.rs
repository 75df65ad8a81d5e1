//! Many episodes stepped together in one headless app, each in its own scene.
//!
//! The batch runner: many episodes stepped in lockstep inside one headless app, each in
//! its own scene (its own rapier context) with its own user, controller and seed, the
//! adaptive options' model answering all scenes of a step in one batched forward pass.
//! A finished episode's scene is despawned and the next episode gets a fresh one, so
//! every episode goes through the same steps as alone in its own app: its result does
//! not depend on the batch it ran in, on the thread count or on the other episodes.

use std::sync::atomic::{AtomicUsize, Ordering};

use adof_core::UpdatePolicy;
use adof_gripper::{ControlOption, ControlPlugin, ControlSettings};
use adof_sim::Spikes;
use adof_sim::headless::headless_app;
use adof_sim::{Completion, SceneEntities, SimPlugin, SimScene};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

use crate::episode::{AdaptiveSource, EpisodeResult, EpisodeSource, EpisodeSpec, RunSettings};
use crate::library::{InferenceStatistics, ModelLibrary};
use crate::tracker::EpisodeTracker;
use adof_users::{OracleSource, SimulatedUser, SimulatedUserPlugin};

/// What the episodes of one app share: everything but the seed and the user.
#[derive(Debug, Clone, PartialEq)]
pub struct AppKey {
    /// The control option.
    pub option: ControlOption,
    /// What completes a run.
    pub completion: Completion,
    /// The adaptive options' DoF source.
    pub source: AdaptiveSource,
    /// How new DoFs are taken in.
    pub update_policy: UpdatePolicy,
}

impl AppKey {
    /// The key of `spec`.
    pub fn of(spec: &EpisodeSpec) -> Self {
        Self {
            option: spec.option,
            completion: spec.completion,
            source: spec.source.clone(),
            update_policy: spec.update_policy,
        }
    }
}

/// Figures of one lockstep run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LockstepStatistics {
    /// Scene (physics) steps simulated, summed over episodes.
    pub scene_steps: u64,
    /// Worker threads the episodes ran on (set by [`crate::run_episodes`]).
    pub threads: usize,
    /// The batched model requests.
    pub inference: InferenceStatistics,
}

impl LockstepStatistics {
    /// The sum of two runs' figures (the largest batch and thread count are the larger).
    pub fn combined(self, other: Self) -> Self {
        Self {
            scene_steps: self.scene_steps + other.scene_steps,
            threads: self.threads.max(other.threads),
            inference: self.inference.combined(other.inference),
        }
    }
}

/// One episode while it runs.
struct Running {
    /// Its index in the specs.
    index: usize,
    /// What it runs.
    spec: EpisodeSpec,
    scene: Entity,
    parts: SceneEntities,
    /// Steps before it counts as failed.
    limit: u64,
    tracker: EpisodeTracker,
}

/// The headless app of `key`'s episodes: no scenes until the runner spawns them; for the
/// adaptive options on models, the library's models in batched mode.
#[cfg_attr(not(feature = "models"), allow(unused_variables))]
fn lockstep_app(key: &AppKey, models: &ModelLibrary) -> App {
    let settings = ControlSettings {
        option: key.option,
        policy: key.update_policy,
        ..default()
    };
    let scene_plugins = (
        SimPlugin {
            startup_scenes: 0,
            completion: key.completion,
            ..SimPlugin::original_rate()
        },
        ControlPlugin::headless(settings),
        SimulatedUserPlugin,
    );
    match (key.option.is_adaptive(), &key.source) {
        #[cfg(feature = "models")]
        (true, AdaptiveSource::Models(paths)) => {
            headless_app((scene_plugins, models.batched_plugin(paths)), 1)
        }
        _ => headless_app(scene_plugins, 1),
    }
}

/// Runs `specs`, which share one [`AppKey`] (the first spec's; the others must match),
/// in one app with up to `batch` episodes at a time, in order; `on_done` is called as
/// each finishes. Results come in the order of `specs`.
pub fn run_lockstep(
    specs: &[EpisodeSpec],
    batch: usize,
    models: &ModelLibrary,
    on_done: &(dyn Fn(&EpisodeResult) + Sync),
) -> (Vec<EpisodeResult>, LockstepStatistics) {
    let settings = RunSettings {
        batch,
        ..RunSettings::default()
    };
    let members: Vec<usize> = (0..specs.len()).collect();
    let (mut finished, stats) = run_lockstep_shared(
        (&specs, &members),
        &AtomicUsize::new(0),
        settings,
        models,
        (on_done, true),
    );
    finished.sort_by_key(|(index, _)| *index);
    (
        finished.into_iter().map(|(_, result)| result).collect(),
        stats,
    )
}

/// [`run_lockstep`] on the episodes of `specs` that this app claims from `queue` (the
/// index of the next unclaimed spec, shared with other apps on other threads): a scene
/// that finishes makes room for the next unclaimed episode, so apps on several threads
/// share the work to its last episode. Returns the claimed episodes' `(index, result)`
/// in the order they finished; builds no app when nothing is left to claim. `settings`:
/// its batch and whether to record frames (its thread count is not read).
pub(crate) fn run_lockstep_shared(
    (source, members): (&dyn EpisodeSource, &[usize]),
    queue: &AtomicUsize,
    settings: RunSettings,
    models: &ModelLibrary,
    (on_done, keep): (&(dyn Fn(&EpisodeResult) + Sync), bool),
) -> (Vec<(usize, EpisodeResult)>, LockstepStatistics) {
    let Some(&first) = members.first() else {
        return (Vec::new(), LockstepStatistics::default());
    };
    if queue.load(Ordering::Relaxed) >= members.len() {
        return (Vec::new(), LockstepStatistics::default());
    }
    let key = AppKey::of(&source.spec(first));
    let mut app = lockstep_app(&key, models);
    let step_s = app
        .world()
        .resource::<Time<Fixed>>()
        .timestep()
        .as_secs_f64();
    let mut finished: Vec<(usize, EpisodeResult)> = Vec::new();
    let claim = || {
        let index = queue.fetch_add(1, Ordering::Relaxed);
        let spec = members.get(index).map(|&member| source.spec(member))?;
        assert!(
            AppKey::of(&spec) == key,
            "run_lockstep: every spec must share option, completion and source"
        );
        Some((index, spec))
    };
    let mut running: Vec<Running> = Vec::new();
    let mut stats = LockstepStatistics::default();
    let finish = |app: &mut App, mut episode: Running, finished: &mut Vec<(usize, _)>| {
        let result = episode
            .tracker
            .result(&episode.spec, app.world(), episode.parts.gripper);
        on_done(&result);
        if keep {
            finished.push((episode.index, result));
        }
        app.world_mut().entity_mut(episode.scene).despawn();
    };
    loop {
        let mut new = Vec::new();
        while running.len() + new.len() < settings.batch.max(1) {
            let Some((index, spec)) = claim() else {
                break;
            };
            let scene = app
                .world_mut()
                .spawn((SimScene { seed: spec.seed }, Spikes(spec.spikes)))
                .id();
            new.push((index, spec, scene));
        }
        if !new.is_empty() {
            // New scenes get one update without a fixed step before their reset, as alone
            // in a new app (whose first update runs no fixed step); the running ones are
            // untouched by it (nothing of theirs runs outside the fixed step).
            app.insert_resource(TimeUpdateStrategy::FixedTimesteps(0));
            app.update();
            app.insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
        }
        for (index, spec, scene) in new {
            let episode = Running {
                index,
                scene,
                parts: set_up(&mut app, scene, &spec),
                limit: (spec.time_limit_s / step_s).ceil() as u64,
                spec,
                tracker: EpisodeTracker::new(settings.record_frames),
            };
            if episode.limit == 0 {
                finish(&mut app, episode, &mut finished);
            } else {
                running.push(episode);
            }
        }
        if running.is_empty() {
            break;
        }
        app.update();
        stats.scene_steps += running.len() as u64;
        let mut still_running = Vec::with_capacity(running.len());
        for mut episode in running {
            let done = episode
                .tracker
                .after_step(app.world(), episode.scene, &episode.parts);
            if done || episode.tracker.steps >= episode.limit {
                finish(&mut app, episode, &mut finished);
            } else {
                still_running.push(episode);
            }
        }
        running = still_running;
    }
    stats.inference = InferenceStatistics::of(app.world());
    (finished, stats)
}

/// After a new scene's first update: its layout ([`EpisodeSpec::layout`]), the user on its gripper
/// and, for the oracle, the user's intention as DoF source.
fn set_up(app: &mut App, scene: Entity, spec: &EpisodeSpec) -> SceneEntities {
    let parts = *app
        .world()
        .get::<SceneEntities>(scene)
        .expect("a scene is populated when it is spawned");
    let layout = spec.layout();
    app.world_mut().trigger(adof_sim::ResetScene {
        entity: scene,
        layout,
    });
    if let (true, Some(person)) = (spec.persons_task, &spec.person) {
        let radius = app.world().resource::<adof_sim::DeliveryRadius>().0;
        let delivered = layout
            .boxes
            .map(|b| b.position.distance(layout.goal) <= radius);
        if let Some(mut progress) = app.world_mut().get_mut::<adof_sim::TaskProgress>(scene) {
            *progress = adof_sim::TaskProgress::asking_for(person.intent.task_boxes(delivered));
        }
    }
    let mut user = SimulatedUser::new(spec.user.clone(), spec.seed);
    match (&spec.learned_intent, &spec.person) {
        (Some(learned), _) => user = user.with_learned_intent(learned.clone()),
        (None, Some(person)) => user = user.following(person.intent.clone()),
        (None, None) => {}
    }
    let intention = user.shared_intention();
    let mut gripper = app.world_mut().entity_mut(parts.gripper);
    gripper.insert(user);
    if spec.option.is_adaptive() {
        let oracle = match spec.source {
            AdaptiveSource::Oracle => Some(OracleSource::new(intention)),
            AdaptiveSource::CardinalOracle => Some(OracleSource::cardinal(intention)),
            #[cfg(feature = "models")]
            AdaptiveSource::Models(_) => None,
        };
        if let Some(oracle) = oracle {
            gripper.insert(adof_gripper::DofSourceSlot(Box::new(oracle)));
        }
    }
    parts
}
