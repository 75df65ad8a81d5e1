//! Benchmarks that print figures (`adof bench ...`): speed targets are checked here, never
//! in timed tests.

mod infer;
mod live;
mod raw_scene;
mod sim;

pub use infer::{InferBenchOptions, InferBenchReport, measure_infer, run_infer_bench};
pub use live::{LiveReport, measure_live};
pub use raw_scene::RawScene;
pub use sim::{SimBenchOptions, SimBenchReport, measure_sim, run_sim_bench};
