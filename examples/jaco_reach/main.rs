//! A Kinova Jaco 2 arm on a joystick, by modes and adaptively.
//!
//! A second robot on the same DoF control layer: a Kinova Jaco 2's end effector (n = 7,
//! its 7 joints moved by damped least squares) on a 3-axis joystick (m = 3) reaches a
//! target pose, once by the Jaco's three cardinal modes
//! and once adaptively (an oracle's first DoF points at the target), each driven by a
//! simple simulated user; prints the steps each took. Headless:
//! `cargo run --example jaco_reach`; `-- --episodes 200` runs 200 seeded targets with
//! both schemes and prints success, time, mode switches and the paired test;
//! `--switch-pause S` gives the user S seconds without input after each mode switch.

mod robot;

use std::collections::VecDeque;

use adof_control::{DofControl, DofControlSystems, DofInput};
use bevy::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::{Effector, JacoPlugin, Scheme, Target, home_pose, jaco_app, remaining};

/// Steps per second.
const STEP_HZ: f64 = 30.0;
/// Close enough, in seconds at full speed per DoF.
const TOLERANCE_S: f64 = 0.02;

/// The longest a reach may take, steps (60 s).
const TIME_LIMIT_STEPS: u32 = 60 * 30;

fn main() {
    // `--episodes N`: N seeded targets around the home pose, both schemes on each;
    // `--switch-pause S`: seconds without input after each mode switch.
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse::<f64>().ok())
    };
    let switch_pause_s = value("--switch-pause").unwrap_or(0.0);
    if let Some(n) = value("--episodes") {
        return seeded_episodes(n as u64, switch_pause_s);
    }
    // From Kinova's home pose: 10 cm along x and y, 10 cm down, turned about all three
    // axes, the fingers closed.
    let offset = [0.1, 0.1, -0.1, 0.3, -0.2, 0.5, 1.0];
    let target: [f64; 7] = std::array::from_fn(|i| home_pose()[i] + offset[i]);
    for scheme in [Scheme::CardinalModes, Scheme::Adaptive] {
        match reach(scheme, target, 0, switch_pause_s) {
            (steps, Some(switches)) => println!(
                "{scheme:?}: target reached in {steps} steps ({:.1} s), {switches} mode switches",
                steps as f64 / STEP_HZ
            ),
            (steps, None) => println!("{scheme:?}: target not reached in {steps} steps"),
        }
    }
}

/// Runs one reach of `target` by `scheme`, the user's noise seeded `seed`: the steps taken
/// and, if the target was reached, the mode switches made.
fn reach(scheme: Scheme, target: [f64; 7], seed: u64, switch_pause_s: f64) -> (u32, Option<u64>) {
    let mut app = jaco_app(JacoPlugin { scheme, target }, STEP_HZ);
    app.insert_resource(Hands::new(seed, switch_pause_s))
        .add_systems(FixedUpdate, simulated_user.in_set(DofControlSystems::Input));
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
fn seeded_episodes(n: u64, switch_pause_s: f64) {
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
        runs.push(
            [Scheme::CardinalModes, Scheme::Adaptive]
                .map(|s| reach(s, target, seed, switch_pause_s)),
        );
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

/// How the example's user acts: a decision every 0.1 s, acted on 0.2 s later (a reaction
/// time), each axis with uniform noise of 5 % of full deflection, and `switch_pause_s`
/// without input after each mode switch (looking at the new mode; 0 by default).
#[derive(Resource)]
struct Hands {
    step: u32,
    /// Decisions waiting for the reaction time: due step, axes, whether to switch.
    pending: VecDeque<(u32, Vec<f32>, bool)>,
    /// No decision before this step (after a switch, or while one is on its way).
    quiet_until: u32,
    switch_pause_steps: u32,
    rng: ChaCha8Rng,
}

impl Hands {
    fn new(seed: u64, switch_pause_s: f64) -> Self {
        Self {
            step: 0,
            pending: VecDeque::new(),
            quiet_until: 0,
            switch_pause_steps: (switch_pause_s * STEP_HZ).round() as u32,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
}

/// Steps between decisions (0.1 s) and from a decision to the hands (0.2 s).
const DECIDE_STEPS: u32 = 3;
/// See [`DECIDE_STEPS`].
const REACT_STEPS: u32 = 6;
/// Uniform noise on each axis, share of full deflection.
const NOISE: f32 = 0.05;

/// Deflection per second of full-speed motion left: a person's loop gain times their delay
/// (reaction plus half a decision interval, 0.25 s) stays at 0.8, as `adof_users`'
/// `LOOP_GAIN` has it, so the user eases in without overshooting.
const EASE_PER_S: f64 = 0.8 / 0.25;

/// A user who pushes each offered axis towards the target (full deflection, eased in near
/// it); with cardinal modes it asks for the next mode when the offered DoFs have nothing
/// left to do, with adaptive DoFs it lets go and the new DoFs come; it decides every
/// 0.1 s and acts 0.2 s later ([`Hands`]).
fn simulated_user(
    mut hands: ResMut<Hands>,
    mut robots: Query<(&Effector, &Target, &DofControl, &mut DofInput)>,
) {
    let hands = &mut *hands;
    hands.step += 1;
    for (effector, target, control, mut input) in &mut robots {
        if hands.step.is_multiple_of(DECIDE_STEPS) && hands.step >= hands.quiet_until {
            let left = remaining(effector, target);
            let offered = control.offered();
            let axes: Vec<f32> = (0..control.input_dofs())
                .map(|axis| {
                    let column = offered.column(axis).unwrap_or_else(|| left.clone() * 0.0);
                    let along = column.dot(&left);
                    if along.abs() < TOLERANCE_S / 2.0 {
                        0.0
                    } else {
                        let noise = hands.rng.random_range(-NOISE..=NOISE);
                        ((along * EASE_PER_S) as f32 + noise).clamp(-1.0, 1.0)
                    }
                })
                .collect();
            // Adaptive DoFs arrive at zero input; cardinal modes are the user's to switch.
            let next = !control.is_adaptive() && axes.iter().all(|&a| a == 0.0);
            if next {
                // No other decision until the switch is made and the pause is over.
                hands.quiet_until = hands.step + REACT_STEPS + 1 + hands.switch_pause_steps;
            }
            hands
                .pending
                .push_back((hands.step + REACT_STEPS, axes, next));
        }
        input.next = false;
        input.first = false;
        while hands
            .pending
            .front()
            .is_some_and(|(due, _, _)| *due <= hands.step)
        {
            if let Some((_, axes, next)) = hands.pending.pop_front() {
                input.next = next;
                input.axes = axes;
            }
        }
    }
}
