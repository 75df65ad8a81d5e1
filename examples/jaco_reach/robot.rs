//! A Kinova Jaco 2 arm with a target pose, driven by adof_control.
//!
//! A 7-DoF robot for the DoF control layer: the 7-joint Kinova Jaco 2 of [`adof_arm`]
//! (its kinematics from Kinova's URDF), commanded in its end effector's space (x, y, z,
//! rotations about the base's x, y, z, fingers: the order of
//! `adof_core::cardinal::KINOVA_JACO_DOFS`), each command a twist that damped least
//! squares turns into joint rates within the joints' speeds and ranges. The effector's
//! pose is read back from the joints: the tool's position and its rotation from the start
//! (a rotation vector), with the fingers' closure. Driven on a 3-axis joystick, by the
//! Jaco's three cardinal modes or adaptively, with an oracle [`DofSource`] whose first DoF
//! points at the target. Shared by the `jaco_reach` example, its test and `jaco_window`.

use std::collections::VecDeque;

use adof_arm::Chain;
use adof_arm::jaco::{HOME, j2s7s300};
use adof_arm::nalgebra::{UnitQuaternion, Vector6};
use adof_control::{
    DofControl, DofControlPlugin, DofControlSystems, DofInput, DofSource, ProposedDofs,
    RobotCommand,
};
use adof_core::cardinal::{KINOVA_JACO_DOFS, KINOVA_JACO_JOYSTICK_AXES, kinova_jaco_modes};
use adof_core::{CompleteDofSet, Covariance, DVector, ORACLE_EPS, SelectorConfig, SignRule};
use bevy::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The robot's DoFs n.
pub const JACO_DOFS: usize = KINOVA_JACO_DOFS.len();

/// Full speed per DoF: m/s for x, y, z; rad/s for the rotations; closure per second for
/// the fingers (the joints' own limits may slow a command down).
pub const FULL_SPEED: [f64; JACO_DOFS] = [0.2, 0.2, 0.2, 1.0, 1.0, 1.0, 1.0];

/// Damping of the least-squares joint rates (a singular pose slows instead of blowing up).
pub const DAMPING: f64 = 0.02;

/// The end effector's pose and finger closure, in the order of the DoFs, read back from
/// the arm's joints.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default)]
#[require(EffectorVelocity)]
pub struct Effector(pub [f64; JACO_DOFS]);

/// The arm: its kinematic chain, joint angles, and the tool's start orientation (the
/// effector's rotation is read from it).
#[derive(Component, Debug, Clone)]
pub struct Arm {
    /// The Jaco 2's joints.
    pub chain: Chain,
    /// The joint angles, rad.
    pub q: Vec<f64>,
    /// The tool's orientation at the start.
    pub start_rotation: UnitQuaternion<f64>,
}

impl Arm {
    /// The Jaco 2 in Kinova's home pose.
    pub fn at_home() -> Self {
        let chain = j2s7s300();
        let start_rotation = chain.forward(&HOME).rotation;
        Self {
            chain,
            q: HOME.to_vec(),
            start_rotation,
        }
    }

    /// The effector's pose coordinates with the fingers at `fingers`.
    pub fn pose(&self, fingers: f64) -> [f64; JACO_DOFS] {
        let tool = self.chain.forward(&self.q);
        let p = tool.translation.vector;
        let r = (tool.rotation * self.start_rotation.inverse()).scaled_axis();
        [p.x, p.y, p.z, r.x, r.y, r.z, fingers]
    }
}

/// The effector's pose at the arm's home, fingers open (where every run starts).
pub fn home_pose() -> [f64; JACO_DOFS] {
    Arm::at_home().pose(0.0)
}

/// The pose to reach.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct Target(pub [f64; JACO_DOFS]);

/// The command from the DoF control: a share of [`FULL_SPEED`] per DoF, in [-1, 1].
#[derive(Component, Debug, Clone, Copy, PartialEq, Default)]
pub struct EffectorVelocity(pub [f64; JACO_DOFS]);

impl RobotCommand for EffectorVelocity {
    fn set_command(&mut self, command: &[f64]) {
        for (out, value) in self.0.iter_mut().zip(command) {
            *out = value.clamp(-1.0, 1.0);
        }
    }
}

/// How the joystick reaches the DoFs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// The Jaco's translation, wrist and finger modes, switched by the user.
    CardinalModes,
    /// The first DoFs of the oracle's complete set (the first points at the target).
    Adaptive,
}

/// The arm at its home pose with `target`, driven by `scheme`; kinematics and the oracle
/// in `FixedUpdate`.
pub struct JacoPlugin {
    /// The control scheme.
    pub scheme: Scheme,
    /// The pose to reach (in [`Effector`]'s coordinates).
    pub target: [f64; JACO_DOFS],
}

