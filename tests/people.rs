//! People users start from a recorded run and take the person's intent.
//!
//! A people run starts from its sequence's recorded layout; the path-following end keeps
//! to the person's path on the gamepad; lambda 0 adds nothing to the arrow user with the
//! person's choices; the same runs give the same rows on any thread count and batch;
//! `adof crossval --by person` leaves each person out once.

use std::sync::Arc;

use adof_eval::{AdaptiveSource, EpisodeSpec, ModelLibrary, RunSettings, run_episodes};
use adof_gripper::{ControlOption, DeviceInput};
use adof_sim::{GripperState, TaskProgress};
use adof_users::people::Intent;
use adof_users::{PersonRun, SimulatedUser, UserProfile, person_runs};
use bevy::prelude::*;

use crate::common::*;

fn fixture_runs() -> Vec<PersonRun> {
    person_runs(&fixture("square")).unwrap()
}

/// A headless app on `option` with the scene laid out as `run` starts, and `user` (seed
/// 1) following it.
fn people_app(run: &PersonRun, option: ControlOption, user: UserProfile) -> (App, Entity, Entity) {
    let (mut app, scene, parts) = user_app(option, run.layout);
    step(&mut app, 1);
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(SimulatedUser::new(user, 1).following(run.intent.clone()));
    (app, scene, parts.gripper)
}

#[test]
fn a_people_run_starts_from_its_recorded_layout() {
    let runs = fixture_runs();
    assert_eq!(runs.len(), 2, "one run in each fixture file");
    for run in &runs {
        let rows = adof_data::reference_data::read_file(std::path::Path::new(&run.file)).unwrap();
        let first = &rows[run.sequence - 1].rows[0];
        let (app, _, gripper) = people_app(run, ControlOption::Gamepad, UserProfile::person(0.0));
        let state = app.world().get::<GripperState>(gripper).unwrap();
        let recorded = Vec2::new(first.target[0] as f32, first.target[1] as f32);
        assert!(
            state.target.distance(recorded) < 0.01,
            "{}: goal at {} but recorded {recorded}",
            run.file,
            state.target
        );
        // The boxes too, within what the first physics step may nudge a box touching a
        // finger (a wrong frame or sign is tens of pixels off).
        for (b, recorded) in [first.box1, first.box2].into_iter().enumerate() {
            let at = Vec2::new(recorded[0] as f32, recorded[1] as f32);
            let off = state.boxes[b].position.distance(at);
            assert!(
                off < 0.5,
                "{}: box {b} {off} px from the recorded",
                run.file
            );
        }
        assert!(
            !run.intent.box_order.is_empty(),
            "{}: the person held a box",
            run.file
        );
    }
}

/// The gripper's world distance from the person's at the same time of the run, each step
/// of the person's run, for `user` on the gamepad following `run`.
fn distances_from_the_person(run: &PersonRun, user: UserProfile) -> Vec<f32> {
    let (mut app, _, gripper) = people_app(run, ControlOption::Gamepad, user);
    let intent: &Arc<Intent> = &run.intent;
    let step_s = 1.0 / adof_sim::constants::DEFAULT_STEP_HZ as f32;
    let duration_s = intent.path.len() as f32 * intent.frame_s;
    let mut distances = Vec::new();
    for k in 1..(duration_s / step_s) as usize {
        step(&mut app, 1);
        let row = ((k as f32 * step_s) / intent.frame_s).round() as usize;
        let person = intent.path[row.min(intent.path.len() - 1)].gripper.position;
        distances.push(pose(&app, gripper).position.distance(person));
    }
    distances.sort_by(f32::total_cmp);
    distances
}

#[test]
fn the_path_following_user_keeps_to_the_persons_path_on_the_gamepad() {
    for run in &fixture_runs() {
        let following = distances_from_the_person(run, UserProfile::person(1000.0));
        let median = following[following.len() / 2];
        let p90 = following[following.len() * 9 / 10];
        println!(
            "{}: median {median:.1} px, 90th percentile {p90:.1} px",
            run.file
        );
        assert!(
            median < 5.0 && p90 < 15.0,
            "{}: median {median}, p90 {p90}",
            run.file
        );
        // The time-optimal user (lambda 0) goes its own way at its own pace.
        let own = distances_from_the_person(run, UserProfile::person(0.0));
        assert!(
            own[own.len() / 2] > 3.0 * median,
            "{}: {}",
            run.file,
            own[own.len() / 2]
        );
    }
}

