//! People users' habits set on the command line: holding, keeping, turning in.
//!
//! `adof eval --hold-without-squeezing`, `--keep-the-persons-way` and
//! `--turn-on-the-way-in`: the users are named for the habit (`people-hold`,
//! `people-keep`, `people-turn`), `run.json` says so and the folder merges back; the
//! primary user has none of the habits.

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
