//! Command-line interface: `adof bench sim [--json]` and friends.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::bench::{self, SimBenchOptions};

/// Adaptive DoF mapping for assistive robot control.
#[derive(Parser, Debug)]
#[command(name = "adof", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Measure speed: `adof bench sim`.
    Bench {
        /// Which benchmark.
        #[command(subcommand)]
        which: BenchCommand,
    },
}

/// The benchmarks.
#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Physics steps per second of the full scene under the plugins (headless) against raw
    /// rapier2d stepping the same bodies.
    Sim(SimBenchOptions),
}

/// Parses the command line, runs it, and maps errors to a message and exit code 1.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench {
            which: BenchCommand::Sim(options),
        } => bench::run_sim_bench(&options),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("adof: {error}");
            ExitCode::FAILURE
        }
    }
}
