//! The adof application: command line, benchmarks and (in later slices) the windowed demo,
//! built on the reusable crates under `plugins/`.
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
