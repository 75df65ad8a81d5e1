//! The per-option summary of an evaluation and its paired comparisons.
//!
//! The summary of an evaluation's episodes: per control option (success, times with 95 %
//! intervals, mode switches, idle share; pooled and per user preset) and paired t-tests of
//! the adaptive options against options 2 and 3 on the same seeds and users.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::EpisodeResult;
use crate::stats::{PairedTest, mean, mean_interval_95, median, paired_t_test};

/// The figures of one option.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// Mean button presses per episode.
    pub button_presses: f64,
    /// Mean path length of the gripper, px.
    pub path_length_px: f64,
    /// The failed runs counted by the task phase they ended in (the phase's name without
    /// its box, e.g. `Approach`), so every failure has a cause to look at.
    pub failed_final_phases: BTreeMap<String, usize>,
    /// Mean seconds per episode in each task phase ([`crate::TIMED_PHASES`]): where an
    /// option's time goes.
    pub phase_time_s: BTreeMap<String, f64>,
    /// Mean mode switches per episode in each task phase: where its waits for the idle
    /// switch come.
    pub phase_switches: BTreeMap<String, f64>,
    /// Mean share of the steps on which every offered DoF lay near a cardinal axis
    /// ([`EpisodeResult::cardinal_dof_share`]).
    pub cardinal_dof_share: f64,
    /// People runs: mean seconds off the person's path ([`EpisodeResult::off_intent_s`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub off_intent_s: Option<f64>,
    /// People runs: mean share of the time waiting for an idle mode switch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch_wait_share: Option<f64>,
    /// People runs: mean share of the DoF input on the first offered DoF.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_dof_share: Option<f64>,
}

/// The name of a `final_phase` without its box: `Approach(1)` -> `Approach`.
fn phase_name(final_phase: &str) -> &str {
    final_phase.split('(').next().unwrap_or(final_phase)
}

/// One paired comparison (`a` against `b` on the same seeds and users).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairedComparison {
    /// The option tested.
    pub a: String,
    /// The option it is compared with.
    pub b: String,
    /// Pairs (episodes run with both options).
    pub pairs: usize,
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
    /// Mean time of a over mean time of b.
    pub time_ratio: f64,
}

/// How fast a run went (wall clock, this machine).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Throughput {
    /// Episodes run.
    pub episodes: usize,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Episodes per wall-clock minute.
    pub episodes_per_minute: f64,
    /// Worker threads.
    pub threads: usize,
    /// Episodes stepped together per app at most (`--batch`; on several threads, apps
    /// take at most a quarter of a thread's share at once).
    pub batch: usize,
    /// Scene (physics) steps run, all episodes: each episode's time over the step.
    pub scene_steps: u64,
    /// Scene (physics) steps per wall-clock second, summed over threads.
    pub scene_steps_per_s: f64,
    /// Model folders read from disk.
    pub model_loads: usize,
    /// Batched forward passes.
    pub forward_passes: u64,
    /// Inputs per forward pass, on average.
    pub mean_forward_batch: f64,
    /// Share of the inputs whose image's kept encoding stood in for the convs (the picture
    /// unchanged since the scene's last request, only the fingers moved).
    pub reused_encoding_share: f64,
    /// Episodes of the report taken from an earlier, stopped run of it (`--resume`), not
    /// run by this process.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kept_episodes: usize,
    /// The process's resident memory once the episodes were run, before the report is
    /// built from their rows, MiB (where the system says; a run without `--out` holds
    /// every result by then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resident_mib: Option<f64>,
}

fn is_zero(value: &usize) -> bool {
    *value == 0
}

/// The figures of one user preset (a run with several users pools them above).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UserSummary {
    /// Keyed by option number.
    pub options: BTreeMap<String, OptionSummary>,
    /// Each adaptive option against option 2 (and against option 3 where it ran).
    pub paired: Vec<PairedComparison>,
}

/// The report: per option and the paired tests.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EvalSummary {
    /// Keyed by option number.
    pub options: BTreeMap<String, OptionSummary>,
    /// Each adaptive option against option 2 (and against option 3 where it ran).
    pub paired: Vec<PairedComparison>,
    /// The same per user preset, when the run had more than one.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub users: BTreeMap<String, UserSummary>,
    /// How fast the run went (absent for merged shards).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub throughput: Option<Throughput>,
}

