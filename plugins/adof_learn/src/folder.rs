//! The files of a model folder and the folder layout's version.

/// The architecture and label space of a model (`model.json`).
pub const SPEC_FILE: &str = "model.json";
/// The weights (burnpack).
pub const WEIGHTS_FILE: &str = "weights.bpk";
/// The model card (`card.json`).
pub const CARD_FILE: &str = "card.json";
/// The loss curves (PNG).
pub const PLOT_FILE: &str = "loss.png";
/// The files a model's hash covers, in this order ([`crate::ModelLocation::content_hash`]).
pub const HASHED_FILES: [&str; 3] = [SPEC_FILE, WEIGHTS_FILE, CARD_FILE];
/// Version of the model folder layout.
pub const FORMAT: u32 = 1;
