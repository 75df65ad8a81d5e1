//! adof_dof_control: DoF control for any robot with n DoFs and any device with m inputs.
//!
//! The host gives an entity a [`DofControl`] (cardinal modes cycled by the user, or a
//! complete DoF set whose first m DoFs the inputs drive, as the paper's adaptive control),
//! writes the device's m values into its [`DofInput`] and, for adaptive control, new
//! complete sets into its [`ProposedDofs`] in [`DofControlSystems::Input`] (from a
//! [`DofSource`] of the host's observation, for example). Each fixed step
//! the plugin turns the input into the robot command v = D u and hands it to the host's
//! command component through [`RobotCommand`]. Zero input always gives zero motion.
#![warn(missing_docs)]

mod control;
mod source;

use std::marker::PhantomData;

use bevy::ecs::component::Mutable;
use bevy::prelude::*;

pub use control::{DofControl, DofInput, ProposedDofs};
pub use source::DofSource;

/// The host's command component, which receives v = D u (n values, in the robot's own
/// units per second) once a fixed step.
pub trait RobotCommand: Component<Mutability = Mutable> {
    /// Takes this step's command (zero when the input is zero).
    fn set_command(&mut self, command: &[f64]);
}

/// Ordering of the plugin's work in `FixedUpdate`.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DofControlSystems {
    /// Write [`DofInput`] and [`ProposedDofs`] here (devices, simulated users, sources).
    Input,
    /// Proposed sets are taken in, and the commands decided and handed to the robot.
    Decide,
}

/// The DoF control of every entity with a [`DofControl`] and a command component `C`.
/// Add it once per command type; the host orders its robot's motion after
/// [`DofControlSystems::Decide`].
pub struct DofControlPlugin<C: RobotCommand> {
    command: PhantomData<fn() -> C>,
}

impl<C: RobotCommand> Default for DofControlPlugin<C> {
    fn default() -> Self {
        Self {
            command: PhantomData,
        }
    }
}

impl<C: RobotCommand> Plugin for DofControlPlugin<C> {
    fn build(&self, app: &mut App) {
        app.register_type::<DofInput>()
            .configure_sets(
                FixedUpdate,
                (DofControlSystems::Input, DofControlSystems::Decide).chain(),
            )
            .add_systems(FixedUpdate, decide::<C>.in_set(DofControlSystems::Decide));
    }
}

/// Takes each proposed set in, then writes v = D u into the robot's command.
fn decide<C: RobotCommand>(
    time: Res<Time>,
    mut robots: Query<(&mut DofControl, &DofInput, &mut ProposedDofs, &mut C)>,
) {
    let dt_s = f64::from(time.delta_secs());
    for (mut control, input, mut proposed, mut command) in &mut robots {
        // Only a proposal there is taken out (an empty slot is not marked changed).
        if proposed.0.is_some()
            && let Some(set) = proposed.0.take()
            && let Err(error) = control.propose(set)
        {
            warn!("DoF control: proposed set refused: {error}");
        }
        let motion = control.step(input, dt_s);
        command.set_command(motion.as_slice());
    }
}
