//! Append-only line files that lose nothing, kept in memory when the disk fails.
//!
//! Append-only line files that lose nothing: every line is written to the file as it
//! comes (a crash or kill leaves every line written so far), lines that cannot be written
//! (full disk, unwritable folder) wait in memory and are retried, up to
//! [`MAX_PENDING_BYTES`] (past it new lines are refused and counted, and [`LineFile::error`]
//! says how many), and the file lives under a `.partial` name until it is finished, when
//! one rename moves it into place.

use std::collections::VecDeque;
use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Appended to a file's name while it is being written.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// `path` with [`PARTIAL_SUFFIX`] appended.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(PARTIAL_SUFFIX);
    PathBuf::from(name)
}

/// How many bytes of lines a [`LineFile`] keeps in memory while it cannot write them (at a
/// recording's 30 rows a second of about 100 bytes, over five hours).
pub const MAX_PENDING_BYTES: usize = 64 << 20;

/// A text file written line by line under its partial name.
#[derive(Debug)]
pub struct LineFile {
    path: PathBuf,
    partial: PathBuf,
    file: Option<File>,
    /// Bytes known to be in the file: only whole lines.
    written: u64,
    /// Lines (with their newline) not written yet, oldest first.
    pending: VecDeque<String>,
    /// Their bytes.
    pending_bytes: usize,
    /// At most this many pending bytes are kept.
    pending_limit: usize,
    /// Lines refused because `pending_limit` was reached.
    refused: u64,
    /// The last write error.
    error: Option<String>,
    /// How many lines were refused, once one was.
    refusal: Option<String>,
    retry_interval: Duration,
    next_retry: Option<Instant>,
    opened_once: bool,
}

impl LineFile {
    /// A file that will end up at `path`; nothing is touched until the first write.
    /// After a failure, writing is tried again at most every `retry_interval`.
    pub fn new(path: PathBuf, retry_interval: Duration) -> Self {
        Self {
            partial: partial_path(&path),
            path,
            file: None,
            written: 0,
            pending: VecDeque::new(),
            pending_bytes: 0,
            pending_limit: MAX_PENDING_BYTES,
            refused: 0,
            error: None,
            refusal: None,
            retry_interval,
            next_retry: None,
            opened_once: false,
        }
    }

