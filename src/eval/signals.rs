//! SIGTERM and SIGINT stop an evaluation between two rows of its journal.
//!
//! A batch scheduler stops a job with SIGTERM (Slurm's preemption and `--signal`,
//! Kubernetes' termination) and a person with Ctrl-C (SIGINT). [`StopOnSignal`] catches
//! both: a watcher thread takes the journal's lock (so no row is half written), says how
//! many episodes are kept and how to resume, and ends the process with the usual code
//! (128 + the signal: 130, 143). The episodes still running are dropped; a second signal
//! ends the process at once.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::time::Duration;

use super::journal::Journal;

/// The signal received, 0 before any.
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// How often the watcher looks for a signal.
const POLL: Duration = Duration::from_millis(50);

#[cfg(unix)]
extern "C" fn on_signal(signal: libc::c_int) {
    if RECEIVED.swap(signal, Ordering::SeqCst) != 0 {
        // The second signal: end now (only async-signal-safe calls here).
        // SAFETY: `_exit` may be called from a signal handler.
        unsafe { libc::_exit(128 + signal) };
    }
}

/// Installs the handlers for SIGINT and SIGTERM.
#[cfg(unix)]
fn install() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only touches an atomic and calls `_exit`.
        unsafe { libc::signal(signal, handler) };
    }
}

#[cfg(not(unix))]
fn install() {}

/// The name of `signal` as people know it.
fn name(signal: i32) -> String {
    #[cfg(unix)]
    match signal {
        libc::SIGINT => return "SIGINT".into(),
        libc::SIGTERM => return "SIGTERM".into(),
        _ => {}
    }
    format!("signal {signal}")
}

/// A watcher that stops the run on SIGTERM or SIGINT until it is dropped.
pub struct StopOnSignal {
    done: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl StopOnSignal {
    /// Watches for a signal; on one, keeps `journal`'s rows, prints how many are kept and
    /// `resume` (the command that goes on), and exits.
    pub fn watch(journal: Arc<Journal>, resume: String) -> Self {
        install();
        let done = Arc::new(AtomicBool::new(false));
        let finished = done.clone();
        let thread = std::thread::spawn(move || {
            while !finished.load(Ordering::SeqCst) {
                let signal = RECEIVED.load(Ordering::SeqCst);
                if signal != 0 {
                    stop(&journal, signal, &resume);
                }
                std::thread::sleep(POLL);
            }
        });
        Self {
            done,
            thread: Some(thread),
        }
    }
}

impl Drop for StopOnSignal {
    fn drop(&mut self) {
        self.done.store(true, Ordering::SeqCst);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Ends the process after `signal`, the journal's rows kept.
fn stop(journal: &Journal, signal: i32, resume: &str) -> ! {
    let mut file = journal.lock();
    let unwritten = file.flush().map(str::to_string);
    let kept = journal.rows() - file.pending_lines();
    eprintln!(
        "stopped by {}: {kept} finished episodes kept in {} (the running ones dropped)",
        name(signal),
        adof_record::sink::partial_path(file.path()).display()
    );
    if let Some(error) = unwritten {
        eprintln!(
            "{} rows could not be written: {error}",
            file.pending_lines()
        );
    }
    eprintln!("resume with: {resume}");
    std::process::exit(128 + signal)
}
