//! `adof --version`: the crate version and a hash of each shipped model folder, so that a
//! figure in a report can be tied to the models that made it.

use std::path::Path;

/// The files of a model folder the hash covers, in this order (spec, weights, card).
pub const HASHED_FILES: [&str; 3] = ["model.json", "weights.bpk", "card.json"];

/// The version text: `adof VERSION`, then one line per model folder under `models_dir`
/// (sorted by name) with the first 16 hex digits of the BLAKE3 hash over its
/// [`HASHED_FILES`] (each file's name, length and bytes; a missing file counts as empty).
pub fn long_version(models_dir: &Path) -> String {
    let mut text = env!("CARGO_PKG_VERSION").to_string();
    let mut folders: Vec<_> = std::fs::read_dir(models_dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.join(HASHED_FILES[0]).is_file())
        .collect();
    folders.sort();
    if folders.is_empty() {
        text.push_str(&format!("\nno models under {}", models_dir.display()));
    } else {
        text.push_str(&format!("\nmodels under {}:", models_dir.display()));
    }
    for folder in folders {
        let name = folder.file_name().unwrap_or_default().to_string_lossy();
        text.push_str(&format!("\n  {name:<12} {}", model_hash(&folder)));
    }
    text
}

/// The first 16 hex digits of the BLAKE3 hash over the folder's [`HASHED_FILES`].
pub fn model_hash(folder: &Path) -> String {
    let mut hasher = blake3::Hasher::new();
    for name in HASHED_FILES {
        let bytes = std::fs::read(folder.join(name)).unwrap_or_default();
        hasher.update(name.as_bytes());
        hasher.update(&(bytes.len() as u64).to_le_bytes());
        hasher.update(&bytes);
    }
    hasher.finalize().to_hex()[..16].to_string()
}
