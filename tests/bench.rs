//! The benchmark compares like with like: the raw rapier2d baseline follows the same
//! trajectory as the plugins, and the report's figures are consistent.

use adof::bench::{RawScene, SimBenchOptions, measure_sim};
use adof_sim::random_commands::{RandomCommandPlugin, RandomCommander};
use adof_sim::{GripperCommand, Layout, SimPlugin, scene_poses};
use bevy::prelude::*;

use crate::common::*;

#[test]
fn raw_baseline_moves_like_the_plugins() {
    let seed = 5;
    let mut app = app((SimPlugin { seed, ..default() }, RandomCommandPlugin));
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
    assert!((report.ratio - report.steps_per_s / report.raw_steps_per_s).abs() < 1e-9);
    let json = serde_json::to_value(&report).unwrap();
    for key in ["steps_per_s", "raw_steps_per_s", "ratio"] {
        assert!(json[key].is_f64(), "missing {key} in {json}");
    }
}
