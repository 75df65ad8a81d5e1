//! `adof study-report`: the paper's analysis over every participant.
//!
//! `adof study-report DIR`: the paper's analysis over every participant under DIR: mean
//! ratings and times per method, paired one-sided t-tests of the three hypotheses
//! (Table 1) and a PNG of the completion-time distributions (Figure 7).

use std::path::{Path, PathBuf};

use adof_eval::stats::{PairedTest, mean, paired_t_test, sample_sd};
use plotters::style::RGBColor;
use serde::Serialize;

use crate::error::{AppError, AppResult};
use crate::plot::{LinePlot, Series};
use adof_study::results::{PARTICIPANT_FILE, ParticipantResults, read_participant};

/// Options of `adof study-report`.
#[derive(clap::Args, Debug, Clone)]
pub struct ReportOptions {
    /// The study folder (one sub-folder per participant).
    pub dir: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Where the completion-time PNG goes (default DIR/completion-times.png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// One method over all participants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// `standard` or `adaptive`.
    pub role: String,
    /// The control option.
    pub option: u8,
    /// Runs with this method.
    pub runs: usize,
    /// Share of them completed.
    pub success_rate: f64,
    /// Mean completion time, s (unfinished runs at the time limit).
    pub mean_time_s: f64,
    /// Its standard deviation over runs.
    pub sd_time_s: f64,
    /// Mean speed rating (1-5) of those who answered.
    pub mean_speed: Option<f64>,
    /// Mean ease rating (1-5).
    pub mean_ease: Option<f64>,
}

/// One row of Table 1: a paired one-sided t-test over participants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HypothesisTest {
    /// What is claimed.
    pub hypothesis: String,
    /// The difference tested (first minus second).
    pub difference: String,
    /// The paired t-test over participants (`p` two-sided).
    #[serde(flatten)]
    pub test: PairedTest,
    /// One-sided p in the hypothesis' direction.
    pub p_one_sided: f64,
}

/// The report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyReport {
    /// Participants read.
    pub participants: usize,
    /// Those whose study did not finish (their finished runs count).
    pub unfinished: Vec<String>,
    /// Standard method first, then adaptive.
    pub methods: Vec<MethodSummary>,
    /// H1-H3; a test needs two participants with the measure.
    pub tests: Vec<HypothesisTest>,
}

/// Every participant folder under `dir` (those holding `participant.json`), sorted.
pub fn read_study(dir: &Path) -> AppResult<Vec<ParticipantResults>> {
    let entries = std::fs::read_dir(dir).map_err(adof_data::FileError::read(dir))?;
    let mut folders: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(PARTICIPANT_FILE).is_file())
        .collect();
    folders.sort();
    if folders.is_empty() {
        return Err(AppError::Input(format!(
            "{}: no participant folders (with {PARTICIPANT_FILE})",
            dir.display()
        )));
    }
    folders
        .iter()
        .map(|f| read_participant(f).map_err(AppError::from))
        .collect()
}

/// A per-participant measure of `option`.
fn per_participant(
    participants: &[ParticipantResults],
    measure: impl Fn(&ParticipantResults) -> Option<f64>,
) -> Vec<Option<f64>> {
    participants.iter().map(measure).collect()
}

fn mean_time(p: &ParticipantResults, option: u8) -> Option<f64> {
    let times: Vec<f64> = p
        .runs
        .iter()
        .filter(|r| r.option == option)
        .map(|r| r.time_s)
        .collect();
    (!times.is_empty()).then(|| mean(&times))
}

fn rating(p: &ParticipantResults, option: u8, speed: bool) -> Option<f64> {
    let r = p.record.ratings.iter().find(|r| r.option == option)?;
    let value = if speed { r.speed } else { r.ease };
    (1..=5).contains(&value).then_some(f64::from(value))
}

/// Paired one-sided test that `a - b` is positive (`greater`) or negative.
fn test(
    hypothesis: &str,
    difference: &str,
    a: &[Option<f64>],
    b: &[Option<f64>],
    greater: bool,
) -> Option<HypothesisTest> {
    let (a, b): (Vec<f64>, Vec<f64>) = a
        .iter()
        .zip(b)
        .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
        .unzip();
    let test = paired_t_test(&a, &b)?;
    Some(HypothesisTest {
        hypothesis: hypothesis.into(),
        difference: difference.into(),
        p_one_sided: if greater {
            1.0 - test.p_less
        } else {
            test.p_less
        },
        test,
    })
}

