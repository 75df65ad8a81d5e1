//! `adof bench infer`: the time from a state to its DoFs.
//!
//! `adof bench infer`: time from a state to its DoFs per call (rasterize or compute the
//! features, network forward on one input, covariance check and eigen-decomposition),
//! single-threaded, median and p99; batched forward passes on the compiled network and on
//! burn's, in one run; then the live path in a running scene ([`crate::bench::measure_live`]).

use adof_learn::ModelError;
use std::time::Instant;

use adof_core::SignRule;
use adof_data::reference_data::ReferenceRow;
use adof_learn::TrainedModel;
use adof_sim::ObservationSource;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::bench::{LiveReport, measure_live, percentile};
use crate::error::AppResult;

/// Options of `adof bench infer`.
#[derive(clap::Args, Debug, Clone)]
pub struct InferBenchOptions {
    /// A model folder or a shipped model's name.
    #[arg(long, default_value = "square-cnn")]
    pub model: String,
    /// Timed calls (after 20 untimed ones).
    #[arg(long, default_value_t = 500)]
    pub calls: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Inputs per forward pass of the batched timing (as `adof eval` batches its scenes).
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub batch: u64,
    /// Frames per variant of the live path at 60 FPS (0: skip it).
    #[arg(long, default_value_t = 300)]
    pub live_frames: usize,
    /// Who draws the live path's observations: `rasterizer` or `camera`.
    #[arg(long, value_parser = crate::observation_parser(), default_value = "rasterizer")]
    pub observation: ObservationSource,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The figures, in milliseconds per call.
#[derive(Debug, Clone, Serialize)]
pub struct InferBenchReport {
    /// The model folder.
    pub model: String,
    /// Timed calls.
    pub calls: usize,
    /// Threads the backend ran on.
    pub threads: usize,
    /// Median of the whole call.
    pub median_ms: f64,
    /// 99th percentile of the whole call.
    pub p99_ms: f64,
    /// Median of the encoding (rasterizer or features) alone.
    pub encode_median_ms: f64,
    /// Median of the network forward alone.
    pub forward_median_ms: f64,
    /// Median of the covariance check + eigen-decomposition + sign rule alone.
    pub eigen_median_ms: f64,
    /// Inputs per batched forward pass.
    pub batch: usize,
    /// Median of a batched forward pass over its inputs, per input, on the compiled network
    /// (which an image model's predictions run on; an MLP's run on burn's).
    pub batched_forward_ms_per_input: f64,
    /// `forward_median_ms / batched_forward_ms_per_input`.
    pub batch_speedup: f64,
    /// The same batched passes on burn's forward pass (flex backend), per input.
    pub burn_batched_forward_ms_per_input: f64,
    /// `burn_batched_forward_ms_per_input / batched_forward_ms_per_input`.
    pub compiled_speedup: f64,
    /// The live path (absent with `--live-frames 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub live: Option<LiveReport>,
}

fn random_row(rng: &mut ChaCha8Rng) -> ReferenceRow {
    let mut pose = || {
        [
            rng.random_range(-400.0..400.0),
            rng.random_range(-300.0..300.0),
            rng.random_range(-3.1..3.1),
        ]
    };
    let (target, box1, box2) = (pose(), pose(), pose());
    ReferenceRow {
        command: [0.0; 4],
        target: [target[0], target[1]],
        box1,
        box2,
        fingers: rng.random_range(0.0..1.0),
    }
}

/// Times `options.calls` calls on one thread.
pub fn measure_infer(options: &InferBenchOptions) -> AppResult<InferBenchReport> {
    let location = crate::models::catalog().resolve(&options.model);
    let model = TrainedModel::load_from(&location)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let rows: Vec<ReferenceRow> = (0..options.calls + 20)
        .map(|_| random_row(&mut rng))
        .collect();
    let stages = pool.install(|| -> AppResult<Vec<[f64; 3]>> {
        let mut stages = Vec::with_capacity(rows.len());
        for row in &rows {
            let start = Instant::now();
            let inputs = model.encoder().encode_batch(&[row], model.device());
            let encoded = Instant::now();
            let mut covariances = model.forward(inputs)?;
            let forwarded = Instant::now();
            let covariance = covariances
                .pop()
                .ok_or_else(|| ModelError::BadOutput("no output".into()))?;
            let set = covariance.dof_set(SignRule::default(), None);
            std::hint::black_box(set);
            let done = Instant::now();
            let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
            stages.push([
                ms(start, encoded),
                ms(encoded, forwarded),
                ms(forwarded, done),
            ]);
        }
        Ok(stages)
    })?;
    let batch = options.batch as usize;
    let compiled = adof_learn::CompiledNet::new(model.network())?;
    let compiled_pass = Forward::Compiled(&compiled);
    let batched = pool.install(|| time_batches(&model, &rows[20..], batch, compiled_pass))?;
    let burn = pool.install(|| time_batches(&model, &rows[20..], batch, Forward::Burn))?;
    let timed = &stages[20..];
    let sorted = |f: &dyn Fn(&[f64; 3]) -> f64| {
        let mut v: Vec<f64> = timed.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let total = sorted(&|s| s.iter().sum());
    Ok(InferBenchReport {
        model: location.to_string(),
        calls: timed.len(),
        threads: 1,
        median_ms: percentile(&total, 0.5),
        p99_ms: percentile(&total, 0.99),
        encode_median_ms: percentile(&sorted(&|s| s[0]), 0.5),
        forward_median_ms: percentile(&sorted(&|s| s[1]), 0.5),
        eigen_median_ms: percentile(&sorted(&|s| s[2]), 0.5),
        batch,
        batched_forward_ms_per_input: batched,
        batch_speedup: percentile(&sorted(&|s| s[1]), 0.5) / batched,
        burn_batched_forward_ms_per_input: burn,
        compiled_speedup: burn / batched,
        live: match options.live_frames {
            0 => None,
            frames => Some(measure_live(&location, options.observation, frames)?),
        },
    })
}

/// Which forward pass a timing runs.
#[derive(Debug, Clone, Copy)]
enum Forward<'a> {
    /// [`adof_learn::CompiledNet`] (which an image model's predictions run on).
    Compiled(&'a adof_learn::CompiledNet),
    /// Burn's forward pass of the same network.
    Burn,
}

/// The median time per input of forward passes over `batch` encoded rows (at least 20
/// passes, cycling through `rows`), from flat rows to the `[batch, 4, 4]` values.
fn time_batches(
    model: &TrainedModel,
    rows: &[ReferenceRow],
    batch: usize,
    forward: Forward<'_>,
) -> AppResult<f64> {
    use burn::prelude::*;
    let passes = rows.len().div_ceil(batch).max(20);
    let width = model.spec().model.input_len();
    let mut per_input = Vec::with_capacity(passes);
    for pass in 0..passes {
        let flat: Vec<f32> = (0..batch)
            .flat_map(|i| {
                model
                    .encoder()
                    .encode(&rows[(pass * batch + i) % rows.len()])
            })
            .collect();
        let start = Instant::now();
        let values: Vec<f32> = match forward {
            Forward::Compiled(compiled) => compiled.forward_rows(&flat, batch)?,
            Forward::Burn => {
                let data = TensorData::new(flat, [batch, width]);
                model
                    .network()
                    .forward(Tensor::from_data(data, model.device()))
                    .into_data()
                    .try_to_vec()
                    .map_err(|e| ModelError::BadOutput(format!("{e:?}")))?
            }
        };
        per_input.push(start.elapsed().as_secs_f64() * 1e3 / batch as f64);
        std::hint::black_box(values);
    }
    per_input.sort_by(f64::total_cmp);
    Ok(percentile(&per_input, 0.5))
}

/// Runs `adof bench infer` and prints the figures.
pub fn run_infer_bench(options: &InferBenchOptions) -> AppResult<()> {
    let report = measure_infer(options)?;
    if options.json {
        crate::print_json(&report)?;
    } else {
        println!(
            "{}: {} calls on 1 thread: median {:.3} ms, p99 {:.3} ms (encode {:.3}, forward {:.3}, eigen {:.3} ms median)",
            report.model,
            report.calls,
            report.median_ms,
            report.p99_ms,
            report.encode_median_ms,
            report.forward_median_ms,
            report.eigen_median_ms
        );
        println!(
            "batched forward, {} inputs a pass: {:.4} ms per input median ({:.1}x faster than one at a time); burn's forward pass {:.4} ms per input (the compiled one {:.2}x as fast)",
            report.batch,
            report.batched_forward_ms_per_input,
            report.batch_speedup,
            report.burn_batched_forward_ms_per_input,
            report.compiled_speedup
        );
        if let Some(live) = &report.live {
            println!(
                "live path ({}, {} frames at 60 FPS): {} updates, observation to DoFs median {:.2} ms, p99 {:.2} ms, {:.1} % within one frame (at most {} polls waited)",
                live.observation,
                live.frames,
                live.updates,
                live.latency_median_ms,
                live.latency_p99_ms,
                100.0 * live.within_one_frame,
                live.polls_waited_max
            );
            let [a, b, c] = live.frame_ms_with_model;
            let [d, e, f] = live.frame_ms_without_model;
            println!(
                "frame time with the model median {a:.2} / p99 {b:.2} / max {c:.2} ms, without {d:.2} / {e:.2} / {f:.2} ms; frames over 20 ms: {} with, {} without",
                live.frames_over_20_ms[0], live.frames_over_20_ms[1]
            );
        }
    }
    Ok(())
}
