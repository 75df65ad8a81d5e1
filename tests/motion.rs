//! Human-likeness figures, and recorded episodes in the reference format.
//!
//! Human-likeness figures: the motion statistics on hand-made runs, and `adof eval
//! --record` writing each episode's frames in the reference format without changing it.

use adof_data::motion::motion_statistics;
use adof_data::reference_data::{DataFile, ReferenceRow, Sequence, read_file};
use adof_eval::RunSettings;
use bevy::math::Vec2;

use crate::common::scratch_dir;
use crate::eval::short_eval;

/// A frame with `command` and fixed poses (no pure-forward frame pair moves the goal, so
/// the frame time is the nominal 1/30 s).
fn frame(command: [f64; 4]) -> ReferenceRow {
    ReferenceRow {
        command,
        target: [100.0, 0.0],
        ..ReferenceRow::default()
    }
}

#[test]
fn motion_statistics_count_combined_turning_speed_and_grasp_timing() {
    let first = vec![
        frame([0.0; 4]),              // no input
        frame([1.0, 0.0, 0.0, 0.0]),  // forward, 50 px/s
        frame([0.6, 0.8, 0.0, 0.0]),  // combined, 50 px/s
        frame([0.0, 0.0, -1.0, 0.0]), // turning in place
        frame([0.05, 0.0, 1.0, 0.0]), // turning in place (0.05 is below the threshold)
        frame([0.0, 0.0, 0.0, 1.0]),  // closing while still, first close at 5 frames
        frame([0.3, 0.0, 0.0, 1.0]),  // closing while moving, combined, 15 px/s
    ];
    let second = vec![frame([0.0, 0.0, 0.0, 0.0]), frame([0.0, 0.0, 0.0, 1.0])];
    let files = [DataFile {
        path: "hand-made.csv".into(),
        sequences: vec![
            Sequence {
                first_line: 2,
                rows: first,
            },
            Sequence {
                first_line: 10,
                rows: second,
            },
        ],
    }];
    let s = motion_statistics(&files);
    assert_eq!((s.files, s.runs, s.frames), (1, 2, 9));
    // 7 frames with input of 9.
    assert!((s.active_share - 7.0 / 9.0).abs() < 1e-12, "{s:?}");
    assert!((s.combined_share - 2.0 / 7.0).abs() < 1e-12, "{s:?}");
    assert!((s.turn_in_place_share - 2.0 / 7.0).abs() < 1e-12, "{s:?}");
    // 50 + 50 + 0 + 2.5 + 0 + 15 + 0 over 7 (the 0.05 counts in the speed, not as given).
    assert!((s.mean_speed_px_s - 117.5 / 7.0).abs() < 1e-9, "{s:?}");
    // First close: 5 and 1 frames in, median 3 frames.
    assert!(
        (s.first_close_s.unwrap() - 3.0 / 30.0).abs() < 1e-12,
        "{s:?}"
    );
    // Of 3 closing frames, one translates.
    assert!(
        (s.close_while_moving_share - 1.0 / 3.0).abs() < 1e-12,
        "{s:?}"
    );
    // 3 of 9 frames command the fingers at all.
    assert!((s.finger_command_share - 3.0 / 9.0).abs() < 1e-12, "{s:?}");
    // Runs of 7 and 2 frames at 1/30 s: 4.5 frames a run, SD 2.5 * sqrt(2) frames.
    assert!(
        (s.run_time_mean_s.unwrap() - 4.5 / 30.0).abs() < 1e-12,
        "{s:?}"
    );
    let sd = 2.5 * 2.0f64.sqrt() / 30.0;
    assert!((s.run_time_sd_s.unwrap() - sd).abs() < 1e-12, "{s:?}");
    // No closing at all: no timing.
    let still = [DataFile {
        path: "still.csv".into(),
        sequences: vec![Sequence {
            first_line: 2,
            rows: vec![frame([1.0, 0.0, 0.0, 0.0])],
        }],
    }];
    let still = motion_statistics(&still);
    assert_eq!(still.first_close_s, None);
    // A one-row run is no run of a person's: no time per run.
    assert_eq!((still.run_time_mean_s, still.run_time_sd_s), (None, None));
}

/// A frame with `command`, the goal at `target` and the small box at `box1` (the large
/// one far away).
fn posed(command: [f64; 4], target: [f64; 2], box1: [f64; 3]) -> ReferenceRow {
    ReferenceRow {
        command,
        target,
        box1,
        box2: [400.0, 300.0, 0.0],
        ..ReferenceRow::default()
    }
}

