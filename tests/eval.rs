//! Simulated users and `adof eval`: the device mapping chooses the button combination
//! that serves the intention best, the task policy brings both boxes to the goal through
//! a control option's device, the oracle bound, and the runner's determinism, shards and
//! merged reports, all headless.

use adof::error::AppError;
use adof::table::TableError;
use adof_control::{ControlOption, ControlPlugin, ControlSettings};
use adof_core::{DMatrix, DofMap};
use adof_eval::device::{best_buttons, stick};
use adof_eval::{
    EpisodeSpec, OracleSource, SimulatedUser, SimulatedUserPlugin, UserProfile, oracle_set,
    run_episode,
};
use adof_sim::{Layout, SimPlugin};
use bevy::prelude::*;

use crate::common::*;

/// A headless scene under `option` with the simulated-user plugin, moved to the layout of
/// `seed`.
fn user_app(option: ControlOption, seed: u64) -> (App, adof_sim::SceneEntities) {
    let settings = ControlSettings {
        option,
        ..default()
    };
    let mut app = app((
        SimPlugin::original_rate(),
        ControlPlugin::headless(settings),
        SimulatedUserPlugin,
    ));
    let (scene, parts) = first_scene(&mut app);
    reset(&mut app, scene, Layout::random(seed));
    (app, parts)
}

fn episode(option: ControlOption, seed: u64, source: &str) -> adof_eval::EpisodeResult {
    run_episode(&EpisodeSpec {
        option,
        user: UserProfile::expert(),
        seed,
        spikes: false,
        time_limit_s: 90.0,
        source: adof_eval::AdaptiveSource::from_setting(source, &crate::common::shipped_catalog()),
        completion: adof_sim::Completion::EachDelivered,
        update_policy: adof_core::UpdatePolicy::default(),
    })
}

#[test]
fn an_expert_completes_the_task_on_the_gamepad_and_on_eight_buttons() {
    // Measured over 100 seeded layouts each (`adof eval --options 1,3`): 100 % complete,
    // about 30 s (gamepad) and 35 s (eight buttons, tapping for fine moves).
    for option in [ControlOption::Gamepad, ControlOption::CardinalButtons] {
        let results: Vec<_> = (0..6).map(|seed| episode(option, seed, "cnn")).collect();
        let complete = results.iter().filter(|r| r.success).count();
        assert!(complete >= 5, "{option:?}: {results:?}");
    }
}

#[test]
fn with_the_oracle_as_dof_source_adaptive_buttons_are_as_quick_as_a_gamepad() {
    let oracle: Vec<_> = (0..4)
        .map(|seed| episode(ControlOption::AdaptiveButtons, seed, "oracle"))
        .collect();
    assert!(oracle.iter().all(|r| r.success), "{oracle:?}");
    // The user's own intention is always the first DoF: no mode switch is ever needed.
    assert!(oracle.iter().all(|r| r.mode_switches == 0), "{oracle:?}");
    let mean = |rows: &[adof_eval::EpisodeResult]| {
        rows.iter().map(|r| r.time_s).sum::<f64>() / rows.len() as f64
    };
    let pairs: Vec<_> = (0..4)
        .map(|seed| episode(ControlOption::CardinalPairs, seed, "cnn"))
        .collect();
    assert!(
        mean(&oracle) < 0.7 * mean(&pairs),
        "{oracle:?} vs {pairs:?}"
    );
}

fn offered(columns: &[[f64; 4]]) -> DofMap {
    let flat: Vec<f64> = columns.iter().flatten().copied().collect();
    DofMap::new(DMatrix::from_column_slice(4, columns.len(), &flat)).unwrap()
}

