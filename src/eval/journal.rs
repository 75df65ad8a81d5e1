//! A run's finished episodes kept on disk as they finish, and read back to resume.
//!
//! While `adof eval --out DIR` runs, each finished episode's row is appended to
//! `DIR/episodes.csv.partial` (the `episodes.csv` format, rows in the order they finish)
//! and handed to the system at once, so a kill, a preemption or a crash keeps every
//! finished episode and at most one torn last line. Rows that cannot be written (a full
//! disk, a read-only volume) wait in memory, up to a bound, as the recorder's do
//! ([`adof_record::sink::LineFile`]). When the run ends, `episodes.csv` is written in the
//! order of the run's episodes and the partial file goes. `--resume` reads the partial
//! file (or a finished `episodes.csv`) back, drops a torn last line with a warning, and
//! runs only the episodes not in it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use adof_eval::{EpisodeResult, EpisodeSource, EpisodeSpec};
use adof_record::sink::{LineFile, partial_path};

use super::report::{columns_for, parse_csv};
use crate::error::{AppError, AppResult};

/// The report's episode table; its journal is the same name with `.partial`.
pub const EPISODES: &str = "episodes.csv";

/// The journal of a run into `dir`: `episodes.csv.partial` while the run goes on.
pub fn journal_path(dir: &Path) -> PathBuf {
    partial_path(&dir.join(EPISODES))
}

/// How long a journal waits after a failed write before it tries again.
const RETRY_INTERVAL: Duration = Duration::from_secs(5);

/// What identifies an episode within a run: option, user, seed, and the person's file and
/// run for people users.
pub type EpisodeKey = (u8, String, u64, Option<String>, Option<usize>);

/// The key of a finished episode.
pub fn result_key(result: &EpisodeResult) -> EpisodeKey {
    (
        result.option,
        result.user.clone(),
        result.seed,
        result.file.clone(),
        result.sequence,
    )
}

/// The key of the episode `spec` runs.
pub fn spec_key(spec: &EpisodeSpec) -> EpisodeKey {
    (
        spec.option.number(),
        spec.user.name.clone(),
        spec.seed,
        spec.person.as_ref().map(|p| p.file.clone()),
        spec.person.as_ref().map(|p| p.sequence),
    )
}

/// `option N, user U, seed S` (and the person's file and run), as errors name an episode.
pub fn describe(key: &EpisodeKey) -> String {
    let (option, user, seed, file, sequence) = key;
    match (file, sequence) {
        (Some(file), Some(sequence)) => {
            format!("option {option}, user {user}, seed {seed} ({file}, run {sequence})")
        }
        _ => format!("option {option}, user {user}, seed {seed}"),
    }
}

/// The episodes a folder already holds, and a torn line dropped from it.
#[derive(Debug, Default)]
pub struct Finished {
    /// The finished episodes: their index in the run's specs and result, by index.
    pub results: Vec<(usize, EpisodeResult)>,
    /// A torn last line that was dropped: the file and its line.
    pub torn: Option<(PathBuf, usize)>,
}

impl Finished {
    /// How many episodes finished.
    pub fn count(&self) -> usize {
        self.results.len()
    }
}

