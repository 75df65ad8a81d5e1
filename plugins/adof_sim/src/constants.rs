//! The original scene's constants, re-exported from adof_core.
//!
//! The original scene's constants, re-exported from `adof_core::scene` (Bevy-free, so the
//! learning crate and the tools share the same numbers).

pub use adof_core::scene::*;
