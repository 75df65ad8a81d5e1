//! Benchmarks that print figures: speed targets are checked here.
//!
//! Benchmarks that print figures (`adof bench ...`): speed targets are checked here, never
//! in timed tests.

mod eval;
mod infer;
mod live;
mod raw_scene;
mod sim;

pub use eval::{EvalBenchOptions, EvalBenchReport, measure_eval, run_eval_bench};
pub use infer::{InferBenchOptions, InferBenchReport, measure_infer, run_infer_bench};
pub use live::{LiveReport, measure_live};
pub use raw_scene::RawScene;
pub use sim::{SimBenchOptions, SimBenchReport, measure_sim, run_sim_bench};

/// The `p` quantile (0..=1) of `sorted` values, nearest rank; NaN when empty.
pub(crate) fn percentile(sorted: &[f64], p: f64) -> f64 {
    let index = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted.get(index).copied().unwrap_or(f64::NAN)
}
