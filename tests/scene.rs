//! The 2D scene under the plugins, headless.
//!
//! The 2D scene under the plugins: spawning, determinism, grasping, arena bounds, zero
//! command, delivery, spikes and the measured finger closure, all headless with manual fixed steps.

use adof_data::fingers::estimate_finger_closure;
use adof_data::reference_data::ReferenceRow;
use adof_sim::constants::{BOX_SIZES, FINGER_OFFSET_X};
use adof_sim::frames::Pose2;
use adof_sim::random_commands::{RandomCommandPlugin, RandomCommander};
use adof_sim::{
    ARENA_LIMIT, BoxDelivered, BoxGrasped, Completion, EpisodeComplete, Finger, Goal, Gripper,
    GripperState, InScene, KeptInArena, Layout, SimBox, SimPlugin, Spikes, TaskProgress, Wall,
    scene_hash,
};
use bevy::prelude::*;
use bevy_rapier2d::prelude::{Collider, RapierRigidBodySet};

use crate::common::*;

#[test]
fn scene_spawns_all_entities_in_its_own_physics_context() {
    let mut app = app(SimPlugin {
        startup_scenes: 3,
        ..SimPlugin::original_rate()
    });
    step(&mut app, 1);
    let world = app.world_mut();
    let count = |world: &mut World, f: fn(&mut World) -> usize| f(world);
    assert_eq!(count(world, |w| w.query::<&Gripper>().iter(w).count()), 3);
    assert_eq!(count(world, |w| w.query::<&Finger>().iter(w).count()), 6);
    assert_eq!(count(world, |w| w.query::<&SimBox>().iter(w).count()), 6);
    assert_eq!(count(world, |w| w.query::<&Goal>().iter(w).count()), 3);
    assert_eq!(count(world, |w| w.query::<&Wall>().iter(w).count()), 12);
    assert!(world.query::<&Goal>().iter(world).count() == 3);
    for (scene, _) in scenes(&mut app) {
        let bodies = app.world().get::<RapierRigidBodySet>(scene).unwrap();
        // gripper + 2 fingers + 2 boxes; walls are bodiless colliders.
        assert_eq!(bodies.entity2body().len(), 5);
    }
    // Every part names its scene, and despawning a scene takes its parts along.
    let (scene, parts) = first_scene(&mut app);
    assert_eq!(app.world().get::<InScene>(parts.gripper).unwrap().0, scene);
    app.world_mut().despawn(scene);
    assert!(app.world().get_entity(parts.gripper).is_err());
}

fn hash_after(seed: u64, steps: usize) -> u64 {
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
        .insert(RandomCommander::new(seed));
    step(&mut app, steps);
    scene_hash(app.world(), scene).unwrap()
}

/// Update after a deliberate change of the simulation: run the test and paste the
/// printed hash here.
///
/// What the pin guarantees: the same build on the same target (x86-64 Linux, where it was
/// taken and where CI runs) gives the same bits, run after run and machine after machine,
/// so any change of the simulation shows. It is not a cross-platform promise: rapier runs
/// without its `enhanced-determinism` feature (that feature swaps the platform's `sin`,
/// `cos` and SIMD paths for libm and scalar maths, which would move every figure of the
/// README and rebuild the whole glam / Bevy stack), and our own code calls the platform's
/// `f32::sin_cos` too, so another OS's libm or another architecture may differ in the
/// last bits and the hash with them.
const PINNED_HASH_SEED_7_600_STEPS: u64 = 13736674830127297696;

#[test]
fn same_seed_same_episode_and_pinned_hash() {
    let first = hash_after(7, 600);
    assert_eq!(first, hash_after(7, 600), "two runs with seed 7 differ");
    assert_ne!(
        first,
        hash_after(8, 600),
        "different seeds gave the same episode"
    );
    assert_eq!(
        first, PINNED_HASH_SEED_7_600_STEPS,
        "the simulation changed: if intended, set PINNED_HASH_SEED_7_600_STEPS in tests/scene.rs to {first}"
    );
}

/// A layout with the small box right between the open fingers, the other box and the goal
/// far away.
fn box_in_gripper_layout() -> Layout {
    let gripper = Pose2::new(Vec2::new(-100.0, 0.0), 0.0);
    Layout {
        gripper,
        boxes: [
            Pose2::new(
                gripper.transform_point(Vec2::new(FINGER_OFFSET_X, 0.0)),
                0.0,
            ),
            Pose2::new(Vec2::new(200.0, 200.0), 0.0),
        ],
        goal: Vec2::new(200.0, -200.0),
    }
}

