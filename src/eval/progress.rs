//! Progress of a long evaluation: a bar on a terminal, dated lines in a log.
//!
//! On a terminal the run shows a redrawn bar; without one (a Slurm log, `nohup`, a pipe)
//! it writes a line every `--log-every` seconds instead: episodes done, episodes per
//! minute, the time left at that rate, how many were kept from before a resume, and the
//! process's resident memory.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// How a run shows its progress.
pub struct Progress {
    bar: ProgressBar,
    log: Option<Mutex<Instant>>,
    every: Duration,
    start: Instant,
    total: usize,
    kept: usize,
    done: AtomicUsize,
}

impl Progress {
    /// Progress over `total` episodes to run now (`kept` more were finished before): a
    /// bar on a terminal, else a line every `every` (none when `every` is zero), nothing
    /// when `!shown`.
    pub fn new(total: usize, kept: usize, every: Duration, shown: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = if shown && terminal {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template("episodes [{bar:30}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            bar
        } else {
            ProgressBar::hidden()
        };
        let now = Instant::now();
        let log = (shown && !terminal && !every.is_zero()).then(|| Mutex::new(now));
        Self {
            bar,
            log,
            every,
            start: now,
            total,
            kept,
            done: AtomicUsize::new(0),
        }
    }

    /// One more episode finished.
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        self.bar.inc(1);
        let Some(log) = &self.log else { return };
        let mut last = log.lock().unwrap_or_else(PoisonError::into_inner);
        if last.elapsed() >= self.every || done == self.total {
            *last = Instant::now();
            eprintln!("{}", self.line(done));
        }
    }

    /// The log line after `done` episodes.
    fn line(&self, done: usize) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let per_minute = done as f64 / elapsed.max(1e-9) * 60.0;
        let left = (self.total - done.min(self.total)) as f64 / per_minute.max(1e-9) * 60.0;
        let kept = match self.kept {
            0 => String::new(),
            k => format!(", {k} kept from before"),
        };
        let memory = super::resident_mib()
            .map(|now| format!(", {now:.0} MiB resident"))
            .unwrap_or_default();
        format!(
            "episodes {done}/{} ({:.0} %), {per_minute:.0} per minute, {} left{kept}{memory}",
            self.total,
            done as f64 / self.total.max(1) as f64 * 100.0,
            duration(left)
        )
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// `seconds` as `1 h 02 min`, `3 min 05 s` or `12 s`.
pub fn duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(duration(12.4), "12 s");
        assert_eq!(duration(185.0), "3 min 05 s");
        assert_eq!(duration(3720.0), "1 h 02 min");
    }

    #[test]
    fn a_log_line_gives_done_rate_and_time_left() {
        let progress = Progress::new(200, 50, Duration::from_secs(30), false);
        let line = progress.line(100);
        assert!(line.starts_with("episodes 100/200 (50 %), "), "{line}");
        assert!(line.contains(" left, 50 kept from before"), "{line}");
    }
}