    /// A file that goes on where the partial file of `path` (left by a stopped or killed
    /// run) ends: its whole lines are kept, a torn last line is cut off at the first
    /// write. Returns the file and the whole lines' bytes; an absent partial file starts
    /// empty, as [`LineFile::new`] does.
    pub fn continuing(path: PathBuf, retry_interval: Duration) -> std::io::Result<(Self, Vec<u8>)> {
        let mut file = Self::new(path, retry_interval);
        let mut bytes = match std::fs::read(&file.partial) {
            Ok(bytes) => bytes,
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
                return Ok((file, Vec::new()));
            }
            Err(error) => return Err(error),
        };
        bytes.truncate(bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1));
        file.written = bytes.len() as u64;
        file.opened_once = true;
        Ok((file, bytes))
    }

    /// The same file keeping at most `bytes` of unwritten lines in memory.
    pub fn with_pending_limit(self, bytes: usize) -> Self {
        Self {
            pending_limit: bytes,
            ..self
        }
    }

    /// Lines refused while the memory for unwritten lines was full: they are not in the
    /// file, and [`Self::error`] says so.
    pub fn refused_lines(&self) -> u64 {
        self.refused
    }

    /// Where the finished file goes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Lines waiting in memory because they could not be written yet.
    pub fn pending_lines(&self) -> usize {
        self.pending.len()
    }

    /// The last write error, until a write succeeds again; after that, if lines were
    /// refused, a note of how many.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref().or(self.refusal.as_deref())
    }

    /// Queues `line` (without its newline) and writes what is queued, unless a retry after
    /// a failure is not due yet.
    pub fn push(&mut self, line: &str) {
        let size = line.len() + 1;
        if self.pending_bytes + size > self.pending_limit {
            // No room: try writing first, and refuse the line if that does not make room.
            self.retry();
            if self.pending_bytes + size > self.pending_limit {
                self.refused += 1;
                self.refusal = Some(format!(
                    "{}: {} line(s) not recorded: the {} bytes that could not be written yet fill the memory kept for them",
                    self.partial.display(),
                    self.refused,
                    self.pending_bytes
                ));
                return;
            }
        }
        let mut text = String::with_capacity(line.len() + 1);
        text.push_str(line);
        text.push('\n');
        self.pending_bytes += text.len();
        self.pending.push_back(text);
        if self.next_retry.is_none_or(|at| Instant::now() >= at) {
            self.flush();
        }
    }

    /// Writes what waits in memory if a retry is due.
    pub fn retry(&mut self) {
        if !self.pending.is_empty() && self.next_retry.is_none_or(|at| Instant::now() >= at) {
            self.flush();
        }
    }

    /// Writes every queued line now; on failure keeps them queued, cuts the file back to
    /// its last whole line and records the error.
    pub fn flush(&mut self) -> Option<&str> {
        match self.write_pending() {
            Ok(()) => {
                self.error = None;
                self.next_retry = None;
            }
            Err(error) => {
                // Reopened at the last whole line on the next try.
                self.file = None;
                self.error = Some(format!("{}: {error}", self.partial.display()));
                self.next_retry = Some(Instant::now() + self.retry_interval);
            }
        }
        self.error.as_deref()
    }

    fn open(&mut self) -> std::io::Result<&mut File> {
        if self.file.is_none() {
            if let Some(parent) = self.partial.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)?;
            }
            let mut options = OpenOptions::new();
            options.write(true).create(true);
            // A new file starts empty; a reopened one keeps its whole lines.
            options.truncate(!self.opened_once);
            let mut file = options.open(&self.partial)?;
            if self.opened_once {
                file.set_len(self.written)?;
            }
            file.seek(SeekFrom::Start(self.written))?;
            self.opened_once = true;
            self.file = Some(file);
        }
        Ok(self.file.as_mut().expect("opened above"))
    }

    fn write_pending(&mut self) -> std::io::Result<()> {
        if self.pending.is_empty() && self.file.is_some() {
            return Ok(());
        }
        let written = self.written;
        self.open()?;
        let file = self.file.as_mut().expect("opened above");
        let mut done = 0u64;
        let mut lines = 0;
        let mut result = Ok(());
        for line in &self.pending {
            if let Err(error) = file.write_all(line.as_bytes()) {
                // A line written in part is cut off, so the file stays whole lines.
                let _ = file.set_len(written + done);
                result = Err(error);
                break;
            }
            done += line.len() as u64;
            lines += 1;
        }
        self.written += done;
        self.pending_bytes -= done as usize;
        self.pending.drain(..lines);
        result
    }

    /// Writes what is queued, syncs the file to disk and renames it into place. On
    /// failure the file stays open under its partial name and can be finished later.
    pub fn finish(&mut self) -> Result<PathBuf, FinishError> {
        if let Some(error) = self.flush() {
            return Err(FinishError::Unwritten(error.to_string()));
        }
        let partial = self.partial.clone();
        self.open()
            .and_then(|file| file.sync_all())
            .map_err(adof_data::FileError::write(&partial))?;
        self.file = None;
        std::fs::rename(&self.partial, &self.path).map_err(|source| FinishError::Rename {
            from: self.partial.clone(),
            to: self.path.clone(),
            source,
        })?;
        Ok(self.path.clone())
    }
}

