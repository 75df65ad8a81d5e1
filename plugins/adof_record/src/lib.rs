#![doc = include_str!("../README.md")]

pub mod log;
mod recorder;
pub mod recovery;
mod replay;
pub mod sink;
mod systems;

use std::path::PathBuf;
use std::time::Duration;

use adof_gripper::ControlSystems;
use adof_sim::SimSystems;
use bevy::prelude::*;

pub use log::{RecordedRun, RecordedSession, parse_log, read_log};
pub use recorder::{HostSettings, Recorder, RecordingRequest, utc_stamp};
pub use replay::{
    ReplayPlugin, ReplayReport, ReplaySystems, ReplayTolerance, layout_of, replay_headless,
};
pub use sink::FinishError;

/// Ordering of the recorder's systems.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RecordSystems {
    /// `PreUpdate`: [`RecordingRequest`]s start and stop sessions.
    Requests,
    /// `FixedUpdate`, after the command is decided: a row and a step line.
    Steps,
    /// `FixedUpdate`, after the scene is observed: event lines.
    Events,
    /// `Update`: writes that failed are retried.
    Retry,
}

/// Records the app's scene (one gripper) on [`RecordingRequest`]s. Needs the scene and
/// control plugins.
#[derive(Debug, Clone)]
pub struct RecordPlugin {
    /// Where sessions are written.
    pub folder: PathBuf,
    /// How often a failed write is tried again.
    pub retry_interval: Duration,
    /// A new session starts a new run in a fresh scene (so its first run starts at rest in
    /// a fresh physics world and replays exactly); off where the app starts runs itself
    /// (study mode, with `adof_sim::respawn_scene`).
    pub restart_on_start: bool,
}

impl Default for RecordPlugin {
    fn default() -> Self {
        Self {
            folder: PathBuf::from("recordings"),
            retry_interval: Duration::from_secs(1),
            restart_on_start: true,
        }
    }
}

impl Plugin for RecordPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(Recorder::new(
            self.folder.clone(),
            self.retry_interval,
            self.restart_on_start,
        ))
        .init_resource::<HostSettings>()
        .register_type::<Recorder>()
        .register_type::<HostSettings>()
        .add_message::<RecordingRequest>()
        // A session starts (and its settings apply) before the frame's devices are read.
        .configure_sets(
            PreUpdate,
            RecordSystems::Requests
                .before(ControlSystems::ReadDevices)
                .before(ControlSystems::EarlySources),
        )
        .configure_sets(
            FixedUpdate,
            (
                RecordSystems::Steps
                    .in_set(SimSystems::Input)
                    .after(ControlSystems::Decide),
                RecordSystems::Events.after(SimSystems::Observe),
            ),
        )
        .add_systems(
            PreUpdate,
            systems::handle_requests.in_set(RecordSystems::Requests),
        )
        .add_systems(
            FixedUpdate,
            (
                systems::record_step.in_set(RecordSystems::Steps),
                systems::record_events.in_set(RecordSystems::Events),
            ),
        )
        .add_systems(Update, systems::retry_writes.in_set(RecordSystems::Retry))
        .add_systems(Last, systems::finish_on_exit);
    }
}

/// What a host needs to record and replay its scene.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        RecordPlugin, RecordSystems, Recorder, RecordingRequest, ReplayPlugin, ReplayReport,
    };
}
