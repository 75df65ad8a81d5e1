//! The command line: every `adof` command and its options.
//!
//! Command-line interface: `adof [demo]`, `adof bench sim|infer`, `adof settings`,
//! `adof dofs pca`, `adof train`, `adof crossval`, `adof score`, `adof eval`, `adof motion`,
//! `adof replay`, `adof study`, `adof study-report`, `adof models`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::bench::{self, EvalBenchOptions, InferBenchOptions, SimBenchOptions};
use crate::dofs::{PcaOptions, run_pca};
use crate::error::AppError;
use crate::score::{ScoreOptions, run_score};
use crate::train::{TrainOptions, run_train};

/// Adaptive DoF mapping for assistive robot control.
#[derive(Parser, Debug)]
#[command(name = "adof", about, disable_version_flag = true)]
pub struct Cli {
    /// An assets folder whose `models/NAME` folders are preferred to the shipped models
    /// (as the `ADOF_ASSETS` variable; see `adof models`).
    #[arg(long, global = true, value_name = "DIR")]
    pub assets: Option<std::path::PathBuf>,
    /// Print the version and each model on offer with the hash of its files.
    #[arg(long, short = 'V')]
    pub version: bool,
    /// What to do; without a subcommand the windowed demo starts.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The windowed demo (the default).
    #[cfg(feature = "window")]
    Demo(crate::demo::DemoOptions),
    /// Train a covariance model on recorded demonstrations.
    Train(TrainOptions),
    /// Cross-validate a training setup by whole files or by person: one model per fold,
    /// figures per fold.
    Crossval(crate::crossval::CrossvalOptions),
    /// L, C1, C2 of a model on CSV files or folders, next to the baselines.
    Score(ScoreOptions),
    /// Simulated users over seeded episodes per control option: success, times, paired tests.
    Eval(crate::eval::EvalOptions),
    /// How demonstrations move (combined motions, turning in place, speed, grasp timing),
    /// one line per file or folder: people's files beside `adof eval --record` folders.
    Motion(crate::motion::MotionOptions),
    /// Join the folders of a sharded `adof eval` run into one report (`--pool`: people
    /// runs of several folders).
    EvalMerge(crate::eval::MergeOptions),
    /// People runs over the path weight lambda: options 4 and 5 against 2, and a PNG.
    LambdaCurve(crate::eval::LambdaCurveOptions),
    /// Play a recorded session log back and check that its poses are reproduced.
    Replay(crate::replay::ReplayOptions),
    /// The user study protocol for one participant (a person, or simulated headless).
    Study(crate::study::StudyOptions),
    /// Ratings, times and the paired t-tests over a study's participants, and a PNG.
    StudyReport(crate::study::ReportOptions),
    /// Fuzz the file readers: seeded mutations of valid files, no panic, no hang, values
    /// read back as written.
    Fuzz(crate::fuzz::FuzzOptions),
    /// The models `--model NAME` can name, where each is taken from and its hash.
    Models(crate::models::ModelsOptions),
    /// Measure speed: `adof bench sim`, `adof bench infer`.
    Bench {
        /// Which benchmark.
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Write the default control settings (TOML) to a file to edit: `adof settings --out adof.toml`.
    Settings {
        /// Where to write them.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// DoF sets from data: `adof dofs pca`.
    Dofs {
        /// What to compute.
        #[command(subcommand)]
        which: DofsCommand,
    },
}

/// The benchmarks.
#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Physics steps per second of the full scene under the plugins (headless) against raw
    /// rapier2d stepping the same bodies.
    Sim(SimBenchOptions),
    /// State-to-DoFs time per call of a trained model, single-threaded, and per input in
    /// a batched forward pass.
    Infer(InferBenchOptions),
    /// The batch runner of `adof eval` against the scene's own step rate.
    Eval(EvalBenchOptions),
}

/// DoF set computations.
#[derive(Subcommand, Debug)]
pub enum DofsCommand {
    /// The static DoF set (PCA of the recorded commands) of a data set, as JSON.
    Pca(PcaOptions),
}

#[cfg(feature = "window")]
fn run_demo(options: crate::demo::DemoOptions) -> crate::error::AppResult<()> {
    use bevy::prelude::*;
    crate::display::require_display("the demo")?;
    let exit = App::new()
        .add_plugins(crate::demo::DemoPlugin {
            options,
            windowed: true,
            recording: true,
        })
        .run();
    match exit {
        AppExit::Success => Ok(()),
        AppExit::Error(code) => Err(AppError::Unavailable(format!(
            "the demo ended with error {code}"
        ))),
    }
}

/// Parses the command line, runs it, and maps errors to a message and their exit code
/// ([`AppError::exit_code`]: 2 for a missing display, else 1).
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    if let Some(dir) = &cli.assets {
        crate::models::set_assets_option(dir.clone());
    }
    if cli.version {
        println!("adof {}", crate::version::long_version());
        return ExitCode::SUCCESS;
    }
    let result = match cli.command {
        #[cfg(feature = "window")]
        None => run_demo(crate::demo::DemoOptions::default()),
        #[cfg(not(feature = "window"))]
        None => Err(AppError::Unavailable(
            "built without the `window` feature: no demo; see `adof --help`".into(),
        )),
        #[cfg(feature = "window")]
        Some(Command::Demo(options)) => run_demo(options),
        Some(Command::Bench {
            which: BenchCommand::Sim(options),
        }) => bench::run_sim_bench(&options),
        Some(Command::Bench {
            which: BenchCommand::Infer(options),
        }) => bench::run_infer_bench(&options),
        Some(Command::Bench {
            which: BenchCommand::Eval(options),
        }) => bench::run_eval_bench(&options),
        Some(Command::Train(options)) => run_train(&options),
        Some(Command::Models(options)) => crate::models::run_models(&options),
        Some(Command::Crossval(options)) => crate::crossval::run_crossval(&options),
        Some(Command::Score(options)) => run_score(&options),
        Some(Command::Eval(options)) => crate::eval::run_eval(&options),
        Some(Command::Fuzz(options)) => crate::fuzz::run_fuzz(&options),
        Some(Command::Motion(options)) => crate::motion::run_motion(&options),
        Some(Command::EvalMerge(options)) => crate::eval::run_merge(&options),
        Some(Command::LambdaCurve(options)) => crate::eval::run_lambda_curve(&options),
        Some(Command::Replay(options)) => crate::replay::run_replay(&options),
        Some(Command::Study(options)) => crate::study::run_study(&options),
        Some(Command::StudyReport(options)) => crate::study::run_report(&options),
        Some(Command::Settings { out }) => crate::settings::Settings::default()
            .save(&out)
            .map_err(AppError::from),
        Some(Command::Dofs {
            which: DofsCommand::Pca(options),
        }) => run_pca(&options),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("adof: {error}");
            ExitCode::from(error.exit_code())
        }
    }
}