#[test]
fn fingers_close_on_a_box_and_carry_it_while_moving_and_turning() {
    let mut app = one_scene_app(0);
    let (scene, parts) = first_scene(&mut app);
    reset(&mut app, scene, box_in_gripper_layout());
    command(&mut app, &parts, [0.0, 0.0, 0.0, 1.0]);
    let grasped = step_collecting::<BoxGrasped>(&mut app, 90);
    let progress = *app.world().get::<TaskProgress>(scene).unwrap();
    assert!(progress.held[0], "box not held after closing: {progress:?}");
    assert_eq!(
        grasped,
        [BoxGrasped {
            scene,
            box_index: 0
        }]
    );

    let start = pose(&app, parts.boxes[0]).position;
    command(&mut app, &parts, [1.0, 0.3, 0.5, 1.0]);
    step(&mut app, 90);
    let state = *app.world().get::<GripperState>(parts.gripper).unwrap();
    let held = state.boxes[0].position;
    assert!(
        (held.x - FINGER_OFFSET_X).abs() < 8.0 && held.y.abs() < 8.0,
        "box slipped out of the grip: relative position {held}"
    );
    assert!(
        pose(&app, parts.boxes[0]).position.distance(start) > 50.0,
        "box was not carried"
    );
    assert!(app.world().get::<TaskProgress>(scene).unwrap().held[0]);
}

#[test]
fn bodies_stay_inside_the_arena_under_random_commands() {
    let mut app = app((
        SimPlugin {
            startup_scenes: 4,
            seed: 11,
            ..SimPlugin::original_rate()
        },
        RandomCommandPlugin,
    ));
    for (index, (_, parts)) in scenes(&mut app).into_iter().enumerate() {
        app.world_mut()
            .entity_mut(parts.gripper)
            .insert(RandomCommander::new(index as u64));
    }
    let tolerance = Vec2::splat(1.0);
    for chunk in 0..100 {
        step(&mut app, 100);
        let world = app.world_mut();
        let mut bodies = world.query_filtered::<&Transform, With<KeptInArena>>();
        for transform in bodies.iter(world) {
            let p = transform.translation.truncate();
            assert!(
                p.is_finite() && transform.rotation.is_finite(),
                "NaN at step {}",
                chunk * 100
            );
            assert!(
                p.abs().cmple(ARENA_LIMIT + tolerance).all(),
                "body at {p} left the arena by step {}",
                (chunk + 1) * 100
            );
        }
    }
}

#[test]
fn zero_command_gives_no_gripper_motion() {
    let mut app = one_scene_app(3);
    let (_, parts) = first_scene(&mut app);
    let before = pose(&app, parts.gripper);
    command(&mut app, &parts, [0.0; 4]);
    step(&mut app, 120);
    assert_eq!(pose(&app, parts.gripper), before);
    // Non-finite input is treated as zero, never as motion.
    command(&mut app, &parts, [f32::NAN, f32::INFINITY, f32::NAN, 0.0]);
    step(&mut app, 10);
    assert_eq!(pose(&app, parts.gripper), before);
}

#[test]
fn boxes_at_the_goal_complete_the_episode() {
    let mut app = one_scene_app(0);
    let (scene, _) = first_scene(&mut app);
    let goal = Vec2::new(100.0, 50.0);
    let mut layout = Layout {
        gripper: Pose2::new(Vec2::new(-250.0, -150.0), 0.0),
        boxes: [
            Pose2::new(goal + Vec2::new(-12.0, 0.0), 0.0),
            Pose2::new(Vec2::new(200.0, -100.0), 0.0),
        ],
        goal,
    };
    reset(&mut app, scene, layout);
    let delivered = step_collecting::<BoxDelivered>(&mut app, 3);
    let progress = *app.world().get::<TaskProgress>(scene).unwrap();
    assert_eq!(progress.delivered, [true, false]);
    assert_eq!(progress.completed_at, None);
    assert_eq!(
        delivered,
        [BoxDelivered {
            scene,
            box_index: 0
        }]
    );

    layout.boxes[1] = Pose2::new(goal + Vec2::new(14.0, 0.0), 0.0);
    reset(&mut app, scene, layout);
    let complete = step_collecting::<EpisodeComplete>(&mut app, 3);
    let progress = *app.world().get::<TaskProgress>(scene).unwrap();
    assert_eq!(progress.delivered, [true, true]);
    assert!(progress.completed_at.is_some());
    assert_eq!(complete.len(), 1);
    assert_eq!(complete[0].scene, scene);
}

