//! Benchmarks that print figures (`adof bench ...`): speed targets are checked here, never
//! in timed tests.

mod raw_scene;
mod sim;

pub use raw_scene::RawScene;
pub use sim::{SimBenchOptions, SimBenchReport, measure_sim, run_sim_bench};
