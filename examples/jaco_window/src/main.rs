//! The Kinova Jaco 2 of `jaco_reach` in a 3D window, its offered DoFs as arrows.
//!
//! The arm of the `jaco_reach` example (Kinova's j2s7s300 by `adof_arm`, 7 joints moved
//! by damped least squares, on a 3-axis joystick through `adof_control`) in Bevy's 3D
//! renderer: the links as cylinders, the target as a box, the DoFs the joystick's axes
//! drive now as arrows (translation) and rings (rotation) at the end effector, and a HUD
//! line with the scheme, the mode and the switches. The example's simulated user reaches
//! one seeded target after another, by the Jaco's cardinal modes or (`--adaptive`) with
//! the oracle's DoFs; with `--drive` a person drives it from the keyboard instead
//! ([`keys`]).
//!
//! `cargo run --manifest-path examples/jaco_window/Cargo.toml -- [--adaptive] [--drive]
//! [--seed N] [--exit-after S] [--screenshot PATH]`

mod keys;
#[path = "../../jaco_reach/robot.rs"]
#[allow(dead_code)]
mod robot;
mod view;

use std::path::PathBuf;
use std::time::Duration;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use robot::seeded_target;
use robot::{Effector, JacoPlugin, JacoUserPlugin, STEP_HZ, Scheme, Target, at_target};

/// What the command line asks for.
struct Args {
    scheme: Scheme,
    drive: bool,
    seed: u64,
    exit_after: Option<f64>,
    screenshot: Option<PathBuf>,
}

impl Args {
    /// `--adaptive`, `--drive`, `--seed N`, `--exit-after S`, `--screenshot PATH`; a wrong one ends
    /// the program with a message.
    fn parse() -> Result<Self, String> {
        let mut args = Self {
            scheme: Scheme::CardinalModes,
            drive: false,
            seed: 1,
            exit_after: None,
            screenshot: None,
        };
        let mut given = std::env::args().skip(1);
        while let Some(flag) = given.next() {
            let mut value = || given.next().ok_or(format!("{flag} needs a value"));
            match flag.as_str() {
                "--adaptive" => args.scheme = Scheme::Adaptive,
                "--drive" => args.drive = true,
                "--seed" => args.seed = parse(&flag, &value()?)?,
                "--exit-after" => args.exit_after = Some(parse(&flag, &value()?)?),
                "--screenshot" => args.screenshot = Some(value()?.into()),
                _ => return Err(format!("unknown argument {flag}")),
            }
        }
        Ok(args)
    }
}

fn parse<T: std::str::FromStr>(flag: &str, value: &str) -> Result<T, String> {
    value
        .parse()
        .map_err(|_| format!("{flag}: not a valid value: {value}"))
}

fn main() -> AppExit {
    let args = match Args::parse() {
        Ok(args) => args,
        Err(message) => {
            eprintln!("jaco_window: {message}");
            return AppExit::from_code(2);
        }
    };
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: "adof: a Kinova Jaco 2 on a 3-axis joystick".into(),
            resolution: (960, 640).into(),
            ..default()
        }),
        ..default()
    }))
    .insert_resource(Time::<Fixed>::from_hz(STEP_HZ))
    .insert_resource(Reaches {
        seed: args.seed,
        done: 0,
    })
    .add_plugins((
        JacoPlugin {
            scheme: args.scheme,
            target: seeded_target(args.seed),
        },
        view::ArmViewPlugin,
    ))
    .add_systems(Update, next_target_when_reached);
    if args.drive {
        app.add_plugins(keys::KeyboardJoystickPlugin);
    } else {
        app.add_plugins(JacoUserPlugin {
            seed: args.seed,
            switch_pause_s: 0.0,
        });
    }
    if let Some(seconds) = args.exit_after {
        app.insert_resource(ExitPlan {
            after: Duration::from_secs_f64(seconds.max(0.0)),
            screenshot: args.screenshot,
            asked: false,
        })
        .add_systems(Update, exit_when_due);
    }
    app.run()
}

/// The seed of the target being reached and how many were reached before it.
#[derive(Resource, Debug, Clone, Copy)]
pub struct Reaches {
    /// The target's seed ([`seeded_target`]).
    pub seed: u64,
    /// Targets reached so far.
    pub done: u32,
}

/// At the target, the next seed's target.
fn next_target_when_reached(mut reaches: ResMut<Reaches>, robot: Single<(&Effector, &mut Target)>) {
    let (effector, mut target) = robot.into_inner();
    if at_target(effector, &target) {
        reaches.seed += 1;
        reaches.done += 1;
        target.0 = seeded_target(reaches.seed);
    }
}

/// When to close the window, and where to save a screenshot first.
#[derive(Resource)]
struct ExitPlan {
    after: Duration,
    screenshot: Option<PathBuf>,
    asked: bool,
}

/// After the plan's time, a screenshot (if asked for), then the exit once it is saved.
fn exit_when_due(
    time: Res<Time<Real>>,
    mut plan: ResMut<ExitPlan>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
) {
    if time.elapsed() < plan.after || plan.asked {
        return;
    }
    plan.asked = true;
    match plan.screenshot.clone() {
        Some(path) => {
            commands
                .spawn(Screenshot::primary_window())
                .observe(save_to_disk(path))
                .observe(
                    |_: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
                        exit.write(AppExit::Success);
                    },
                );
        }
        None => {
            exit.write(AppExit::Success);
        }
    }
}