/// Delivers box 0, moves it off the goal, then delivers box 1; returns the progress.
fn deliver_one_after_the_other(completion: Completion) -> TaskProgress {
    let mut app = app(SimPlugin {
        completion,
        ..SimPlugin::original_rate()
    });
    let (scene, parts) = first_scene(&mut app);
    let goal = Vec2::new(100.0, 50.0);
    let away = Vec2::new(-200.0, -100.0);
    reset(
        &mut app,
        scene,
        Layout {
            gripper: Pose2::new(Vec2::new(-250.0, 150.0), 0.0),
            boxes: [
                Pose2::new(goal, 0.0),
                Pose2::new(Vec2::new(200.0, -100.0), 0.0),
            ],
            goal,
        },
    );
    step(&mut app, 3);
    assert_eq!(
        app.world().get::<TaskProgress>(scene).unwrap().done,
        [true, false]
    );
    let teleport = |app: &mut App, entity: Entity, to: Vec2| {
        app.world_mut()
            .get_mut::<Transform>(entity)
            .unwrap()
            .translation = to.extend(0.0);
        step(app, 3);
    };
    teleport(&mut app, parts.boxes[0], away);
    teleport(&mut app, parts.boxes[1], goal);
    let progress = *app.world().get::<TaskProgress>(scene).unwrap();
    assert_eq!(progress.delivered, [false, true], "the boxes moved");
    progress
}

#[test]
fn each_box_delivered_once_completes_unless_both_must_lie_there_at_once() {
    let each = deliver_one_after_the_other(Completion::EachDelivered);
    assert_eq!(each.done, [true, true]);
    assert!(each.completed_at.is_some());
    let both = deliver_one_after_the_other(Completion::BothAtOnce);
    assert_eq!(both.done, [false, true]);
    assert_eq!(both.completed_at, None);
}

#[test]
fn pushed_box_comes_to_rest_by_floor_friction() {
    let mut app = one_scene_app(0);
    let (scene, parts) = first_scene(&mut app);
    let gripper = Pose2::new(Vec2::new(-200.0, 0.0), 0.0);
    reset(
        &mut app,
        scene,
        Layout {
            gripper,
            // The large box just ahead of the gripper's face, between the fingers.
            boxes: [
                Pose2::new(Vec2::new(200.0, 200.0), 0.0),
                Pose2::new(
                    gripper.transform_point(Vec2::new(FINGER_OFFSET_X + 5.0, 0.0)),
                    0.0,
                ),
            ],
            goal: Vec2::new(200.0, -200.0),
        },
    );
    command(&mut app, &parts, [1.0, 0.0, 0.0, 0.0]);
    step(&mut app, 60);
    let pushed = pose(&app, parts.boxes[1]).position;
    assert!(
        pushed.x > -200.0 + FINGER_OFFSET_X + 5.0 + 30.0,
        "box was not pushed: {pushed}"
    );
    command(&mut app, &parts, [-1.0, 0.0, 0.0, 0.0]);
    step(&mut app, 30);
    let rest = pose(&app, parts.boxes[1]);
    step(&mut app, 30);
    let later = pose(&app, parts.boxes[1]);
    assert!(
        rest.position.distance(later.position) < 1e-3,
        "box still sliding"
    );
}

#[test]
fn spikes_toggle_the_box_colliders_at_run_time() {
    let mut app = one_scene_app(0);
    let (scene, parts) = first_scene(&mut app);
    let is_compound = |app: &App| {
        let collider = app.world().get::<Collider>(parts.boxes[1]).unwrap();
        collider.as_compound().is_some()
    };
    assert!(!is_compound(&app));
    app.world_mut().get_mut::<Spikes>(scene).unwrap().0 = true;
    step(&mut app, 1);
    assert!(is_compound(&app));
    let size = app.world().get::<SimBox>(parts.boxes[1]).unwrap().size;
    assert_eq!(size, BOX_SIZES[1]);
    app.world_mut().get_mut::<Spikes>(scene).unwrap().0 = false;
    step(&mut app, 1);
    assert!(!is_compound(&app));
}

