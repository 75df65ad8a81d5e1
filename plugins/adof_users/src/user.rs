//! A simulated user: a task policy behind a person's limits.
//!
//! [`SimulatedUser`]: a task policy behind a person's limits. Every decision interval it
//! looks at the scene and forms an intention (plus noise); after its reaction time the
//! intention reaches its hands, which work the device of the control option in use:
//! following that one planned direction (`expert`, `novice`) or, for the `arrow-` presets,
//! reading the arrows ([`crate::reader`]: the input whose previewed pose makes the most
//! progress on the task phase's cost-to-go).

use std::collections::VecDeque;
use std::sync::{Arc, PoisonError};

use adof_core::DofMap;
use adof_gripper::{ControlOption, Controller, DeviceInput, DofControl};
use adof_sim::frames::Pose2;
use adof_sim::{
    Completion, GripperState, InScene, SceneClock, SceneEntities, Spikes, TaskProgress,
};
use bevy::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::device::{Tapping, operate};
use crate::field::FieldCache;
use crate::follow::{PathFollower, PathPull, blend, keep_progress, track};
use crate::learned::LearnedIntent;
use crate::navigate::to_world;
use crate::oracle::SharedIntention;
use crate::people::{Intent, PathPoint};
use crate::policy::{Phase, TaskPolicy, TaskView};
use crate::preview::CostToGo;
use crate::profile::UserProfile;
use crate::reader::{Press, read_arrows};
use crate::watch::PressWatch;

/// What a user decided: the intended motion and, for a user reading the arrows, the
/// press it chose for it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Decision {
    /// The intended gripper command (forward, sideways, rotation, grasp), with noise.
    pub intention: [f32; 4],
    /// The device input chosen from the arrows, if the user reads them (not for the
    /// gamepad, which takes the intention as it is).
    pub press: Option<Press>,
}

/// A simulated user at one gripper.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct SimulatedUser {
    profile: UserProfile,
    policy: TaskPolicy,
    rng: ChaCha8Rng,
    /// Decisions on their way to the hands: (step due, decision).
    pending: VecDeque<(u64, Decision)>,
    /// The decision the hands act on now.
    acting: Decision,
    next_decision: u64,
    /// Where the newest intention is published (for an oracle DoF source).
    shared: SharedIntention,
    /// What the arrow reader's hands have pressed since when, and whether it works.
    watch: PressWatch,
    /// The route field of the arrow reader's last goal.
    fields: FieldCache,
    /// Where along a person's path the user is ([`SimulatedUser::following`]).
    follower: Option<PathFollower>,
    /// Where the user's intent comes from when it is learned from other people
    /// ([`SimulatedUser::with_learned_intent`]).
    learned: Option<Arc<LearnedIntent>>,
    /// Steps spent off the person's path.
    off_path_steps: u64,
    /// The phase at the last decision and the step until which the hands pause after a
    /// change of phase ([`Hands::phase_pause_s`]).
    pause: (Option<Phase>, u64),
}

impl SimulatedUser {
    /// A user with `profile`, its noise drawn from `seed`.
    pub fn new(profile: UserProfile, seed: u64) -> Self {
        Self {
            policy: TaskPolicy::new(profile.policy),
            profile,
            rng: ChaCha8Rng::seed_from_u64(seed),
            pending: VecDeque::new(),
            acting: Decision::default(),
            next_decision: 0,
            shared: SharedIntention::default(),
            watch: PressWatch::default(),
            fields: FieldCache::default(),
            follower: None,
            learned: None,
            off_path_steps: 0,
            pause: (None, 0),
        }
    }

    /// Whether the hands pause at `step`: within [`Hands::phase_pause_s`] of the last
    /// change of task phase (`steps` turns seconds into steps).
    fn pauses_at(&mut self, step: u64, steps: impl Fn(f64) -> u64) -> bool {
        let pause_s = self.profile.hands.phase_pause_s;
        if pause_s <= 0.0 {
            return false;
        }
        let phase = self.policy.phase();
        if self.pause.0 != Some(phase) {
            self.pause = (Some(phase), step + steps(f64::from(pause_s)));
        }
        step < self.pause.1
    }

    /// This user following a person's run: the task policy takes the person's choices
    /// ([`TaskPolicy::with_intent`]) and, with a path weight above 0, the hands keep to
    /// the person's path.
    pub fn following(mut self, intent: Arc<Intent>) -> Self {
        self.policy = self.policy.with_intent(intent.clone());
        self.follower = Some(PathFollower::new(intent));
        self
    }

    /// This user with its intent learned from other people: with a path weight above 0
    /// the hands weigh the mean command those people gave in a state like this one
    /// ([`LearnedIntent::command`]) against the task's cost-to-go, as a user
    /// following a person weighs the person's path (the task policy keeps its own
    /// choices: no person's run is followed).
    pub fn with_learned_intent(mut self, intent: Arc<LearnedIntent>) -> Self {
        self.learned = Some(intent);
        self
    }

    /// The learned intent's command for `state`, when the user has one and a path weight
    /// above 0.
    fn learned_command(&self, state: &GripperState) -> Option<[f32; 4]> {
        let learned = self.learned.as_ref()?;
        (self.profile.path_weight > 0.0).then(|| learned.command(state))
    }

    /// Steps the user spent off the person's path it follows (0 without one).
    pub fn off_path_steps(&self) -> u64 {
        self.off_path_steps
    }

    /// Where along the person's path the user is, if it follows one.
    pub fn follower(&self) -> Option<&PathFollower> {
        self.follower.as_ref()
    }

