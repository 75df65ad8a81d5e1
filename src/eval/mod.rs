//! `adof eval`: simulated users drive the scene headless over seeded episodes for each
//! control option; one CSV row per episode, a summary per option, and paired t-tests of
//! each adaptive option against option 2 on the same seeds. Episodes run in parallel on
//! worker threads; each is its own deterministic app, so the results do not depend on
//! the thread count. `--shard I/N` runs every N-th episode from the I-th, and
//! `adof eval-merge` ([`merge`]) joins the shards' folders into one report.

mod merge;
mod report;

use std::path::{Path, PathBuf};

use adof_control::ControlOption;
use adof_eval::{AdaptiveSource, EpisodeResult, EpisodeSpec, UserProfile, run_episode};
use adof_sim::Completion;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use merge::{MergeOptions, merge_dirs, run_merge};
pub use report::{
    CSV_HEADER, EvalSummary, OptionSummary, PairedComparison, plot_times, print_summary, read_csv,
    summarize, write_csv,
};

/// Options of `adof eval`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalOptions {
    /// `square` or `spikes`.
    #[arg(long, default_value = "square")]
    pub scene: String,
    /// Control options to compare, e.g. `2,4`.
    #[arg(long, value_delimiter = ',', default_value = "2,4")]
    pub options: Vec<u8>,
    /// User presets, e.g. `expert,novice`.
    #[arg(long, value_delimiter = ',', default_value = "expert")]
    pub users: Vec<String>,
    /// Episodes per option and user (seeds `seed`, `seed + 1`, ...).
    #[arg(long, default_value_t = 20)]
    pub episodes: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scene seconds before an episode counts as failed.
    #[arg(long, default_value_t = 120.0)]
    pub time_limit: f64,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// DoF source of the adaptive options: a model (`cnn`, `mlp`, a name or a folder) or
    /// `oracle` (the simulated user's own intention as the first DoF: the bound).
    #[arg(long, default_value = "cnn")]
    pub model: String,
    /// What completes a run: `each-delivered` (each box brought to the goal once) or
    /// `both-at-once` (both boxes on the goal together).
    #[arg(long, default_value = "each-delivered")]
    pub completion: String,
    /// Run only the episodes `I`, `I + N`, `I + 2N`, ... of the full list (`I/N`, I from 0),
    /// for runs spread over several machines; join the folders with `adof eval-merge`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Folder for `episodes.csv`, `summary.json`, `run.json` and `times.png`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// One slice of a run: the episodes whose index modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, from 0.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

/// Parses `I/N` with `I < N`.
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let (index, count) = text
        .split_once('/')
        .ok_or(format!("`{text}`: a shard is I/N, e.g. 0/4"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{text}`: `{s}` is not a whole number"))
    };
    let shard = Shard {
        index: number(index)?,
        count: number(count)?,
    };
    if shard.count == 0 || shard.index >= shard.count {
        return Err(format!("`{text}`: I must be below N (0/4 ... 3/4)"));
    }
    Ok(shard)
}

/// What a run was (written as `run.json`, so shards can be checked when merged).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// `square` or `spikes`.
    pub scene: String,
    /// The options compared.
    pub options: Vec<u8>,
    /// The user presets.
    pub users: Vec<String>,
    /// Episodes per option and user.
    pub episodes: u64,
    /// The first seed.
    pub seed: u64,
    /// Scene seconds per episode.
    pub time_limit_s: f64,
    /// The adaptive options' DoF source.
    pub model: String,
    /// What completes a run.
    pub completion: String,
    /// The slice this folder holds (`None`: the whole run).
    pub shard: Option<Shard>,
}

impl RunInfo {
    /// The run `options` describe.
    pub fn of(options: &EvalOptions) -> Self {
        Self {
            scene: options.scene.clone(),
            options: options.options.clone(),
            users: options.users.clone(),
            episodes: options.episodes,
            seed: options.seed,
            time_limit_s: options.time_limit,
            model: options.model.clone(),
            completion: options.completion.clone(),
            shard: options.shard,
        }
    }
}

/// The episodes `options` asks for, in a fixed order (only its shard's, with `--shard`).
pub fn episode_specs(options: &EvalOptions) -> Result<Vec<EpisodeSpec>, String> {
    let spikes = match options.scene.as_str() {
        "square" => false,
        "spikes" => true,
        other => return Err(format!("unknown scene `{other}` (square or spikes)")),
    };
    let completion = Completion::from_name(&options.completion).ok_or(format!(
        "unknown completion `{}` (each-delivered or both-at-once)",
        options.completion
    ))?;
    let source = AdaptiveSource::from_setting(&options.model, &crate::assets_dir().join("models"));
    let mut specs = Vec::new();
    for &number in &options.options {
        let option = ControlOption::from_number(number)
            .ok_or(format!("no control option {number} (1-5)"))?;
        for name in &options.users {
            let user = UserProfile::preset(name)
                .ok_or(format!("unknown user `{name}` (expert or novice)"))?;
            for i in 0..options.episodes {
                specs.push(EpisodeSpec {
                    option,
                    user: user.clone(),
                    seed: options.seed + i,
                    spikes,
                    time_limit_s: options.time_limit,
                    source: source.clone(),
                    completion,
                });
            }
        }
    }
    Ok(match options.shard {
        Some(shard) => specs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % shard.count == shard.index)
            .map(|(_, spec)| spec)
            .collect(),
        None => specs,
    })
}

/// Runs the episodes on `threads` workers (0: all cores), with a progress bar if `progress`.
pub fn run_specs(
    specs: &[EpisodeSpec],
    threads: usize,
    progress: bool,
) -> Result<Vec<EpisodeResult>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let bar = if progress {
        let bar = ProgressBar::new(specs.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("episodes [{bar:30}] {pos}/{len} {elapsed}")
                .map_err(|e| e.to_string())?
                .progress_chars("=> "),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let results = pool.install(|| {
        specs
            .par_iter()
            .map(|spec| {
                let result = run_episode(spec);
                bar.inc(1);
                result
            })
            .collect()
    });
    bar.finish_and_clear();
    Ok(results)
}

/// Writes a report folder: `episodes.csv`, `summary.json`, `run.json`, `times.png`.
pub fn write_outputs(
    dir: &Path,
    info: &RunInfo,
    results: &[EpisodeResult],
    summary: &EvalSummary,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    write_csv(&dir.join("episodes.csv"), results)?;
    write_json(&dir.join("summary.json"), summary)?;
    write_json(&dir.join("run.json"), info)?;
    let title = format!(
        "{} scene, {}: completion times per option",
        info.scene,
        info.users.join(", ")
    );
    plot_times(&dir.join("times.png"), results, &title)
}

/// Writes `value` as pretty JSON to `path`.
fn write_json(path: &Path, value: &impl Serialize) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs `adof eval`.
pub fn run_eval(options: &EvalOptions) -> Result<(), String> {
    let specs = episode_specs(options)?;
    let start = std::time::Instant::now();
    let results = run_specs(&specs, options.threads, !options.json)?;
    let seconds = start.elapsed().as_secs_f64();
    let summary = summarize(&results);
    if let Some(dir) = &options.out {
        write_outputs(dir, &RunInfo::of(options), &results, &summary)?;
    }
    if options.json {
        return crate::print_json(&summary);
    }
    println!(
        "{} episodes in {seconds:.1} s ({:.0} per minute)",
        results.len(),
        results.len() as f64 / seconds * 60.0
    );
    print_summary(&summary);
    Ok(())
}
