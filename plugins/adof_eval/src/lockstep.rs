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
use adof_gripper::{ControlOption, ControlPlugin, ControlSettings, DeviceInput, DofControl};
use adof_sim::headless::headless_app;
use adof_sim::{Completion, Layout, SceneEntities, SimPlugin, SimScene};
use adof_sim::{Spikes, TaskProgress};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

use crate::episode::{
    AdaptiveSource, EpisodeResult, EpisodeSource, EpisodeSpec, RunSettings, timed_phase,
};
use crate::library::{InferenceStatistics, ModelLibrary};
use crate::recorded_frames::FrameRecorder;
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

/// What an episode counts as it runs.
#[derive(Default)]
struct EpisodeTracker {
    steps: u64,
    presses: u64,
    path_px: f64,
    was_pressed: bool,
    last: Option<Vec2>,
    first_delivery_steps: Option<u64>,
    success: bool,
    /// The episode's reference rows, when recording.
    frames: Option<FrameRecorder>,
    /// Steps the user spent in each of [`crate::TIMED_PHASES`] (the phase it acted in).
    phase_steps: [u64; 6],
    /// Mode switches made in each of [`crate::TIMED_PHASES`].
    phase_switches: [u64; 6],
    /// All mode switches up to the last step.
    switches_seen: u64,
    /// Steps on which the offered DoFs were near cardinal axes.
    cardinal_steps: u64,
    /// Steps without input since the last input or mode switch.
    idle_run: u64,
    /// Steps without input that ended in a mode switch: waiting for the idle switch.
    switch_wait_steps: u64,
    /// Steps with a DoF input (the DoF buttons or the stick), and those among them that
    /// press the first offered DoF at least as much as the second.
    dof_steps: (u64, u64),
}

/// How far from a cardinal axis an offered DoF may lie and still count as one, rad.
const NEAR_CARDINAL_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

impl EpisodeTracker {
    /// Counts the step just taken; true when the episode is complete.
    fn after_step(&mut self, world: &World, scene: Entity, parts: &SceneEntities) -> bool {
        self.steps += 1;
        if let Some(input) = world.get::<DeviceInput>(parts.gripper) {
            let pressed = input
                .cardinal_buttons
                .iter()
                .chain(&input.dof_buttons)
                .chain(&input.axes)
                .any(|&v| v != 0.0);
            self.presses += u64::from(pressed && !self.was_pressed);
            self.was_pressed = pressed;
            self.idle_run = if pressed { 0 } else { self.idle_run + 1 };
            // The DoF input: the DoF buttons, else the stick; the first DoF counts where it
            // is pressed as much as the second or more.
            let [a, b] = [0, 1].map(|k| input.dof_buttons[k].abs().max(input.axes[k].abs()));
            let any = a > 0.0 || b > 0.0;
            let first = a > 0.0 && a >= b;
            self.dof_steps.0 += u64::from(any);
            self.dof_steps.1 += u64::from(any && first);
        }
        if let Some(frames) = &mut self.frames {
            frames.after_step(world, parts);
        }
        let control = world.get::<DofControl>(parts.gripper);
        let switches = control.map_or(0, DofControl::mode_switches);
        let phase = world.get::<SimulatedUser>(parts.gripper);
        if let Some(k) = phase.and_then(|u| timed_phase(u.policy().phase())) {
            self.phase_steps[k] += 1;
            self.phase_switches[k] += switches.saturating_sub(self.switches_seen);
        }
        if switches > self.switches_seen {
            self.switch_wait_steps += self.idle_run;
            self.idle_run = 0;
        }
        self.switches_seen = switches;
        if control.is_some_and(|c| c.offered().is_near_cardinal(NEAR_CARDINAL_RAD)) {
            self.cardinal_steps += 1;
        }
        if let Some(transform) = world.get::<Transform>(parts.gripper) {
            let at = transform.translation.truncate();
            if let Some(previous) = self.last {
                self.path_px += f64::from(at.distance(previous));
            }
            self.last = Some(at);
        }
        let Some(progress) = world.get::<TaskProgress>(scene) else {
            return false;
        };
        if self.first_delivery_steps.is_none() && progress.delivered.contains(&true) {
            self.first_delivery_steps = Some(self.steps);
        }
        self.success = progress.completed_at.is_some();
        self.success
    }

    /// The episode's result (its recorded frames move into it).
    fn result(&mut self, spec: &EpisodeSpec, world: &World, gripper: Entity) -> EpisodeResult {
        let step_s = world.resource::<Time<Fixed>>().timestep().as_secs_f64();
        let control = world.get::<DofControl>(gripper);
        let (idle_s, total_s) = control.map_or((0.0, 0.0), DofControl::idle_and_total_s);
        let phase_s = self.phase_steps.map(|steps| steps as f64 * step_s);
        let switches = self.phase_switches;
        EpisodeResult {
            option: spec.option.number(),
            user: spec.user.name.clone(),
            seed: spec.seed,
            success: self.success,
            time_s: self.steps as f64 * step_s,
            first_delivery_s: self.first_delivery_steps.map(|s| s as f64 * step_s),
            mode_switches: control.map_or(0, DofControl::mode_switches),
            idle_share: if total_s > 0.0 { idle_s / total_s } else { 0.0 },
            button_presses: self.presses,
            path_length_px: self.path_px,
            frames: self.frames.take().map_or_else(Vec::new, |f| f.rows),
            final_phase: world
                .get::<SimulatedUser>(gripper)
                .map_or(String::new(), |u| format!("{:?}", u.policy().phase())),
            cardinal_dof_share: self.cardinal_steps as f64 / self.steps.max(1) as f64,
            approach_s: phase_s[0],
            enter_s: phase_s[1],
            grasp_s: phase_s[2],
            carry_s: phase_s[3],
            release_s: phase_s[4],
            back_off_s: phase_s[5],
            approach_switches: switches[0],
            enter_switches: switches[1],
            grasp_switches: switches[2],
            carry_switches: switches[3],
            release_switches: switches[4],
            back_off_switches: switches[5],
            file: spec.person.as_ref().map(|p| p.file.clone()),
            sequence: spec.person.as_ref().map(|p| p.sequence),
            off_intent_s: spec.person.as_ref().map(|_| {
                world
                    .get::<SimulatedUser>(gripper)
                    .map_or(0.0, |u| u.off_path_steps() as f64 * step_s)
            }),
            switch_wait_share: spec
                .person
                .as_ref()
                .map(|_| self.switch_wait_steps as f64 / self.steps.max(1) as f64),
            first_dof_share: spec
                .person
                .as_ref()
                .map(|_| self.dof_steps.1 as f64 / self.dof_steps.0.max(1) as f64),
        }
    }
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
                tracker: EpisodeTracker {
                    frames: settings.record_frames.then(FrameRecorder::default),
                    ..EpisodeTracker::default()
                },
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

/// After a new scene's first update: its layout from the seed (or the person's run), the user on its gripper
/// and, for the oracle, the user's intention as DoF source.
fn set_up(app: &mut App, scene: Entity, spec: &EpisodeSpec) -> SceneEntities {
    let parts = *app
        .world()
        .get::<SceneEntities>(scene)
        .expect("a scene is populated when it is spawned");
    let layout = spec
        .person
        .as_ref()
        .map_or_else(|| Layout::random(spec.seed), |p| p.layout);
    app.world_mut().trigger(adof_sim::ResetScene {
        entity: scene,
        layout,
    });
    let mut user = SimulatedUser::new(spec.user.clone(), spec.seed);
    if let Some(person) = &spec.person {
        user = user.following(person.intent.clone());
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