fn option_summary(rows: &[&EpisodeResult]) -> OptionSummary {
    let times: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let share =
        |f: &dyn Fn(&EpisodeResult) -> f64| mean(&rows.iter().map(|r| f(r)).collect::<Vec<_>>());
    let per_phase = |f: &dyn Fn(&EpisodeResult, usize) -> f64| -> BTreeMap<String, f64> {
        crate::TIMED_PHASES
            .iter()
            .enumerate()
            .map(|(k, phase)| (phase.name.to_string(), share(&|r| f(r, k))))
            .collect()
    };
    OptionSummary {
        episodes: rows.len(),
        success_rate: share(&|r| f64::from(u8::from(r.success))),
        mean_time_s: mean(&times),
        mean_time_95_s: mean_interval_95(&times),
        median_time_s: median(&times),
        mode_switches: share(&|r| r.mode_switches as f64),
        idle_share: share(&|r| r.idle_share),
        button_presses: share(&|r| r.button_presses as f64),
        path_length_px: share(&|r| r.path_length_px),
        failed_final_phases: rows.iter().filter(|r| !r.success).fold(
            BTreeMap::new(),
            |mut counts, r| {
                *counts
                    .entry(phase_name(&r.final_phase).to_string())
                    .or_default() += 1;
                counts
            },
        ),
        phase_time_s: per_phase(&|r, k| r.phase_times_s()[k]),
        phase_switches: per_phase(&|r, k| r.phase_switches()[k] as f64),
        cardinal_dof_share: share(&|r| r.cardinal_dof_share),
        off_intent_s: people_mean(rows, |r| r.off_intent_s),
        switch_wait_share: people_mean(rows, |r| r.switch_wait_share),
        first_dof_share: people_mean(rows, |r| r.first_dof_share),
    }
}

/// The mean of a people column over the rows that have it (`None` without any).
fn people_mean(
    rows: &[&EpisodeResult],
    column: impl Fn(&EpisodeResult) -> Option<f64>,
) -> Option<f64> {
    let values: Vec<f64> = rows.iter().filter_map(|r| column(r)).collect();
    (!values.is_empty()).then(|| mean(&values))
}

/// What pairs two episodes: the user, the seed and, for people runs, the recorded run.
type PairKey = (String, u64, Option<String>, Option<usize>);

/// The paired test of option `a` against `b` over the (user, seed, recorded run) pairs
/// both ran.
fn compare(results: &[EpisodeResult], a: u8, b: u8) -> Option<PairedComparison> {
    let time_of = |option: u8| -> BTreeMap<PairKey, f64> {
        results
            .iter()
            .filter(|r| r.option == option)
            .map(|r| {
                let key = (r.user.clone(), r.seed, r.file.clone(), r.sequence);
                (key, r.time_s)
            })
            .collect()
    };
    let baseline = time_of(b);
    let (ta, tb): (Vec<f64>, Vec<f64>) = time_of(a)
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
    } = paired_t_test(&ta, &tb)?;
    Some(PairedComparison {
        a: a.to_string(),
        b: b.to_string(),
        pairs: ta.len(),
        mean_diff_s: mean_diff,
        sd_diff_s: sd_diff,
        t,
        df,
        p,
        p_faster: p_less,
        time_ratio: mean(&ta) / mean(&tb),
    })
}

/// `results` grouped by control option, in option order.
pub fn by_option(results: &[EpisodeResult]) -> BTreeMap<u8, Vec<&EpisodeResult>> {
    let mut groups: BTreeMap<u8, Vec<&EpisodeResult>> = BTreeMap::new();
    for row in results {
        groups.entry(row.option).or_default().push(row);
    }
    groups
}

/// The per-option figures and paired tests of `results`.
fn summarize_rows(results: &[EpisodeResult]) -> UserSummary {
    let by_option = by_option(results);
    let options = by_option
        .iter()
        .map(|(option, rows)| (option.to_string(), option_summary(rows)))
        .collect();
    let paired = [2, 3]
        .into_iter()
        .flat_map(|b| [(4, b), (5, b)])
        .filter(|(a, b)| by_option.contains_key(a) && by_option.contains_key(b))
        .filter_map(|(a, b)| compare(results, a, b))
        .collect();
    UserSummary { options, paired }
}

/// `results` grouped by user preset, in name order.
pub fn by_user(results: &[EpisodeResult]) -> BTreeMap<&str, Vec<EpisodeResult>> {
    let mut groups: BTreeMap<&str, Vec<EpisodeResult>> = BTreeMap::new();
    for row in results {
        groups
            .entry(row.user.as_str())
            .or_default()
            .push(row.clone());
    }
    groups
}

/// The summary of `results`: pooled over users, and per user when there are several.
pub fn summarize(results: &[EpisodeResult]) -> EvalSummary {
    let UserSummary { options, paired } = summarize_rows(results);
    let by_user = by_user(results);
    let users = if by_user.len() > 1 {
        by_user
            .into_iter()
            .map(|(user, rows)| (user.to_string(), summarize_rows(&rows)))
            .collect()
    } else {
        BTreeMap::new()
    };
    EvalSummary {
        options,
        paired,
        users,
        throughput: None,
    }
}
