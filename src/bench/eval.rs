//! `adof bench eval`: the batch runner against the scene's own step rate.
//!
//! `adof bench eval`: the batch runner of `adof eval` against the scene's own step rate
//! (`adof bench sim` with as many scenes per app), both on one thread and in alternating
//! rounds, so the share of the machine's limit the runner reaches is in one table; then,
//! optionally, the same episodes on all cores for episodes per minute.

use serde::Serialize;

use adof_eval::RunSettings;

use crate::bench::{SimBenchOptions, measure_sim};
use crate::error::AppResult;
use crate::eval::{EvalOptions, SceneChoice, Throughput, episode_specs, run_specs};

/// Options of `adof bench eval`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalBenchOptions {
    /// The scene.
    #[arg(long, value_enum, default_value_t = SceneChoice::Square)]
    pub scene: SceneChoice,
    /// Control options, e.g. `2,4`.
    #[arg(long, value_delimiter = ',', default_value = "2,4")]
    pub options: Vec<u8>,
    /// Episodes per option (seeds 1, 2, ...).
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    /// Scene seconds before an episode counts as failed (above 0, at most 1e6).
    #[arg(long, default_value_t = 300.0, value_parser = crate::parse_time_limit)]
    pub time_limit: f64,
    /// The adaptive options' DoF source (as `adof eval --model`).
    #[arg(long, default_value = adof_infer::DEFAULT_MODEL_SETTING)]
    pub model: String,
    /// Episodes per app, and scenes per app of the step-rate baseline.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub batch: u64,
    /// Seconds of the step-rate baseline.
    #[arg(long, default_value_t = 3.0)]
    pub sim_seconds: f64,
    /// Rounds of baseline then runner, one after the other; the ratio is their median (a
    /// shared machine's speed drifts between two measurements).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=20))]
    pub rounds: u64,
    /// Also run the episodes on all cores (episodes per minute as `adof eval` gives them).
    #[arg(long)]
    pub all_cores: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// One round of the benchmark: the baseline, then the runner right after it.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EvalBenchRound {
    /// Scene steps per second of `bench sim`, one thread.
    pub sim_steps_per_s: f64,
    /// Scene steps per second of the runner, one thread.
    pub runner_steps_per_s: f64,
    /// The runner's over the baseline's.
    pub ratio: f64,
}

/// The benchmark's figures.
#[derive(Debug, Clone, Serialize)]
pub struct EvalBenchReport {
    /// The runner on one thread, in the round of the median ratio.
    pub one_thread: Throughput,
    /// Scene steps per second of `bench sim` (plugins, random commands, one fixed step per
    /// update, as many scenes per app), one thread, in that round.
    pub sim_steps_per_s: f64,
    /// The median over the rounds of the runner's scene steps per second over the
    /// baseline's.
    pub ratio: f64,
    /// Every round, in order.
    pub rounds: Vec<EvalBenchRound>,
    /// The runner on all cores (with `--all-cores`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub all_cores: Option<Throughput>,
}

/// Runs the baseline and the runner.
pub fn measure_eval(options: &EvalBenchOptions) -> AppResult<EvalBenchReport> {
    let eval = EvalOptions {
        scene: options.scene,
        options: options.options.clone(),
        users: vec!["expert".into()],
        episodes: options.episodes,
        seed: 1,
        time_limit: options.time_limit,
        threads: 1,
        batch: options.batch,
        model: options.model.clone(),
        json: true,
        ..EvalOptions::default()
    };
    let specs = episode_specs(&eval)?;
    let batch = options.batch as usize;
    let settings = |threads| RunSettings {
        threads,
        batch,
        record_frames: false,
    };
    let mut rounds = Vec::new();
    for _ in 0..options.rounds.max(1) {
        let sim = measure_sim(&SimBenchOptions {
            scenes: batch,
            steps_per_update: 1,
            seconds: options.sim_seconds,
            seed: 1,
            json: true,
        });
        let runner = run_specs(&specs, settings(1), false)?.throughput();
        let round = EvalBenchRound {
            sim_steps_per_s: sim.steps_per_s,
            runner_steps_per_s: runner.scene_steps_per_s,
            ratio: runner.scene_steps_per_s / sim.steps_per_s,
        };
        rounds.push((round, runner));
    }
    let mut order: Vec<usize> = (0..rounds.len()).collect();
    order.sort_by(|&a, &b| rounds[a].0.ratio.total_cmp(&rounds[b].0.ratio));
    let (median, one_thread) = rounds[order[order.len() / 2]].clone();
    let all_cores = options
        .all_cores
        .then(|| run_specs(&specs, settings(0), false).map(|run| run.throughput()))
        .transpose()?;
    Ok(EvalBenchReport {
        ratio: median.ratio,
        sim_steps_per_s: median.sim_steps_per_s,
        one_thread,
        rounds: rounds.into_iter().map(|(round, _)| round).collect(),
        all_cores,
    })
}

/// `adof bench eval`: measures and prints a table, or one JSON object with `--json`.
pub fn run_eval_bench(options: &EvalBenchOptions) -> AppResult<()> {
    let report = measure_eval(options)?;
    if options.json {
        return crate::print_json(&report);
    }
    println!(
        "{} scene, options {:?}, {} episodes each, {} s limit, {} scenes per app",
        options.scene, options.options, options.episodes, options.time_limit, options.batch
    );
    println!(
        "{:<34} {:>14} {:>12} {:>10}",
        "", "steps/s", "episodes/min", "wall s"
    );
    println!(
        "{:<34} {:>14.0}",
        "bench sim (1 thread)", report.sim_steps_per_s
    );
    let row = |name: &str, t: &Throughput| {
        println!(
            "{:<34} {:>14.0} {:>12.0} {:>10.1}",
            name, t.scene_steps_per_s, t.episodes_per_minute, t.wall_s
        );
    };
    row("eval runner (1 thread)", &report.one_thread);
    if let Some(all) = &report.all_cores {
        row(&format!("eval runner ({} threads)", all.threads), all);
    }
    for (number, round) in report.rounds.iter().enumerate() {
        println!(
            "round {}: bench sim {:.0}, runner {:.0} steps/s, ratio {:.3}",
            number + 1,
            round.sim_steps_per_s,
            round.runner_steps_per_s,
            round.ratio
        );
    }
    println!(
        "{:<34} {:>14.3}",
        "ratio runner / sim (1 thread, median)", report.ratio
    );
    println!(
        "model loads {}, forward passes {}, {:.1} inputs per pass on average, {:.0} % of them on a kept encoding",
        report.one_thread.model_loads,
        report.one_thread.forward_passes,
        report.one_thread.mean_forward_batch,
        report.one_thread.reused_encoding_share * 100.0
    );
    Ok(())
}
