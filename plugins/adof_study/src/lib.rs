#![doc = include_str!("../README.md")]

mod error;
pub mod plugin;
pub mod protocol;
pub mod results;
#[cfg(feature = "window")]
pub mod screen;
pub mod simulated;

pub use error::{StudyError, StudyResult};
pub use plugin::{Study, StudyAnswer, StudyConfirm, StudyPlugin, StudyStage, StudySystems};
pub use protocol::{PlannedRun, StudyProtocol};
pub use results::{ParticipantRecord, Rating, RunResult};
pub use simulated::SimulatedParticipantPlugin;

/// What a host needs to run the study in its app.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        SimulatedParticipantPlugin, Study, StudyPlugin, StudyProtocol, StudyStage, StudySystems,
    };
}
