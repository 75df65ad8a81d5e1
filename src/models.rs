//! Where the application finds models: asset folders, then built-in copies.
//!
//! Where the application finds models: the folders of a user's assets path (`--assets`,
//! `ADOF_ASSETS`), the checkout's or the executable's `assets`, and the six shipped models
//! built into the binary, so that every command runs from any folder; `adof models`
//! lists what is on offer and from where.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use adof_learn::inference::{CARD_FILE, SPEC_FILE, WEIGHTS_FILE};
use adof_learn::{BuiltInModel, ModelCatalog, ModelLocation};
use serde::Serialize;

use crate::error::AppResult;

/// The shipped model `name`'s files under `assets/models`, built in.
macro_rules! built_in_model {
    ($name:literal) => {
        BuiltInModel {
            name: $name,
            files: &[
                (
                    SPEC_FILE,
                    include_bytes!(concat!("../assets/models/", $name, "/model.json")),
                ),
                (
                    WEIGHTS_FILE,
                    include_bytes!(concat!("../assets/models/", $name, "/weights.bpk")),
                ),
                (
                    CARD_FILE,
                    include_bytes!(concat!("../assets/models/", $name, "/card.json")),
                ),
            ],
        }
    };
}

/// The shipped models, built into the binary (about 5 MB).
pub static BUILT_IN_MODELS: [BuiltInModel; 6] = [
    built_in_model!("spikes-balanced"),
    built_in_model!("spikes-cnn"),
    built_in_model!("spikes-mlp"),
    built_in_model!("square-balanced"),
    built_in_model!("square-cnn"),
    built_in_model!("square-mlp"),
];

/// The environment variable naming a user's assets folder (models under `models/NAME`).
pub const ASSETS_VARIABLE: &str = "ADOF_ASSETS";

/// The `--assets` folder of this run, once set.
static ASSETS_OPTION: OnceLock<PathBuf> = OnceLock::new();

/// Sets the run's `--assets` folder (first call wins), searched before all others.
pub fn set_assets_option(dir: PathBuf) {
    let _ = ASSETS_OPTION.set(dir);
}

/// The assets folders searched for `models/NAME`, first first: `--assets`, then
/// `ADOF_ASSETS`, then `$CARGO_MANIFEST_DIR/assets` (under cargo), `assets` beside the
/// executable and `./assets`, those that exist.
pub fn asset_folders() -> Vec<PathBuf> {
    let mut folders: Vec<PathBuf> = ASSETS_OPTION.get().cloned().into_iter().collect();
    folders.extend(std::env::var_os(ASSETS_VARIABLE).map(PathBuf::from));
    folders
        .extend(std::env::var_os("CARGO_MANIFEST_DIR").map(|dir| Path::new(&dir).join("assets")));
    folders.extend(
        std::env::current_exe()
            .ok()
            .and_then(|exe| exe.parent().map(|dir| dir.join("assets"))),
    );
    folders.push(PathBuf::from("assets"));
    // The checkout's folder is often also `./assets`: each folder once, first place kept.
    let mut seen = Vec::new();
    folders.retain(|folder| match folder.canonicalize() {
        Ok(real) if folder.is_dir() && !seen.contains(&real) => {
            seen.push(real);
            true
        }
        _ => false,
    });
    folders
}

/// The models `--model NAME` can name: `models/NAME` in each of [`asset_folders`], then
/// the built-in models.
pub fn catalog() -> ModelCatalog {
    ModelCatalog {
        folders: asset_folders()
            .into_iter()
            .map(|folder| folder.join("models"))
            .collect(),
        built_in: &BUILT_IN_MODELS,
    }
}

/// Options of `adof models`.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelsOptions {
    /// Print one JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write this model's files (as `--model NAME` finds them) to the folder `--out`
    /// instead of listing, e.g. to start training from a built-in model.
    #[arg(long, value_name = "NAME", requires = "out")]
    pub export: Option<String>,
    /// The folder `--export` writes (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// One line of `adof models`.
#[derive(Debug, Clone, Serialize)]
pub struct ModelListing {
    /// The model's name (`--model NAME`).
    pub name: String,
    /// Where it is taken from: a folder, or `built-in NAME`.
    pub location: String,
    /// The first 16 hex digits of the BLAKE3 hash of its files
    /// ([`adof_learn::ModelLocation::content_hash`]).
    pub hash: String,
    /// Copies of that name it hides.
    pub hidden: Vec<String>,
}

/// What `adof models` lists.
pub fn model_listing() -> Vec<ModelListing> {
    catalog()
        .entries()
        .into_iter()
        .map(|entry| ModelListing {
            hash: entry.location.content_hash(),
            name: entry.name,
            location: entry.location.to_string(),
            hidden: entry.hidden.iter().map(ModelLocation::to_string).collect(),
        })
        .collect()
}

/// `adof models`: every model by name, where it is taken from, its hash and the copies it
/// hides.
pub fn run_models(options: &ModelsOptions) -> AppResult<()> {
    if let (Some(name), Some(out)) = (&options.export, &options.out) {
        return export_model(name, out);
    }
    let listing = model_listing();
    if options.json {
        return crate::print_json(&listing);
    }
    println!(
        "searched: --assets, {ASSETS_VARIABLE}, the checkout's or the executable's assets, ./assets, then the built-in models"
    );
    for model in &listing {
        println!("{:<12} {}  {}", model.name, model.hash, model.location);
        for hidden in &model.hidden {
            println!("{:<12} {:<16}  (hides {hidden})", "", "");
        }
    }
    Ok(())
}

/// Writes the files of the model `name` (model.json, weights.bpk, card.json where it has
/// one) into `out`.
pub fn export_model(name: &str, out: &Path) -> AppResult<()> {
    let location = catalog().resolve(name);
    adof_data::files::create_folder(out)?;
    for file in adof_learn::inference::HASHED_FILES {
        if file == CARD_FILE && !location.has(file) {
            continue;
        }
        let bytes = location.read(file)?;
        let path = out.join(file);
        adof_data::files::write_atomically(&path, &bytes)?;
    }
    println!("{location} written to {}", out.display());
    Ok(())
}
