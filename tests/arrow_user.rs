//! The users who read the arrows press what serves the task.
//!
//! The user who reads the arrows (`arrow-expert`, `arrow-novice`): it never presses an
//! input whose preview loses ground, it presses the axis that leads to an axis-aligned
//! target, its episodes do not depend on the thread count, and moving in with a line to
//! keep (the people users) a press counts only up to where it would leave the line. And
//! what it reads off the arrows: a preview's best point, the way past a clearance that
//! holds the target, fingers that do not open into a wall.

use adof_core::{DMatrix, DofMap};
use adof_gripper::ControlOption;
use adof_sim::ARENA_LIMIT;
use adof_sim::constants::TRANSLATION_SPEED;
use adof_sim::frames::Pose2;
use adof_users::field::FieldCache;
use adof_users::navigate::{Obstacle, to_gripper};
use adof_users::preview::{CostToGo, FINGER_PX, HORIZON_S, Preview, gain};
use adof_users::reader::{MIN_GAIN_PX, Press, press_gain, read_arrows};
use adof_users::way_in::WayIn;
use bevy::math::Vec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn offered(columns: &[[f64; 4]]) -> DofMap {
    let flat: Vec<f64> = columns.iter().flatten().copied().collect();
    DofMap::new(DMatrix::from_column_slice(4, columns.len(), &flat)).unwrap()
}

/// A goal for the gripper's centre in the middle of the arena, nothing in the way.
fn goal_at(target: Pose2) -> CostToGo {
    CostToGo::towards(target, Pose2::default())
}

/// The expert's noise and settling time.
const EXPERT: (f32, f32) = (0.05, 0.3125);

fn read(option: ControlOption, dofs: &DofMap, goal: &CostToGo) -> Press {
    read_arrows(
        option,
        dofs,
        goal,
        0.0,
        EXPERT,
        &[],
        &mut ChaCha8Rng::seed_from_u64(7),
    )
}

