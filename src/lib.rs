//! The adof application: command line, the windowed demo, benchmarks and data tools,
//! built on the reusable crates under `plugins/`.
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
#[cfg(feature = "window")]
pub mod demo;
pub mod dofs;
