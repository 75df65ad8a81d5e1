//! `adof --version`: the version and a hash of every model on offer.
//!
//! `adof --version`: the crate version and a hash of each model on offer (the shipped
//! ones, built in or from a folder), so that a figure in a report can be tied to the
//! models that made it.

/// The version text: `adof VERSION`, then one line per model of [`crate::models::catalog`]
/// (sorted by name) with its hash ([`adof_learn::ModelLocation::content_hash`]) and where it is
/// taken from.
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
