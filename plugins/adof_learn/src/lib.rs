#![doc = include_str!("../README.md")]

pub mod card;
pub mod compiled;
pub mod data;
mod encoded_input;
pub mod encoding_cache;
pub mod error;
mod folder;
pub mod inference;
pub mod location;
pub mod metrics;
pub mod model;
pub mod observation;
pub mod order;
mod prediction;
pub mod scoring;
pub mod training;

pub use card::{ModelCard, NewPersonFigures, PersonFigures, weights_blake3};
pub use compiled::{CompiledNet, NetInput};
pub use data::{DataSplit, Example, InputEncoder, SplitOptions};
pub use encoding_cache::{EncodingStatistics, encoding_statistics};
pub use error::{CardError, CompileError, ModelError, ScoreError, SpecError, TrainingError};
pub use inference::{ModelInput, ModelSpec, TrainedModel, parse_spec};
pub use location::{BuiltInModel, CatalogEntry, ModelCatalog, ModelLocation};
pub use metrics::{BaselineCovariances, ScoreSum, Scores};
pub use model::{CovarianceNet, InputKind, ModelConfig};
pub use order::{OrderFlips, order_flips};
pub use scoring::{SCORE_WEIGHTING, TrainingRun, score_rows};
pub use training::{
    EpochRecord, MemberRun, StopReason, TrainingConfig, TrainingObserver, TrainingOutcome, train,
};

/// The types most users of the models need.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        CompiledNet, ModelCatalog, ModelLocation, ModelSpec, Scores, TrainedModel, TrainingConfig,
    };
}
