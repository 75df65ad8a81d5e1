#![doc = include_str!("../README.md")]

mod attention;
mod carry;
mod choice;
pub mod device;
pub mod field;
pub mod follow;
mod goal;
mod hands;
mod intent;
pub mod learned;
pub mod navigate;
mod nearest;
mod oracle;
pub mod people;
pub mod policy;
mod policy_config;
pub mod preview;
mod profile;
pub mod reader;
mod user;
mod watch;
pub mod way_in;

use adof_gripper::ControlSystems;
use bevy::prelude::*;

pub use hands::{Hands, PEOPLE_DEAD_ZONE};
pub use intent::PERSONS_WAY_TRIES;
pub use learned::LearnedIntent;
pub use oracle::{ORACLE_EPS, OracleSource, SharedIntention, cardinal_oracle_set, oracle_set};
pub use people::{PersonRun, person_runs};
pub use policy::{
    IN_HAND_PX, PULLS_BACK_BELOW, Phase, PolicyConfig, TURNS_ABOVE, TaskPolicy, TaskView,
    drags_the_box,
};
pub use profile::{PRIMARY_PATH_WEIGHT, UnknownUser, UserProfile};
pub use user::{Decision, SimulatedUser};

/// What a host needs to put simulated users on its grippers.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        OracleSource, Phase, PolicyConfig, SimulatedUser, SimulatedUserPlugin,
        SimulatedUserSystems, UserProfile,
    };
}

/// Runs the simulated users each fixed step, where devices are read.
#[derive(Debug, Clone, Default)]
pub struct SimulatedUserPlugin;

/// `FixedUpdate`, inside `ControlSystems::DeviceInput`: the simulated users press.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SimulatedUserSystems;

impl Plugin for SimulatedUserPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<SimulatedUser>()
            .configure_sets(
                FixedUpdate,
                SimulatedUserSystems.in_set(ControlSystems::DeviceInput),
            )
            .add_systems(FixedUpdate, user::drive_users.in_set(SimulatedUserSystems));
    }
}
