//! `adof lambda-curve`: how the adaptive options' verdict depends on the path weight.
//!
//! `adof lambda-curve DIR...` reads `adof eval` folders of people runs (one per path
//! weight lambda, e.g. each the `eval-merge --pool` of the held-out people's folders),
//! prints per lambda the time ratio of options 4 and 5 to option 2 with the paired mean
//! difference and p, and draws both ratios over lambda (`--out lambda.png`, lambda on a
//! log scale with lambda 0 at the left).

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::report::EvalSummary;
use super::{RunInfo, people};
use crate::error::{AppError, AppResult};
use crate::plot::{LinePlot, Series};

/// Options of `adof lambda-curve`.
#[derive(clap::Args, Debug, Clone)]
pub struct LambdaCurveOptions {
    /// `adof eval` (or `eval-merge`) folders of people runs, each with one path weight.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the PNG of the ratios over lambda.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// One folder's figures: lambda, and per adaptive option against option 2 the time ratio,
/// mean difference, t and two-sided p.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The path weight.
    pub lambda: f32,
    /// (option, ratio, mean difference s, t, p) for options 4 and 5 against 2.
    pub against_2: Vec<(String, f64, f64, f64, f64)>,
}

/// The path weight of a folder's people users (all the same, or an error).
fn lambda_of(dir: &Path, info: &RunInfo) -> AppResult<f32> {
    let mut weights = Vec::new();
    for user in &info.users {
        let hands = adof_users::Hands::default();
        match people::parse_user(user, hands, info.people_habits())? {
            Some(people) => weights.push(people.profile.path_weight),
            None => {
                return Err(AppError::Input(format!(
                    "{}: `{user}` is not a people user",
                    dir.display()
                )));
            }
        }
    }
    weights.dedup();
    match weights[..] {
        [lambda] => Ok(lambda),
        _ => Err(AppError::Input(format!(
            "{}: one path weight per folder, found {weights:?}",
            dir.display()
        ))),
    }
}

/// The curve's point of one folder.
pub fn curve_point(dir: &Path) -> AppResult<CurvePoint> {
    fn read<T: serde::de::DeserializeOwned>(path: &Path) -> AppResult<T> {
        let text = adof_data::files::read_text(path)?;
        Ok(serde_json::from_str(&text).map_err(adof_data::JsonError::of(path))?)
    }
    let info: RunInfo = read(&dir.join("run.json"))?;
    let summary: EvalSummary = read(&dir.join("summary.json"))?;
    let against_2 = summary
        .paired
        .iter()
        .filter(|p| p.b == "2")
        .map(|p| (p.a.clone(), p.time_ratio, p.mean_diff_s, p.t, p.p))
        .collect();
    Ok(CurvePoint {
        lambda: lambda_of(dir, &info)?,
        against_2,
    })
}

/// Runs `adof lambda-curve`.
pub fn run_lambda_curve(options: &LambdaCurveOptions) -> AppResult<()> {
    let mut points = options
        .dirs
        .iter()
        .map(|dir| curve_point(dir))
        .collect::<AppResult<Vec<_>>>()?;
    points.sort_by(|a, b| a.lambda.total_cmp(&b.lambda));
    println!("| lambda | option | time ratio to option 2 | mean difference s | t | p |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for point in &points {
        for (option, ratio, diff, t, p) in &point.against_2 {
            println!(
                "| {} | {option} | {ratio:.3} | {diff:+.1} | {t:.2} | {p:.2e} |",
                point.lambda
            );
        }
    }
    if let Some(path) = &options.out {
        // Lambda on a log scale: log10(lambda), lambda 0 one decade left of the smallest.
        let smallest = points
            .iter()
            .map(|p| p.lambda)
            .filter(|l| *l > 0.0)
            .fold(f32::INFINITY, f32::min);
        let x = |lambda: f32| match lambda {
            0.0 => f64::from(smallest.min(1.0).log10()) - 1.0,
            l => f64::from(l.log10()),
        };
        let series = [("4", RGBColor(31, 119, 180)), ("5", RGBColor(44, 160, 44))]
            .into_iter()
            .map(|(option, colour)| Series {
                name: format!("option {option} / option 2"),
                points: points
                    .iter()
                    .filter_map(|p| {
                        let found = p.against_2.iter().find(|a| a.0 == option)?;
                        Some((x(p.lambda), found.1))
                    })
                    .collect(),
                colour,
            })
            .collect();
        LinePlot {
            title: "People users: time ratio to option 2 over the path weight".into(),
            x_label: "log10 lambda (leftmost point: lambda 0)".into(),
            y_label: "mean time ratio".into(),
            series,
        }
        .save(path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
