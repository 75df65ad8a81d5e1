//! `adof bench sim`: the scene's steps per second against raw rapier2d.
//!
//! `adof bench sim`: steps per second of the full scene under the plugins (headless, many
//! scenes per app, single-threaded) against raw rapier2d stepping the same scenes.

use std::time::{Duration, Instant};

use adof_sim::headless::headless_app;
use adof_sim::random_commands::{RandomCommandPlugin, RandomCommander};
use adof_sim::{GripperCommand, Layout, SceneEntities, SimPlugin};
use bevy::prelude::*;
use serde::Serialize;

use super::RawScene;

use crate::error::{AppError, AppResult};

/// Options of `adof bench sim`.
#[derive(clap::Args, Debug, Clone)]
pub struct SimBenchOptions {
    /// Independent scenes per app (each its own rapier context); steps are summed.
    #[arg(long, default_value_t = 64)]
    pub scenes: usize,
    /// Fixed steps per `app.update()`.
    #[arg(long, default_value_t = 10)]
    pub steps_per_update: u32,
    /// Seconds of measurement for each side (after a short warm-up).
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Seed of the layouts and random commands.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The benchmark's figures.
#[derive(Debug, Clone, Serialize)]
pub struct SimBenchReport {
    /// Scene steps per second under the Bevy plugins (summed over scenes).
    pub steps_per_s: f64,
    /// Scene steps per second of raw rapier2d on the same scenes.
    pub raw_steps_per_s: f64,
    /// `steps_per_s / raw_steps_per_s`.
    pub ratio: f64,
    /// Scenes per app.
    pub scenes: usize,
    /// Fixed steps per update.
    pub steps_per_update: u32,
    /// Microseconds per scene step under the plugins.
    pub us_per_step: f64,
    /// Microseconds per scene step of raw rapier2d.
    pub raw_us_per_step: f64,
    /// Scene steps counted under the plugins while timed (all scenes).
    pub plugin_steps: u64,
    /// Scene seconds the plugins' fixed clock advanced while timed: `plugin_steps` must be
    /// this many fixed steps for each scene, or the count does not measure real steps.
    pub plugin_scene_s: f64,
}

/// Runs both sides for `options.seconds` each, on this thread.
pub fn measure_sim(options: &SimBenchOptions) -> SimBenchReport {
    let budget = Duration::from_secs_f64(options.seconds.max(0.1));
    let plugins = measure_plugins(options, budget);
    let plugin_steps_per_s = plugins.steps as f64 / plugins.wall_s;
    let raw_steps_per_s = measure_raw(options, budget);
    SimBenchReport {
        steps_per_s: plugin_steps_per_s,
        raw_steps_per_s,
        ratio: plugin_steps_per_s / raw_steps_per_s,
        scenes: options.scenes,
        steps_per_update: options.steps_per_update,
        us_per_step: 1e6 / plugin_steps_per_s,
        raw_us_per_step: 1e6 / raw_steps_per_s,
        plugin_steps: plugins.steps,
        plugin_scene_s: plugins.scene_s,
    }
}

/// What the plugins' side did while timed.
struct PluginMeasurement {
    /// Scene steps counted, all scenes.
    steps: u64,
    /// Wall-clock seconds.
    wall_s: f64,
    /// Scene seconds of the app's fixed clock.
    scene_s: f64,
}

fn commander_seed(seed: u64, scene: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(scene as u64)
}

fn measure_plugins(options: &SimBenchOptions, budget: Duration) -> PluginMeasurement {
    let plugin = SimPlugin {
        startup_scenes: options.scenes,
        seed: options.seed,
        ..SimPlugin::original_rate()
    };
    let mut app = headless_app((plugin, RandomCommandPlugin), options.steps_per_update);
    app.update();
    let grippers: Vec<Entity> = app
        .world_mut()
        .query::<&SceneEntities>()
        .iter(app.world())
        .map(|parts| parts.gripper)
        .collect();
    for (index, gripper) in grippers.into_iter().enumerate() {
        app.world_mut()
            .entity_mut(gripper)
            .insert(RandomCommander::new(commander_seed(options.seed, index)));
    }
    for _ in 0..5 {
        app.update();
    }
    let scene_clock = |app: &App| app.world().resource::<Time<Fixed>>().elapsed_secs_f64();
    let scene_start = scene_clock(&app);
    let start = Instant::now();
    let mut updates = 0u64;
    while start.elapsed() < budget {
        app.update();
        updates += 1;
    }
    PluginMeasurement {
        steps: updates * u64::from(options.steps_per_update) * options.scenes as u64,
        wall_s: start.elapsed().as_secs_f64(),
        scene_s: scene_clock(&app) - scene_start,
    }
}

fn measure_raw(options: &SimBenchOptions, budget: Duration) -> f64 {
    let mut scenes: Vec<(RawScene, RandomCommander)> = (0..options.scenes)
        .map(|index| {
            let layout = Layout::random(options.seed + index as u64);
            (
                RawScene::new(&layout, adof_sim::constants::DEFAULT_STEP_HZ),
                RandomCommander::new(commander_seed(options.seed, index)),
            )
        })
        .collect();
    let round = |scenes: &mut Vec<(RawScene, RandomCommander)>| {
        for (scene, commander) in scenes.iter_mut() {
            scene.step(&GripperCommand(commander.next_command()));
        }
    };
    for _ in 0..50 {
        round(&mut scenes);
    }
    let start = Instant::now();
    let mut rounds = 0u64;
    while start.elapsed() < budget {
        for _ in 0..options.steps_per_update {
            round(&mut scenes);
        }
        rounds += u64::from(options.steps_per_update);
    }
    (rounds * options.scenes as u64) as f64 / start.elapsed().as_secs_f64()
}

/// `adof bench sim`: measures and prints a table, or one JSON object with `--json`.
pub fn run_sim_bench(options: &SimBenchOptions) -> AppResult<()> {
    if options.scenes == 0 || options.steps_per_update == 0 {
        return Err(AppError::Arguments(
            "--scenes and --steps-per-update must be at least 1".into(),
        ));
    }
    let report = measure_sim(options);
    if options.json {
        crate::print_json(&report)?;
    } else {
        println!(
            "scene steps per second, {} scenes per app, {} fixed steps per update, one thread",
            report.scenes, report.steps_per_update
        );
        println!("{:<24} {:>14} {:>12}", "", "steps/s", "us/step");
        println!(
            "{:<24} {:>14.0} {:>12.2}",
            "adof_sim plugins", report.steps_per_s, report.us_per_step
        );
        println!(
            "{:<24} {:>14.0} {:>12.2}",
            "raw rapier2d", report.raw_steps_per_s, report.raw_us_per_step
        );
        println!("{:<24} {:>14.3}", "ratio", report.ratio);
    }
    Ok(())
}
