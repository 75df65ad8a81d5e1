//! Simulated users and `adof eval` bring both boxes home on every option.
//!
//! Simulated users and `adof eval`: the device mapping chooses the button combination
//! that serves the intention best, the task policy brings both boxes to the goal through
//! a control option's device, the oracle bound, the command line and the runner's
//! determinism, all headless (the report's shards and groupings: `report`; the
//! statistics: `stats`).

use adof_core::{DMatrix, DofMap};
use adof_eval::{EpisodeSpec, run_episode};
use adof_gripper::ControlOption;
use adof_sim::Layout;
use adof_users::device::{best_buttons, stick};
use adof_users::{OracleSource, SimulatedUser, UserProfile, cardinal_oracle_set, oracle_set};
use bevy::prelude::*;

/// A headless scene under `option` with the simulated-user plugin, moved to the layout of
/// `seed`.
fn user_app(option: ControlOption, seed: u64) -> (App, adof_sim::SceneEntities) {
    let (app, _, parts) = crate::common::user_app(option, Layout::random(seed));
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
        person: None,
        learned_intent: None,
        persons_task: false,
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
        // Every step but those after the task was done falls in one phase.
        for r in &results {
            let phases: f64 = r.phase_times_s().iter().sum();
            assert!(
                phases <= r.time_s + 1e-6 && phases > r.time_s - 0.1,
                "{phases} s of phases in {} s",
                r.time_s
            );
            assert!(r.approach_s > 0.0 && r.enter_s > 0.0, "{r:?}");
        }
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
    // Each switch falls in the phase the user waited in: the cardinal pairs switch to
    // the fingers' mode to grasp.
    for r in &pairs {
        assert_eq!(
            r.phase_switches().iter().sum::<u64>(),
            r.mode_switches,
            "{r:?}"
        );
        assert_eq!(r.cardinal_dof_share, 1.0, "{r:?}");
    }
    assert!(pairs.iter().all(|r| r.grasp_switches > 0), "{pairs:?}");
    // The oracle offers the intention, which is diagonal much of the time.
    let cardinal = oracle.iter().map(|r| r.cardinal_dof_share).sum::<f64>() / 4.0;
    assert!(cardinal > 0.0 && cardinal < 0.9, "{oracle:?}");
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
                proptest::prop_assert!(cosine([x, y]) <= best.max(adof_users::device::HELPS) + 1e-5);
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
        adof_gripper::DofSourceSlot(Box::new(OracleSource::new(intention.clone()))),
    ));
    let mut checked = 0;
    for _ in 0..300 {
        app.update();
        let Some(wanted) = *intention.lock().unwrap() else {
            continue;
        };
        let controller = app
            .world()
            .get::<adof_gripper::Controller>(parts.gripper)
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
fn the_cardinal_oracle_offers_the_axes_in_the_order_of_the_intention() {
    let set = cardinal_oracle_set([0.2, -0.9, 0.0, 0.4]).unwrap();
    // Sideways, fingers, forward, rotation: unit axes, weights falling.
    for (column, axis) in [1, 3, 0, 2].into_iter().enumerate() {
        let dof = set.dof(column).unwrap();
        assert_eq!(dof[axis], 1.0, "DoF {column}: {dof:?}");
        assert_eq!(dof.iter().map(|v| v.abs()).sum::<f64>(), 1.0, "{dof:?}");
    }
    let weights = set.weights();
    assert!(
        weights.as_slice().windows(2).all(|w| w[0] >= w[1]),
        "{weights:?}"
    );
    assert!(cardinal_oracle_set([0.0; 4]).is_none());
    // In an episode its DoFs are cardinal axes at every step, and the user seldom waits.
    let runs: Vec<_> = (0..3)
        .map(|seed| episode(ControlOption::AdaptiveButtons, seed, "oracle-cardinal"))
        .collect();
    for r in &runs {
        assert!(r.success, "{r:?}");
        assert_eq!(r.cardinal_dof_share, 1.0, "{r:?}");
        assert!(r.mode_switches <= 2, "{r:?}");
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
        model: "mlp".into(),
        json: true,
        ..adof::eval::EvalOptions::default()
    }
}

#[test]
fn eval_results_do_not_depend_on_the_thread_count() {
    let options = short_eval(&[2, 3, 4], &["expert", "novice"]);
    let specs = adof::eval::episode_specs(&options).unwrap();
    assert_eq!(specs.len(), 3 * 2 * 2);
    // One batch of 12 on one thread against batches of 5, 5 and 2 on two threads.
    let one = run_on(&specs, 1, 64);
    let two = run_on(&specs, 2, 5);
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
    // `EvalOptions::default()` is a bare `adof eval`.
    let bare = adof::cli::Cli::try_parse_from(["adof", "eval"]).unwrap();
    let Some(adof::cli::Command::Eval(bare)) = bare.command else {
        panic!("adof eval parses as eval");
    };
    let default = adof::eval::EvalOptions::default();
    assert_eq!(format!("{bare:?}"), format!("{default:?}"));
    assert_eq!(
        (default.batch, default.update_policy.as_str()),
        (64, "at-zero-input")
    );
}

#[test]
fn a_plan_makes_each_episode_in_the_order_of_the_run_and_its_shards() {
    use adof_eval::EpisodeSource;
    let mut options = short_eval(&[2, 4], &["expert", "novice"]);
    options.episodes = 5;
    let whole = adof::eval::episode_specs(&options).unwrap();
    // Per option, per user, per seed.
    let order: Vec<(u8, String, u64)> = whole
        .iter()
        .map(|s| (s.option.number(), s.user.name.clone(), s.seed))
        .collect();
    let mut expected = Vec::new();
    for option in [2, 4] {
        for user in ["expert", "novice"] {
            expected.extend((5..10).map(|seed| (option, user.to_string(), seed)));
        }
    }
    assert_eq!(order, expected);
    // A shard's plan makes the whole run's every third from the second, one at a time.
    options.shard = Some(adof::eval::Shard { index: 1, count: 3 });
    let plan = adof::eval::EpisodePlan::of(&options).unwrap();
    let every_third: Vec<_> = whole.iter().skip(1).step_by(3).cloned().collect();
    assert_eq!(plan.count(), every_third.len());
    for (i, spec) in every_third.iter().enumerate() {
        assert_eq!(plan.spec(i), *spec, "episode {i} of the shard");
    }
}
