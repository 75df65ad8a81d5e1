#![doc = include_str!("../README.md")]

pub mod dataset;
mod error;
pub mod files;
pub mod fingers;
pub mod grasp_approach;
pub mod motion;
pub mod reference_data;
mod reference_row;
pub mod table;

pub use error::{FileError, JsonError};

/// The types most readers of recorded demonstrations need.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        FileError, JsonError,
        reference_data::{DataError, DataFile, ReferenceRow, Sequence},
    };
}