/// Reads the finished episodes of `dir` for a run of `specs`: its journal if there is one
/// (a torn last line dropped), else a finished `episodes.csv`, else none. A row that is
/// not one of the run's episodes, or one given twice, is an error naming file and line.
pub fn read_finished(dir: &Path, specs: &dyn EpisodeSource) -> AppResult<Finished> {
    let table = dir.join(EPISODES);
    let partial = journal_path(dir);
    let (path, mut bytes) = if partial.exists() {
        (partial.clone(), adof_data::table::read_bytes(&partial)?)
    } else if table.exists() {
        (table.clone(), adof_data::table::read_bytes(&table)?)
    } else {
        return Ok(Finished::default());
    };
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let torn = (whole < bytes.len()).then(|| (path.clone(), line_count(&bytes[..whole]) + 1));
    bytes.truncate(whole);
    let index: HashMap<EpisodeKey, usize> = (0..specs.count())
        .map(|i| (spec_key(&specs.spec(i)), i))
        .collect();
    let mut results: Vec<Option<EpisodeResult>> = vec![None; specs.count()];
    if bytes.is_empty() {
        return Ok(Finished {
            results: Vec::new(),
            torn,
        });
    }
    for (row, result) in parse_csv(&path, &bytes)?.into_iter().enumerate() {
        // Row k of the table is on line k + 2 (after the header; no blank lines written).
        let line = row + 2;
        let key = result_key(&result);
        let Some(&slot) = index.get(&key) else {
            return Err(AppError::Input(format!(
                "{}, line {line}: {} is not an episode of this run",
                path.display(),
                describe(&key)
            )));
        };
        if results[slot].replace(result).is_some() {
            return Err(AppError::Input(format!(
                "{}, line {line}: {} is in the file twice",
                path.display(),
                describe(&key)
            )));
        }
    }
    let results = results
        .into_iter()
        .enumerate()
        .filter_map(|(i, r)| r.map(|r| (i, r)))
        .collect();
    Ok(Finished { results, torn })
}

/// Lines in `bytes` (each ended by a newline).
fn line_count(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

/// The journal a running evaluation appends its finished episodes to.
#[derive(Debug)]
pub struct Journal {
    file: Mutex<LineFile>,
    /// Episodes in the journal (or waiting in memory to be written to it).
    rows: AtomicUsize,
}

impl Journal {
    /// The journal of `dir`: continued where a stopped run left it (its whole lines kept,
    /// `kept` rows in them), or started with the header of a people run or not.
    pub fn open(dir: &Path, people: bool, kept: usize) -> AppResult<Self> {
        adof_data::files::create_folder(dir)?;
        let table = dir.join(EPISODES);
        let (mut file, bytes) = LineFile::continuing(table.clone(), RETRY_INTERVAL)
            .map_err(adof_data::FileError::read(&journal_path(dir)))?;
        if bytes.is_empty() {
            file.push(&columns_for(people).join(","));
        }
        let journal = Self {
            file: Mutex::new(file),
            rows: AtomicUsize::new(kept),
        };
        journal.check()?;
        Ok(journal)
    }

    /// Appends `result`'s row and writes it (or keeps it in memory while the disk fails).
    pub fn append(&self, result: &EpisodeResult) -> AppResult<()> {
        let line = adof_data::table::record_line(result)?;
        let mut file = self.lock();
        file.push(&line);
        self.rows.fetch_add(1, Ordering::SeqCst);
        match file.refused_lines() {
            0 => Ok(()),
            _ => Err(AppError::Input(
                file.error().unwrap_or("rows refused").to_string(),
            )),
        }
    }

    /// The last write error, naming the file, while rows wait in memory.
    pub fn error(&self) -> Option<String> {
        self.lock().error().map(str::to_string)
    }

    /// An error if the journal cannot be written now (named file and reason).
    pub fn check(&self) -> AppResult<()> {
        let mut file = self.lock();
        match file.flush() {
            Some(error) => Err(AppError::Input(error.to_string())),
            None => Ok(()),
        }
    }

    /// Episodes in the journal.
    pub fn rows(&self) -> usize {
        self.rows.load(Ordering::SeqCst)
    }

    /// The journal's file, locked: no row is written while the guard lives (a stop holds
    /// it, so the process ends between two rows).
    pub fn lock(&self) -> MutexGuard<'_, LineFile> {
        self.file.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Where the journal lies.
    pub fn path(&self) -> PathBuf {
        partial_path(self.lock().path())
    }

    /// Writes what waits and removes the journal once `episodes.csv` is in place (call
    /// after writing it).
    pub fn close(self) -> AppResult<()> {
        let mut file = self
            .file
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner);
        if let Some(error) = file.flush() {
            return Err(AppError::Input(error.to_string()));
        }
        let partial = partial_path(file.path());
        drop(file);
        std::fs::remove_file(&partial).map_err(adof_data::FileError::write(&partial))?;
        Ok(())
    }
}
