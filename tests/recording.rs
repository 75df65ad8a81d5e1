//! Recording writes rows the reader takes and a log that replays.
//!
//! Recording: a headless app driven by a simulated user writes reference rows that the
//! data reader takes and a log that replays to the same poses; write failures keep every
//! row in memory until the folder works again; a damaged log is caught by the replay.

use std::path::Path;
use std::time::Duration;

use adof::demo_actions::{DemoActionsPlugin, DemoRequests};
use adof_data::reference_data::read_file;
use adof_gripper::{ControlOption, ControlPlugin, ControlSettings};
use adof_record::log::{EventKind, LogLine};
use adof_record::{
    RecordPlugin, Recorder, RecordingRequest, ReplayTolerance, read_log, replay_headless,
};
use adof_sim::frames::Pose2;
use adof_sim::{GripperState, SimPlugin};
use adof_users::{SimulatedUser, SimulatedUserPlugin, UserProfile};
use bevy::prelude::*;

use crate::common::*;

/// A headless app with an expert on option 2 (four buttons, cardinal pairs: no model
/// needed), recording into `folder`.
fn recording_app(folder: &Path, seed: u64) -> App {
    let settings = ControlSettings {
        option: ControlOption::CardinalPairs,
        ..default()
    };
    let mut app = app((
        SimPlugin {
            seed,
            ..SimPlugin::original_rate()
        },
        ControlPlugin::headless(settings),
        DemoActionsPlugin { devices: false },
        SimulatedUserPlugin,
        RecordPlugin {
            folder: folder.to_path_buf(),
            retry_interval: Duration::ZERO,
            restart_on_start: true,
        },
    ));
    let (_, parts) = first_scene(&mut app);
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(SimulatedUser::new(UserProfile::expert(), seed));
    app
}

fn request(app: &mut App, request: RecordingRequest) {
    app.world_mut().write_message(request);
}

/// Starts recording as `name`: the next update starts a fresh scene, whose gripper gets
/// an expert again; returns the new gripper.
fn start(app: &mut App, name: &str, seed: u64) -> Entity {
    let name = Some(name.to_string());
    request(app, RecordingRequest::Start { name });
    step(app, 1);
    let (_, parts) = first_scene(app);
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(SimulatedUser::new(UserProfile::expert(), seed));
    parts.gripper
}

/// Records two runs (the second after a restart) of `steps` steps each after `before`
/// steps of play, and stops.
fn record_two_runs(app: &mut App, before: usize, steps: usize) {
    step(app, before);
    let gripper = start(app, "two-runs", 1);
    step(app, steps - 1);
    let mut requests = app.world_mut().get_mut::<DemoRequests>(gripper).unwrap();
    requests.restart = true;
    step(app, steps);
    request(app, RecordingRequest::Stop);
    step(app, 1);
}

#[test]
fn a_recording_reads_as_reference_data_and_replays_to_the_recorded_poses() {
    let folder = scratch_dir("record-replay");
    let mut app = recording_app(&folder, 5);
    // Played before the recording starts: the history the replay does not have.
    record_two_runs(&mut app, 120, 1500);
    let recorder = app.world().resource::<Recorder>();
    assert_eq!(recorder.saved().len(), 2, "{:?}", recorder.status_line());
    assert!(!folder.join("two-runs.csv.partial").exists());

    let sequences = read_file(&folder.join("two-runs.csv")).unwrap();
    let session = read_log(&folder.join("two-runs.jsonl")).unwrap();
    assert!(session.ended);
    assert_eq!(session.runs.len(), 2);
    assert_eq!(sequences.len(), 2);
    for (sequence, run) in sequences.iter().zip(&session.runs) {
        // One row per step (the step that takes the stop request may add one).
        assert_eq!(sequence.rows.len(), run.steps.len());
        assert!(
            (1499..=1502).contains(&run.steps.len()),
            "{}",
            run.steps.len()
        );
        // The CSV row is the log's world poses seen from the gripper.
        for (row, step) in sequence.rows.iter().zip(&run.steps).step_by(50) {
            let pose = |p: [f32; 3]| Pose2::new(Vec2::new(p[0], p[1]), p[2]);
            let goal = Vec2::from(run.header.layout.goal);
            let boxes = [pose(step.poses[3]), pose(step.poses[4])];
            let state = GripperState::from_world(step.command, pose(step.poses[0]), goal, boxes);
            let expected = state.to_reference_row();
            for (a, b) in row.to_array().iter().zip(expected.to_array()) {
                assert!((a - b).abs() < 1e-4, "{row:?} vs {expected:?}");
            }
        }
        assert!(sequence.rows.iter().filter(|r| r.is_labelled()).count() > 100);
    }
    // The expert grasps within the first run.
    let events: Vec<EventKind> = session.runs[0].events.iter().map(|e| e.event).collect();
    assert!(events.contains(&EventKind::Grasp), "{events:?}");
    assert_ne!(session.runs[0].header.seed, session.runs[1].header.seed);

    let report = replay_headless(&session, ReplayTolerance::default());
    println!("{}", report.summary());
    assert!(report.reproduced(), "{}", report.summary());
    assert_eq!(
        report.compared,
        (session.runs[0].steps.len() + session.runs[1].steps.len() - 2) as u64
    );
    // Twice the same: replay is deterministic.
    assert_eq!(
        replay_headless(&session, ReplayTolerance::default()),
        report
    );
}

