//! People users' habits and task set on the command line, and what each does.
//!
//! `adof eval --hold-without-squeezing`, `--keep-the-persons-way` and
//! `--turn-on-the-way-in`: the users are named for the habit (`people-hold`,
//! `people-keep`, `people-turn`), `run.json` says so and the folder merges back; the
//! primary user has none of the habits. A run asks only for the boxes the person held in
//! it unless `--both-boxes` is given.

use adof_users::UserProfile;

use crate::common::*;

/// A short option-3 run of the primary on the square fixture with `habit` set on the
/// command line: every row's user is `name`, `run.json` holds `key` as true, and the
/// folder merges back into the same rows.
fn a_habit_is_named_and_merges_back(
    habit: fn(&mut adof::eval::EvalOptions),
    name: &str,
    key: &str,
) {
    let scratch = scratch_dir("people-habit");
    let out = scratch.join("run");
    let mut options = adof::eval::EvalOptions {
        options: vec![3],
        users: vec![format!("people:{}", fixture("square").display())],
        time_limit: 8.0,
        threads: 1,
        json: true,
        out: Some(out.clone()),
        ..crate::eval::short_eval(&[3], &["expert"])
    };
    habit(&mut options);
    adof::eval::run_eval(&options).unwrap();
    let rows = adof::eval::read_csv(&out.join("episodes.csv")).unwrap();
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r.user == name), "{rows:?}");
    let run_json = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(run_json.contains(&format!("\"{key}\": true")), "{run_json}");
    // eval-merge plans the same episodes from run.json, so the folder merges whole.
    let (_, merged) = adof::eval::merge_dirs(&[out]).unwrap();
    assert_eq!(merged, rows);
}

#[test]
fn people_users_holding_without_squeezing_are_named_so_and_merge_back() {
    a_habit_is_named_and_merges_back(
        |o| o.hold_without_squeezing = true,
        "people-hold",
        "people_hold_without_squeezing",
    );
    // Without the flag the primary user squeezes, named as published.
    let profile = UserProfile::person(0.0);
    assert!(!profile.policy.holds_without_squeezing);
    assert_eq!(profile.holding_without_squeezing().name, "people-hold");
}

#[test]
fn users_keeping_the_persons_way_are_named_so_and_merge_back() {
    a_habit_is_named_and_merges_back(
        |o| o.keep_the_persons_way = true,
        "people-keep",
        "people_keep_the_persons_way",
    );
    let primary = UserProfile::person(0.0);
    assert!(!primary.policy.keeps_the_persons_way);
    let keeping = primary.keeping_the_persons_way();
    assert!(keeping.policy.keeps_the_persons_way);
    assert_eq!(keeping.name, "people-keep");
}

#[test]
fn users_turning_on_the_way_in_are_named_so_and_merge_back() {
    a_habit_is_named_and_merges_back(
        |o| o.turn_on_the_way_in = true,
        "people-turn",
        "people_turn_on_the_way_in",
    );
    let primary = UserProfile::person(0.0);
    assert!(!primary.policy.turns_on_the_way_in);
    let turning = primary.turning_on_the_way_in();
    assert!(turning.policy.turns_on_the_way_in);
    assert_eq!(turning.name, "people-turn");
}

#[test]
fn a_run_for_the_persons_task_ends_with_the_boxes_the_person_held() {
    use adof_eval::{AdaptiveSource, EpisodeSpec, ModelLibrary, RunSettings, run_episodes};
    let mut run = adof_users::person_runs(&fixture("square/sDJRPFA_100-0.csv")).unwrap()[0].clone();
    // The person held only the box it held first.
    let mut intent = (*run.intent).clone();
    let first = intent.box_order[0];
    intent.box_order.truncate(1);
    intent.grasps[1 - first] = None;
    assert_eq!(intent.task_boxes([false; 2]), [first == 0, first == 1]);
    // A held box that lies delivered as the run starts is no task: both are asked then.
    let on_the_goal = [first == 0, first == 1];
    assert_eq!(intent.task_boxes(on_the_goal), [true, true]);
    run.intent = std::sync::Arc::new(intent);
    let spec = |persons_task| EpisodeSpec {
        option: adof_gripper::ControlOption::Gamepad,
        user: UserProfile::person(0.0),
        seed: 1,
        spikes: false,
        time_limit_s: 200.0,
        source: AdaptiveSource::Oracle,
        completion: adof_sim::Completion::EachDelivered,
        update_policy: adof_core::UpdatePolicy::default(),
        person: Some(run.clone()),
        learned_intent: None,
        persons_task,
    };
    let settings = RunSettings {
        threads: 1,
        batch: 1,
        record_frames: false,
    };
    let rows = run_episodes(
        &[spec(false), spec(true)],
        settings,
        &ModelLibrary::default(),
        &|_| {},
    )
    .unwrap()
    .0;
    let (both, persons) = (&rows[0], &rows[1]);
    assert!(both.success && persons.success, "{rows:?}");
    // The person's task is done as its one box is delivered; both boxes take longer.
    let delivered = persons.first_delivery_s.unwrap();
    assert!((persons.time_s - delivered).abs() < 0.05, "{persons:?}");
    assert!(
        both.time_s > both.first_delivery_s.unwrap() + 1.0,
        "{both:?}"
    );
    // A run with no held box asks for both.
    let mut nobody = (*run.intent).clone();
    nobody.box_order.clear();
    assert_eq!(nobody.task_boxes([false; 2]), [true, true]);
}

#[test]
fn the_persons_task_is_the_default_and_refused_with_boxes_delivered_at_once() {
    let options = adof::eval::EvalOptions {
        users: vec![format!("people:{}", fixture("square").display())],
        persons_task: true,
        completion: "both-at-once".into(),
        ..crate::eval::short_eval(&[3], &["expert"])
    };
    let error = adof::eval::run_eval(&options).unwrap_err().to_string();
    assert!(
        error.contains("--both-boxes") && error.contains("both-at-once"),
        "{error}"
    );
    // The person's task is the default; `--both-boxes` asks for both, and run.json says which.
    assert!(adof::eval::EvalOptions::default().persons_task);
    let scratch = scratch_dir("persons-task");
    for persons_task in [true, false] {
        let out = scratch.join(format!("run-{persons_task}"));
        let options = adof::eval::EvalOptions {
            users: vec![format!("people:{}", fixture("square").display())],
            persons_task,
            out: Some(out.clone()),
            ..crate::eval::short_eval(&[3], &["expert"])
        };
        adof::eval::run_eval(&options).unwrap();
        let run_json = std::fs::read_to_string(out.join("run.json")).unwrap();
        let recorded = run_json.contains("\"people_persons_task\": true");
        assert_eq!(recorded, persons_task, "{run_json}");
    }
}