#[test]
fn grasps_that_held_give_the_close_offset_and_the_way_in() {
    use adof_core::scene::FINGER_OFFSET_X;
    use adof_data::grasp_approach::grasp_approach;
    let grasp = f64::from(FINGER_OFFSET_X);
    let goal = [200.0, 0.0];
    let close = [0.0, 0.0, 0.0, 1.0];
    let none = [0.0; 4];
    // 70 px out, 7 px to the side, the box turned a quarter turn and 0.3 rad: then
    // closer, then between the fingers 3 px deep and 4 px to the side, where the fingers
    // close; the gripper then turns with the box held.
    let mut held = vec![
        posed(
            none,
            goal,
            [grasp + 70.0, 7.0, std::f64::consts::FRAC_PI_2 + 0.3],
        ),
        posed(none, goal, [grasp + 40.0, 2.0, 0.1]),
        posed(none, goal, [grasp + 3.0, 4.0, 0.1]),
        posed(close, goal, [grasp + 3.0, 4.0, 0.1]),
    ];
    for k in 1..=5 {
        held.push(posed(
            close,
            [200.0, 5.0 * k as f64],
            [grasp + 1.0, 1.0, 0.0],
        ));
    }
    // A box between the fingers that the gripper leaves behind, and a close with none.
    let mut lost = vec![
        posed(none, goal, [grasp + 2.0, 0.0, 0.0]),
        posed(close, goal, [grasp + 2.0, 0.0, 0.0]),
    ];
    lost.push(posed(close, [200.0, 30.0], [grasp + 30.0, 0.0, 0.0]));
    let empty = vec![
        posed(none, goal, [300.0, 0.0, 0.0]),
        posed(close, goal, [300.0, 0.0, 0.0]),
    ];
    let sequences = [held, lost, empty]
        .into_iter()
        .enumerate()
        .map(|(k, rows)| Sequence {
            first_line: 2 + 20 * k,
            rows,
        })
        .collect();
    let files = [DataFile {
        path: "grasps.csv".into(),
        sequences,
    }];
    let g = grasp_approach(&files);
    assert_eq!(g.grasps, 1, "{g:?}");
    assert!((g.close_offset_px.unwrap() - 5.0).abs() < 1e-9, "{g:?}");
    assert!((g.close_lateral_px.unwrap() - 4.0).abs() < 1e-9, "{g:?}");
    assert!(
        (g.bearing_deg.unwrap() - 7.0f64.atan2(70.0).to_degrees()).abs() < 1e-9,
        "{g:?}"
    );
    assert!(
        (g.side_angle_deg.unwrap() - 0.3f64.to_degrees()).abs() < 1e-9,
        "{g:?}"
    );
    // Three frames of the nominal 1/30 s from 70 px out to the close.
    assert!((g.move_in_s.unwrap() - 3.0 / 30.0).abs() < 1e-9, "{g:?}");
    let none_held = grasp_approach(&files[..0]);
    assert_eq!((none_held.grasps, none_held.bearing_deg), (0, None));
    // The distribution behind the median: the one grasp's angle on its way in.
    let (with_angles, angles) = adof_data::grasp_approach::grasp_approach_and_side_angles(&files);
    assert_eq!(with_angles, g);
    assert_eq!(angles.len(), 1);
    assert!((angles[0] - 0.3f64.to_degrees()).abs() < 1e-9, "{angles:?}");
}

#[test]
fn the_ks_distance_is_the_largest_gap_between_the_distribution_functions() {
    use adof::motion::ks_distance;
    let a = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(ks_distance(&a, &a), Some(0.0));
    assert_eq!(ks_distance(&a, &[10.0, 11.0]), Some(1.0));
    // After 1 and 2, a's function is at 1/2 and b's (2.5, 3.5) still at 0.
    assert_eq!(ks_distance(&a, &[2.5, 3.5]), Some(0.5));
    // Symmetric, and ties count on both sides at once.
    assert_eq!(ks_distance(&[2.5, 3.5], &a), Some(0.5));
    assert_eq!(
        ks_distance(&[1.0, 1.0, 2.0], &[1.0, 2.0, 2.0]),
        Some(1.0 / 3.0)
    );
    assert_eq!(ks_distance(&a, &[]), None);
}

#[test]
fn the_square_share_counts_the_ways_in_under_five_degrees() {
    use adof::motion::{SQUARE_DEG, square_share};
    assert_eq!(square_share(&[0.5, 4.9, SQUARE_DEG, 20.0]), Some(0.5));
    assert_eq!(square_share(&[12.0]), Some(0.0));
    assert_eq!(square_share(&[]), None);
}