#[test]
fn a_damaged_log_fails_the_replay_at_the_damaged_step_and_names_bad_lines() {
    let folder = scratch_dir("record-damaged");
    let mut app = recording_app(&folder, 9);
    record_two_runs(&mut app, 0, 200);
    let path = folder.join("two-runs.jsonl");
    let mut session = read_log(&path).unwrap();
    // A recorded box pose moved by 2 px at run 2, step 100.
    session.runs[1].steps[100].poses[3][0] += 2.0;
    let report = replay_headless(&session, ReplayTolerance::default());
    assert_eq!(report.first_divergence, Some((2, 100)));
    assert!(!report.reproduced());

    // A line cut in the middle is an error naming file and line.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let cut = &lines[5][..lines[5].len() / 2];
    lines[5] = cut;
    let damaged = folder.join("damaged.jsonl");
    std::fs::write(&damaged, lines.join("\n") + "\n").unwrap();
    let error = read_log(&damaged).unwrap_err().to_string();
    assert!(error.contains("damaged.jsonl:6:"), "{error}");
    // A torn last line (a kill mid-write) is not an error: it is left out.
    let torn = folder.join("torn.jsonl");
    std::fs::write(&torn, format!("{}\n{cut}", lines[..5].join("\n"))).unwrap();
    assert!(read_log(&torn).is_ok());
    // A session line whose step rate no scene can run is refused, naming line and field.
    for bad in [0.0, -30.0, 1e300] {
        let mut first: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
        first["step_hz"] = serde_json::json!(bad);
        let mut edited = lines.clone();
        let first = first.to_string();
        edited[0] = &first;
        let odd = folder.join("odd-rate.jsonl");
        std::fs::write(&odd, edited[..5].join("\n") + "\n").unwrap();
        let error = read_log(&odd).unwrap_err().to_string();
        assert!(
            error.contains("odd-rate.jsonl:1: field `step_hz`"),
            "{error}"
        );
    }
    // Session lines are tagged by kind.
    assert!(matches!(
        serde_json::from_str::<LogLine>(text.lines().next().unwrap()).unwrap(),
        LogLine::Session(_)
    ));
}

#[test]
fn an_unwritable_folder_is_reported_the_run_goes_on_and_no_row_is_lost() {
    let root = scratch_dir("record-unwritable");
    let blocked = root.join("recordings");
    // A file where the folder should be: every write fails.
    std::fs::write(&blocked, "not a folder").unwrap();
    let mut app = recording_app(&blocked, 3);
    start(&mut app, "blocked", 3);
    step(&mut app, 59);
    let status = app.world().resource::<Recorder>().status_line().unwrap();
    assert!(
        status.contains("cannot write") && status.contains("blocked.csv.partial"),
        "{status}"
    );
    let (_, steps) = app.world().resource::<Recorder>().progress().unwrap();
    assert!(steps >= 59, "the run went on: {steps} steps recorded");
    // The folder works again: everything kept in memory lands.
    std::fs::remove_file(&blocked).unwrap();
    step(&mut app, 10);
    assert_eq!(app.world().resource::<Recorder>().error(), None);
    request(&mut app, RecordingRequest::Stop);
    step(&mut app, 1);
    let rows: usize = read_file(&blocked.join("blocked.csv"))
        .unwrap()
        .iter()
        .map(|s| s.rows.len())
        .sum();
    let session = read_log(&blocked.join("blocked.jsonl")).unwrap();
    assert_eq!(rows, session.runs[0].steps.len());
    assert!(rows >= 69, "{rows} rows");
}

/// The windowed replay without a display stops before Bevy starts with exit code 2 and
/// the ways out; `--headless` replays the same log there.
#[test]
fn the_windowed_replay_exits_with_code_2_without_a_display_and_headless_replays() {
    let folder = scratch_dir("replay-no-display");
    let mut app = recording_app(&folder, 7);
    record_two_runs(&mut app, 10, 60);
    let log = folder.join("two-runs.jsonl");
    let replay = |extra: &[&str]| {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_adof"));
        command.arg("replay").arg(&log).args(extra);
        for name in adof::display::DISPLAY_VARIABLES {
            command.env_remove(name);
        }
        command.output().unwrap()
    };
    let windowed = replay(&[]);
    let stderr = String::from_utf8_lossy(&windowed.stderr);
    if cfg!(feature = "window") {
        assert_eq!(windowed.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("needs a display"), "{stderr}");
        assert!(stderr.contains("--headless"), "{stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    let headless = replay(&["--headless"]);
    let stdout = String::from_utf8_lossy(&headless.stdout);
    assert!(
        headless.status.success(),
        "{stdout} {}",
        String::from_utf8_lossy(&headless.stderr)
    );
    assert!(stdout.contains("reproduced"), "{stdout}");
}
