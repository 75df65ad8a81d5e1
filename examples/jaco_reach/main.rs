//! A Kinova Jaco 2 arm on a joystick, by modes and adaptively.
//!
//! A second robot on the same DoF control layer: a Kinova Jaco 2's end effector (n = 7,
//! its 7 joints moved by damped least squares) on a 3-axis joystick (m = 3) reaches a
//! target pose, once by the Jaco's three cardinal modes
//! and once adaptively (an oracle's first DoF points at the target), each driven by a
//! simple simulated user; prints the steps each took. Headless:
//! `cargo run --example jaco_reach`.

mod robot;

use adof_control::{DofControl, DofControlSystems, DofInput};
use bevy::prelude::*;
use robot::{Effector, JacoPlugin, Scheme, Target, home_pose, jaco_app, remaining};

/// Steps per second.
const STEP_HZ: f64 = 30.0;
/// Close enough, in seconds at full speed per DoF.
const TOLERANCE_S: f64 = 0.02;

fn main() {
    // From Kinova's home pose: 10 cm along x and y, 10 cm down, turned about all three
    // axes, the fingers closed.
    let offset = [0.1, 0.1, -0.1, 0.3, -0.2, 0.5, 1.0];
    let target: [f64; 7] = std::array::from_fn(|i| home_pose()[i] + offset[i]);
    for scheme in [Scheme::CardinalModes, Scheme::Adaptive] {
        let plugin = JacoPlugin { scheme, target };
        let mut app = jaco_app(plugin, STEP_HZ);
        app.add_systems(FixedUpdate, simulated_user.in_set(DofControlSystems::Input));
        let mut steps = 0;
        let reached = loop {
            app.update();
            steps += 1;
            let mut robots = app.world_mut().query::<(&Effector, &Target, &DofControl)>();
            let (effector, target, control) = robots.single(app.world()).expect("one robot");
            if remaining(effector, target).amax() < TOLERANCE_S {
                break Some(control.mode_switches());
            }
            if steps >= 30 * 60 {
                break None;
            }
        };
        match reached {
            Some(switches) => println!(
                "{scheme:?}: target reached in {steps} steps ({:.1} s), {switches} mode switches",
                steps as f64 / STEP_HZ
            ),
            None => println!("{scheme:?}: target not reached in {steps} steps"),
        }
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
