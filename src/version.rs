//! `adof --version`: the crate version and a hash of each model on offer (the shipped
//! ones, built in or from a folder), so that a figure in a report can be tied to the
//! models that made it.

use adof_learn::ModelLocation;
use adof_learn::inference::{CARD_FILE, SPEC_FILE, WEIGHTS_FILE};

/// The files of a model the hash covers, in this order (spec, weights, card).
pub const HASHED_FILES: [&str; 3] = [SPEC_FILE, WEIGHTS_FILE, CARD_FILE];

/// The version text: `adof VERSION`, then one line per model of [`crate::models::catalog`]
/// (sorted by name) with the first 16 hex digits of the BLAKE3 hash over its
/// [`HASHED_FILES`] (each file's name, length and bytes; a missing file counts as empty)
/// and where it is taken from.
pub fn long_version() -> String {
    let mut text = env!("CARGO_PKG_VERSION").to_string();
    let listing = crate::models::model_listing();
    if listing.is_empty() {
        text.push_str("\nno models");
    } else {
        text.push_str("\nmodels:");
    }
    for model in listing {
        text.push_str(&format!(
            "\n  {:<12} {}  {}",
            model.name, model.hash, model.location
        ));
    }
    text
}

/// The first 16 hex digits of the BLAKE3 hash over the model's [`HASHED_FILES`].
pub fn model_hash(location: &ModelLocation) -> String {
    let mut hasher = blake3::Hasher::new();
    for name in HASHED_FILES {
        let bytes = location.read(name).unwrap_or_default();
        hasher.update(name.as_bytes());
        hasher.update(&(bytes.len() as u64).to_le_bytes());
        hasher.update(&bytes);
    }
    hasher.finalize().to_hex()[..16].to_string()
}
