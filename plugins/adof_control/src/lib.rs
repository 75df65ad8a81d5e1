#![doc = include_str!("../README.md")]

mod control;
mod source;

use std::marker::PhantomData;

use bevy::ecs::component::Mutable;
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

pub use control::{DofControl, DofInput, ProposedDofs};
pub use source::DofSource;

/// What a host needs to put DoF control on its robot.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        DofControl, DofControlPlugin, DofControlSystems, DofInput, DofSource, ProposedDofs,
        RobotCommand,
    };
}

/// The host's command component, which receives v = D u (n values, in the robot's own
/// units per second) once a fixed step.
pub trait RobotCommand: Component<Mutability = Mutable> {
    /// Takes this step's command (zero when the input is zero).
    fn set_command(&mut self, command: &[f64]);
}

/// Ordering of the plugin's work in its schedule (`FixedUpdate` unless the host chose
/// another).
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
    /// The schedule the control runs in, once per step of the robot (default
    /// `FixedUpdate`).
    pub schedule: Interned<dyn ScheduleLabel>,
    command: PhantomData<fn() -> C>,
}

impl<C: RobotCommand> DofControlPlugin<C> {
    /// The control in `schedule` (the host's own fixed loop, say).
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
            command: PhantomData,
        }
    }
}

impl<C: RobotCommand> Default for DofControlPlugin<C> {
    fn default() -> Self {
        Self::new(FixedUpdate)
    }
}

impl<C: RobotCommand> Plugin for DofControlPlugin<C> {
    fn build(&self, app: &mut App) {
        app.register_type::<DofInput>()
            .register_type::<ProposedDofs>()
            .register_type::<DofControl>()
            .configure_sets(
                self.schedule,
                (DofControlSystems::Input, DofControlSystems::Decide).chain(),
            )
            .add_systems(self.schedule, decide::<C>.in_set(DofControlSystems::Decide));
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
