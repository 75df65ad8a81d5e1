//! adof_core: the maths of adaptive DoF mapping, generic in the number of robot DoFs n and
//! input DoFs m, with no Bevy dependency.
//!
//! - [`DofMap`]: the n x m matrix D that turns an input u into a motion v = D u.
//! - [`CompleteDofSet`]: n orthonormal DoFs (columns), largest first, with their weights;
//!   [`ModeSet`] stacks m of them at a time into the modes a user cycles through.
//! - [`Covariance`]: a checked symmetric positive definite S; its eigenvectors sorted by
//!   descending eigenvalue are the complete DoF set of the paper.
//! - [`SignRule`] and [`track_dofs`]: keeping DoFs stable across updates.
//! - [`DofSelector`]: the mode state machine (idle switching, next/first, update policies).
//! - [`scene`]: the original 2D scene's geometry and speeds.
//! - [`cardinal`]: the cardinal sets of the 2D gripper and the Kinova Jaco.
//! - [`observation`]: the gripper-centric image the networks look at.
//! - [`reference_data`]: reader for the recorded demonstrations of the original study;
//!   [`dataset`]: labels, sampling and seeded splits for training; [`motion`]: how a set
//!   of demonstrations moves (combined motions, turning in place, speed, grasp timing);
//!   [`grasp_approach`]: where the box lies as the fingers close and how the way in
//!   stood towards it.
#![warn(missing_docs)]

pub mod cardinal;
mod covariance;
pub mod dataset;
mod dof_map;
mod dof_set;
mod error;
pub mod files;
pub mod fingers;
pub mod grasp_approach;
pub mod motion;
pub mod observation;
pub mod reference_data;
mod reference_row;
pub mod scene;
mod selector;
mod tracking;

pub use covariance::{Covariance, SYMMETRY_TOLERANCE};
pub use dof_map::DofMap;
pub use dof_set::{CompleteDofSet, ModeSet};
pub use error::{CovarianceError, DimensionError, FileError, JsonError};
pub use selector::{DofSelector, SelectorConfig, UPDATE_THRESHOLD_DEG, UpdatePolicy};
pub use tracking::{SignRule, apply_sign_rule, best_matching_permutation, track_dofs};

/// Re-export of the linear algebra types used in the public API.
pub use nalgebra::{DMatrix, DVector};