#[test]
fn buttons_serve_the_intention_or_stay_released() {
    let pairs = offered(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
    // Diagonal intention: both buttons, with the right signs.
    assert_eq!(best_buttons(&pairs, [0.7, -0.7, 0.0, 0.0]), [1.0, -1.0]);
    // Mostly forward: the forward button alone serves it best.
    assert_eq!(best_buttons(&pairs, [-0.9, 0.1, 0.1, 0.0]), [-1.0, 0.0]);
    // An intention the offered DoFs cannot serve: release everything and wait.
    assert_eq!(best_buttons(&pairs, [0.0, 0.0, 1.0, 0.5]), [0.0, 0.0]);
    assert_eq!(best_buttons(&pairs, [0.0; 4]), [0.0, 0.0]);
    // A stick projects the intention onto the offered DoFs.
    assert_eq!(stick(&pairs, [0.5, -2.0, 1.0, 0.0]), [0.5, -1.0]);
}

proptest::proptest! {
    #[test]
    fn no_button_combination_serves_better_than_the_chosen_one(
        a in proptest::array::uniform4(-1.0f64..1.0),
        b in proptest::array::uniform4(-1.0f64..1.0),
        want in proptest::array::uniform4(-1.0f32..1.0),
    ) {
        let map = offered(&[a, b]);
        let chosen = best_buttons(&map, want);
        let cosine = |u: [f32; 2]| {
            let motion: Vec<f32> = (0..4)
                .map(|r| u[0] * a[r] as f32 + u[1] * b[r] as f32)
                .collect();
            let norm = motion.iter().map(|v| v * v).sum::<f32>().sqrt()
                * want.iter().map(|v| v * v).sum::<f32>().sqrt();
            if norm < 1e-6 { 0.0 } else { motion.iter().zip(want).map(|(m, w)| m * w).sum::<f32>() / norm }
        };
        let best = cosine(chosen);
        for x in [-1.0, 0.0, 1.0] {
            for y in [-1.0, 0.0, 1.0] {
                proptest::prop_assert!(cosine([x, y]) <= best.max(adof_eval::device::HELPS) + 1e-5);
            }
        }
    }
}

#[test]
fn the_oracle_offers_the_users_intention_as_the_first_dof() {
    let (mut app, parts) = user_app(ControlOption::AdaptiveButtons, 2);
    let user = SimulatedUser::new(UserProfile::expert(), 2);
    let intention = user.shared_intention();
    app.world_mut().entity_mut(parts.gripper).insert((
        user,
        adof_control::DofSourceSlot(Box::new(OracleSource::new(intention.clone()))),
    ));
    let mut checked = 0;
    for _ in 0..300 {
        app.update();
        let Some(wanted) = *intention.lock().unwrap() else {
            continue;
        };
        let controller = app
            .world()
            .get::<adof_control::Controller>(parts.gripper)
            .unwrap();
        let first = controller.adaptive_set().dof(0).unwrap();
        let norm = wanted.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm < 1e-3 {
            continue;
        }
        let cosine: f64 = first
            .iter()
            .zip(wanted)
            .map(|(d, w)| d * f64::from(w / norm))
            .sum();
        assert!(
            cosine.abs() > 0.999,
            "first DoF {first:?} vs intention {wanted:?}"
        );
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
    assert!(oracle_set([0.0; 4]).is_none());
}

#[test]
fn t_distribution_and_paired_test_match_published_values() {
    use adof_eval::stats::{mean_interval_95, median, paired_t_test, t_cdf, t_quantile};
    // Table values of Student's t: 97.5 % quantiles for 1, 10 and 1000 degrees of freedom.
    for (df, quantile) in [(1.0, 12.706), (10.0, 2.228), (1000.0, 1.962)] {
        assert!((t_quantile(0.975, df) - quantile).abs() < 1e-3, "df {df}");
        assert!((t_cdf(quantile, df) - 0.975).abs() < 1e-4);
    }
    assert!((t_cdf(0.0, 5.0) - 0.5).abs() < 1e-12);
    // Differences 1..5: mean 3, sd 1.5811, t = 4.2426 on 4 df, two-sided p = 0.01324.
    let a = [2.0, 4.0, 6.0, 8.0, 10.0];
    let b = [1.0, 2.0, 3.0, 4.0, 5.0];
    let test = paired_t_test(&a, &b).unwrap();
    assert!((test.mean_diff - 3.0).abs() < 1e-12);
    assert!((test.sd_diff - 1.581_139).abs() < 1e-6);
    assert!((test.t - 4.242_641).abs() < 1e-6);
    assert_eq!(test.df, 4.0);
    assert!((test.p - 0.013_24).abs() < 1e-4, "{test:?}");
    assert!(test.p_less > 0.99);
    assert!(paired_t_test(&b, &a).unwrap().p_less < 0.01);
    assert!(paired_t_test(&a, &b[..4]).is_none());
    // Equal pairs: t = 0, nothing either way.
    let same = paired_t_test(&a, &a).unwrap();
    assert_eq!((same.t, same.p, same.p_less), (0.0, 1.0, 0.5));
    // Equal differences: infinite t, and p in its direction.
    let shifted: Vec<f64> = a.iter().map(|v| v + 1.0).collect();
    let sure = paired_t_test(&a, &shifted).unwrap();
    assert_eq!((sure.p, sure.p_less), (0.0, 0.0));
    assert_eq!(median(&[3.0, 1.0, 2.0, 10.0]), 2.5);
    let [low, high] = mean_interval_95(&b);
    assert!((low - 1.036_757).abs() < 1e-5 && (high - 4.963_243).abs() < 1e-5);
}

#[test]
fn small_p_values_keep_their_digits() {
    use adof_eval::stats::{t_cdf, t_sf};
    // Closed forms without cancellation: with 1 df (Cauchy) P(T > t) = atan(1 / t) / pi;
    // with 2 df, P(T > t) = 1 / (t^2 + 2 + t sqrt(t^2 + 2)).
    for t in [1e3, 1e6, 1e11] {
        let cauchy = (1.0f64 / t).atan() / std::f64::consts::PI;
        let two = 1.0 / (t * t + 2.0 + t * (t * t + 2.0).sqrt());
        assert!(
            (t_sf(t, 1.0) / cauchy - 1.0).abs() < 1e-6,
            "t {t}: {}",
            t_sf(t, 1.0)
        );
        assert!(
            (t_sf(t, 2.0) / two - 1.0).abs() < 1e-6,
            "t {t}: {}",
            t_sf(t, 2.0)
        );
        assert!((t_cdf(-t, 1.0) / cauchy - 1.0).abs() < 1e-6);
    }
    assert!(t_sf(1e11, 1.0) < 1e-10 && t_sf(1e11, 1.0) > 0.0);
    // A paired test whose p is far below 1e-10: 100 differences of 10 +- 1 (t about 100).
    let b: Vec<f64> = (0..100).map(f64::from).collect();
    let a: Vec<f64> = b
        .iter()
        .enumerate()
        .map(|(i, v)| v + 10.0 + if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let test = adof_eval::stats::paired_t_test(&a, &b).unwrap();
    assert!(test.p > 0.0 && test.p < 1e-10, "{test:?}");
    assert!((test.p - 2.0 * t_sf(test.t, 99.0)).abs() < 1e-300);
}

#[test]
fn t_quantiles_match_the_printed_tables() {
    // Student's t critical values (two-sided 95 % and 99 %, one-sided 95 %), as printed in
    // statistics tables to four decimals.
    for (p, df, table) in [
        (0.975, 1.0, 12.7062),
        (0.975, 2.0, 4.3027),
        (0.975, 5.0, 2.5706),
        (0.975, 10.0, 2.2281),
        (0.975, 30.0, 2.0423),
        (0.975, 120.0, 1.9799),
        (0.95, 10.0, 1.8125),
        (0.995, 20.0, 2.8453),
        (0.025, 10.0, -2.2281),
    ] {
        let t = adof_eval::stats::t_quantile(p, df);
        assert!(
            (t - table).abs() < 6e-5,
            "t({p}, {df}) = {t}, tables: {table}"
        );
        let back = adof_eval::stats::t_cdf(t, df);
        assert!((back - p).abs() < 1e-9, "cdf({t}, {df}) = {back}");
    }
}

/// The results of `specs` run on `threads` threads, `batch` per app, frames not kept.
pub fn run_on(
    specs: &[adof_eval::EpisodeSpec],
    threads: usize,
    batch: usize,
) -> Vec<adof_eval::EpisodeResult> {
    let settings = adof_eval::RunSettings {
        threads,
        batch,
        record_frames: false,
    };
    adof::eval::run_specs(specs, settings, false)
        .unwrap()
        .results
}

/// An `adof eval` run of 2 episodes per option and user from seed 5, 8 s each, on the
/// MLP models, one thread.
pub fn short_eval(options: &[u8], users: &[&str]) -> adof::eval::EvalOptions {
    adof::eval::EvalOptions {
        scene: adof::eval::SceneChoice::Square,
        options: options.to_vec(),
        users: users.iter().map(|u| u.to_string()).collect(),
        episodes: 2,
        seed: 5,
        time_limit: 8.0,
        threads: 1,
        batch: 64,
        model: "mlp".into(),
        completion: "each-delivered".into(),
        update_policy: "at-zero-input".into(),
        shard: None,
        out: None,
        record: None,
        json: true,
    }
}

#[test]
fn eval_results_do_not_depend_on_the_thread_count() {
    let options = short_eval(&[2, 3, 4], &["expert", "novice"]);
    let specs = adof::eval::episode_specs(&options).unwrap();
    assert_eq!(specs.len(), 3 * 2 * 2);
    let one = run_on(&specs, 1, 64);
    let two = run_on(&specs, 2, 64);
    assert_eq!(one, two);
    // The users moved, and the adaptive option used the model (no panic, real rows).
    assert!(
        one.iter()
            .all(|r| r.path_length_px > 0.0 && r.button_presses > 0),
        "{one:?}"
    );
    let summary = serde_json::to_value(adof::eval::summarize(&one)).unwrap();
    for option in ["2", "3", "4"] {
        let entry = &summary["options"][option];
        for key in [
            "episodes",
            "success_rate",
            "mean_time_s",
            "median_time_s",
            "mode_switches",
            "idle_share",
        ] {
            assert!(
                entry.get(key).is_some(),
                "options.{option}.{key} in {summary}"
            );
        }
    }
    let paired = &summary["paired"][0];
    assert_eq!(
        (paired["a"].as_str(), paired["b"].as_str()),
        (Some("4"), Some("2"))
    );
    for key in ["mean_diff_s", "sd_diff_s", "t", "df", "p"] {
        assert!(paired.get(key).is_some(), "paired.{key}");
    }
    // Choices are checked as the command line is read, naming what is allowed.
    use clap::Parser;
    let moon = adof::cli::Cli::try_parse_from(["adof", "eval", "--scene", "moon"]).unwrap_err();
    let text = moon.to_string();
    assert!(
        text.contains("moon") && text.contains("square") && text.contains("spikes"),
        "{text}"
    );
    let rule =
        adof::cli::Cli::try_parse_from(["adof", "eval", "--completion", "never"]).unwrap_err();
    assert!(rule.to_string().contains("both-at-once"), "{rule}");
    let policy = adof::cli::Cli::try_parse_from(["adof", "eval", "--update-policy", "later"])
        .unwrap_err()
        .to_string();
    assert!(policy.contains("track-permutation"), "{policy}");
    let user = adof::cli::Cli::try_parse_from(["adof", "eval", "--users", "expert,robot"])
        .unwrap_err()
        .to_string();
    assert!(
        user.contains("robot") && user.contains("arrow-novice"),
        "{user}"
    );
    let camera = ["adof", "bench", "infer", "--observation", "cam"];
    let observation = adof::cli::Cli::try_parse_from(camera)
        .unwrap_err()
        .to_string();
    assert!(
        observation.contains("rasterizer") && observation.contains("camera"),
        "{observation}"
    );
    let parsed =
        adof::cli::Cli::try_parse_from(["adof", "bench", "infer", "--observation", "camera"]);
    assert!(parsed.is_ok(), "{:?}", parsed.err());
    for limit in ["0", "-5", "NaN", "inf", "1e300", "soon"] {
        let argument = format!("--time-limit={limit}");
        let error = adof::cli::Cli::try_parse_from(["adof", "eval", argument.as_str()])
            .unwrap_err()
            .to_string();
        assert!(
            error.contains(limit) && error.contains("time-limit"),
            "{error}"
        );
    }
    let parsed = adof::cli::Cli::try_parse_from(["adof", "eval", "--scene", "spikes"]).unwrap();
    assert!(matches!(
        parsed.command,
        Some(adof::cli::Command::Eval(adof::eval::EvalOptions {
            scene: adof::eval::SceneChoice::Spikes,
            ..
        }))
    ));
}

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
        batch: 64,
        model: "oracle".into(),
        completion: "each-delivered".into(),
        update_policy: "at-zero-input".into(),
        shard: None,
        out: None,
        record: None,
        json: true,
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
        frames: Vec::new(),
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
        frames: Vec::new(),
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
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["options"]["2"]["failed_final_phases"]["Approach"], 2);
}