#[test]
fn with_cardinal_dofs_and_an_axis_aligned_target_it_presses_that_axis() {
    let driving = offered(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
    let ahead = goal_at(Pose2::new(Vec2::new(200.0, 0.0), 0.0));
    assert_eq!(
        read(ControlOption::CardinalPairs, &driving, &ahead)
            .input
            .dof_buttons,
        [1.0, 0.0]
    );
    let aside = goal_at(Pose2::new(Vec2::new(0.0, -150.0), 0.0));
    assert_eq!(
        read(ControlOption::CardinalPairs, &driving, &aside)
            .input
            .dof_buttons,
        [0.0, -1.0]
    );
    // Far off, the press is held (share 1); the stick goes all the way.
    assert_eq!(
        read(ControlOption::CardinalPairs, &driving, &aside).share,
        1.0
    );
    let stick = read(ControlOption::AdaptiveStick, &driving, &aside)
        .input
        .stick;
    assert!(stick[0].abs() < 0.4 && stick[1] < -0.9, "{stick:?}");
    // Eight buttons: forward alone for a target straight ahead.
    let cardinal = offered(&[
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    assert_eq!(
        read(ControlOption::CardinalButtons, &cardinal, &ahead)
            .input
            .cardinal_buttons,
        [1.0, 0.0, 0.0, 0.0]
    );
    // A heading to reach with the turning pair: turn towards it.
    let turning = offered(&[[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]);
    let turn = goal_at(Pose2::new(Vec2::ZERO, -1.0));
    assert_eq!(
        read(ControlOption::CardinalPairs, &turning, &turn)
            .input
            .dof_buttons,
        [-1.0, 0.0],
        "turn, and no grasp button (it adds nothing)"
    );
    // Nothing the offered DoFs do gets closer: it rests (the idle switch comes).
    assert_eq!(
        read(ControlOption::CardinalPairs, &turning, &ahead),
        Press::rest()
    );
    // Near the target it taps: a share of full speed.
    let near = goal_at(Pose2::new(Vec2::new(6.0, 0.0), 0.0));
    let press = read(ControlOption::CardinalPairs, &driving, &near);
    assert_eq!(press.input.dof_buttons, [1.0, 0.0]);
    assert!(press.share > 0.0 && press.share < 1.0, "{press:?}");
}

/// Over random offered DoFs, goals, fingers and a box in the way, a press never loses
/// ground, and the reader does press in a share of the cases (a reader that always
/// rested would pass the first check alone).
#[test]
fn it_never_presses_an_input_whose_preview_loses_ground() {
    use proptest::prelude::*;
    let cases = std::cell::Cell::new(0usize);
    let pressed = std::cell::Cell::new(0usize);
    let scenes = (
        proptest::array::uniform4(-1.0f64..1.0),
        proptest::array::uniform4(-1.0f64..1.0),
        -250.0f32..250.0,
        -250.0f32..250.0,
        -3.0f32..3.0,
        0.0f32..1.0,
        proptest::option::of(0.0f32..1.0),
        proptest::option::of((-150.0f32..150.0, -150.0f32..150.0)),
        0u64..1000,
    );
    // The cases this file's earlier failures recorded are replayed first, as the macro does.
    let config = ProptestConfig {
        source_file: Some(file!()),
        ..ProptestConfig::with_cases(256)
    };
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let outcome = runner.run(
        &scenes,
        |(a, b, x, y, angle, fingers, wanted, box_at, seed)| {
            let dofs = offered(&[a, b]);
            let mut goal = goal_at(Pose2::new(Vec2::new(x, y), angle));
            goal.fingers = wanted.map(|f| (f, f));
            goal.obstacles = box_at
                .map(|(bx, by)| adof_users::navigate::Obstacle {
                    position: Vec2::new(bx, by),
                    clearance: 74.0,
                })
                .into_iter()
                .collect();
            let start_inside = goal
                .obstacles
                .iter()
                .any(|o| o.position.length() < o.clearance);
            let cost_now = goal.cost(&Preview::now(fingers), start_inside);
            for option in [
                ControlOption::CardinalPairs,
                ControlOption::AdaptiveButtons,
                ControlOption::AdaptiveStick,
            ] {
                let press = read_arrows(
                    option,
                    &dofs,
                    &goal,
                    fingers,
                    EXPERT,
                    &[],
                    &mut ChaCha8Rng::seed_from_u64(seed),
                );
                cases.set(cases.get() + 1);
                if press != Press::rest() {
                    pressed.set(pressed.get() + 1);
                    let gain = press_gain(option, &dofs, &goal, fingers, &press);
                    prop_assert!(gain.px > 0.0, "{option:?} {press:?} {gain:?}");
                    prop_assert!(gain.left_px < cost_now, "{gain:?} from {cost_now}");
                }
            }
            Ok(())
        },
    );
    outcome.unwrap();
    // Most random targets lie off the goal: the reader presses in at least a third.
    assert!(
        pressed.get() * 3 >= cases.get(),
        "pressed in {} of {} cases",
        pressed.get(),
        cases.get()
    );
}

#[test]
fn arrow_user_episodes_do_not_depend_on_the_thread_count() {
    let options = crate::eval::short_eval(&[1, 2, 4, 5], &["arrow-expert", "arrow-novice"]);
    let specs = adof::eval::episode_specs(&options).unwrap();
    assert_eq!(specs.len(), 4 * 2 * 2);
    assert!(specs.iter().all(|s| s.user.reads_arrows));
    let one = crate::eval::run_on(&specs, 1, 64);
    let two = crate::eval::run_on(&specs, 2, 7);
    assert_eq!(one, two);
    // The users pressed and moved in most episodes (8 s: some wait for a mode switch).
    let moved = one.iter().filter(|r| r.path_length_px > 0.0).count();
    assert!(moved * 2 > one.len(), "{one:?}");
    let error = adof::eval::episode_specs(&adof::eval::EvalOptions {
        users: vec!["arrow-person".into()],
        ..options
    })
    .unwrap_err();
    assert!(
        matches!(&error, adof::error::AppError::User(user) if user.0 == "arrow-person"),
        "{error:?}"
    );
    assert!(error.to_string().contains("arrow-expert"), "{error}");
}

#[test]
fn between_two_boxes_it_finds_the_way_round_both() {
    // A run's hollow (spikes, seed 84 before the route field): the gripper between the
    // two boxes' clearances, its standoff beyond them. A route round only the first box
    // in the way led into the second, and no press gained.
    let gripper = Pose2::new(Vec2::new(-182.6, -29.9), -0.11);
    let local = |x: f32, y: f32| to_gripper(gripper, Vec2::new(x, y));
    let obstacle = |x: f32, y: f32, clearance: f32| Obstacle {
        position: local(x, y),
        clearance,
    };
    let mut goal = CostToGo::towards(Pose2::new(local(-272.2, 64.9), 0.04), gripper);
    goal.obstacles = vec![
        obstacle(-254.0, -42.0, 74.0),
        obstacle(-276.0, -64.0, 69.0),
        obstacle(-186.0, 52.0, 81.0),
        obstacle(-150.0, 47.0, 69.0),
    ];
    goal.tolerance = (6.0, 0.12);
    let goal = goal.with_route_field(&mut FieldCache::default());
    let driving = offered(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
    let press = read(ControlOption::CardinalPairs, &driving, &goal);
    let found = press_gain(ControlOption::CardinalPairs, &driving, &goal, 0.0, &press);
    assert!(
        press.input.dof_buttons != [0.0, 0.0] && found.px >= MIN_GAIN_PX,
        "{press:?} gains {found:?}"
    );
}

/// Where `command` takes the gripper after `time_s`, stepped as the preview steps.
fn pose_after(command: [f32; 4], time_s: f32) -> Pose2 {
    let steps = (time_s / 0.1).round() as usize;
    (0..steps)
        .fold(Preview::now(0.0), |p, _| p.advance(command, 0.1))
        .pose
}

#[test]
fn a_press_that_turns_while_moving_in_counts_only_up_to_the_line() {
    // The grasp 60 px ahead; the offered DoF moves forward while turning.
    let grasp = Pose2::new(Vec2::new(60.0, 0.0), 0.0);
    let free = CostToGo::towards(grasp, Pose2::default());
    let kept = CostToGo {
        way_in: Some(WayIn { grasp }),
        ..free.clone()
    };
    let command = [1.0, 0.0, 0.3, 0.0];
    // Judged without the line, its best point lies past the policy's limit: pressed
    // there, the gripper is knocked off and lines up again, over and over.
    let unaware = gain(&free, 0.0, command);
    let past = pose_after(command, unaware.time_s);
    assert!(
        WayIn::knocked_off(past.relative(&grasp)),
        "{unaware:?} at {past:?}"
    );
    // Judged with it, the press still gains, and stops inside the line.
    let aware = gain(&kept, 0.0, command);
    let stop = pose_after(command, aware.time_s);
    assert!(
        aware.px > 10.0 && aware.px < unaware.px,
        "{aware:?} against {unaware:?}"
    );
    let off = WayIn { grasp }.off_line(stop);
    assert!(
        off <= 1.0 && !WayIn::knocked_off(stop.relative(&grasp)),
        "{off} at {stop:?}"
    );
    // A straight press is untouched.
    let straight = [1.0, 0.0, 0.0, 0.0];
    assert_eq!(gain(&kept, 0.0, straight), gain(&free, 0.0, straight));
}

#[test]
fn the_best_point_of_a_preview_is_found_and_moving_away_gains_nothing() {
    let goal = goal_at(Pose2::new(Vec2::new(200.0, 0.0), 0.0));
    let forward = gain(&goal, 0.0, [1.0, 0.0, 0.0, 0.0]);
    assert!(
        (forward.rate() - TRANSLATION_SPEED).abs() < 1.0,
        "{forward:?}"
    );
    assert!((forward.time_s - HORIZON_S).abs() < 1e-4, "{forward:?}");
    assert_eq!(gain(&goal, 0.0, [-1.0, 0.0, 0.0, 0.0]).px, 0.0);
    let side = goal_at(Pose2::new(Vec2::new(0.0, 150.0), 0.0));
    assert!(gain(&side, 0.0, [0.0, 1.0, 0.0, 0.0]).rate() > 40.0);
    let turn = goal_at(Pose2::new(Vec2::ZERO, 1.0));
    assert!(gain(&turn, 0.0, [0.0, 0.0, 0.5, 0.0]).rate() > 10.0);
    assert_eq!(gain(&turn, 0.0, [0.0, 0.0, -0.5, 0.0]).px, 0.0);
    // Near the target the best point comes early: 10 px ahead, 0.2 s at full speed.
    let near = gain(
        &goal_at(Pose2::new(Vec2::new(10.0, 0.0), 0.0)),
        0.0,
        [1.0, 0.0, 0.0, 0.0],
    );
    assert!(
        (near.time_s - 0.2).abs() < 1e-4 && (near.px - 10.0).abs() < 0.1,
        "{near:?}"
    );
}

#[test]
fn a_target_inside_another_box_clearance_can_be_reached() {
    // A grasp next to the other box lies inside its clearance: the way in may come as
    // close to that box as the target itself.
    let mut goal = goal_at(Pose2::new(Vec2::new(40.0, 0.0), 0.0));
    goal.obstacles = vec![Obstacle {
        position: Vec2::new(75.0, -30.0),
        clearance: 81.0,
    }];
    let forward = gain(&goal, 0.0, [1.0, 0.0, 0.0, 0.0]);
    assert!(forward.px > 35.0 && forward.left_px < 5.0, "{forward:?}");
    // Deeper than the target is still a loss.
    let mut deeper = goal.clone();
    deeper.target.position = Vec2::new(40.0, 40.0);
    let towards_box = gain(&deeper, 0.0, [0.0, -1.0, 0.0, 0.0]);
    assert_eq!(towards_box.px, 0.0, "{towards_box:?}");
}

#[test]
fn fingers_do_not_open_into_a_wall() {
    let open = [0.0, 0.0, 0.0, -1.0];
    let mut goal = goal_at(Pose2::default());
    goal.fingers = Some((0.0, 0.0));
    let free = gain(&goal, 0.9, open);
    assert!((free.px - 0.9 * FINGER_PX).abs() < 0.5, "{free:?}");
    // At the right-hand wall, facing up the canvas: a finger points at the wall, 25 px
    // away, so the fingers open only to 17.5 px from the centre line (closure 2/3).
    goal.gripper = Pose2::new(Vec2::new(ARENA_LIMIT.x, 0.0), std::f32::consts::FRAC_PI_2);
    let walled = gain(&goal, 0.9, open);
    let room = (0.9 - 2.0 / 3.0) * FINGER_PX;
    assert!(
        (walled.px - room).abs() < 0.5,
        "{walled:?}, expected {room}"
    );
}