/// The device inputs of each step over `steps`, and the box first held.
fn inputs_and_first_box(
    run: &PersonRun,
    user: UserProfile,
    steps: usize,
) -> (Vec<DeviceInput>, Option<usize>) {
    let (mut app, scene, gripper) = people_app(run, ControlOption::CardinalPairs, user);
    let mut inputs = Vec::new();
    let mut first_held = None;
    for _ in 0..steps {
        step(&mut app, 1);
        inputs.push(*app.world().get::<DeviceInput>(gripper).unwrap());
        let held = app.world().get::<TaskProgress>(scene).unwrap().held;
        first_held = first_held.or(held.iter().position(|h| *h));
    }
    (inputs, first_held)
}

#[test]
fn at_lambda_zero_the_user_is_the_arrow_user_with_the_persons_choices() {
    let run = &fixture_runs()[1];
    // The arrow user with the people's dead zone and their way in (straight, kept to
    // the line).
    let person = UserProfile::person(0.0);
    let arrow_user_with_dead_zone = UserProfile {
        policy: person.policy,
        ..UserProfile::named("arrow-expert")
            .unwrap()
            .with_hands(adof_users::Hands {
                dead_zone: 0.1,
                ..Default::default()
            })
    };
    let (people, first) = inputs_and_first_box(run, person, 3000);
    let (arrow, _) = inputs_and_first_box(run, arrow_user_with_dead_zone, 3000);
    assert!(
        people == arrow,
        "lambda 0 adds nothing to the arrow user's inputs"
    );
    assert_eq!(
        first,
        Some(run.intent.box_order[0]),
        "the person's first box"
    );
    // A path weight changes the inputs, so the comparison can tell.
    let (pulled, _) = inputs_and_first_box(run, UserProfile::person(3.0), 3000);
    assert!(pulled != people);
}

fn people_specs(runs: &[PersonRun], user: UserProfile) -> Vec<EpisodeSpec> {
    [ControlOption::CardinalPairs, ControlOption::Gamepad]
        .into_iter()
        .flat_map(|option| {
            let user = user.clone();
            runs.iter().enumerate().map(move |(i, run)| EpisodeSpec {
                option,
                user: user.clone(),
                seed: 1 + i as u64,
                spikes: false,
                time_limit_s: 60.0,
                source: AdaptiveSource::Oracle,
                completion: adof_sim::Completion::EachDelivered,
                update_policy: adof_core::UpdatePolicy::default(),
                person: Some(run.clone()),
                learned_intent: None,
                persons_task: false,
            })
        })
        .collect()
}

#[test]
fn people_runs_give_the_same_rows_on_any_thread_count_and_batch() {
    let specs = people_specs(&fixture_runs(), UserProfile::person(1.0));
    let run = |threads, batch| {
        let settings = RunSettings {
            threads,
            batch,
            record_frames: false,
        };
        run_episodes(&specs, settings, &ModelLibrary::default(), &|_| {})
            .unwrap()
            .0
    };
    let one = run(1, 1);
    assert_eq!(one, run(2, 3));
    for (result, spec) in one.iter().zip(&specs) {
        let person = spec.person.as_ref().unwrap();
        assert_eq!(result.file.as_deref(), Some(person.file.as_str()));
        assert_eq!(result.sequence, Some(person.sequence));
        let off = result.off_intent_s.unwrap();
        assert!((0.0..=result.time_s).contains(&off), "{result:?}");
    }
}

