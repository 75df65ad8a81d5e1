//! People users that keep to the person's way in after it failed.
//!
//! `adof eval --keep-the-persons-way`: the users are named `people-keep`, `run.json`
//! says so and the folder merges back; the primary user does not keep the way.

use adof_users::UserProfile;

use crate::common::*;

#[test]
fn users_keeping_the_persons_way_are_named_so_and_merge_back() {
    let scratch = scratch_dir("persons-way");
    let out = scratch.join("run");
    let options = adof::eval::EvalOptions {
        options: vec![3],
        users: vec![format!("people:{}", fixture("square").display())],
        time_limit: 8.0,
        keep_the_persons_way: true,
        out: Some(out.clone()),
        ..crate::eval::short_eval(&[3], &["expert"])
    };
    adof::eval::run_eval(&options).unwrap();
    let rows = adof::eval::read_csv(&out.join("episodes.csv")).unwrap();
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r.user == "people-keep"), "{rows:?}");
    let run_json = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(
        run_json.contains("\"people_keep_the_persons_way\": true"),
        "{run_json}"
    );
    let (_, merged) = adof::eval::merge_dirs(&[out]).unwrap();
    assert_eq!(merged, rows);
    let primary = UserProfile::person(0.0);
    assert!(!primary.policy.keeps_the_persons_way);
    assert!(
        primary
            .keeping_the_persons_way()
            .policy
            .keeps_the_persons_way
    );
}