#[test]
fn eval_record_writes_each_episode_in_the_reference_format_and_changes_no_result() {
    let dir = scratch_dir("eval-record");
    let mut options = short_eval(&[3], &["expert"]);
    options.record = Some(dir.clone());
    let specs = adof::eval::episode_specs(&options).unwrap();
    let settings = |record_frames| RunSettings {
        threads: 1,
        batch: 64,
        record_frames,
    };
    let plain = adof::eval::run_specs(&specs, settings(false), false)
        .unwrap()
        .results;
    let recorded = adof::eval::run_specs(&specs, settings(true), false)
        .unwrap()
        .results;
    for (a, b) in plain.iter().zip(&recorded) {
        assert!(a.frames.is_empty());
        let without_frames = adof_eval::EpisodeResult {
            frames: Vec::new(),
            file: None,
            sequence: None,
            off_intent_s: None,
            switch_wait_share: None,
            first_dof_share: None,
            ..b.clone()
        };
        assert_eq!(*a, without_frames, "recording changed a result");
    }
    adof::eval::write_frames(&dir, options.scene, &recorded).unwrap();
    let mut files = 0;
    for result in &recorded {
        let path = dir.join(format!("square-option3-expert-seed{}.csv", result.seed));
        let sequences = read_file(&path).unwrap();
        assert_eq!(sequences.len(), 1, "{}", path.display());
        let rows = &sequences[0].rows;
        // One row per step after the first.
        let steps = (result.time_s * 30.0).round() as usize;
        assert_eq!(rows.len(), steps - 1, "{}", path.display());
        assert!(rows.iter().any(|r| r.command.iter().any(|&v| v != 0.0)));
        // Until the user's first command the poses are the seed's layout, seen from the
        // gripper in the data's frame (a sign flip, an axis swap or world coordinates
        // would show here).
        let layout = adof_sim::Layout::random(result.seed);
        // By hand, not through the recorder's own conversion: the offset turned into the
        // gripper's frame, y mirrored (the canvas's y points down).
        let seen = |at: Vec2| {
            let local =
                Vec2::from_angle(-layout.gripper.angle).rotate(at - layout.gripper.position);
            Vec2::new(local.x, -local.y)
        };
        let (goal, boxes) = (seen(layout.goal), layout.boxes.map(|b| seen(b.position)));
        let still = rows.iter().take_while(|r| r.command == [0.0; 4]).count();
        assert!(still >= 2, "a reaction time before the first command");
        for row in &rows[..still] {
            let target = Vec2::new(row.target[0] as f32, row.target[1] as f32);
            assert!(target.distance(goal) < 1e-3, "{target} against {goal}");
            for (k, recorded) in [row.box1, row.box2].into_iter().enumerate() {
                let at = Vec2::new(recorded[0] as f32, recorded[1] as f32);
                assert!(
                    at.distance(boxes[k]) < 1.0,
                    "box {k}: {at} against {}",
                    boxes[k]
                );
            }
        }
        files += 1;
    }
    assert_eq!(files, 2);
    let reports = adof::motion::motion_reports(std::slice::from_ref(&dir)).unwrap();
    let total: usize = recorded.iter().map(|r| r.frames.len()).sum();
    assert_eq!(reports[0].statistics.frames, total);
    // The first set has no KS distance: it is what the others are set against.
    assert_eq!(reports[0].side_angle_ks, None);
    assert!(reports[0].statistics.active_share > 0.5);
    assert!(adof::motion::motion_reports(&[dir.join("missing")]).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_with_out_makes_the_record_folder_and_writes_every_episode() {
    let scratch = scratch_dir("eval-record-out");
    let mut options = short_eval(&[2, 3], &["expert"]);
    options.out = Some(scratch.join("run"));
    // Neither the folder nor its parent exists yet.
    options.record = Some(scratch.join("not-yet").join("rec"));
    adof::eval::run_eval(&options).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(scratch.join("not-yet").join("rec"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "square-option2-expert-seed5.csv",
            "square-option2-expert-seed6.csv",
            "square-option3-expert-seed5.csv",
            "square-option3-expert-seed6.csv",
        ]
    );
    for name in &names {
        let sequences = read_file(&scratch.join("not-yet").join("rec").join(name)).unwrap();
        assert!(!sequences[0].rows.is_empty(), "{name}");
    }
    // A record folder that cannot be made fails the run before any episode, naming it.
    let blocker = scratch.join("a-file");
    std::fs::write(&blocker, "x").unwrap();
    options.out = Some(scratch.join("run-2"));
    options.record = Some(blocker.join("rec"));
    let error = adof::eval::run_eval(&options).unwrap_err().to_string();
    assert!(error.contains("a-file"), "{error}");
    assert!(!scratch.join("run-2").join("episodes.csv").exists());
}