/// Why a recorded file could not be finished; its lines stay in memory and in the partial
/// file, and finishing can be tried again.
#[derive(Debug, thiserror::Error)]
pub enum FinishError {
    /// Queued lines could not be written (the message names the partial file).
    #[error("{0}")]
    Unwritten(String),
    /// The partial file could not be synced to disk.
    #[error(transparent)]
    Sync(#[from] adof_data::FileError),
    /// The partial file could not be moved into place.
    #[error("cannot move {} to {}: {source}", from.display(), to.display())]
    Rename {
        /// The partial file.
        from: PathBuf,
        /// The finished file's path.
        to: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fresh folder, removed when the test ends (kept alive by the returned guard).
    pub(crate) fn folder(name: &str) -> (tempfile::TempDir, PathBuf) {
        let guard = tempfile::Builder::new()
            .prefix(&format!("adof-sink-{name}-"))
            .tempdir()
            .unwrap();
        let dir = guard.path().to_path_buf();
        (guard, dir)
    }

    #[test]
    fn lines_are_on_disk_as_they_come_and_finish_renames() {
        let (_guard, dir) = folder("plain");
        let path = dir.join("a.csv");
        let mut file = LineFile::new(path.clone(), Duration::ZERO);
        file.push("one");
        file.push("two");
        // Before finishing, the partial file already holds both lines.
        let partial = std::fs::read_to_string(partial_path(&path)).unwrap();
        assert_eq!(partial, "one\ntwo\n");
        assert!(!path.exists());
        assert_eq!(file.finish().unwrap(), path);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "one\ntwo\n");
        assert!(!partial_path(&path).exists());
    }

    #[test]
    fn a_full_disk_keeps_lines_in_memory_until_writing_works_again() {
        if !Path::new("/dev/full").exists() {
            return;
        }
        let (_guard, dir) = folder("full");
        let path = dir.join("b.csv");
        // The partial name points at /dev/full: every write fails with ENOSPC.
        std::os::unix::fs::symlink("/dev/full", partial_path(&path)).unwrap();
        let mut file = LineFile::new(path.clone(), Duration::ZERO);
        file.push("a");
        let error = file.error().expect("a write error").to_string();
        assert!(error.contains("b.csv.partial"), "{error}");
        assert!(error.to_lowercase().contains("space"), "{error}");
        // (Retries on /dev/full fail too, on cutting the file back to its whole lines.)
        file.push("b");
        file.push("c");
        assert!(file.error().is_some());
        assert_eq!(file.pending_lines(), 3);
        assert!(file.finish().is_err());
        // Space again: the queued lines land, in order, and the file moves into place.
        std::fs::remove_file(partial_path(&path)).unwrap();
        file.push("d");
        assert_eq!(file.error(), None);
        assert_eq!(file.finish().unwrap(), path);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a\nb\nc\nd\n");
    }

    #[test]
    fn lines_past_the_memory_limit_are_refused_counted_and_told() {
        let (_guard, dir) = folder("limit");
        std::fs::write(dir.join("not-a-folder"), "").unwrap();
        let path = dir.join("not-a-folder").join("d.csv");
        // Room for two lines of "xxxx\n".
        let mut file = LineFile::new(path.clone(), Duration::ZERO).with_pending_limit(10);
        for line in ["xxx1", "xxx2", "xxx3", "xxx4"] {
            file.push(line);
        }
        assert_eq!((file.pending_lines(), file.refused_lines()), (2, 2));
        // The write error is told first; the folder is made writable again...
        assert!(file.error().unwrap().contains("d.csv.partial"));
        std::fs::remove_file(dir.join("not-a-folder")).unwrap();
        // ...and the kept lines land, the refused ones stay told.
        file.push("xxx5");
        let note = file.error().expect("the refusal note").to_string();
        assert!(note.contains("2 line(s) not recorded"), "{note}");
        assert_eq!(file.finish().unwrap(), path);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "xxx1\nxxx2\nxxx5\n"
        );
    }

    #[test]
    fn an_unwritable_folder_is_an_error_naming_the_file() {
        let (_guard, dir) = folder("unwritable");
        std::fs::write(dir.join("not-a-folder"), "").unwrap();
        let path = dir.join("not-a-folder").join("c.csv");
        let mut file = LineFile::new(path, Duration::from_secs(3600));
        file.push("x");
        file.push("y");
        let error = file.error().expect("an error");
        assert!(error.contains("c.csv.partial"), "{error}");
        // Within the retry interval nothing is tried: both lines wait.
        assert_eq!(file.pending_lines(), 2);
    }

    #[test]
    fn a_continued_file_keeps_its_whole_lines_and_cuts_a_torn_one() {
        let (_guard, dir) = folder("continue");
        let path = dir.join("e.csv");
        std::fs::write(partial_path(&path), "h\n1\n2\n3-torn").unwrap();
        let (mut file, kept) = LineFile::continuing(path.clone(), Duration::ZERO).unwrap();
        assert_eq!(kept, b"h\n1\n2\n");
        file.push("3");
        assert_eq!(file.finish().unwrap(), path);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "h\n1\n2\n3\n");
        // Nothing to continue: an empty start.
        let (_, kept) = LineFile::continuing(dir.join("f.csv"), Duration::ZERO).unwrap();
        assert!(kept.is_empty());
    }
}
