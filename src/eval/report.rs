//! The report of an evaluation: printed summary, episode CSV and plots.
//!
//! The report of an evaluation: the printed summary ([`adof_eval::summary`] computes it),
//! the episode CSV (written and read back, for merging shards) and a PNG of the
//! completion-time distributions.

use crate::error::AppResult;
use adof_data::table::TableError;
use std::collections::BTreeMap;
use std::path::Path;

use adof_eval::EpisodeResult;
pub use adof_eval::summary::{
    EvalSummary, OptionSummary, PairedComparison, Throughput, UserSummary, summarize,
};
use adof_eval::summary::{by_option, by_user};
use plotters::style::RGBColor;

use crate::plot::{LinePlot, Series};

/// The columns of `episodes.csv` before the phases' ([`adof_eval::TIMED_PHASES`]).
const RESULT_COLUMNS: [&str; 12] = [
    "option",
    "user",
    "seed",
    "success",
    "time_s",
    "first_delivery_s",
    "mode_switches",
    "idle_share",
    "button_presses",
    "path_length_px",
    "final_phase",
    "cardinal_dof_share",
];

/// Prints `figures` (keyed by phase name) in the order of [`adof_eval::TIMED_PHASES`],
/// those that do not round to 0.0 only, each followed by `unit`; nothing when none is.
fn print_by_phase(indent: &str, title: &str, figures: &BTreeMap<String, f64>, unit: &str) {
    let parts: Vec<String> = adof_eval::TIMED_PHASES
        .iter()
        .filter_map(|phase| Some((phase.name, *figures.get(phase.name)?)))
        .filter(|(_, value)| (value * 10.0).round() > 0.0)
        .map(|(name, value)| format!("{name} {value:.1}{unit}"))
        .collect();
    if !parts.is_empty() {
        println!("{indent}  {title}: {}", parts.join(", "));
    }
}

/// The columns `episodes.csv` adds for people runs ([`EpisodeResult::file`], ...).
pub const PEOPLE_COLUMNS: [&str; 5] = [
    "file",
    "sequence",
    "off_intent_s",
    "switch_wait_share",
    "first_dof_share",
];

/// Writes one CSV row per episode (numbers in full, so reading them back is exact; text
/// quoted where it needs it), with [`PEOPLE_COLUMNS`] when the episodes followed people's
/// runs.
pub fn write_csv(path: &Path, results: &[EpisodeResult]) -> AppResult<()> {
    let people = results.iter().any(|r| r.file.is_some());
    if people && results.iter().any(|r| r.file.is_none()) {
        return Err(crate::error::AppError::Arguments(
            "one run cannot mix people users with presets: run them apart".into(),
        ));
    }
    Ok(adof_data::table::write_table(
        path,
        &columns_for(people),
        results,
    )?)
}

/// [`episode_columns`], and [`PEOPLE_COLUMNS`] after them for people runs.
pub(crate) fn columns_for(people: bool) -> Vec<&'static str> {
    let mut columns = episode_columns();
    if people {
        columns.extend(PEOPLE_COLUMNS);
    }
    columns
}

/// The columns of `episodes.csv`, its header: the results, each phase's time, each
/// phase's mode switches.
pub fn episode_columns() -> Vec<&'static str> {
    let times = adof_eval::TIMED_PHASES.map(|phase| phase.time_column);
    let switches = adof_eval::TIMED_PHASES.map(|phase| phase.switches_column);
    RESULT_COLUMNS
        .into_iter()
        .chain(times)
        .chain(switches)
        .collect()
}

/// Reads an `episodes.csv` written by [`write_csv`]; errors name the file, line and column.
pub fn read_csv(path: &Path) -> Result<Vec<EpisodeResult>, TableError> {
    parse_csv(path, &adof_data::table::read_bytes(path)?)
}

/// Parses the text of an `episodes.csv` as [`read_csv`] does (`path` names it in errors).
pub fn parse_csv(path: &Path, text: &[u8]) -> Result<Vec<EpisodeResult>, TableError> {
    use adof_data::table::finite;
    let header = text.split(|b| *b == b'\n').next().unwrap_or_default();
    let people = String::from_utf8_lossy(header)
        .trim_end()
        .ends_with(&PEOPLE_COLUMNS.join(","));
    adof_data::table::parse_table(path, text, &columns_for(people), &|row: &EpisodeResult| {
        finite("time_s", row.time_s)?;
        finite("first_delivery_s", row.first_delivery_s.unwrap_or(0.0))?;
        finite("idle_share", row.idle_share)?;
        finite("cardinal_dof_share", row.cardinal_dof_share)?;
        for (phase, seconds) in adof_eval::TIMED_PHASES.iter().zip(row.phase_times_s()) {
            finite(phase.time_column, seconds)?;
        }
        finite("path_length_px", row.path_length_px)
    })
}

