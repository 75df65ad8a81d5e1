//! What one episode counts as it runs, and the result it adds up to.
//!
//! [`EpisodeTracker`] counts each step of an episode: presses, path length, the first
//! delivery, time and mode switches per task phase, steps with the offered DoFs near the
//! cardinal axes, the wait for idle switches and the share of DoF input on the first DoF;
//! at the end it writes the episode's [`EpisodeResult`].

use adof_gripper::{DeviceInput, DofControl};
use adof_sim::{SceneEntities, TaskProgress};
use adof_users::SimulatedUser;
use bevy::prelude::*;

use crate::episode::{EpisodeResult, EpisodeSpec, timed_phase};
use crate::recorded_frames::FrameRecorder;

/// What an episode counts as it runs.
#[derive(Default)]
pub(crate) struct EpisodeTracker {
    pub(crate) steps: u64,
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
    /// A tracker at an episode's start, keeping its reference rows when `recording`.
    pub(crate) fn new(recording: bool) -> Self {
        Self {
            frames: recording.then(FrameRecorder::default),
            ..Self::default()
        }
    }

    /// Counts the step just taken; true when the episode is complete.
    pub(crate) fn after_step(
        &mut self,
        world: &World,
        scene: Entity,
        parts: &SceneEntities,
    ) -> bool {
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
    pub(crate) fn result(
        &mut self,
        spec: &EpisodeSpec,
        world: &World,
        gripper: Entity,
    ) -> EpisodeResult {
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
