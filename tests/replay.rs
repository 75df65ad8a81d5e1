//! Units and frames match the recorded data.
//!
//! Units and frames match the recorded data: a fixture sequence replayed open-loop through
//! the plugins reproduces the goal's relative position step by step.

use adof_data::reference_data::{ReferenceRow, read_file};
use adof_sim::{GripperState, Layout, SimPlugin};
use adof_users::people::start_pose;
use bevy::prelude::*;

use crate::common::*;

/// The fixture file's frame time: 1/31 s exactly (checked on its pure-forward rows: the
/// goal's relative x drops by 50 px/s times 0.032258 s).
const FIXTURE_STEP_HZ: f64 = 31.0;

/// Worst allowed distance between simulated and recorded goal position, px. The recorded
/// values come from Box2D's f32 state written as f64; ours is f32 in a frame centred on the
/// arena. Both integrate the same velocities over the same 1/31 s steps, so only rounding
/// separates them: 0.02 px worst seen over 930 steps, and a wrong sign or speed shows up as
/// several pixels within a few steps.
const TOLERANCE_PX: f32 = 0.1;

/// Replays `rows` open-loop and returns the worst goal error and how many steps turned and
/// moved sideways (to show both signs are exercised).
fn replay(rows: &[ReferenceRow]) -> (f32, usize, usize) {
    let dt = (1.0 / FIXTURE_STEP_HZ) as f32;
    let mut app = app(SimPlugin {
        step_hz: Some(FIXTURE_STEP_HZ),
        ..SimPlugin::original_rate()
    });
    let (scene, parts) = first_scene(&mut app);
    reset(
        &mut app,
        scene,
        Layout::from_reference_row(&rows[0], start_pose(rows, dt)),
    );
    let (mut worst, mut turning, mut sideways) = (0.0f32, 0, 0);
    for (index, pair) in rows.windows(2).enumerate() {
        let (row, next) = (&pair[0], &pair[1]);
        command(&mut app, &parts, row.command.map(|c| c as f32));
        step(&mut app, 1);
        let state = *app.world().get::<GripperState>(parts.gripper).unwrap();
        let recorded = Vec2::new(next.target[0] as f32, next.target[1] as f32);
        let error = state.target.distance(recorded);
        worst = worst.max(error);
        turning += usize::from(row.command[2] != 0.0);
        sideways += usize::from(row.command[1] != 0.0);
        assert!(
            error < TOLERANCE_PX,
            "row {}: simulated goal at {} but recorded {recorded} (error {error} px)",
            index + 1,
            state.target
        );
    }
    (worst, turning, sideways)
}

#[test]
fn replayed_commands_reproduce_the_recorded_goal_positions() {
    let (mut all_turning, mut all_sideways) = (0, 0);
    for file in ["square/sDJRPFA_100-72.csv", "square/sDJRPFA_100-0.csv"] {
        for sequence in read_file(&fixture(file)).unwrap() {
            let rows = &sequence.rows;
            let (worst, turning, sideways) = replay(rows);
            all_turning += turning;
            all_sideways += sideways;
            println!(
                "replay {file}: {} steps, worst goal error {worst:.4} px",
                rows.len() - 1
            );
        }
    }
    assert!(
        all_turning > 200 && all_sideways > 150,
        "too few turning ({all_turning}) or sideways ({all_sideways}) steps to test the signs"
    );
}