const COLOURS: [RGBColor; 5] = [
    RGBColor(120, 120, 120),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// `colour` mixed with white, more for each `shade` (0: as it is).
fn lighter(colour: RGBColor, shade: usize) -> RGBColor {
    let white = 0.4 * (shade.min(2) as f64);
    let mix = |c: u8| (f64::from(c) + (255.0 - f64::from(c)) * white).round() as u8;
    RGBColor(mix(colour.0), mix(colour.1), mix(colour.2))
}

/// A PNG of the completion-time distributions: per option (and per user, in lighter
/// shades of the option's colour, when the run had several), the share of episodes
/// completed by each time (the curve ends at the success rate).
pub fn plot_times(path: &Path, results: &[EpisodeResult], title: &str) -> AppResult<()> {
    let by_user = by_user(results);
    let several = by_user.len() > 1;
    let series = by_user
        .iter()
        .enumerate()
        .flat_map(|(shade, (user, rows))| {
            by_option(rows)
                .into_iter()
                .map(|(option, rows)| {
                    let times: Vec<f64> = rows
                        .iter()
                        .filter(|r| r.success)
                        .map(|r| r.time_s)
                        .collect();
                    let limit = rows.iter().map(|r| r.time_s).fold(0.0, f64::max);
                    let colour = COLOURS[usize::from(option.saturating_sub(1)) % COLOURS.len()];
                    let name = if several {
                        format!("option {option}, {user}")
                    } else {
                        format!("option {option}")
                    };
                    Series::completion(name, lighter(colour, shade), times, rows.len(), limit)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    LinePlot {
        title: title.to_string(),
        x_label: "completion time (s)".into(),
        y_label: "share of episodes completed".into(),
        series,
    }
    .save(path)
}

/// Prints the summary as text: pooled, then per user when there are several.
pub fn print_summary(summary: &EvalSummary) {
    print_options("", &summary.options, &summary.paired);
    for (user, figures) in &summary.users {
        println!("user {user}:");
        print_options("  ", &figures.options, &figures.paired);
    }
    if let Some(t) = &summary.throughput {
        println!(
            "{} episodes in {:.1} s: {:.0} episodes per minute on {} threads (up to {} per app, {:.0} scene steps/s, {} model loads, {} forward passes of {:.1} inputs on average, {:.0} % of them on a kept encoding)",
            t.episodes,
            t.wall_s,
            t.episodes_per_minute,
            t.threads,
            t.batch,
            t.scene_steps_per_s,
            t.model_loads,
            t.forward_passes,
            t.mean_forward_batch,
            t.reused_encoding_share * 100.0
        );
        if t.kept_episodes > 0 {
            println!(
                "{} more episodes kept from the stopped run resumed",
                t.kept_episodes
            );
        }
        if let Some(mib) = t.resident_mib {
            println!("resident memory after the episodes: {mib:.0} MiB");
        }
    }
}

/// Prints the per-option lines and the paired tests, each line after `indent`.
fn print_options(
    indent: &str,
    options: &BTreeMap<String, OptionSummary>,
    paired: &[PairedComparison],
) {
    for (option, s) in options {
        println!(
            "{indent}option {option}: {} episodes, success {:.1} %, time mean {:.1} s [{:.1}, {:.1}], median {:.1} s, {:.1} mode switches, idle {:.0} %",
            s.episodes,
            100.0 * s.success_rate,
            s.mean_time_s,
            s.mean_time_95_s[0],
            s.mean_time_95_s[1],
            s.median_time_s,
            s.mode_switches,
            100.0 * s.idle_share
        );
        if let (Some(off), Some(wait), Some(first)) =
            (s.off_intent_s, s.switch_wait_share, s.first_dof_share)
        {
            println!(
                "{indent}  people: {off:.1} s off the person's path, {:.1} % of the time waiting for an idle switch, {:.0} % of the DoF input on the first DoF",
                100.0 * wait,
                100.0 * first
            );
        }
        if !s.failed_final_phases.is_empty() {
            let phases: Vec<String> = s
                .failed_final_phases
                .iter()
                .map(|(phase, count)| format!("{phase} {count}"))
                .collect();
            println!("{indent}  failed runs ended in: {}", phases.join(", "));
        }
        print_by_phase(indent, "time per run by phase", &s.phase_time_s, " s");
        print_by_phase(
            indent,
            "mode switches per run by phase",
            &s.phase_switches,
            "",
        );
        if s.cardinal_dof_share < 1.0 {
            println!(
                "{indent}  offered DoFs within 15 degrees of cardinal axes: {:.1} % of the time",
                100.0 * s.cardinal_dof_share
            );
        }
    }
    for p in paired {
        println!(
            "{indent}option {} vs {}: {:.2}x the time, mean difference {:.1} s (SD {:.1}), t {:.2}, df {}, p {:.4} (one-sided, {} faster: {:.4})",
            p.a, p.b, p.time_ratio, p.mean_diff_s, p.sd_diff_s, p.t, p.df, p.p, p.a, p.p_faster
        );
    }
}
