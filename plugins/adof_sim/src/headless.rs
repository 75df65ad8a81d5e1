//! Headless apps for tests, benchmarks and batch runs.
//!
//! Headless apps for tests, benchmarks and batch runs: `MinimalPlugins`, the scene
//! plugin, time advanced by whole fixed steps per `app.update()`, single-threaded
//! executors (on 2 cores the multi-threaded executor costs more than the work) and no
//! static transform optimisation.

use bevy::app::{FixedMain, Plugins, RunFixedMainLoop};
use bevy::ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

#[cfg(doc)]
use crate::SimPlugin;

/// Runs every schedule of `app` on one thread. Parallelism belongs across apps.
pub fn use_single_threaded_executors(app: &mut App) {
    let labels = [
        Main.intern(),
        PreStartup.intern(),
        Startup.intern(),
        PostStartup.intern(),
        First.intern(),
        PreUpdate.intern(),
        RunFixedMainLoop.intern(),
        FixedMain.intern(),
        FixedFirst.intern(),
        FixedPreUpdate.intern(),
        FixedUpdate.intern(),
        FixedPostUpdate.intern(),
        FixedLast.intern(),
        Update.intern(),
        PostUpdate.intern(),
        Last.intern(),
    ];
    for label in labels {
        app.edit_schedule(label, |schedule| {
            schedule.set_executor(SingleThreadedExecutor::new());
        });
    }
}

/// A finished headless app with `MinimalPlugins` and `plugins` (normally a [`SimPlugin`]
/// first), advancing `fixed_steps_per_update` physics steps per `app.update()`. Bevy's
/// static transform optimisation is off: in a scene where every body moves it saves
/// nothing, and its dirty-tree pass spawns tasks on the compute pool at every update (a
/// thread wake-up each, about a fifth of an option-4 episode's time); the transforms are
/// the same.
pub fn headless_app<M>(plugins: impl Plugins<M>, fixed_steps_per_update: u32) -> App {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins).add_plugins(plugins);
    app.insert_resource(TimeUpdateStrategy::FixedTimesteps(fixed_steps_per_update))
        .insert_resource(bevy::transform::StaticTransformOptimizations::Disabled);
    use_single_threaded_executors(&mut app);
    app.finish();
    app.cleanup();
    app
}
