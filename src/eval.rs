//! `adof eval`: simulated users drive the scene headless over seeded episodes for each
//! control option; one CSV row per episode, a summary per option, and paired t-tests of
//! each adaptive option against option 2 on the same seeds. Episodes run in parallel on
//! worker threads; each is its own deterministic app, so the results do not depend on
//! the thread count.

use std::collections::BTreeMap;
use std::path::PathBuf;

use adof_control::ControlOption;
use adof_eval::stats::{PairedTest, mean, mean_interval_95, median, paired_t_test};
use adof_eval::{EpisodeResult, EpisodeSpec, UserProfile, run_episode};
use adof_infer::SceneModelPaths;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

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
    /// Model for the adaptive options (`cnn`, `mlp`, a name or a folder).
    #[arg(long, default_value = "cnn")]
    pub model: String,
    /// Folder for `episodes.csv` and `summary.json`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// The figures of one option.
#[derive(Debug, Clone, Serialize)]
pub struct OptionSummary {
    /// Episodes run.
    pub episodes: usize,
    /// Share completed within the time limit.
    pub success_rate: f64,
    /// Mean completion time (the limit for failures), s.
    pub mean_time_s: f64,
    /// Its 95 % interval.
    pub mean_time_95_s: [f64; 2],
    /// Median completion time, s.
    pub median_time_s: f64,
    /// Mean mode switches per episode.
    pub mode_switches: f64,
    /// Mean share of the time without input.
    pub idle_share: f64,
}

/// One paired comparison (`a` against `b` on the same seeds and users).
#[derive(Debug, Clone, Serialize)]
pub struct PairedComparison {
    /// The option tested.
    pub a: String,
    /// The option it is compared with.
    pub b: String,
    /// Mean of time(a) - time(b), s.
    pub mean_diff_s: f64,
    /// SD of the differences, s.
    pub sd_diff_s: f64,
    /// t statistic.
    pub t: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p.
    pub p: f64,
    /// One-sided p for "a is faster".
    pub p_faster: f64,
}

/// The report: per option and the paired tests.
#[derive(Debug, Clone, Serialize)]
pub struct EvalSummary {
    /// Keyed by option number.
    pub options: BTreeMap<String, OptionSummary>,
    /// Each adaptive option against option 2.
    pub paired: Vec<PairedComparison>,
}

fn option_summary(rows: &[&EpisodeResult]) -> OptionSummary {
    let times: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let share =
        |f: &dyn Fn(&EpisodeResult) -> f64| mean(&rows.iter().map(|r| f(r)).collect::<Vec<_>>());
    OptionSummary {
        episodes: rows.len(),
        success_rate: share(&|r| f64::from(u8::from(r.success))),
        mean_time_s: mean(&times),
        mean_time_95_s: mean_interval_95(&times),
        median_time_s: median(&times),
        mode_switches: share(&|r| r.mode_switches as f64),
        idle_share: share(&|r| r.idle_share),
    }
}

/// The summary of `results` (in spec order).
pub fn summarize(results: &[EpisodeResult]) -> EvalSummary {
    let mut by_option: BTreeMap<u8, Vec<&EpisodeResult>> = BTreeMap::new();
    for row in results {
        by_option.entry(row.option).or_default().push(row);
    }
    let options = by_option
        .iter()
        .map(|(option, rows)| (option.to_string(), option_summary(rows)))
        .collect();
    let time_of = |option: u8| -> BTreeMap<(String, u64), f64> {
        results
            .iter()
            .filter(|r| r.option == option)
            .map(|r| ((r.user.clone(), r.seed), r.time_s))
            .collect()
    };
    let baseline = time_of(2);
    let paired = by_option
        .keys()
        .filter(|&&o| o == 4 || o == 5)
        .filter_map(|&option| {
            let times = time_of(option);
            let (a, b): (Vec<f64>, Vec<f64>) = times
                .iter()
                .filter_map(|(key, t)| baseline.get(key).map(|u| (*t, *u)))
                .unzip();
            let PairedTest {
                mean_diff,
                sd_diff,
                t,
                df,
                p,
                p_less,
                ..
            } = paired_t_test(&a, &b)?;
            Some(PairedComparison {
                a: option.to_string(),
                b: "2".into(),
                mean_diff_s: mean_diff,
                sd_diff_s: sd_diff,
                t,
                df,
                p,
                p_faster: p_less,
            })
        })
        .collect();
    EvalSummary { options, paired }
}

/// The episodes `options` asks for, in a fixed order.
pub fn episode_specs(options: &EvalOptions) -> Result<Vec<EpisodeSpec>, String> {
    let spikes = match options.scene.as_str() {
        "square" => false,
        "spikes" => true,
        other => return Err(format!("unknown scene `{other}` (square or spikes)")),
    };
    let models = SceneModelPaths::from_setting(&options.model, &crate::assets_dir().join("models"));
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
                    models: models.clone(),
                });
            }
        }
    }
    Ok(specs)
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

fn write_csv(path: &std::path::Path, results: &[EpisodeResult]) -> Result<(), String> {
    let mut text = String::from(
        "option,user,seed,success,time_s,first_delivery_s,mode_switches,idle_share,button_presses,path_length_px\n",
    );
    for r in results {
        text.push_str(&format!(
            "{},{},{},{},{:.4},{},{},{:.4},{},{:.1}\n",
            r.option,
            r.user,
            r.seed,
            r.success,
            r.time_s,
            r.first_delivery_s
                .map_or(String::new(), |t| format!("{t:.4}")),
            r.mode_switches,
            r.idle_share,
            r.button_presses,
            r.path_length_px
        ));
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs `adof eval`.
pub fn run_eval(options: &EvalOptions) -> Result<(), String> {
    let specs = episode_specs(options)?;
    let start = std::time::Instant::now();
    let results = run_specs(&specs, options.threads, !options.json)?;
    let seconds = start.elapsed().as_secs_f64();
    let summary = summarize(&results);
    if let Some(dir) = &options.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        write_csv(&dir.join("episodes.csv"), &results)?;
        let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        std::fs::write(dir.join("summary.json"), json + "\n").map_err(|e| e.to_string())?;
    }
    if options.json {
        return crate::print_json(&summary);
    }
    println!(
        "{} episodes in {seconds:.1} s ({:.0} per minute)",
        results.len(),
        results.len() as f64 / seconds * 60.0
    );
    for (option, s) in &summary.options {
        println!(
            "option {option}: {} episodes, success {:.0} %, time mean {:.1} s [{:.1}, {:.1}], median {:.1} s, {:.1} mode switches, idle {:.0} %",
            s.episodes,
            100.0 * s.success_rate,
            s.mean_time_s,
            s.mean_time_95_s[0],
            s.mean_time_95_s[1],
            s.median_time_s,
            s.mode_switches,
            100.0 * s.idle_share
        );
    }
    for p in &summary.paired {
        println!(
            "option {} vs {}: mean difference {:.1} s (SD {:.1}), t {:.2}, df {}, p {:.4} (one-sided, {} faster: {:.4})",
            p.a, p.b, p.mean_diff_s, p.sd_diff_s, p.t, p.df, p.p, p.a, p.p_faster
        );
    }
    Ok(())
}
