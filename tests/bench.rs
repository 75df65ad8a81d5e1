//! The benchmarks compare like with like.
//!
//! The benchmark compares like with like: the raw rapier2d baseline follows the same
//! trajectory as the plugins, and the reports' figures (scene, eval runner) are consistent.

use adof::bench::{RawScene, SimBenchOptions, measure_sim};
use adof_sim::random_commands::{RandomCommandPlugin, RandomCommander};
use adof_sim::{GripperCommand, Layout, SimPlugin, scene_poses};
use bevy::prelude::*;

use crate::common::*;

#[test]
fn raw_baseline_moves_like_the_plugins() {
    let seed = 5;
    let mut app = app((
        SimPlugin {
            seed,
            ..SimPlugin::original_rate()
        },
        RandomCommandPlugin,
    ));
    let (scene, parts) = first_scene(&mut app);
    app.world_mut()
        .entity_mut(parts.gripper)
        .insert(RandomCommander::new(99));
    let mut raw = RawScene::new(&Layout::random(seed), adof_sim::constants::DEFAULT_STEP_HZ);
    let mut commander = RandomCommander::new(99);
    for step_index in 0..300 {
        step(&mut app, 1);
        raw.step(&GripperCommand(commander.next_command()));
        let ours = scene_poses(app.world(), scene).unwrap();
        let theirs = raw.poses();
        // Gripper and fingers: same kinematics and joint; boxes may part ways after contacts
        // are solved in a different order, so they are not compared.
        for (a, b) in ours.iter().zip(&theirs).take(3) {
            assert!(
                a.position.distance(b.position) < 0.05 && (a.angle - b.angle).abs() < 1e-3,
                "step {step_index}: plugins {a:?} vs raw {b:?}"
            );
        }
    }
}

#[test]
fn sim_bench_reports_consistent_figures() {
    let report = measure_sim(&SimBenchOptions {
        scenes: 2,
        steps_per_update: 5,
        seconds: 0.1,
        seed: 1,
        json: true,
    });
    assert!(report.steps_per_s > 0.0 && report.raw_steps_per_s > 0.0);
    // The counted steps are steps the scenes really took: the app's fixed clock advanced
    // by as many steps per scene.
    let fixed_steps = report.plugin_scene_s * adof_sim::constants::DEFAULT_STEP_HZ;
    assert!(report.plugin_steps > 0);
    assert_eq!(
        report.plugin_steps,
        fixed_steps.round() as u64 * 2,
        "{report:?}"
    );
    let json = serde_json::to_value(&report).unwrap();
    for key in ["steps_per_s", "raw_steps_per_s", "ratio"] {
        assert!(json[key].is_f64(), "missing {key} in {json}");
    }
}

#[test]
fn eval_bench_and_eval_report_the_runners_throughput() {
    let report = adof::bench::measure_eval(&adof::bench::EvalBenchOptions {
        scene: adof::eval::SceneChoice::Square,
        options: vec![2, 4],
        episodes: 2,
        time_limit: 2.0,
        model: "mlp".into(),
        batch: 3,
        sim_seconds: 0.1,
        rounds: 3,
        all_cores: false,
        json: true,
    })
    .unwrap();
    // The ratio is the middle one of the three rounds'.
    let mut ratios: Vec<f64> = report.rounds.iter().map(|r| r.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    assert_eq!((ratios.len(), ratios[1]), (3, report.ratio), "{report:?}");
    let one = &report.one_thread;
    assert_eq!((one.episodes, one.threads, one.batch), (4, 1, 3));
    // The steps behind the runner's rate: 4 episodes, none done in 2 s, each ended by the
    // step that passes the limit (61 steps of 1/30 s, as `time_s` 2.033 says).
    assert_eq!(one.scene_steps, 4 * 61, "{one:?}");
    assert!(one.scene_steps_per_s > 0.0 && report.sim_steps_per_s > 0.0);
    // Option 4's episodes asked the model: two folders read once, batched passes run.
    assert_eq!(one.model_loads, 2);
    assert!(
        one.forward_passes > 0 && one.mean_forward_batch >= 1.0,
        "{one:?}"
    );
    assert!(report.all_cores.is_none());

    let dir = scratch_dir("eval-throughput");
    adof::eval::run_eval(&adof::eval::EvalOptions {
        scene: adof::eval::SceneChoice::Square,
        options: vec![2],
        users: vec!["expert".into()],
        episodes: 3,
        seed: 1,
        time_limit: 1.0,
        threads: 2,
        batch: 2,
        model: "cnn".into(),
        out: Some(dir.clone()),
        json: true,
        ..adof::eval::EvalOptions::default()
    })
    .unwrap();
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let throughput = &summary["throughput"];
    assert_eq!(throughput["episodes"], 3);
    assert_eq!(throughput["threads"], 2);
    assert!(
        throughput["episodes_per_minute"].as_f64().unwrap() > 0.0,
        "{summary}"
    );
    assert!(throughput["wall_s"].as_f64().unwrap() > 0.0);
    // The steps behind steps per second are the episodes' own: each ran its time in steps.
    let results = adof::eval::read_csv(&dir.join("episodes.csv")).unwrap();
    let steps: f64 = results
        .iter()
        .map(|r| (r.time_s * adof_sim::constants::DEFAULT_STEP_HZ).round())
        .sum();
    assert_eq!(throughput["scene_steps"].as_f64(), Some(steps), "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}
