//! Study mode run by simulated participants, headless.
//!
//! Study mode: two simulated participants run the protocol headless (the `adof study`
//! code path), their recorded runs train a model with `adof train`, `adof study-report`
//! analyses them; a study process killed mid-run leaves readable files.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use adof::cli::{Cli, Command as AdofCommand};
use adof::study::StudyOptions;
use adof::study::report::{analyse, read_study};
use adof_data::reference_data::read_file;
use adof_record::recovery::recover_partials;
use adof_record::{ReplayTolerance, read_log, replay_headless};
use bevy::prelude::*;
use clap::Parser;

use crate::common::*;

/// A settings file with a shorter time limit (the protocol otherwise the paper's).
fn settings_file(dir: &Path) -> PathBuf {
    let path = dir.join("study.toml");
    std::fs::write(&path, "[study]\ntime_limit_s = 240\n").unwrap();
    path
}

fn parse(args: &[&str]) -> AdofCommand {
    Cli::try_parse_from(args).unwrap().command.unwrap()
}

/// `adof study --participant ID --simulated expert --headless --out OUT [--settings F]`.
fn simulated_study(participant: &str, out: &Path, settings: Option<&Path>) -> StudyOptions {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "adof",
        "study",
        "--participant",
        participant,
        "--simulated",
        "expert",
        "--headless",
        "--out",
        out,
    ];
    if let Some(settings) = settings {
        args.extend(["--settings", settings.to_str().unwrap()]);
    }
    let AdofCommand::Study(options) = parse(&args) else {
        unreachable!()
    };
    options
}

