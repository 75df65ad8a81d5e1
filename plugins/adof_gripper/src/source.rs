//! Where the gripper's complete DoF sets come from: cardinal, stored, learned.
//!
//! Where complete DoF sets come from: the [`DofSource`] trait, the cardinal set, and a
//! static covariance of recorded commands (a PCA of a data set's labels, computed once and
//! stored as JSON) that exercises the adaptive options until a learned model is plugged in.

use std::path::Path;

pub use adof_control::DofSource;
use adof_core::{CompleteDofSet, Covariance, DMatrix, DVector, SignRule};
use adof_data::reference_data::ReferenceRow;
use adof_sim::{GripperObservation, GripperState};
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

/// What a DoF source may look at in a step.
#[derive(Debug, Clone, Copy)]
pub struct SourceInput<'a> {
    /// The gripper-relative state after the last physics step.
    pub state: &'a GripperState,
    /// The gripper's latest observation image, where a producer writes one.
    pub observation: Option<&'a GripperObservation>,
    /// Whether a set returned by this poll is used before a newer one could replace it:
    /// the gripper is in an adaptive option, this is a fixed step's poll, and the update
    /// policy takes new sets at this step's input (by default only at zero input). A
    /// source with costly work may skip it while this is false and do it once it is true
    /// (its input has then changed since the last result, or nothing is lost); one that
    /// works in the background may work ahead, so a result is ready when the user lets go.
    pub applies_now: bool,
}

/// A provider of complete DoF sets for one gripper: a [`DofSource`] of the gripper's
/// [`SourceInput`]. Its notices are logged and sent as [`DofSourceNotice`]s.
pub type GripperDofSource = dyn for<'a> DofSource<SourceInput<'a>>;

/// A DoF source's notice for the user (shown on screen by the windowed app).
#[derive(Message, Debug, Clone, PartialEq)]
pub struct DofSourceNotice {
    /// The gripper whose source spoke.
    pub gripper: Entity,
    /// The source's name and what it said.
    pub message: String,
}

/// The DoF source of a gripper (adaptive options 4 and 5 use it).
#[derive(Component, Reflect)]
#[reflect(Component, Default, from_reflect = false)]
pub struct DofSourceSlot(#[reflect(ignore)] pub Box<GripperDofSource>);

impl Default for DofSourceSlot {
    fn default() -> Self {
        Self(Box::new(CardinalSource))
    }
}

/// The cardinal set: forward, sideways, rotation, grasp.
#[derive(Debug, Clone, Copy, Default)]
pub struct CardinalSource;

impl DofSource<SourceInput<'_>> for CardinalSource {
    fn name(&self) -> String {
        "cardinal".into()
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        None
    }
}

/// One fixed complete set, proposed once.
#[derive(Debug, Clone)]
pub struct StaticSource {
    name: String,
    set: CompleteDofSet,
    sent: bool,
}

impl StaticSource {
    /// A source that proposes `set` once, under `name`.
    pub fn new(name: impl Into<String>, set: CompleteDofSet) -> Self {
        Self {
            name: name.into(),
            set,
            sent: false,
        }
    }

    /// The set it proposes.
    pub fn set(&self) -> &CompleteDofSet {
        &self.set
    }
}

impl DofSource<SourceInput<'_>> for StaticSource {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        (!std::mem::replace(&mut self.sent, true)).then(|| self.set.clone())
    }
}

/// The covariance of the unit command vectors of the labelled rows (rows with any input),
/// plus `1e-7 I`, as the paper's covariance layer builds it. `None` with no labelled rows.
pub fn label_covariance<'a>(
    rows: impl IntoIterator<Item = &'a ReferenceRow>,
) -> Option<Covariance> {
    adof_data::dataset::label_covariance(rows, &adof_data::dataset::LabelWeighting::UNIT, 1e-7)
}

/// A stored complete DoF set (JSON), e.g. the static PCA of a data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredDofSet {
    /// Where it came from.
    pub description: String,
    /// Labelled rows it was computed from.
    pub rows: usize,
    /// The DoFs, one array of n numbers each, most important first.
    pub dofs: Vec<Vec<f64>>,
    /// One weight (eigenvalue) per DoF.
    pub eigenvalues: Vec<f64>,
}

