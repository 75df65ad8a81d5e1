//! A Kinova Jaco 2 arm on a joystick, by modes and adaptively.
//!
//! A second robot on the same DoF control layer: a Kinova Jaco 2's end effector (n = 7,
//! its 7 joints moved by damped least squares) on a 3-axis joystick (m = 3) reaches a
//! target pose, once by the Jaco's three cardinal modes
//! and once adaptively (an oracle's first DoF points at the target), each driven by a
//! simple simulated user; prints the steps each took. Headless:
//! `cargo run --example jaco_reach`; `-- --episodes 200` runs 200 seeded targets with
//! both schemes and prints success, time, mode switches and the paired test.

mod robot;

use adof_control::{DofControl, DofControlSystems, DofInput};
use bevy::prelude::*;
use robot::{Effector, JacoPlugin, Scheme, Target, home_pose, jaco_app, remaining};

/// Steps per second.
const STEP_HZ: f64 = 30.0;
/// Close enough, in seconds at full speed per DoF.
const TOLERANCE_S: f64 = 0.02;

/// The longest a reach may take, steps (60 s).
const TIME_LIMIT_STEPS: u32 = 60 * 30;

fn main() {
    // `--episodes N`: N seeded targets around the home pose, both schemes on each.
    let args: Vec<String> = std::env::args().collect();
    if let Some(n) = args
        .iter()
        .position(|a| a == "--episodes")
        .and_then(|i| args.get(i + 1))
        .and_then(|n| n.parse::<u64>().ok())
    {
        return seeded_episodes(n);
    }
    // From Kinova's home pose: 10 cm along x and y, 10 cm down, turned about all three
    // axes, the fingers closed.
    let offset = [0.1, 0.1, -0.1, 0.3, -0.2, 0.5, 1.0];
    let target: [f64; 7] = std::array::from_fn(|i| home_pose()[i] + offset[i]);
    for scheme in [Scheme::CardinalModes, Scheme::Adaptive] {
        match reach(scheme, target) {
            (steps, Some(switches)) => println!(
                "{scheme:?}: target reached in {steps} steps ({:.1} s), {switches} mode switches",
                steps as f64 / STEP_HZ
            ),
            (steps, None) => println!("{scheme:?}: target not reached in {steps} steps"),
        }
    }
}

/// Runs one reach of `target` by `scheme`: the steps taken and, if the target was
/// reached, the mode switches made.
fn reach(scheme: Scheme, target: [f64; 7]) -> (u32, Option<u64>) {
    let mut app = jaco_app(JacoPlugin { scheme, target }, STEP_HZ);
    app.add_systems(FixedUpdate, simulated_user.in_set(DofControlSystems::Input));
    for steps in 1..=TIME_LIMIT_STEPS {
        app.update();
        let mut robots = app.world_mut().query::<(&Effector, &Target, &DofControl)>();
        let (effector, target, control) = robots.single(app.world()).expect("one robot");
        if remaining(effector, target).amax() < TOLERANCE_S {
            return (steps, Some(control.mode_switches()));
        }
    }
    (TIME_LIMIT_STEPS, None)
}

/// `n` targets from seeds 1 to n, each the pose of a joint vector near home (each joint
/// moved by up to 0.4 rad within its range, so every target is one the arm can take), the
/// fingers closed; both schemes on each: success, time and mode switches per scheme, and
/// the paired test of the times where both succeeded.
fn seeded_episodes(n: u64) {
    use rand::{Rng, SeedableRng};
    let arm = robot::Arm::at_home();
    let mut runs: Vec<[(u32, Option<u64>); 2]> = Vec::new();
    for seed in 1..=n {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut there = arm.clone();
        for (angle, joint) in there.q.iter_mut().zip(&arm.chain.joints) {
            *angle += rng.random_range(-0.4..=0.4);
            if let Some(limits) = joint.limits {
                *angle = angle.clamp(limits.lower + 0.05, limits.upper - 0.05);
            }
        }
        let target = there.pose(1.0);
        runs.push([Scheme::CardinalModes, Scheme::Adaptive].map(|s| reach(s, target)));
    }
    let seconds = |steps: u32| f64::from(steps) / STEP_HZ;
    for (k, scheme) in ["cardinal modes", "adaptive oracle"].iter().enumerate() {
        let done: Vec<&(u32, Option<u64>)> = runs
            .iter()
            .map(|r| &r[k])
            .filter(|r| r.1.is_some())
            .collect();
        let times: Vec<f64> = done.iter().map(|r| seconds(r.0)).collect();
        let switches: Vec<f64> = done.iter().map(|r| r.1.unwrap_or(0) as f64).collect();
        println!(
            "{scheme}: {} of {n} reached ({:.1} %), {:.2} s and {:.2} mode switches per reach",
            done.len(),
            done.len() as f64 / n as f64 * 100.0,
            adof_eval::stats::mean(&times),
            adof_eval::stats::mean(&switches)
        );
    }
    let both: Vec<_> = runs
        .iter()
        .filter(|r| r[0].1.is_some() && r[1].1.is_some())
        .collect();
    let cardinal: Vec<f64> = both.iter().map(|r| seconds(r[0].0)).collect();
    let adaptive: Vec<f64> = both.iter().map(|r| seconds(r[1].0)).collect();
    if let Some(test) = adof_eval::stats::paired_t_test(&adaptive, &cardinal) {
        println!(
            "adaptive against cardinal: {:.2}x the time, mean difference {:.2} s (t {:.2}, df {}, p {:.2e}) over {} reaches both made",
            adof_eval::stats::mean(&adaptive) / adof_eval::stats::mean(&cardinal),
            test.mean_diff,
            test.t,
            test.df,
            test.p,
            test.pairs
        );
    }
}

/// A user who pushes each offered axis towards the target (full deflection, eased in near
/// it); with cardinal modes it asks for the next mode when the offered DoFs have nothing
/// left to do, with adaptive DoFs it lets go and the new DoFs come.
fn simulated_user(mut robots: Query<(&Effector, &Target, &DofControl, &mut DofInput)>) {
    for (effector, target, control, mut input) in &mut robots {
        let left = remaining(effector, target);
        let offered = control.offered();
        let axes: Vec<f32> = (0..control.input_dofs())
            .map(|axis| {
                let column = offered.column(axis).unwrap_or_else(|| left.clone() * 0.0);
                let along = column.dot(&left);
                if along.abs() < TOLERANCE_S / 2.0 {
                    0.0
                } else {
                    (along * STEP_HZ).clamp(-1.0, 1.0) as f32
                }
            })
            .collect();
        // Adaptive DoFs arrive at zero input; cardinal modes are the user's to switch.
        input.next = !control.is_adaptive() && axes.iter().all(|&a| a == 0.0);
        input.axes = axes;
        input.first = false;
    }
}
