//! `adof fuzz`: a structured mutation fuzzer for every file reader.
//!
//! `adof fuzz`: a structured mutation fuzzer for every file reader (coverage-guided
//! fuzzers need a nightly compiler these machines do not have). Each input is a seeded
//! mutation of a valid file; the contract is no panic, no hang (a watchdog stops the run
//! on an input slower than the limit) and, where the target says, a value that reads back
//! as written. A failing input is saved under `--crashes` to become a regression test.

use crate::error::{AppError, AppResult};

mod mutate;
mod targets;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

pub use mutate::mutate;
pub use targets::FuzzTarget;

/// `adof fuzz`'s options.
#[derive(clap::Args, Debug, Clone)]
pub struct FuzzOptions {
    /// The readers to fuzz (all of them when none is given).
    #[arg(value_enum)]
    pub targets: Vec<FuzzTarget>,
    /// Inputs per target.
    #[arg(long, default_value_t = 100_000)]
    pub runs: u64,
    /// The generator's seed (the same seed gives the same inputs).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The most milliseconds one input may take before the run stops as a hang.
    #[arg(long, default_value_t = 2_000)]
    pub time_limit_ms: u64,
    /// Where failing inputs are written.
    #[arg(long, default_value = "fuzz-crashes")]
    pub crashes: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What fuzzing one target found.
#[derive(Debug, Clone, Serialize)]
pub struct FuzzReport {
    /// The target's name.
    pub target: String,
    /// Inputs run.
    pub inputs: u64,
    /// Inputs the reader took as a value (the rest were clean errors or failures).
    pub accepted: u64,
    /// Inputs that panicked or broke the round trip, with where each was saved.
    pub failures: Vec<String>,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The slowest input, milliseconds.
    pub slowest_ms: f64,
}

/// Runs `adof fuzz`: each target in turn; an error if any input failed.
pub fn run_fuzz(options: &FuzzOptions) -> AppResult<()> {
    let targets = if options.targets.is_empty() {
        FuzzTarget::ALL.to_vec()
    } else {
        options.targets.clone()
    };
    let limit = Duration::from_millis(options.time_limit_ms.max(1));
    let mut failed = 0;
    for target in targets {
        let report = fuzz_target(target, options.runs, options.seed, limit, &options.crashes);
        failed += report.failures.len();
        if options.json {
            crate::print_json(&report)?;
        } else {
            print_report(&report);
        }
    }
    match failed {
        0 => Ok(()),
        count => Err(AppError::FuzzFailures {
            count,
            folder: options.crashes.clone(),
        }),
    }
}

fn print_report(report: &FuzzReport) {
    println!(
        "{}: {} inputs in {:.1} s ({:.0}/s), {:.1} % read as values, slowest {:.2} ms, {} failure(s)",
        report.target,
        report.inputs,
        report.seconds,
        report.inputs as f64 / report.seconds.max(1e-9),
        100.0 * report.accepted as f64 / report.inputs.max(1) as f64,
        report.slowest_ms,
        report.failures.len()
    );
    for failure in &report.failures {
        println!("  {failure}");
    }
}

/// Fuzzes `target` with `runs` inputs from `seed`; an input slower than `limit` stops the
/// process (after saving it under `crashes`), since a hung reader cannot be interrupted.
pub fn fuzz_target(
    target: FuzzTarget,
    runs: u64,
    seed: u64,
    limit: Duration,
    crashes: &Path,
) -> FuzzReport {
    let corpus = target.seeds();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let watchdog = Watchdog::start(target, limit, crashes.to_path_buf());
    let quiet = QuietPanics::install();
    let start = Instant::now();
    let mut report = FuzzReport {
        target: target.name(),
        inputs: 0,
        accepted: 0,
        failures: Vec::new(),
        seconds: 0.0,
        slowest_ms: 0.0,
    };
    for index in 0..runs {
        // The seeds themselves first, then mutations of them.
        let input = match corpus.get(index as usize) {
            Some(seed) => seed.clone(),
            None if corpus.is_empty() => mutate(b"", &corpus, &mut rng),
            None => mutate(
                &corpus[rng.random_range(0..corpus.len())],
                &corpus,
                &mut rng,
            ),
        };
        watchdog.begin(&input);
        let began = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| target.check(&input)));
        report.slowest_ms = report.slowest_ms.max(began.elapsed().as_secs_f64() * 1e3);
        watchdog.end();
        report.inputs += 1;
        let failure = match outcome {
            Ok(Ok(accepted)) => {
                report.accepted += u64::from(accepted);
                continue;
            }
            Ok(Err(broken)) => broken.0,
            Err(_) => format!("panic: {}", quiet.last_message()),
        };
        let saved = save_input(crashes, &report.target, index, &input);
        report
            .failures
            .push(format!("input {index} ({saved}): {failure}"));
    }
    report.seconds = start.elapsed().as_secs_f64();
    report
}

/// Writes a failing input as `DIR/TARGET-INDEX.bin`; says where, or why not.
fn save_input(dir: &Path, target: &str, index: u64, input: &[u8]) -> String {
    let path = dir.join(format!("{target}-{index}.bin"));
    match std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&path, input)) {
        Ok(()) => path.display().to_string(),
        Err(error) => format!("not saved: {}: {error}", path.display()),
    }
}

/// The input being run and when it began, shared with the watchdog.
type CurrentInput = Arc<Mutex<Option<(Instant, Vec<u8>)>>>;

/// A thread that stops the process when one input runs past the limit.
struct Watchdog {
    current: CurrentInput,
    done: Arc<AtomicBool>,
}

impl Watchdog {
    fn start(target: FuzzTarget, limit: Duration, crashes: PathBuf) -> Self {
        let current: CurrentInput = Arc::default();
        let done = Arc::new(AtomicBool::new(false));
        let (watched, finished) = (current.clone(), done.clone());
        std::thread::spawn(move || {
            while !finished.load(Ordering::Relaxed) {
                std::thread::sleep((limit / 4).min(Duration::from_millis(100)));
                let guard = watched.lock().unwrap_or_else(|e| e.into_inner());
                if let Some((began, input)) = guard.as_ref()
                    && began.elapsed() > limit
                {
                    let saved = save_input(&crashes, &target.name(), u64::MAX, input);
                    eprintln!(
                        "{}: an input ran past {} ms (saved: {saved}); stopping",
                        target.name(),
                        limit.as_millis()
                    );
                    std::process::exit(3);
                }
            }
        });
        Self { current, done }
    }

    fn begin(&self, input: &[u8]) {
        *self.current.lock().unwrap_or_else(|e| e.into_inner()) =
            Some((Instant::now(), input.to_vec()));
    }

    fn end(&self) {
        *self.current.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
    }
}

thread_local! {
    /// Whether this thread's panics are kept quiet (it is fuzzing).
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// The last panic message of a quiet thread.
static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

/// While it lives, panics on this thread are kept (the last message) instead of printed;
/// other threads' panics go to the hook that was there before.
struct QuietPanics;

impl QuietPanics {
    fn install() -> Self {
        static INSTALL: std::sync::Once = std::sync::Once::new();
        INSTALL.call_once(|| {
            let previous = std::panic::take_hook();
            std::panic::set_hook(Box::new(move |info| {
                if QUIET.get() {
                    *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = info.to_string();
                } else {
                    previous(info);
                }
            }));
        });
        QUIET.set(true);
        Self
    }

    fn last_message(&self) -> String {
        LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl Drop for QuietPanics {
    fn drop(&mut self) {
        QUIET.set(false);
    }
}
