//! The recording sessions of the app's scene and what to tell the user.
//!
//! [`Recorder`]: the recording sessions of the app's scene (their files, runs and rows)
//! and what to tell the user about them.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use adof_data::reference_data::COLUMNS;
use adof_gripper::ControlSettings;
use bevy::prelude::*;

use crate::log::{EndLine, LOG_FORMAT, LOG_VERSION, LogLine, SessionLine};
use crate::recovery::{free_name, recover_partials};
use crate::sink::LineFile;

/// The host application's own settings (the demo's model and observation, say) that a
/// session line records beside the control settings; empty unless the host sets them.
#[derive(Resource, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct HostSettings(pub serde_json::Map<String, serde_json::Value>);

/// The session line's settings: the control settings' keys, then the host's.
fn session_settings(settings: &ControlSettings, host: &HostSettings) -> serde_json::Value {
    let mut all = match serde_json::to_value(settings) {
        Ok(serde_json::Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    for (key, value) in &host.0 {
        match (all.get_mut(key), value) {
            (Some(serde_json::Value::Object(mine)), serde_json::Value::Object(theirs)) => {
                mine.extend(theirs.clone());
            }
            _ => {
                all.insert(key.clone(), value.clone());
            }
        }
    }
    serde_json::Value::Object(all)
}

/// Starts or stops the recording.
#[derive(Message, Debug, Clone, PartialEq, Eq)]
pub enum RecordingRequest {
    /// Start a session (files `NAME.csv` and `NAME.jsonl`; default name
    /// `session-YYYYMMDD-HHMMSS`, UTC).
    Start {
        /// The files' stem.
        name: Option<String>,
    },
    /// Finish the session: its files move into place.
    Stop,
    /// Start when stopped, stop when recording.
    Toggle,
}

/// One open session: its two files and where it stands.
#[derive(Debug)]
pub(crate) struct Session {
    pub(crate) name: String,
    pub(crate) csv: LineFile,
    pub(crate) log: LineFile,
    pub(crate) started: Instant,
    pub(crate) run: u32,
    pub(crate) steps: u64,
    /// A run line was written and the scene has not been reset since.
    pub(crate) in_run: bool,
    pub(crate) switches: u64,
    pub(crate) option: u8,
}

impl Session {
    pub(crate) fn write(&mut self, line: &LogLine) {
        self.log.push(&line.to_json());
    }

    fn error(&self) -> Option<&str> {
        self.csv.error().or(self.log.error())
    }

    fn pending(&self) -> usize {
        self.csv.pending_lines() + self.log.pending_lines()
    }

    fn finish(&mut self) -> Result<[PathBuf; 2], crate::sink::FinishError> {
        Ok([self.csv.finish()?, self.log.finish()?])
    }
}

/// The recorder: where sessions go, the open one, those still being finished, and what to
/// tell the user.
#[derive(Resource, Debug, Reflect)]
#[reflect(Debug, from_reflect = false)]
pub struct Recorder {
    folder: PathBuf,
    retry_interval: Duration,
    pub(crate) restart_on_start: bool,
    #[reflect(ignore)]
    pub(crate) session: Option<Session>,
    /// Stopped sessions whose files could not be finished yet (retried).
    #[reflect(ignore)]
    closing: Vec<Session>,
    saved: Vec<PathBuf>,
    message: Option<String>,
    /// Partial files of earlier processes were looked for (once, at the first start).
    recovered: bool,
}

impl Recorder {
    /// A recorder writing into `folder`.
    pub fn new(folder: PathBuf, retry_interval: Duration, restart_on_start: bool) -> Self {
        Self {
            folder,
            retry_interval,
            restart_on_start,
            session: None,
            closing: Vec::new(),
            saved: Vec::new(),
            message: None,
            recovered: false,
        }
    }

    /// The folder sessions are written into.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// Whether a session is open.
    pub fn is_recording(&self) -> bool {
        self.session.is_some()
    }

    /// Runs and step rows of the open session.
    pub fn progress(&self) -> Option<(u32, u64)> {
        self.session.as_ref().map(|s| (s.run, s.steps))
    }

    /// Files finished and moved into place so far.
    pub fn saved(&self) -> &[PathBuf] {
        &self.saved
    }

    /// The first write error of the open or closing sessions, if any.
    pub fn error(&self) -> Option<String> {
        self.session.iter().chain(&self.closing).find_map(|s| {
            s.error()
                .map(|e| format!("{e} ({} lines kept in memory, retrying)", s.pending()))
        })
    }

    /// One line for the screen: recording state, error or the last message.
    pub fn status_line(&self) -> Option<String> {
        if let Some(error) = self.error() {
            return Some(format!("recording: cannot write {error}"));
        }
        match &self.session {
            Some(s) => Some(format!("REC {} run {}, {} rows", s.name, s.run, s.steps)),
            None => self.message.clone(),
        }
    }

    /// Opens a session now (a no-op while one is open). Its first run starts at the next
    /// reset of the scene; [`RecordingRequest::Start`] also restarts the run when the
    /// plugin is so set.
    pub fn start(
        &mut self,
        name: Option<String>,
        settings: &ControlSettings,
        host: &HostSettings,
        step_hz: f64,
    ) {
        if self.session.is_some() {
            return;
        }
        let mut notes = Vec::new();
        // Only at the first start: later partial files are this process's own.
        let recovery = if self.recovered {
            Ok(Vec::new())
        } else {
            self.recovered = true;
            recover_partials(&self.folder)
        };
        match recovery {
            Ok(recovered) if !recovered.is_empty() => notes.push(format!(
                "recovered {} file(s) of an interrupted session",
                recovered.len()
            )),
            Ok(_) => {}
            Err(error) => notes.push(format!("cannot recover partial files: {error}")),
        }
        let mut name = name.unwrap_or_else(|| format!("session-{}", utc_stamp(SystemTime::now())));
        let csv_path = |name: &str| self.folder.join(format!("{name}.csv"));
        if csv_path(&name).exists() || self.folder.join(format!("{name}.jsonl")).exists() {
            let free = free_name(&csv_path(&name), "2");
            name = free
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
        }
        let mut session = Session {
            csv: LineFile::new(csv_path(&name), self.retry_interval),
            log: LineFile::new(
                self.folder.join(format!("{name}.jsonl")),
                self.retry_interval,
            ),
            name: name.clone(),
            started: Instant::now(),
            run: 0,
            steps: 0,
            in_run: false,
            switches: 0,
            option: settings.option.number(),
        };
        session.csv.push(&COLUMNS.join(","));
        let started_unix_s = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        session.write(&LogLine::Session(SessionLine {
            format: LOG_FORMAT.into(),
            version: LOG_VERSION,
            name: name.clone(),
            started_unix_s,
            step_hz,
            settings: session_settings(settings, host),
        }));
        notes.insert(0, format!("recording {name}"));
        info!("{}", notes.join("; "));
        self.message = Some(notes.join("; "));
        self.session = Some(session);
    }

    /// Closes the open session now: its files are finished and moved into place (retried
    /// while that fails).
    pub fn stop(&mut self) {
        if let Some(mut session) = self.session.take() {
            session.write(&LogLine::End(EndLine {
                runs: session.run,
                steps: session.steps,
            }));
            self.closing.push(session);
            self.finish_closing();
        }
    }

    /// Tries again to finish stopped sessions; keeps those that still fail.
    fn finish_closing(&mut self) {
        let mut still = Vec::new();
        for mut session in std::mem::take(&mut self.closing) {
            match session.finish() {
                Ok(paths) => {
                    let text = format!(
                        "saved {} and {} ({} runs, {} rows)",
                        paths[0].display(),
                        paths[1].display(),
                        session.run,
                        session.steps
                    );
                    info!("{text}");
                    self.message = Some(text);
                    self.saved.extend(paths);
                }
                Err(error) => {
                    warn!("recording {}: {error}", session.name);
                    still.push(session);
                }
            }
        }
        self.closing = still;
    }

    /// Retries writing what waits in memory, and finishing stopped sessions.
    pub(crate) fn retry(&mut self) {
        if let Some(session) = &mut self.session
            && session.pending() > 0
        {
            session.csv.retry();
            session.log.retry();
        }
        if !self.closing.is_empty() {
            self.finish_closing();
        }
    }
}

/// `YYYYMMDD-HHMMSS` in UTC.
pub fn utc_stamp(time: SystemTime) -> String {
    let secs = time.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rest) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}
