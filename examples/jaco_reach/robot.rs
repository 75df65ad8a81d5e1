//! A 7-DoF Jaco end effector with a target, driven by adof_control.
//!
//! A 7-DoF robot for the DoF control layer: a kinematic end effector of a Kinova Jaco
//! (x, y, z, roll, pitch, yaw, fingers, the order of `adof_core::cardinal::KINOVA_JACO_DOFS`)
//! with a target pose to reach, driven by [`adof_control`] on a 3-axis joystick, either
//! by the Jaco's three cardinal modes or adaptively, with an oracle [`DofSource`] whose
//! first DoF points at the target. Shared by the `jaco_reach` example and its test.

use adof_control::{
    DofControl, DofControlPlugin, DofControlSystems, DofSource, ProposedDofs, RobotCommand,
};
use adof_core::cardinal::{KINOVA_JACO_DOFS, KINOVA_JACO_JOYSTICK_AXES, kinova_jaco_modes};
use adof_core::{CompleteDofSet, Covariance, DVector, SelectorConfig, SignRule};
use bevy::prelude::*;

/// The robot's DoFs n.
pub const JACO_DOFS: usize = KINOVA_JACO_DOFS.len();

/// Full speed per DoF: m/s for x, y, z; rad/s for the rotations; closure per second for
/// the fingers.
pub const FULL_SPEED: [f64; JACO_DOFS] = [0.2, 0.2, 0.2, 1.0, 1.0, 1.0, 1.0];

/// The end effector's pose and finger closure, in the order of the DoFs.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default)]
#[require(EffectorVelocity)]
pub struct Effector(pub [f64; JACO_DOFS]);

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

/// The robot at `start` with `target`, driven by `scheme`; kinematics and the oracle in
/// `FixedUpdate`.
pub struct JacoPlugin {
    /// The control scheme.
    pub scheme: Scheme,
    /// The start pose.
    pub start: [f64; JACO_DOFS],
    /// The pose to reach.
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
        let (start, target) = (self.start, self.target);
        app.add_plugins(DofControlPlugin::<EffectorVelocity>::default())
            .add_systems(Startup, move |mut commands: Commands| {
                commands.spawn((
                    control.clone(),
                    Effector(start),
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

/// A headless app of the robot (`MinimalPlugins`, `step_hz` fixed steps a second, one per
/// `app.update()`), finished, before its first update.
pub fn jaco_app(plugin: JacoPlugin, step_hz: f64) -> App {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins)
        .insert_resource(Time::<Fixed>::from_hz(step_hz))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
        .add_plugins(plugin);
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
    Covariance::along(left.as_slice(), adof_users::ORACLE_EPS)
        .map(|c| c.dof_set(SignRule::default(), None))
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

/// Kinematic motion: the pose advances by the command times full speed.
fn move_effector(time: Res<Time>, mut robots: Query<(&mut Effector, &EffectorVelocity)>) {
    let dt = f64::from(time.delta_secs());
    for (mut effector, velocity) in &mut robots {
        for ((pose, command), speed) in effector.0.iter_mut().zip(velocity.0).zip(FULL_SPEED) {
            *pose += command * speed * dt;
        }
        effector.0[6] = effector.0[6].clamp(0.0, 1.0);
    }
}
