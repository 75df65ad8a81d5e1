#![doc = include_str!("../README.md")]

pub mod cardinal;
mod covariance;
mod dof_map;
mod dof_set;
mod error;
pub mod observation;
pub mod scene;
mod selector;
mod tracking;

pub use covariance::{Covariance, ORACLE_EPS, SYMMETRY_TOLERANCE};
pub use dof_map::DofMap;
pub use dof_set::{CompleteDofSet, ModeSet};
pub use error::{CovarianceError, DimensionError};
pub use selector::{DofSelector, SelectorConfig, UPDATE_THRESHOLD_DEG, UpdatePolicy};
pub use tracking::{SignRule, apply_sign_rule, best_matching_permutation, track_dofs};

/// Re-export of the linear algebra types used in the public API.
pub use nalgebra::{DMatrix, DVector};

/// The types most users of the maths need.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        CompleteDofSet, Covariance, DofMap, DofSelector, ModeSet, SelectorConfig, SignRule,
        UpdatePolicy,
    };
}