impl StoredDofSet {
    /// The stored form of `covariance`'s DoF set.
    pub fn from_covariance(description: String, rows: usize, covariance: &Covariance) -> Self {
        let set = covariance.dof_set(SignRule::LargestComponentPositive, None);
        Self {
            description,
            rows,
            dofs: set
                .matrix()
                .column_iter()
                .map(|c| c.iter().copied().collect())
                .collect(),
            eigenvalues: set.weights().iter().copied().collect(),
        }
    }

    /// Reads and checks a stored set: `n` DoFs of `n` finite numbers, orthonormal within
    /// 1e-6, with n positive eigenvalues. Errors name the file and what is wrong.
    pub fn load(path: &Path, n: usize) -> Result<CompleteDofSet, DofSetFileError> {
        let text = adof_data::files::read_text(path)?;
        Self::parse(path, &text, n)
    }

    /// Parses and checks a stored set's `text` as [`Self::load`] does (`path` names it).
    pub fn parse(path: &Path, text: &str, n: usize) -> Result<CompleteDofSet, DofSetFileError> {
        let stored: StoredDofSet =
            serde_json::from_str(text).map_err(adof_data::JsonError::of(path))?;
        stored
            .to_set(n)
            .map_err(|problem| DofSetFileError::Invalid {
                file: path.to_path_buf(),
                problem,
            })
    }

    /// The checked complete set.
    pub fn to_set(&self, n: usize) -> Result<CompleteDofSet, DofSetProblem> {
        if self.dofs.len() != n || self.dofs.iter().any(|d| d.len() != n) {
            return Err(DofSetProblem::Shape { n });
        }
        if self.eigenvalues.len() != n
            || self
                .eigenvalues
                .iter()
                .any(|w| !(w.is_finite() && *w > 0.0))
        {
            return Err(DofSetProblem::Eigenvalues { n });
        }
        let flat: Vec<f64> = self.dofs.iter().flatten().copied().collect();
        if flat.iter().any(|v| !v.is_finite()) {
            return Err(DofSetProblem::NotFinite);
        }
        let matrix = DMatrix::from_column_slice(n, n, &flat);
        let gram = matrix.transpose() * &matrix;
        if (gram - DMatrix::identity(n, n)).amax() > 1e-6 {
            return Err(DofSetProblem::NotOrthonormal);
        }
        Ok(CompleteDofSet::from_columns(
            matrix,
            DVector::from_vec(self.eigenvalues.clone()),
        )?)
    }
}

/// What is wrong with a stored DoF set's values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DofSetProblem {
    /// `dofs` is not n lists of n numbers.
    #[error("field dofs: expected {n} DoFs of {n} numbers")]
    Shape {
        /// The DoF count expected.
        n: usize,
    },
    /// `eigenvalues` is not n positive numbers.
    #[error("field eigenvalues: expected {n} positive numbers")]
    Eigenvalues {
        /// The DoF count expected.
        n: usize,
    },
    /// A DoF has a NaN or infinite component.
    #[error("field dofs: not finite")]
    NotFinite,
    /// The DoFs are not orthonormal within 1e-6.
    #[error("field dofs: not orthonormal")]
    NotOrthonormal,
    /// The set's sizes do not fit together.
    #[error(transparent)]
    Dimension(#[from] adof_core::DimensionError),
}

/// Why a stored DoF set file cannot be used; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum DofSetFileError {
    /// The file cannot be read.
    #[error(transparent)]
    File(#[from] adof_data::FileError),
    /// The text is not the set's JSON.
    #[error(transparent)]
    Syntax(#[from] adof_data::JsonError),
    /// The JSON reads but its values are not a usable set.
    #[error("{}: {problem}", file.display())]
    Invalid {
        /// The set's file.
        file: std::path::PathBuf,
        /// What is wrong.
        problem: DofSetProblem,
    },
}