/// The analysis of `participants`, who must share the compared methods.
pub fn analyse(participants: &[ParticipantResults]) -> AppResult<StudyReport> {
    let methods = participants[0].record.protocol.methods;
    if let Some(other) = participants
        .iter()
        .find(|p| p.record.protocol.methods != methods)
    {
        return Err(AppError::Input(format!(
            "{}: compares options {:?}, the others {methods:?}",
            other.folder.join(PARTICIPANT_FILE).display(),
            other.record.protocol.methods
        )));
    }
    let [standard, adaptive] = methods;
    let summary = |role: &str, option: u8| {
        let runs: Vec<_> = participants
            .iter()
            .flat_map(|p| &p.runs)
            .filter(|r| r.option == option)
            .collect();
        let times: Vec<f64> = runs.iter().map(|r| r.time_s).collect();
        let ratings = |speed| {
            let values: Vec<f64> = participants
                .iter()
                .filter_map(|p| rating(p, option, speed))
                .collect();
            (!values.is_empty()).then(|| mean(&values))
        };
        MethodSummary {
            role: role.into(),
            option,
            runs: runs.len(),
            success_rate: runs.iter().filter(|r| r.success).count() as f64
                / runs.len().max(1) as f64,
            mean_time_s: mean(&times),
            sd_time_s: sample_sd(&times),
            mean_speed: ratings(true),
            mean_ease: ratings(false),
        }
    };
    let speed = |o| per_participant(participants, move |p| rating(p, o, true));
    let ease = |o| per_participant(participants, move |p| rating(p, o, false));
    let time = |o| per_participant(participants, move |p| mean_time(p, o));
    let tests = [
        test(
            "H1: adaptive is faster (speed rating)",
            "speed rating adaptive - standard",
            &speed(adaptive),
            &speed(standard),
            true,
        ),
        test(
            "H2: standard is easier (ease rating)",
            "ease rating standard - adaptive",
            &ease(standard),
            &ease(adaptive),
            true,
        ),
        test(
            "H3: adaptive is faster (completion time)",
            "mean time adaptive - standard, s",
            &time(adaptive),
            &time(standard),
            false,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    Ok(StudyReport {
        participants: participants.len(),
        unfinished: participants
            .iter()
            .filter(|p| !p.record.finished)
            .map(|p| p.record.participant.clone())
            .collect(),
        methods: vec![summary("standard", standard), summary("adaptive", adaptive)],
        tests,
    })
}

/// The completion-time PNG: per method and scene, the share of runs completed by each time.
pub fn plot_times(
    path: &Path,
    participants: &[ParticipantResults],
    report: &StudyReport,
) -> AppResult<()> {
    const COLOURS: [RGBColor; 4] = [
        RGBColor(31, 119, 180),
        RGBColor(140, 190, 230),
        RGBColor(214, 39, 40),
        RGBColor(245, 150, 150),
    ];
    let runs: Vec<_> = participants.iter().flat_map(|p| &p.runs).collect();
    let limit = participants
        .iter()
        .map(|p| p.record.protocol.time_limit_s)
        .fold(0.0, f64::max);
    let mut series = Vec::new();
    for (index, (method, spikes)) in report
        .methods
        .iter()
        .flat_map(|m| [(m, false), (m, true)])
        .enumerate()
    {
        let these: Vec<_> = runs
            .iter()
            .filter(|r| r.option == method.option && r.spikes == spikes)
            .collect();
        if these.is_empty() {
            continue;
        }
        let times = these
            .iter()
            .filter(|r| r.success)
            .map(|r| r.time_s)
            .collect();
        let scene = if spikes { "spikes" } else { "square" };
        series.push(Series::completion(
            format!("{} (option {}), {scene}", method.role, method.option),
            COLOURS[index % COLOURS.len()],
            times,
            these.len(),
            limit,
        ));
    }
    LinePlot {
        title: format!("Completion times, {} participants", report.participants),
        x_label: "completion time (s)".into(),
        y_label: "share of runs completed".into(),
        series,
    }
    .save(path)
}

fn optional(value: Option<f64>) -> String {
    value.map_or("-".into(), |v| format!("{v:.2}"))
}

/// Prints the report as text: the methods, then Table 1.
pub fn print_report(report: &StudyReport) {
    println!("{} participants", report.participants);
    if !report.unfinished.is_empty() {
        println!("unfinished: {}", report.unfinished.join(", "));
    }
    for m in &report.methods {
        println!(
            "{} (option {}): {} runs, success {:.0} %, time {:.1} s (SD {:.1}), speed {}, ease {}",
            m.role,
            m.option,
            m.runs,
            100.0 * m.success_rate,
            m.mean_time_s,
            m.sd_time_s,
            optional(m.mean_speed),
            optional(m.mean_ease)
        );
    }
    println!(
        "{:<42} {:>10} {:>8} {:>8} {:>4} {:>14}",
        "hypothesis", "mean diff", "SD", "t", "df", "p (one-sided)"
    );
    for h in &report.tests {
        let t = &h.test;
        println!(
            "{:<42} {:>10.3} {:>8.3} {:>8.3} {:>4} {:>14.4}",
            h.hypothesis, t.mean_diff, t.sd_diff, t.t, t.df, h.p_one_sided
        );
    }
    if report.tests.len() < 3 {
        println!("(a test needs two participants with its measure)");
    }
}

/// Runs `adof study-report`.
pub fn run_report(options: &ReportOptions) -> AppResult<()> {
    let participants = read_study(&options.dir)?;
    let report = analyse(&participants)?;
    let plot = options
        .plot
        .clone()
        .unwrap_or_else(|| options.dir.join("completion-times.png"));
    plot_times(&plot, &participants, &report)?;
    if options.json {
        crate::print_json(&report)?;
    } else {
        print_report(&report);
        println!("completion times: {}", plot.display());
    }
    Ok(())
}