    /// The person's pose ahead to keep to, when the user follows a path with a weight
    /// above 0 and is on it.
    fn path_ahead(
        &mut self,
        state: &GripperState,
        view: &TaskView,
        elapsed_s: f64,
    ) -> Option<PathPoint> {
        let follower = self.follower.as_mut()?;
        let boxes = state.boxes.map(|b| to_world(view.gripper, b.position));
        let ahead = follower.look(
            (view.gripper, state.fingers, boxes),
            (elapsed_s as f32, self.profile.delay_s() as f32),
        );
        ahead.filter(|_| self.profile.path_weight > 0.0)
    }

    /// A handle on the newest intention the user formed (give it to an
    /// [`crate::OracleSource`]).
    pub fn shared_intention(&self) -> SharedIntention {
        self.shared.clone()
    }

    /// The task policy (its phase).
    pub fn policy(&self) -> &TaskPolicy {
        &self.policy
    }

    /// The profile.
    pub fn profile(&self) -> &UserProfile {
        &self.profile
    }

    /// One step at `step` (the scene's clock, `step_s` seconds a step) with `option`
    /// offering `offered`: decide when due, pass decisions on after the reaction time;
    /// returns the decision acted on.
    pub fn step(
        &mut self,
        step: u64,
        step_s: f64,
        state: &GripperState,
        view: &TaskView,
        (option, offered): (ControlOption, &DofMap),
    ) -> Decision {
        let steps = |s: f64| (s / step_s).round().max(0.0) as u64;
        if step >= self.next_decision {
            let noise = self.profile.noise;
            let weight = self.profile.path_weight;
            let ahead = self.path_ahead(state, view, step as f64 * step_s);
            let learned = self.learned_command(state);
            let mut intention = self.policy.intend(state, view);
            if let Some(point) = &ahead {
                let path = track(point, view.gripper, &self.profile.policy);
                intention = blend(intention, path, weight);
            }
            if let Some(command) = learned {
                intention = keep_progress(intention, command, weight);
            }
            let noisy =
                intention.map(|v| (v + self.rng.random_range(-1.0..=1.0) * noise).clamp(-1.0, 1.0));
            let pausing = self.pauses_at(step, steps);
            let intention = if pausing {
                [0.0; 4]
            } else {
                self.profile.hands.shape(noisy)
            };
            let press =
                (self.profile.reads_arrows && option != ControlOption::Gamepad).then(|| {
                    if pausing {
                        return Press::rest();
                    }
                    let goal = self.policy.goal(state, view);
                    let goal = goal.map(|g| CostToGo {
                        pull: ahead
                            .map(|p| PathPull::towards(&p, view.gripper, weight))
                            .or(learned.map(|c| PathPull::along(c, state.fingers, weight))),
                        ..g.with_route_field(&mut self.fields)
                    });
                    goal.map_or(Press::rest(), |goal| {
                        let settle_s = self.profile.settle_s();
                        let free = self.watch.look(
                            self.acting.press.unwrap_or_default().input,
                            (self.policy.phase(), goal.cost_now(state.fingers)),
                            (step, offered),
                            steps,
                        );
                        if free.wait {
                            return Press::rest();
                        }
                        read_arrows(
                            option,
                            offered,
                            &goal,
                            state.fingers,
                            (noise, settle_s),
                            &free.futile,
                            &mut self.rng,
                        )
                    })
                });
            self.pending.push_back((
                step + steps(self.profile.reaction_s),
                Decision { intention, press },
            ));
            *self.shared.lock().unwrap_or_else(PoisonError::into_inner) = Some(intention);
            self.next_decision = step + steps(self.profile.decision_interval_s).max(1);
        }
        if self.follower.as_ref().is_some_and(|f| !f.on_path()) {
            self.off_path_steps += 1;
        }
        while self.pending.front().is_some_and(|(due, _)| *due <= step) {
            if let Some((_, decision)) = self.pending.pop_front() {
                self.acting = decision;
            }
        }
        self.acting
    }
}

/// Each step every simulated user looks, decides and works its device.
pub(crate) fn drive_users(
    time: Res<Time<Fixed>>,
    completion: Res<Completion>,
    scenes: Query<(&SceneClock, &TaskProgress, &Spikes, &SceneEntities)>,
    transforms: Query<&Transform>,
    mut users: Query<(
        &mut SimulatedUser,
        &GripperState,
        &Controller,
        &DofControl,
        &mut DeviceInput,
        &InScene,
    )>,
) {
    let step_s = time.timestep().as_secs_f64();
    for (mut user, state, controller, control, mut input, in_scene) in &mut users {
        let Ok((clock, progress, spikes, parts)) = scenes.get(in_scene.0) else {
            continue;
        };
        let finger = |i: usize| {
            transforms
                .get(parts.fingers[i])
                .map(|t| t.translation.truncate())
        };
        let finger_gap_px = match (finger(0), finger(1)) {
            (Ok(a), Ok(b)) => a.distance(b),
            _ => 0.0,
        };
        let Ok(gripper) = transforms.get(parts.gripper) else {
            continue;
        };
        let view = TaskView {
            held: progress.held,
            delivered: progress.done,
            spikes: spikes.0,
            finger_gap_px,
            gripper: Pose2::from_transform(gripper),
            completion: *completion,
        };
        let offered = control.offered();
        let decision = user.step(
            clock.steps,
            step_s,
            state,
            &view,
            (controller.option(), &offered),
        );
        let tapping = Tapping {
            step: clock.steps,
            period_steps: (user.profile.tap_period_s / step_s).round().max(1.0) as u64,
        };
        match decision.press {
            Some(press) => press.apply(tapping.pressed(press.share), &mut input),
            None => operate(
                controller.option(),
                &offered,
                decision.intention,
                tapping,
                &mut input,
            ),
        }
    }
}