#[test]
fn a_box_recorded_inside_the_gripper_starts_clear_of_it() {
    // FmP's run 8 of 2020.10.09_10.10.51.064 starts with the small box's spike through the
    // body and a finger: the fixture's run with its small box put there.
    let mut run = fixture_runs()[0].clone();
    let gripper = run.layout.gripper;
    run.layout.boxes[0] = adof_sim::frames::Pose2::new(
        gripper.transform_point(Vec2::new(22.4, 21.6)),
        gripper.angle + 2.05,
    );
    assert!(run.layout.box_inside_the_gripper(0, true));
    let mut spec = people_specs(std::slice::from_ref(&run), UserProfile::person(0.0))[0].clone();
    spec.spikes = true;
    let start = spec.layout();
    assert!(!start.box_inside_the_gripper(0, true), "{start:?}");
    assert!(
        start.boxes[0]
            .position
            .distance(run.layout.boxes[0].position)
            < 60.0
    );
    assert_eq!(
        (start.gripper, start.goal),
        (run.layout.gripper, run.layout.goal)
    );
    // A recorded start that overlaps nothing is kept as it is.
    let recorded = &fixture_runs()[1];
    let spec = &people_specs(std::slice::from_ref(recorded), UserProfile::person(0.0))[0];
    assert_eq!(spec.layout(), recorded.layout);
    // The seeded layouts stay the original's, overlaps and all.
    let seeded = EpisodeSpec {
        person: None,
        ..spec.clone()
    };
    assert_eq!(seeded.layout(), adof_sim::Layout::random(seeded.seed));
}

#[test]
fn people_rows_name_their_run_in_episodes_csv_and_read_back() {
    let specs = people_specs(&fixture_runs()[..1], UserProfile::person(0.0));
    let (results, _) = run_episodes(
        &specs[..1],
        RunSettings::default(),
        &ModelLibrary::default(),
        &|_| {},
    )
    .unwrap();
    let dir = scratch_dir("people-csv");
    let path = dir.as_ref().join("episodes.csv");
    adof::eval::write_csv(&path, &results).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .ends_with("file,sequence,off_intent_s,switch_wait_share,first_dof_share"),
        "{text}"
    );
    assert_eq!(adof::eval::read_csv(&path).unwrap(), results);
    // A preset's table keeps its columns.
    let mut preset = results[0].clone();
    (preset.file, preset.sequence, preset.off_intent_s) = (None, None, None);
    (preset.switch_wait_share, preset.first_dof_share) = (None, None);
    adof::eval::write_csv(&path, std::slice::from_ref(&preset)).unwrap();
    let header = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        header.lines().next().unwrap(),
        adof::eval::episode_columns().join(",")
    );
    // One table holds people rows or preset rows, not both.
    assert!(adof::eval::write_csv(&path, &[preset, results[0].clone()]).is_err());
}

