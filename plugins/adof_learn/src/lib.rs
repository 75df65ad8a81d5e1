//! Learning the DoFs: gripper-centric observations (CPU rasterizer) and polar features,
//! covariance networks in burn (CNN and MLP), their training loop, model folders with
//! cards, inference and the scores L, C1, C2.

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
mod prediction;
pub mod scoring;
pub mod training;

pub use card::ModelCard;
pub use compiled::{CompiledNet, NetInput};
pub use data::{DataSplit, Example, InputEncoder, SplitOptions};
pub use encoding_cache::{EncodingStatistics, encoding_statistics};
pub use error::{CardError, CompileError, ModelError, ScoreError, SpecError, TrainingError};
pub use inference::{ModelInput, ModelSpec, TrainedModel, parse_spec};
pub use location::{BuiltInModel, CatalogEntry, ModelCatalog, ModelLocation};
pub use metrics::{BaselineCovariances, ScoreSum, Scores};
pub use model::{CovarianceNet, InputKind, ModelConfig};
pub use scoring::{SCORE_WEIGHTING, TrainingRun, score_rows};
pub use training::{
    EpochRecord, MemberRun, StopReason, TrainingConfig, TrainingObserver, TrainingOutcome, train,
};
