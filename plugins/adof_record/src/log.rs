//! The session log: one JSON object per line, and its reader.
//!
//! The session log: one JSON object per line (`adof-log` version 1), documented in the
//! crate's README. A session line, then per run a run line, one step line per physics
//! step and event lines; an end line when the session was closed normally.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The value of [`SessionLine::format`].
pub const LOG_FORMAT: &str = "adof-log";
/// The version this crate writes and reads.
pub const LOG_VERSION: u32 = 1;

/// A pose in the world frame: x and y in pixels (origin at the arena's centre, y up),
/// angle in radians (counter-clockwise).
pub type WorldPose = [f32; 3];

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LogLine {
    /// First line: what was recorded and how.
    Session(SessionLine),
    /// A run starts (the scene was reset to `layout`).
    Run(RunLine),
    /// One physics step: the state before it and the command applied during it.
    Step(StepLine),
    /// Something happened at the end of a step.
    Event(EventLine),
    /// The session was closed normally.
    End(EndLine),
}

/// The session line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionLine {
    /// Always [`LOG_FORMAT`].
    pub format: String,
    /// [`LOG_VERSION`].
    pub version: u32,
    /// The session's name (the files' stem).
    pub name: String,
    /// Seconds since 1970-01-01 UTC when it started.
    pub started_unix_s: f64,
    /// Physics steps per second.
    pub step_hz: f64,
    /// The control settings at the start (TOML keys as JSON).
    pub settings: serde_json::Value,
}

/// Where everything stands at a run's start (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LayoutRecord {
    /// The gripper.
    pub gripper: WorldPose,
    /// Small and large box.
    pub boxes: [WorldPose; 2],
    /// The goal's position.
    pub goal: [f32; 2],
}

/// A run line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLine {
    /// 1-based run number in the session.
    pub run: u32,
    /// The scene's layout seed.
    pub seed: u64,
    /// Boxes with spikes.
    pub spikes: bool,
    /// Control option 1-5.
    pub option: u8,
    /// The poses the scene was reset to.
    pub layout: LayoutRecord,
}

/// The device input of a step (see `adof_gripper::DeviceInput`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputRecord {
    /// The eight cardinal buttons as -1/0/+1 per cardinal DoF.
    pub cardinal_buttons: [f32; 4],
    /// The four DoF buttons as -1/0/+1 per offered DoF.
    pub dof_buttons: [f32; 2],
    /// Stick and trigger axes.
    pub axes: [f32; 4],
}

/// A step line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLine {
    /// The run.
    pub run: u32,
    /// 0-based step in the run.
    pub step: u64,
    /// Scene seconds since the run's start.
    pub t: f64,
    /// Wall-clock seconds since the session's start.
    pub wall_s: f64,
    /// Control option 1-5.
    pub option: u8,
    /// Boxes with spikes.
    pub spikes: bool,
    /// What the device gave.
    pub input: InputRecord,
    /// The cardinal command applied during the step: forward, sideways, rotation, grasp.
    pub command: [f32; 4],
    /// Poses before the step: gripper, left finger, right finger, small box, large box.
    pub poses: [WorldPose; 5],
    /// The offered DoFs, one array of 4 per input DoF.
    pub dofs: Vec<Vec<f64>>,
    /// Eigenvalues (weights) of the current adaptive DoF set, largest first.
    pub eigenvalues: Vec<f64>,
}

/// What an event line reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// Both fingers touch box `box_index`.
    Grasp,
    /// The fingers let box `box_index` go.
    Release,
    /// Box `box_index` lies on the goal.
    Delivered,
    /// The run's task is complete.
    Complete,
    /// The offered DoFs switched (idle switch or a request).
    ModeSwitch,
    /// The control option changed to `option`.
    Option,
}

/// An event line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventLine {
    /// The run.
    pub run: u32,
    /// The step at whose end it happened.
    pub step: u64,
    /// Scene seconds at the end of that step.
    pub t: f64,
    /// What happened.
    pub event: EventKind,
    /// The box, for grasp, release and delivery.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_index: Option<usize>,
    /// The new option, for an option change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub option: Option<u8>,
}

/// The end line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndLine {
    /// Runs recorded.
    pub runs: u32,
    /// Step lines written.
    pub steps: u64,
}

/// A run read back: its header, steps and events.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRun {
    /// The run line.
    pub header: RunLine,
    /// Its steps, in order.
    pub steps: Vec<StepLine>,
    /// Its events, in order.
    pub events: Vec<EventLine>,
}

/// A log read back.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedSession {
    /// The session line.
    pub session: SessionLine,
    /// The runs.
    pub runs: Vec<RecordedRun>,
    /// Whether the end line was there (false: the session was interrupted; everything
    /// up to the last whole line is kept).
    pub ended: bool,
}

/// What is wrong with a log file, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct LogError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line (0: the whole file).
    pub line: usize,
    /// What is wrong (serde names the field).
    pub message: String,
}

impl std::fmt::Display for LogError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for LogError {}

/// Reads a session log. A last line without its newline (a kill mid-write) is ignored.
pub fn read_log(path: &Path) -> Result<RecordedSession, LogError> {
    let text = std::fs::read_to_string(path).map_err(|e| LogError {
        file: path.to_path_buf(),
        line: 0,
        message: format!("cannot read: {e}"),
    })?;
    parse_log(path, &text)
}

