//! `adof eval`'s report: merged shards, several users, failure phases.
//!
//! `adof eval`'s report: shards merge into the report of the whole run, several users are
//! reported each beside the pool, failed runs are counted by the phase they ended in, and
//! each option's time is split by phase.

use adof::error::AppError;
use adof_data::table::TableError;

use crate::eval::run_on;

#[test]
fn shards_merge_into_the_report_of_the_whole_run() {
    let options = adof::eval::EvalOptions {
        scene: adof::eval::SceneChoice::Square,
        options: vec![2, 4],
        users: vec!["expert".into()],
        episodes: 3,
        seed: 11,
        time_limit: 6.0,
        threads: 1,
        model: "oracle".into(),
        json: true,
        ..adof::eval::EvalOptions::default()
    };
    let root = crate::common::scratch_dir("eval");
    let run = |shard: Option<adof::eval::Shard>, name: &str| {
        let options = adof::eval::EvalOptions {
            shard,
            ..options.clone()
        };
        let results = run_on(&adof::eval::episode_specs(&options).unwrap(), 1, 64);
        let dir = root.join(name);
        let summary = adof::eval::summarize(&results);
        adof::eval::write_outputs(&dir, &adof::eval::RunInfo::of(&options), &results, &summary)
            .unwrap();
        (dir, results)
    };
    let (_, whole) = run(None, "whole");
    let shards: Vec<_> = (0..4)
        .map(|index| {
            run(
                Some(adof::eval::Shard { index, count: 4 }),
                &format!("s{index}"),
            )
        })
        .collect();
    assert_eq!(
        shards.iter().map(|(_, r)| r.len()).sum::<usize>(),
        whole.len()
    );
    let dirs: Vec<_> = shards.iter().map(|(d, _)| d.clone()).collect();
    let (info, merged) = adof::eval::merge_dirs(&dirs).unwrap();
    assert_eq!(merged, whole, "read back exactly, in the unsharded order");
    assert_eq!(info.shard, None);
    assert!(root.join("s0/times.png").exists());
    // A missing or doubled shard is an error that names it.
    let error = adof::eval::merge_dirs(&dirs[..3]).unwrap_err();
    assert!(matches!(error, AppError::Input(_)), "{error:?}");
    assert!(error.to_string().contains("3/4"), "{error}");
    let error = adof::eval::merge_dirs(&[dirs[0].clone(), dirs[0].clone()]).unwrap_err();
    assert!(error.to_string().contains("twice"), "{error}");
    assert!(adof::eval::parse_shard("4/4").is_err());
    assert!(adof::eval::parse_shard("1-4").is_err());
    // A damaged row names file, line and column.
    let csv = root.join("s1/episodes.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let damaged = text.replacen(",expert,", ",expert,x", 1);
    std::fs::write(&csv, damaged).unwrap();
    let error = adof::eval::merge_dirs(&dirs).unwrap_err();
    assert!(
        matches!(&error, AppError::Table(TableError::Field { line: 2, column, .. }) if column == "seed"),
        "{error:?}"
    );
    assert!(
        error.to_string().contains("episodes.csv:2: column seed"),
        "{error}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_run_with_several_users_reports_each_user_beside_the_pool() {
    let row = |option: u8, user: &str, seed: u64, time_s: f64| adof_eval::EpisodeResult {
        option,
        user: user.into(),
        seed,
        success: true,
        time_s,
        first_delivery_s: None,
        mode_switches: 0,
        idle_share: 0.0,
        button_presses: 0,
        path_length_px: 0.0,
        final_phase: "Done".into(),
        cardinal_dof_share: 1.0,
        approach_s: 0.0,
        enter_s: 0.0,
        grasp_s: 0.0,
        carry_s: 0.0,
        release_s: 0.0,
        back_off_s: 0.0,
        approach_switches: 0,
        enter_switches: 0,
        grasp_switches: 0,
        carry_switches: 0,
        release_switches: 0,
        back_off_switches: 0,
        frames: Vec::new(),
        file: None,
        sequence: None,
        off_intent_s: None,
        switch_wait_share: None,
        first_dof_share: None,
    };
    let mut rows = Vec::new();
    for seed in 1..=4 {
        let base = 100.0 + seed as f64;
        rows.push(row(2, "quick", seed, base));
        rows.push(row(4, "quick", seed, base / 2.0 + seed as f64));
        rows.push(row(2, "slow", seed, base));
        rows.push(row(4, "slow", seed, base + seed as f64));
    }
    let summary = adof::eval::summarize(&rows);
    assert_eq!(summary.options["4"].episodes, 8, "the pool has both users");
    let ratio = |paired: &[adof::eval::PairedComparison]| paired[0].time_ratio;
    let (quick, slow) = (&summary.users["quick"], &summary.users["slow"]);
    assert_eq!(quick.options["4"].episodes, 4);
    assert!(ratio(&quick.paired) < 0.6 && ratio(&slow.paired) > 1.0);
    let pooled = ratio(&summary.paired);
    assert!(ratio(&quick.paired) < pooled && pooled < ratio(&slow.paired));
    // One user: no per-user part.
    let alone: Vec<_> = rows.iter().filter(|r| r.user == "quick").cloned().collect();
    let json = serde_json::to_value(adof::eval::summarize(&alone)).unwrap();
    assert!(json.get("users").is_none(), "{json}");
}

#[test]
fn failed_runs_are_counted_by_the_phase_they_ended_in() {
    let row = |seed: u64, success: bool, final_phase: &str| adof_eval::EpisodeResult {
        option: 2,
        user: "expert".into(),
        seed,
        success,
        time_s: if success { 50.0 } else { 300.0 },
        first_delivery_s: None,
        mode_switches: 0,
        idle_share: 0.0,
        button_presses: 0,
        path_length_px: 0.0,
        final_phase: final_phase.into(),
        // Adaptive DoFs near cardinal axes half the time in a successful run.
        cardinal_dof_share: if success { 0.5 } else { 1.0 },
        // A failed run spends its time lining up, a successful one carrying too.
        approach_s: if success { 30.0 } else { 300.0 },
        enter_s: 0.0,
        grasp_s: 0.0,
        carry_s: if success { 20.0 } else { 0.0 },
        release_s: 0.0,
        back_off_s: 0.0,
        // A failed run waits for switches while lining up, a successful one carrying.
        approach_switches: if success { 1 } else { 4 },
        enter_switches: 0,
        grasp_switches: 0,
        carry_switches: u64::from(success) * 3,
        release_switches: 0,
        back_off_switches: 0,
        frames: Vec::new(),
        file: None,
        sequence: None,
        off_intent_s: None,
        switch_wait_share: None,
        first_dof_share: None,
    };
    let rows = [
        row(1, false, "Approach(0)"),
        row(2, false, "Approach(1)"),
        row(3, false, "Carry(1)"),
        row(4, true, "Done"),
        row(5, true, "Done"),
    ];
    let summary = adof::eval::summarize(&rows);
    let counts = &summary.options["2"].failed_final_phases;
    assert_eq!(
        counts
            .iter()
            .map(|(p, n)| (p.as_str(), *n))
            .collect::<Vec<_>>(),
        [("Approach", 2), ("Carry", 1)],
        "successful runs are not counted, boxes are pooled"
    );
    // Where the time went: the mean seconds per run in each phase, over all runs.
    let phases = &summary.options["2"].phase_time_s;
    assert_eq!(phases["Approach"], (3.0 * 300.0 + 2.0 * 30.0) / 5.0);
    assert_eq!(phases["Carry"], 2.0 * 20.0 / 5.0);
    assert_eq!(phases["Enter"], 0.0);
    assert_eq!(phases.len(), adof_eval::TIMED_PHASES.len());
    let switches = &summary.options["2"].phase_switches;
    assert_eq!(switches["Approach"], (3.0 * 4.0 + 2.0 * 1.0) / 5.0);
    assert_eq!(switches["Carry"], 2.0 * 3.0 / 5.0);
    assert_eq!(switches["Grasp"], 0.0);
    assert_eq!(switches.len(), adof_eval::TIMED_PHASES.len());
    assert_eq!(
        summary.options["2"].cardinal_dof_share,
        (3.0 + 2.0 * 0.5) / 5.0
    );
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["options"]["2"]["failed_final_phases"]["Approach"], 2);
}