impl Plugin for JacoPlugin {
    fn build(&self, app: &mut App) {
        let control = match self.scheme {
            Scheme::CardinalModes => {
                DofControl::modes(kinova_jaco_modes()).expect("the Jaco has three modes")
            }
            Scheme::Adaptive => DofControl::adaptive(
                CompleteDofSet::identity(JACO_DOFS),
                SelectorConfig {
                    input_dofs: KINOVA_JACO_JOYSTICK_AXES,
                    idle_switch_s: None,
                    ..default()
                },
            ),
        };
        let target = self.target;
        app.add_plugins(DofControlPlugin::<EffectorVelocity>::default())
            .add_systems(Startup, move |mut commands: Commands| {
                let arm = Arm::at_home();
                commands.spawn((
                    control.clone(),
                    Effector(arm.pose(0.0)),
                    arm,
                    Target(target),
                    JacoDofSource(Box::new(TargetOracle)),
                ));
            })
            .add_systems(
                FixedUpdate,
                (
                    propose_from_source.in_set(DofControlSystems::Input),
                    move_effector.after(DofControlSystems::Decide),
                ),
            );
    }
}

/// A headless app of the robot's `plugins` (`MinimalPlugins`, `step_hz` fixed steps a
/// second, one per `app.update()`), finished, before its first update.
pub fn jaco_app<M>(plugins: impl bevy::app::Plugins<M>, step_hz: f64) -> App {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins)
        .insert_resource(Time::<Fixed>::from_hz(step_hz))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
        .add_plugins(plugins);
    app.finish();
    app.cleanup();
    app
}

/// What is left to the target in command units: seconds at full speed per DoF.
pub fn remaining(effector: &Effector, target: &Target) -> DVector<f64> {
    DVector::from_fn(JACO_DOFS, |i, _| {
        (target.0[i] - effector.0[i]) / FULL_SPEED[i]
    })
}

/// The oracle's set for what is `left`: the 2D study's oracle (`adof_users::oracle_set`) in
/// seven DoFs, its first DoF along `left`; `None` at the target.
pub fn oracle_set(left: &DVector<f64>) -> Option<CompleteDofSet> {
    Covariance::along(left.as_slice(), ORACLE_EPS).map(|c| c.dof_set(SignRule::default(), None))
}

/// What the robot's DoF source observes: what is left to the target ([`remaining`]).
pub struct ToTarget(pub DVector<f64>);

/// The oracle as a DoF source of seven DoFs: a complete set whose first DoF points from
/// the effector to the target ([`oracle_set`]).
pub struct TargetOracle;

impl DofSource<ToTarget> for TargetOracle {
    fn name(&self) -> String {
        "oracle".into()
    }

    fn poll(&mut self, left: &ToTarget) -> Option<CompleteDofSet> {
        oracle_set(&left.0)
    }
}

/// The robot's DoF source.
#[derive(Component)]
pub struct JacoDofSource(pub Box<dyn DofSource<ToTarget>>);

/// Each step the source sees what is left and its set is proposed to the DoF control.
fn propose_from_source(
    mut robots: Query<(&Effector, &Target, &mut JacoDofSource, &mut ProposedDofs)>,
) {
    for (effector, target, mut source, mut proposed) in &mut robots {
        proposed.0 = source.0.poll(&ToTarget(remaining(effector, target)));
    }
}

/// The command as a twist, the joints moved by its damped least-squares rates, the pose
/// read back; the fingers close or open at their speed.
fn move_effector(time: Res<Time>, mut robots: Query<(&mut Arm, &mut Effector, &EffectorVelocity)>) {
    let dt = f64::from(time.delta_secs());
    for (mut arm, mut effector, velocity) in &mut robots {
        let command = velocity.0;
        let twist = Vector6::from_fn(|i, _| command[i] * FULL_SPEED[i]);
        let rates = arm.chain.joint_rates(&arm.q, &twist, DAMPING);
        arm.q = arm.chain.step(&arm.q, &rates, dt);
        let fingers = (effector.0[6] + command[6] * FULL_SPEED[6] * dt).clamp(0.0, 1.0);
        effector.0 = arm.pose(fingers);
    }
}

/// Steps per second.
pub const STEP_HZ: f64 = 30.0;
/// Close enough, in seconds at full speed per DoF.
pub const TOLERANCE_S: f64 = 0.02;

/// The longest a reach may take, steps (60 s).
pub const TIME_LIMIT_STEPS: u32 = 60 * 30;

/// Runs one reach of `target` by `scheme`, the user's noise seeded `seed`: the steps taken
/// and, if the target was reached, the mode switches made.
pub fn reach(
    scheme: Scheme,
    target: [f64; 7],
    seed: u64,
    switch_pause_s: f64,
) -> (u32, Option<u64>) {
    let user = JacoUserPlugin {
        seed,
        switch_pause_s,
    };
    let mut app = jaco_app((JacoPlugin { scheme, target }, user), STEP_HZ);
    for steps in 1..=TIME_LIMIT_STEPS {
        app.update();
        let mut robots = app.world_mut().query::<(&Effector, &Target, &DofControl)>();
        let (effector, target, control) = robots.single(app.world()).expect("one robot");
        if at_target(effector, target) {
            return (steps, Some(control.mode_switches()));
        }
    }
    (TIME_LIMIT_STEPS, None)
}