#[test]
fn crossval_by_person_leaves_each_person_out_once() {
    // Two people, each in their own folder with two of the fixture's files (one run
    // each, so that a model trained on one person has a run to validate on).
    let data = scratch_dir("people-data");
    let root = data.as_ref().join("Dataset_square_boxes");
    // The dataset's root holds its README: cards name their data from there.
    std::fs::create_dir_all(&root).unwrap();
    std::fs::write(data.as_ref().join("README.md"), "two people\n").unwrap();
    let spikes = fixture("spikes").join("FmP-2020.10.09_10.10.51.064-first-run.csv");
    for (person, file) in [("Ann", "sDJRPFA_100-0.csv"), ("Bob", "sDJRPFA_100-72.csv")] {
        std::fs::create_dir_all(root.join(person)).unwrap();
        std::fs::copy(fixture("square").join(file), root.join(person).join(file)).unwrap();
        std::fs::copy(&spikes, root.join(person).join("second.csv")).unwrap();
    }
    let out = scratch_dir("people-crossval");
    let (root_arg, out_arg) = (
        root.display().to_string(),
        out.as_ref().display().to_string(),
    );
    let cli = <adof::cli::Cli as clap::Parser>::try_parse_from([
        "adof",
        "crossval",
        "--by",
        "person",
        "--data",
        &root_arg,
        "--input",
        "mlp",
        "--out",
        &out_arg,
        "--epochs",
        "1",
        "--step",
        "10",
        "--time-limit",
        "0",
    ])
    .unwrap();
    let Some(adof::cli::Command::Crossval(options)) = cli.command else {
        panic!("not crossval");
    };
    adof::crossval::run_crossval(&options).unwrap();
    let text = std::fs::read_to_string(out.as_ref().join("crossval.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(report["by"], "person");
    let results = report["results"].as_array().unwrap();
    let people: Vec<&str> = results
        .iter()
        .map(|r| r["person"].as_str().unwrap())
        .collect();
    assert_eq!(people, ["Ann", "Bob"]);
    for result in results {
        let person = result["person"].as_str().unwrap();
        let held = result["test_files"].as_array().unwrap();
        assert_eq!(held.len(), 2);
        assert!(
            held[0].as_str().unwrap().contains(&format!("/{person}/")),
            "{result}"
        );
        // The fold's model was trained on the other person's files only.
        let card =
            adof_learn::ModelCard::load(&out.as_ref().join(format!("fold-{person}/card.json")))
                .unwrap();
        assert_eq!((card.data.files, card.data.train_files), (2, 2), "{person}");
        let root_name = data.as_ref().file_name().unwrap().to_string_lossy();
        assert_eq!(
            card.data.sources,
            [format!("{root_name}/Dataset_square_boxes")],
            "{person}"
        );
        // The held-out person's order flips were measured on all their frames.
        assert!(result["order"]["pairs"].as_u64().unwrap() > 100, "{result}");
        assert!(result["rows"].as_u64().unwrap() > 100);
    }
    // A model of the same recipe carries these figures in its card; another recipe's
    // model is refused before it trains, naming the setting that differs.
    let model = scratch_dir("people-model");
    let model_arg = model.as_ref().display().to_string();
    let train = |extra: &[&str]| {
        let mut args = vec!["adof", "train", "--data", &root_arg, "--input", "mlp"];
        args.extend(["--out", &model_arg, "--epochs", "1", "--step", "10"]);
        args.extend(["--time-limit", "0", "--new-person", &out_arg]);
        args.extend(extra);
        let cli = <adof::cli::Cli as clap::Parser>::try_parse_from(args).unwrap();
        let Some(adof::cli::Command::Train(options)) = cli.command else {
            panic!("not train");
        };
        adof::train::run_train(&options)
    };
    let refused = train(&["--eps", "0.2"]).unwrap_err().to_string();
    assert!(refused.contains("training.model.eps"), "{refused}");
    train(&[]).unwrap();
    let card = adof_learn::ModelCard::load(&model.as_ref().join("card.json")).unwrap();
    let figures = card.new_person.expect("new-person figures");
    let people: Vec<&str> = figures.people.iter().map(|p| p.person.as_str()).collect();
    assert_eq!(people, ["Ann", "Bob"]);
    let root_name = data.as_ref().file_name().unwrap().to_string_lossy();
    assert_eq!(
        figures.sources,
        [format!("{root_name}/Dataset_square_boxes")]
    );
    assert_eq!(figures.pooled.c2, report["C2"]["pooled"].as_f64().unwrap());
    assert_eq!(
        figures.people[1].scores.c1,
        results[1]["C1"].as_f64().unwrap()
    );
}

#[test]
fn hands_that_pause_at_a_change_of_phase_give_no_input_meanwhile() {
    let run = &fixture_runs()[0];
    let pausing = UserProfile::person(0.0).with_hands(adof_users::Hands {
        phase_pause_s: 1.0,
        ..Default::default()
    });
    let (inputs, _) = inputs_and_first_box(run, pausing, 90);
    let (eager, _) = inputs_and_first_box(run, UserProfile::person(0.0), 90);
    let pressed = |input: &DeviceInput| input.dof_buttons.iter().any(|v| *v != 0.0);
    let first = |inputs: &[DeviceInput]| inputs.iter().position(pressed);
    // The first press comes a second later than without the pause (30 steps at 30 Hz).
    let (paused, at_once) = (first(&inputs).unwrap(), first(&eager).unwrap());
    assert!(paused >= at_once + 29, "{paused} against {at_once}");
}