#[test]
fn gripper_state_uses_the_datasets_frame_and_features() {
    let mut app = one_scene_app(0);
    let (scene, parts) = first_scene(&mut app);
    // Gripper facing world +y; the goal 100 px ahead, the small box 80 px to its right
    // (world +x, which is the data's +y) and turned 0.3 rad clockwise relative to it.
    let gripper = Pose2::new(Vec2::new(0.0, -100.0), std::f32::consts::FRAC_PI_2);
    reset(
        &mut app,
        scene,
        Layout {
            gripper,
            boxes: [
                Pose2::new(Vec2::new(80.0, -100.0), std::f32::consts::FRAC_PI_2 - 0.3),
                Pose2::new(Vec2::new(-200.0, 200.0), 0.0),
            ],
            goal: Vec2::new(0.0, 0.0),
        },
    );
    step(&mut app, 1);
    let state = *app.world().get::<GripperState>(parts.gripper).unwrap();
    let row = state.to_row();
    assert!(
        (row[4] - 100.0).abs() < 1e-3 && row[5].abs() < 1e-3,
        "goal {row:?}"
    );
    assert!(
        row[6].abs() < 1e-3 && (row[7] - 80.0).abs() < 1e-3,
        "box {row:?}"
    );
    assert!((row[8] - 0.3).abs() < 1e-4, "box angle {row:?}");
    let features = state.polar_features();
    assert!(
        (features[0] - 0.1).abs() < 1e-5,
        "10 / 100 px: {features:?}"
    );
    assert!(features[1].abs() < 1e-5, "goal dead ahead: {features:?}");
    assert!(
        (features[3] - 0.5).abs() < 1e-4,
        "box at +90 degrees: {features:?}"
    );
    assert!((features[6] - 0.3 / std::f32::consts::PI).abs() < 1e-4);
    assert_eq!(state.to_reference_row().to_array()[4] as f32, row[4]);
}

/// Runs `commands` (each for its number of steps) and returns the rows the data would
/// hold (each step's poses with the command given next) and the measured finger closure.
fn rows_with_measured_fingers(
    app: &mut App,
    parts: &adof_sim::SceneEntities,
    commands: &[([f32; 4], usize)],
) -> (Vec<ReferenceRow>, Vec<f64>) {
    let mut rows = Vec::new();
    let mut measured = Vec::new();
    for &(next, steps) in commands {
        for _ in 0..steps {
            let state = *app.world().get::<GripperState>(parts.gripper).unwrap();
            let mut row = state.to_reference_row();
            row.command = next.map(f64::from);
            measured.push(row.fingers);
            rows.push(row);
            command(app, parts, next);
            step(app, 1);
        }
    }
    (rows, measured)
}

#[test]
fn measured_finger_closure_matches_the_estimate_the_models_learn_from() {
    let mut app = one_scene_app(0);
    let (scene, parts) = first_scene(&mut app);
    reset(&mut app, scene, box_in_gripper_layout());
    step(&mut app, 1);
    // Close on the small box, hold, open again; then close on nothing.
    let (rows, measured) = rows_with_measured_fingers(
        &mut app,
        &parts,
        &[
            ([0.0, 0.0, 0.0, 1.0], 90),
            ([0.0, 0.0, 0.0, -1.0], 75),
            ([-1.0, 0.0, 0.0, 0.0], 30),
            ([0.0, 0.0, 0.0, 0.5], 150),
        ],
    );
    let mut estimated = rows.clone();
    estimate_finger_closure(&mut estimated, 1.0 / 30.0);
    // The small box (20 px) stops both fingers at 2/3 of their travel.
    let on_box = (30.0 - 10.0) / 30.0;
    assert!(
        measured[0] < 0.01,
        "a new scene starts open: {}",
        measured[0]
    );
    assert!((measured[89] - on_box).abs() < 0.05, "{}", measured[89]);
    assert!(measured[164] < 0.01, "opened again: {}", measured[164]);
    assert!(measured[344] > 0.97, "closed on nothing: {}", measured[344]);
    for (i, (m, e)) in measured.iter().zip(&estimated).enumerate() {
        assert!(
            (m - e.fingers).abs() < 0.05,
            "step {i}: measured {m:.3}, estimated {:.3}",
            e.fingers
        );
    }
}
