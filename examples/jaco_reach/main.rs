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

use robot::{STEP_HZ, Scheme, home_pose, reach, seeded_target};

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

/// `n` targets from seeds 1 to n ([`seeded_target`]), both schemes on each: success, time
/// and mode switches per scheme, and the paired test of the times where both succeeded.
fn seeded_episodes(n: u64, switch_pause_s: f64) {
    let mut runs: Vec<[(u32, Option<u64>); 2]> = Vec::new();
    for seed in 1..=n {
        let target = seeded_target(seed);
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
