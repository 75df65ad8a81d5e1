//! People users whose intent is learned from other people's recorded runs.
//!
//! `adof eval --learned-intent`: the users are named for it and their runs merge back,
//! the person served may not be among the people learned from, and the learned command
//! changes what the user does once lambda is above 0.

use crate::common::*;

/// The options of a short people run on the first square fixture with the intent of
/// the second, at path weight `lambda`: mode switching (the arrows' pull) and the
/// gamepad (the progress-keeping blend).
fn learned_eval(lambda: &str, out: std::path::PathBuf) -> adof::eval::EvalOptions {
    adof::eval::EvalOptions {
        options: vec![2, 3],
        users: vec![format!(
            "people:{}@{lambda}",
            fixture("square/sDJRPFA_100-0.csv").display()
        )],
        learned_intent: vec![fixture("square/sDJRPFA_100-72.csv")],
        time_limit: 10.0,
        out: Some(out),
        ..crate::eval::short_eval(&[3], &["expert"])
    }
}

#[test]
fn learned_intent_users_are_named_so_and_merge_back() {
    let scratch = scratch_dir("learned-intent");
    let out = scratch.join("run");
    adof::eval::run_eval(&learned_eval("1", out.clone())).unwrap();
    let rows = adof::eval::read_csv(&out.join("episodes.csv")).unwrap();
    assert!(!rows.is_empty());
    assert!(
        rows.iter().all(|r| r.user == "people-l1-learned"),
        "{rows:?}"
    );
    // No person's path is followed, so none is lost.
    assert!(rows.iter().all(|r| r.off_intent_s == Some(0.0)), "{rows:?}");
    let run_json = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(run_json.contains("\"people_learned_intent\""), "{run_json}");
    assert!(run_json.contains("sDJRPFA_100-72.csv"), "{run_json}");
    let (_, merged) = adof::eval::merge_dirs(&[out]).unwrap();
    assert_eq!(merged, rows);
    // The median's users are named for it, and merge back as well.
    let median_out = scratch.join("median");
    let median = adof::eval::EvalOptions {
        learned_summary: "median".into(),
        ..learned_eval("1", median_out.clone())
    };
    adof::eval::run_eval(&median).unwrap();
    let rows = adof::eval::read_csv(&median_out.join("episodes.csv")).unwrap();
    assert!(
        rows.iter().all(|r| r.user == "people-l1-learned-median"),
        "{rows:?}"
    );
    let (_, merged) = adof::eval::merge_dirs(&[median_out]).unwrap();
    assert_eq!(merged, rows);
}

#[test]
fn the_person_served_may_not_be_among_the_people_learned_from() {
    let scratch = scratch_dir("learned-intent-overlap");
    let options = adof::eval::EvalOptions {
        learned_intent: vec![fixture("square")],
        ..learned_eval("1", scratch.join("run"))
    };
    let error = adof::eval::run_eval(&options).unwrap_err().to_string();
    assert!(error.contains("whom the users serve"), "{error}");
    // Nor does a learned intent apply without people users.
    let presets = adof::eval::EvalOptions {
        users: vec!["expert".into()],
        ..options
    };
    let error = adof::eval::episode_specs(&presets).unwrap_err().to_string();
    assert!(error.contains("people users"), "{error}");
}

#[test]
fn the_learned_command_changes_the_run_only_above_lambda_0() {
    let scratch = scratch_dir("learned-specs");
    let specs = |lambda: &str| {
        adof::eval::episode_specs(&learned_eval(lambda, scratch.join("run"))).unwrap()
    };
    let run = |specs: &[adof_eval::EpisodeSpec]| crate::eval::run_on(specs, 1, 64);
    let (plain, pulled) = (run(&specs("0")), run(&specs("3")));
    assert_eq!(plain.len(), pulled.len());
    let lengths = |rows: &[adof_eval::EpisodeResult]| -> Vec<f64> {
        rows.iter().map(|r| r.path_length_px).collect()
    };
    assert_ne!(lengths(&plain), lengths(&pulled));
    // At lambda 0 the learned intent is read but not used: the same user without it,
    // which takes no person's choices either, gives the same rows.
    let mut without = specs("0");
    for spec in &mut without {
        spec.learned_intent = None;
        spec.person = spec.person.take().map(|mut p| {
            p.intent = std::sync::Arc::new(adof_users::people::Intent {
                box_order: Vec::new(),
                grasps: [None, None],
                releases: [None, None],
                ..(*p.intent).clone()
            });
            p
        });
    }
    let plain_rows = lengths(&plain);
    let intentless = run(&without);
    assert_eq!(plain_rows, lengths(&intentless));
}