#[test]
fn two_simulated_participants_give_the_report_and_their_recordings_train_a_model() {
    let dir = scratch_dir("study");
    let settings = settings_file(&dir);
    let out = dir.join("results");
    for participant in ["sim1", "sim2"] {
        let options = simulated_study(participant, &out, Some(&settings));
        adof::study::run_study(&options).unwrap();
    }
    // The same ID again is refused: results are never written over.
    let again = simulated_study("sim1", &out, None);
    let error = adof::study::run_study(&again).unwrap_err();
    assert!(
        matches!(error, adof::error::AppError::Arguments(_)),
        "{error:?}"
    );
    assert!(error.to_string().contains("already has results"), "{error}");

    let participants = read_study(&out).unwrap();
    assert_eq!(participants.len(), 2);
    for p in &participants {
        assert!(p.record.finished);
        assert_eq!(p.runs.len(), 12);
        let options: Vec<u8> = p.runs.iter().map(|r| r.option).collect();
        let first = p.record.first_option;
        let other = 6 - first;
        assert_eq!(
            options,
            [
                first, first, first, other, other, other, first, first, first, other, other, other
            ]
        );
        assert!(p.runs.iter().all(|r| r.spikes == (r.run > 6)));
        assert_eq!(p.record.ratings.len(), 2);
        // Each run was recorded; the log's runs match the results.
        for run in &p.runs {
            let scene = if run.spikes { "spikes" } else { "square" };
            let name = format!("run{:02}-option{}-{scene}", run.run, run.option);
            let stem = p.folder.join("recordings").join(name);
            let log = read_log(&stem.with_extension("jsonl")).unwrap();
            assert_eq!(log.runs.len(), 1);
            assert_eq!(log.runs[0].header.seed, run.seed);
            assert_eq!(log.runs[0].header.option, run.option);
            // The completing step's events are logged before the run's end closes the
            // recording (they were lost while the two were unordered).
            let complete = log.runs[0]
                .events
                .iter()
                .any(|e| e.event == adof_record::log::EventKind::Complete);
            assert_eq!(complete, run.success, "run {}: complete event", run.run);
            assert!(log.ended, "run {}", run.run);
            let rows = read_file(&stem.with_extension("csv")).unwrap();
            if run.run == 1 {
                // The study's runs replay exactly too.
                let report = replay_headless(&log, ReplayTolerance::default());
                assert!(report.reproduced(), "{}", report.summary());
            }
            assert_eq!(rows[0].rows.len(), log.runs[0].steps.len());
        }
    }
    assert!(
        participants
            .iter()
            .any(|p| p.runs.iter().any(|r| r.success))
    );

    let report = analyse(&participants).unwrap();
    assert_eq!(report.methods[0].option, 2);
    assert_eq!(report.methods[1].option, 4);
    assert_eq!(report.methods[0].runs, 12);
    assert_eq!(report.tests.len(), 3);
    for hypothesis in &report.tests {
        let test = &hypothesis.test;
        assert_eq!((test.pairs, test.df), (2, 1.0));
        // Student's t with one degree of freedom is the Cauchy distribution: the p-values
        // from its closed-form CDF, independently of the crate's t distribution.
        let below = 0.5 + test.t.atan() / std::f64::consts::PI;
        assert!((test.p_less - below).abs() < 1e-9, "{hypothesis:?}");
        assert!(
            (test.p - 2.0 * below.min(1.0 - below)).abs() < 1e-9,
            "{hypothesis:?}"
        );
        let one_sided = [below, 1.0 - below];
        assert!(
            one_sided
                .iter()
                .any(|p| (hypothesis.p_one_sided - p).abs() < 1e-9),
            "{hypothesis:?}"
        );
    }
    let AdofCommand::StudyReport(report_options) =
        parse(&["adof", "study-report", out.to_str().unwrap(), "--json"])
    else {
        unreachable!()
    };
    adof::study::run_report(&report_options).unwrap();
    let png = std::fs::read(out.join("completion-times.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    // `adof train` reads a participant's recordings unchanged.
    let model = dir.join("model");
    let AdofCommand::Train(train) = parse(&[
        "adof",
        "train",
        "--data",
        participants[0].folder.join("recordings").to_str().unwrap(),
        "--input",
        "mlp",
        "--out",
        model.to_str().unwrap(),
        "--epochs",
        "1",
        "--hidden",
        "8",
        "--step",
        "10",
    ]) else {
        unreachable!()
    };
    adof::train::run_train(&train).unwrap();
    assert!(model.join("model.json").is_file());
}

/// Lines of `path` (0 while it does not exist).
fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

#[test]
fn a_study_killed_mid_run_leaves_valid_files_up_to_the_last_row() {
    let dir = scratch_dir("study-kill");
    let settings = settings_file(&dir);
    let out = dir.join("results");
    let mut child = Command::new(env!("CARGO_BIN_EXE_adof"))
        .args([
            "study",
            "--participant",
            "killed",
            "--simulated",
            "expert",
            "--headless",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--settings")
        .arg(&settings)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let folder = out.join("killed");
    let recordings = folder.join("recordings");
    let start = Instant::now();
    // The first run's partial CSV, once it holds 300 rows.
    let partial = loop {
        let found = std::fs::read_dir(&recordings).ok().and_then(|entries| {
            entries.filter_map(|e| e.ok().map(|e| e.path())).find(|p| {
                p.to_string_lossy().ends_with(".csv.partial")
                    && p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with("run01"))
            })
        });
        if let Some(path) = found.filter(|p| lines(p) > 300) {
            break path;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no recording appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    // Everything up to the kill reads back: the CSV as reference data, the log as a session.
    let rows: usize = read_file(&partial)
        .unwrap()
        .iter()
        .map(|s| s.rows.len())
        .sum();
    assert!(rows >= 300, "{rows} rows");
    let log_partial = PathBuf::from(
        partial
            .to_string_lossy()
            .replace(".csv.partial", ".jsonl.partial"),
    );
    let session = read_log(&log_partial).unwrap();
    assert!(!session.ended);
    assert!(
        session.runs[0].steps.len() + 2 >= rows,
        "{} steps",
        session.runs[0].steps.len()
    );
    let participant = std::fs::read_to_string(folder.join("participant.json")).unwrap();
    assert!(participant.contains("\"finished\": false"));
    // Recovery moves the partial files into place, whole lines only.
    let recovered = recover_partials(&recordings).unwrap();
    assert_eq!(recovered.len(), 2, "{recovered:?}");
    assert_eq!(
        recover_partials(&folder).unwrap(),
        [folder.join("runs.csv")]
    );
    let csv = PathBuf::from(
        partial
            .to_string_lossy()
            .trim_end_matches(".partial")
            .to_string(),
    );
    assert!(read_file(&csv).unwrap()[0].rows.len() >= rows);
}

#[test]
fn the_settings_file_holds_the_protocol_and_saving_the_controls_keeps_it() {
    use adof::settings::Settings;
    use adof_study::protocol::StudyProtocol;
    let dir = scratch_dir("study-settings");
    let path = dir.join("adof.toml");
    std::fs::write(
        &path,
        "option = \"adaptive_buttons\"\n\n[study]\nruns = 4\nruns_per_block = 2\n",
    )
    .unwrap();
    let (mut settings, errors) = Settings::load(&path);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(settings.control.option.number(), 4);
    settings.control.idle_switch_s = 7.5;
    settings.demo.model = "mlp".into();
    settings.save(&path).unwrap();
    let (saved, errors) = Settings::load(&path);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(saved, settings);
    let protocol = StudyProtocol::load(&path).unwrap();
    assert_eq!((protocol.runs, protocol.runs_per_block), (4, 2));
    let (_, plan) = protocol.plan(1);
    assert_eq!(plan.len(), 4);
    assert_ne!(plan[1].option, plan[2].option);
}

/// The headless study's systems (scene, control, simulated participant, models, recorder,
/// study) are ordered wherever two share adof's data: the participant presses before the
/// study holds its requests, the run's last events are logged before its end finishes the
/// recording, and the study's `advance` (which starts runs) comes before the recorder's
/// requests, the devices and the frame's DoF poll.
#[test]
fn the_headless_studys_schedules_order_every_pair_that_shares_adofs_data() {
    let dir = scratch_dir("study-schedules");
    let settings = settings_file(&dir);
    let out = dir.join("results");
    let options = simulated_study("schedules", &out, Some(&settings));
    let mut app = adof::study::headless_study_app(&options).unwrap();
    app.update();
    app.update();
    let mut data = adof_data(&app);
    data.push(component::<adof_study::plugin::Study>(&app));
    data.push(component::<adof_record::Recorder>(&app));
    assert_schedules_ordered(&app, &data);
}
