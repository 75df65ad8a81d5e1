//! adof_eval: simulated users for the 2D scene, so control options can be compared
//! without people.
//!
//! A [`SimulatedUser`] on a gripper runs a [`TaskPolicy`] (which box, from which side,
//! grasp, carry, release) behind a person's limits (reaction time, decision interval,
//! noise) and works only the input device of the option in use, seeing only the offered
//! DoFs ([`device`]). [`OracleSource`] offers the user's own intention as the first DoF
//! (the bound for adaptive sources). Add [`SimulatedUserPlugin`] next to the scene and control plugins
//! (headless) and insert a `SimulatedUser` on each gripper; or run seeded episodes with
//! [`run_episode`] (one, alone) and [`run_episodes`] (many, in lockstep batches on worker
//! threads, models loaded once into a [`ModelLibrary`]). Without the default `models`
//! feature neither the learned models nor burn are built: the adaptive options run on the
//! oracle.
#![warn(missing_docs)]

mod attention;
mod choice;
pub mod device;
mod episode;
pub mod field;
mod frames;
mod goal;
mod library;
mod lockstep;
pub mod navigate;
mod oracle;
pub mod policy;
pub mod preview;
pub mod reader;
mod runner;
pub mod stats;
pub mod summary;
mod user;
mod watch;

use adof_control::ControlSystems;
use bevy::prelude::*;

pub use episode::{
    AdaptiveSource, EpisodeResult, EpisodeSpec, RunSettings, TIMED_PHASES, TimedPhase,
};
pub use library::{InferenceStatistics, ModelLibrary};
pub use lockstep::{AppKey, LockstepStatistics, run_lockstep};
pub use oracle::{ORACLE_EPS, OracleSource, SharedIntention, cardinal_oracle_set, oracle_set};
pub use policy::{Phase, PolicyConfig, TaskPolicy, TaskView};
pub use runner::{run_episode, run_episodes};
pub use user::{Decision, SimulatedUser, UnknownUser, UserProfile};

/// Runs the simulated users each fixed step, where devices are read.
#[derive(Debug, Clone, Default)]
pub struct SimulatedUserPlugin;

/// `FixedUpdate`, inside `ControlSystems::DeviceInput`: the simulated users press.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SimulatedUserSystems;

impl Plugin for SimulatedUserPlugin {
    fn build(&self, app: &mut App) {
        app.configure_sets(
            FixedUpdate,
            SimulatedUserSystems.in_set(ControlSystems::DeviceInput),
        )
        .add_systems(FixedUpdate, user::drive_users.in_set(SimulatedUserSystems));
    }
}
