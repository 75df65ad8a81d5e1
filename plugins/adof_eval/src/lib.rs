#![doc = include_str!("../README.md")]

mod episode;
mod library;
mod lockstep;
mod recorded_frames;
mod runner;
pub mod stats;
pub mod summary;
mod tracker;

pub use episode::{
    AdaptiveSource, EpisodeResult, EpisodeSource, EpisodeSpec, RunSettings, TIMED_PHASES,
    TimedPhase,
};
pub use library::{InferenceStatistics, ModelLibrary};
pub use lockstep::{AppKey, LockstepStatistics, run_lockstep};
pub use runner::{run_episode, run_episodes, stream_episodes};

/// The runner's entry points and what they take and give.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        AdaptiveSource, EpisodeResult, EpisodeSpec, ModelLibrary, RunSettings, run_episode,
        run_episodes,
    };
}