/// Parses a session log's `text` as [`read_log`] does; `path` only names it in errors.
pub fn parse_log(path: &Path, text: &str) -> Result<RecordedSession, LogError> {
    let error = |line: usize, message: String| LogError {
        file: path.to_path_buf(),
        line,
        message,
    };
    let whole = match text.rfind('\n') {
        Some(end) => &text[..=end],
        None => "",
    };
    let mut session = None;
    let mut runs: Vec<RecordedRun> = Vec::new();
    let mut ended = false;
    for (index, line) in whole.lines().enumerate() {
        let number = index + 1;
        if line.trim().is_empty() {
            continue;
        }
        let parsed: LogLine =
            serde_json::from_str(line).map_err(|e| error(number, e.to_string()))?;
        if let Some(field) = parsed.non_finite_field() {
            // A number beyond f32's range reads as infinity, which no log can hold (JSON
            // writes it as null) and no replay can use.
            return Err(error(
                number,
                format!("field `{field}`: a number that is not finite or out of range"),
            ));
        }
        let in_run = |runs: &mut Vec<RecordedRun>, run: u32| -> Result<usize, LogError> {
            match runs.last() {
                Some(last) if last.header.run == run => Ok(runs.len() - 1),
                _ => Err(error(
                    number,
                    format!("field `run`: run {run} has no run line before it"),
                )),
            }
        };
        match parsed {
            LogLine::Session(line) if session.is_none() => {
                if line.format != LOG_FORMAT || line.version != LOG_VERSION {
                    return Err(error(
                        number,
                        format!(
                            "field `format`/`version`: expected {LOG_FORMAT} {LOG_VERSION}, found {} {}",
                            line.format, line.version
                        ),
                    ));
                }
                // The replay steps a scene at this rate: it must be one a scene can run.
                if !(line.step_hz.is_finite() && (1.0..=10_000.0).contains(&line.step_hz)) {
                    return Err(error(
                        number,
                        format!(
                            "field `step_hz`: {} is not a step rate (1 to 10000 steps per second)",
                            line.step_hz
                        ),
                    ));
                }
                session = Some(line);
            }
            _ if session.is_none() => {
                return Err(error(
                    number,
                    "the first line must be the session line".into(),
                ));
            }
            LogLine::Session(_) => return Err(error(number, "a second session line".into())),
            LogLine::Run(header) => runs.push(RecordedRun {
                header,
                steps: Vec::new(),
                events: Vec::new(),
            }),
            LogLine::Step(step) => {
                let run = in_run(&mut runs, step.run)?;
                let expected = runs[run].steps.len() as u64;
                if step.step != expected {
                    return Err(error(
                        number,
                        format!(
                            "field `step`: expected step {expected}, found {}",
                            step.step
                        ),
                    ));
                }
                runs[run].steps.push(step);
            }
            LogLine::Event(event) => {
                let run = in_run(&mut runs, event.run)?;
                runs[run].events.push(event);
            }
            LogLine::End(_) => ended = true,
        }
    }
    let session = session.ok_or_else(|| error(0, "empty log: no session line".into()))?;
    Ok(RecordedSession {
        session,
        runs,
        ended,
    })
}

impl RecordedSession {
    /// The session as log text that [`parse_log`] reads back equal: the session line,
    /// each run's line, steps and events, and the end line if it had one.
    pub fn to_log_text(&self) -> String {
        let mut lines = vec![LogLine::Session(self.session.clone())];
        for run in &self.runs {
            lines.push(LogLine::Run(run.header.clone()));
            lines.extend(run.steps.iter().cloned().map(LogLine::Step));
            lines.extend(run.events.iter().cloned().map(LogLine::Event));
        }
        if self.ended {
            lines.push(LogLine::End(EndLine {
                runs: self.runs.len() as u32,
                steps: self.runs.iter().map(|r| r.steps.len() as u64).sum(),
            }));
        }
        lines.iter().map(|line| line.to_json() + "\n").collect()
    }
}

impl LogLine {
    /// The first field holding a non-finite number, if any. Only the f32 fields can: JSON
    /// has no infinity, serde_json refuses an f64 out of range, but a number beyond f32's
    /// range reads into an f32 as infinity.
    pub fn non_finite_field(&self) -> Option<&'static str> {
        let finite = |values: &[f32]| values.iter().all(|v| v.is_finite());
        match self {
            Self::Run(line) => {
                let layout = &line.layout;
                let poses = [layout.gripper, layout.boxes[0], layout.boxes[1]];
                (!(poses.iter().all(|p| finite(p)) && finite(&layout.goal))).then_some("layout")
            }
            Self::Step(line) => {
                let input = &line.input;
                if !(finite(&input.cardinal_buttons)
                    && finite(&input.dof_buttons)
                    && finite(&input.axes))
                {
                    Some("input")
                } else if !finite(&line.command) {
                    Some("command")
                } else if !line.poses.iter().all(|p| finite(p)) {
                    Some("poses")
                } else {
                    None
                }
            }
            _ => None,
        }
    }

    /// The line as JSON (no newline).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("log lines are plain data")
    }
}