/// The example's simulated user ([`Hands`]) at the joystick of every robot, in
/// `FixedUpdate`.
pub struct JacoUserPlugin {
    /// Seeds the user's noise.
    pub seed: u64,
    /// Seconds without input after each mode switch.
    pub switch_pause_s: f64,
}

impl Plugin for JacoUserPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(Hands::new(self.seed, self.switch_pause_s))
            .add_systems(FixedUpdate, simulated_user.in_set(DofControlSystems::Input));
    }
}

/// Whether the effector is at the target, within [`TOLERANCE_S`] on every DoF.
pub fn at_target(effector: &Effector, target: &Target) -> bool {
    remaining(effector, target).amax() < TOLERANCE_S
}

/// The target of seed `seed`: the pose of a joint vector near home (each joint moved by
/// up to 0.4 rad within its range, so that the arm can take it), the fingers closed.
pub fn seeded_target(seed: u64) -> [f64; JACO_DOFS] {
    let arm = Arm::at_home();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut there = arm.clone();
    for (angle, joint) in there.q.iter_mut().zip(&arm.chain.joints) {
        *angle += rng.random_range(-0.4..=0.4);
        if let Some(limits) = joint.limits {
            *angle = angle.clamp(limits.lower + 0.05, limits.upper - 0.05);
        }
    }
    there.pose(1.0)
}

/// How the example's user acts: a decision every 0.1 s, acted on 0.2 s later (a reaction
/// time), each axis with uniform noise of 5 % of full deflection, and `switch_pause_s`
/// without input after each mode switch (looking at the new mode; 0 by default).
#[derive(Resource)]
struct Hands {
    step: u32,
    /// Decisions waiting for the reaction time: due step, axes, whether to switch.
    pending: VecDeque<(u32, Vec<f32>, bool)>,
    /// No decision before this step (after a switch, or while one is on its way).
    quiet_until: u32,
    switch_pause_steps: u32,
    rng: ChaCha8Rng,
}

impl Hands {
    fn new(seed: u64, switch_pause_s: f64) -> Self {
        Self {
            step: 0,
            pending: VecDeque::new(),
            quiet_until: 0,
            switch_pause_steps: (switch_pause_s * STEP_HZ).round() as u32,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
}

/// Steps between decisions (0.1 s) and from a decision to the hands (0.2 s).
const DECIDE_STEPS: u32 = 3;
/// See [`DECIDE_STEPS`].
const REACT_STEPS: u32 = 6;
/// Uniform noise on each axis, share of full deflection.
const NOISE: f32 = 0.05;

/// Deflection per second of full-speed motion left: a person's loop gain times their delay
/// (reaction plus half a decision interval, 0.25 s) stays at 0.8, as `adof_users`'
/// `LOOP_GAIN` has it, so the user eases in without overshooting.
const EASE_PER_S: f64 = 0.8 / 0.25;

/// A user who pushes each offered axis towards the target (full deflection, eased in near
/// it); with cardinal modes it asks for the next mode when the offered DoFs have nothing
/// left to do, with adaptive DoFs it lets go and the new DoFs come; it decides every
/// 0.1 s and acts 0.2 s later ([`Hands`]).
fn simulated_user(
    mut hands: ResMut<Hands>,
    mut robots: Query<(&Effector, &Target, &DofControl, &mut DofInput)>,
) {
    let hands = &mut *hands;
    hands.step += 1;
    for (effector, target, control, mut input) in &mut robots {
        if hands.step.is_multiple_of(DECIDE_STEPS) && hands.step >= hands.quiet_until {
            let left = remaining(effector, target);
            let offered = control.offered();
            let axes: Vec<f32> = (0..control.input_dofs())
                .map(|axis| {
                    let column = offered.column(axis).unwrap_or_else(|| left.clone() * 0.0);
                    let along = column.dot(&left);
                    if along.abs() < TOLERANCE_S / 2.0 {
                        0.0
                    } else {
                        let noise = hands.rng.random_range(-NOISE..=NOISE);
                        ((along * EASE_PER_S) as f32 + noise).clamp(-1.0, 1.0)
                    }
                })
                .collect();
            // Adaptive DoFs arrive at zero input; cardinal modes are the user's to switch.
            let next = !control.is_adaptive() && axes.iter().all(|&a| a == 0.0);
            if next {
                // No other decision until the switch is made and the pause is over.
                hands.quiet_until = hands.step + REACT_STEPS + 1 + hands.switch_pause_steps;
            }
            hands
                .pending
                .push_back((hands.step + REACT_STEPS, axes, next));
        }
        input.next = false;
        input.first = false;
        while hands
            .pending
            .front()
            .is_some_and(|(due, _, _)| *due <= hands.step)
        {
            if let Some((_, axes, next)) = hands.pending.pop_front() {
                input.next = next;
                input.axes = axes;
            }
        }
    }
}
