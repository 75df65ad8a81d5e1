//! Where a model's files are, and the catalogue that finds a model by name.
//!
//! Where a model's files are (a folder on disk, or files built into the program) and the
//! catalogue that resolves a model's name to one of them: folders first, in the order
//! given, then the built-in models.

use std::borrow::Cow;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};

use crate::error::ModelError;
use crate::folder::{HASHED_FILES, SPEC_FILE};

/// A model folder's files built into a program (`include_bytes!`), e.g. the shipped
/// models, so that the program runs from any folder.
#[derive(Debug)]
pub struct BuiltInModel {
    /// The model's name (its folder's name under `assets/models`).
    pub name: &'static str,
    /// The files by name (`model.json`, `weights.bpk`, `card.json`).
    pub files: &'static [(&'static str, &'static [u8])],
}

/// Where a model's files are.
#[derive(Debug, Clone)]
pub enum ModelLocation {
    /// A model folder on disk.
    Folder(PathBuf),
    /// Files built into the program.
    BuiltIn(&'static BuiltInModel),
}

impl ModelLocation {
    /// The first 16 hex digits of the BLAKE3 hash over the model's [`HASHED_FILES`] (each
    /// file's name, length and bytes; a missing file counts as empty): the same for a
    /// folder and a built-in copy of the same files, so a figure can be tied to its model.
    pub fn content_hash(&self) -> String {
        let mut hasher = blake3::Hasher::new();
        for name in HASHED_FILES {
            let bytes = self.read(name).unwrap_or_default();
            hasher.update(name.as_bytes());
            hasher.update(&(bytes.len() as u64).to_le_bytes());
            hasher.update(&bytes);
        }
        hasher.finalize().to_hex()[..16].to_string()
    }

    /// The model's name: the folder's last component, or the built-in model's name.
    pub fn name(&self) -> String {
        match self {
            Self::Folder(path) => path.file_name().map_or_else(
                || path.display().to_string(),
                |name| name.to_string_lossy().into_owned(),
            ),
            Self::BuiltIn(model) => model.name.to_string(),
        }
    }

    /// The path that names one of its files in messages: `FOLDER/FILE`, or
    /// `(built in)/NAME/FILE`.
    pub fn file_path(&self, file: &str) -> PathBuf {
        match self {
            Self::Folder(path) => path.join(file),
            Self::BuiltIn(model) => Path::new("(built in)").join(model.name).join(file),
        }
    }

    /// Whether the model has the file.
    pub fn has(&self, file: &str) -> bool {
        match self {
            Self::Folder(path) => path.join(file).is_file(),
            Self::BuiltIn(model) => model.files.iter().any(|(name, _)| *name == file),
        }
    }

    /// The bytes of one of its files; [`ModelError::Missing`] or
    /// [`ModelError::Unreadable`] naming [`Self::file_path`].
    pub fn read(&self, file: &str) -> Result<Cow<'static, [u8]>, ModelError> {
        let path = self.file_path(file);
        match self {
            Self::Folder(_) if !path.exists() => Err(ModelError::Missing(path)),
            Self::Folder(_) => {
                std::fs::read(&path)
                    .map(Cow::Owned)
                    .map_err(|error| ModelError::Unreadable {
                        path,
                        message: error.to_string(),
                    })
            }
            Self::BuiltIn(model) => model
                .files
                .iter()
                .find(|(name, _)| *name == file)
                .map(|(_, bytes)| Cow::Borrowed(*bytes))
                .ok_or(ModelError::Missing(path)),
        }
    }

    /// One of its files as text (UTF-8).
    pub fn read_text(&self, file: &str) -> Result<String, ModelError> {
        let bytes = self.read(file)?;
        String::from_utf8(bytes.into_owned()).map_err(|error| ModelError::Unreadable {
            path: self.file_path(file),
            message: error.to_string(),
        })
    }
}

impl std::fmt::Display for ModelLocation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Folder(path) => write!(f, "{}", path.display()),
            Self::BuiltIn(model) => write!(f, "built-in {}", model.name),
        }
    }
}

/// Built-in models are the same model when their names are.
impl PartialEq for ModelLocation {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Folder(a), Self::Folder(b)) => a == b,
            (Self::BuiltIn(a), Self::BuiltIn(b)) => a.name == b.name,
            _ => false,
        }
    }
}

impl Eq for ModelLocation {}

impl Hash for ModelLocation {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Self::Folder(path) => (0u8, path).hash(state),
            Self::BuiltIn(model) => (1u8, model.name).hash(state),
        }
    }
}

/// Resolves a model's name (`--model NAME`) to its files: an existing path as given, else
/// the first of [`Self::folders`] that holds a model folder of that name, else the
/// built-in model of that name.
#[derive(Debug, Clone, Default)]
pub struct ModelCatalog {
    /// Folders of model folders, searched in this order.
    pub folders: Vec<PathBuf>,
    /// Models built into the program, used where no folder has the name.
    pub built_in: &'static [BuiltInModel],
}

/// One model a catalogue offers, and the copies it hides.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogEntry {
    /// Its name.
    pub name: String,
    /// Where `--model NAME` takes it from.
    pub location: ModelLocation,
    /// Further copies of that name, hidden by the first.
    pub hidden: Vec<ModelLocation>,
}

impl ModelCatalog {
    /// A catalogue of the model folders under one folder, without built-in models.
    pub fn folder(dir: impl Into<PathBuf>) -> Self {
        Self {
            folders: vec![dir.into()],
            built_in: &[],
        }
    }

    /// Where the model `name_or_path` is: an existing path, a model folder of that name in
    /// the first folder that has one, a built-in model, or else (so that the error names
    /// it) the folder it would be in the first folder.
    pub fn resolve(&self, name_or_path: &str) -> ModelLocation {
        let path = Path::new(name_or_path);
        if path.exists() {
            return ModelLocation::Folder(path.to_path_buf());
        }
        if let Some(entry) = self.copies(name_or_path).into_iter().next() {
            return entry;
        }
        let missing = match self.folders.first() {
            Some(folder) => folder.join(name_or_path),
            None => path.to_path_buf(),
        };
        ModelLocation::Folder(missing)
    }

    /// Every model on offer by name (sorted), with where it is taken from.
    pub fn entries(&self) -> Vec<CatalogEntry> {
        let mut names: Vec<String> = self
            .folders
            .iter()
            .flat_map(|folder| std::fs::read_dir(folder).into_iter().flatten().flatten())
            .filter(|entry| entry.path().join(SPEC_FILE).is_file())
            .map(|entry| entry.file_name().to_string_lossy().into_owned())
            .chain(self.built_in.iter().map(|model| model.name.to_string()))
            .collect();
        names.sort();
        names.dedup();
        names
            .into_iter()
            .filter_map(|name| {
                let mut copies = self.copies(&name).into_iter();
                copies.next().map(|location| CatalogEntry {
                    name,
                    location,
                    hidden: copies.collect(),
                })
            })
            .collect()
    }

    /// Every copy of the model `name`, in the order they are preferred.
    fn copies(&self, name: &str) -> Vec<ModelLocation> {
        let folders = self
            .folders
            .iter()
            .map(|folder| folder.join(name))
            .filter(|dir| dir.join(SPEC_FILE).is_file())
            .map(ModelLocation::Folder);
        let built_in = self
            .built_in
            .iter()
            .filter(|model| model.name == name)
            .map(ModelLocation::BuiltIn);
        folders.chain(built_in).collect()
    }
}
