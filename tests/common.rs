//! Shared helpers: headless apps with manual fixed steps, scene access, fixtures.

use std::path::PathBuf;

use adof_sim::headless::headless_app;
use adof_sim::{GripperCommand, Layout, ResetScene, SceneEntities, SimPlugin};
use bevy::app::Plugins;
use bevy::prelude::*;

/// A shipped model's folder in the checkout (`assets/models/NAME`).
pub fn shipped(name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/models")
        .join(name)
}

/// The catalogue of the checkout's shipped model folders.
pub fn shipped_catalog() -> adof_learn::ModelCatalog {
    adof_learn::ModelCatalog::folder(shipped(""))
}

/// The original study's data beside this checkout (`../shared/datasets/reference-2d`).
/// Without it `test` is skipped with a line on the terminal (written past the harness's
/// capture, so a person running the tests sees it); with `ADOF_REQUIRE_SHARED` set its
/// absence fails the test instead.
pub fn shared_dataset(test: &str) -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/reference-2d");
    if path.is_dir() {
        return Some(path);
    }
    assert!(
        std::env::var_os("ADOF_REQUIRE_SHARED").is_none(),
        "{test}: {} is missing, and ADOF_REQUIRE_SHARED says it must be there",
        path.display()
    );
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "skipped {test}: {} is not beside this checkout",
        path.display()
    );
    None
}

/// The committed fixture folder of reference data.
pub fn fixture(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/reference-2d")
        .join(relative)
}

/// Every row of the fixture file or folder `relative`, in order.
pub fn fixture_rows(relative: &str) -> Vec<adof_data::reference_data::ReferenceRow> {
    adof_data::reference_data::read_paths(&[fixture(relative)])
        .unwrap()
        .into_iter()
        .flat_map(|f| f.sequences)
        .flat_map(|s| s.rows)
        .collect()
}

/// Every `step`-th row of the fixture `relative` as `model`'s flat input row.
pub fn encoded_fixture_rows(
    model: &adof_learn::TrainedModel,
    relative: &str,
    step: usize,
) -> Vec<Vec<f32>> {
    fixture_rows(relative)
        .iter()
        .step_by(step)
        .map(|r| model.encoder().encode(r))
        .collect()
}

/// A headless app with `plugins`, one fixed step per `app.update()`, after its first
/// update (scenes spawned and populated).
pub fn app<M>(plugins: impl Plugins<M>) -> App {
    let mut app = headless_app(plugins, 1);
    app.update();
    app
}

/// A headless scene under `option` with the simulated-user plugin, moved to `layout`
/// (applied at the next step): the app, the scene and its parts.
pub fn user_app(
    option: adof_gripper::ControlOption,
    layout: Layout,
) -> (App, Entity, SceneEntities) {
    let settings = adof_gripper::ControlSettings {
        option,
        ..default()
    };
    let mut app = app((
        SimPlugin::original_rate(),
        adof_gripper::ControlPlugin::headless(settings),
        adof_users::SimulatedUserPlugin,
    ));
    let (scene, parts) = first_scene(&mut app);
    reset(&mut app, scene, layout);
    (app, scene, parts)
}

/// An app with one scene from `seed`.
pub fn one_scene_app(seed: u64) -> App {
    app(SimPlugin {
        seed,
        ..SimPlugin::original_rate()
    })
}

/// All scenes of the app with their parts, in spawn order.
pub fn scenes(app: &mut App) -> Vec<(Entity, SceneEntities)> {
    let mut scenes: Vec<(Entity, SceneEntities)> = app
        .world_mut()
        .query::<(Entity, &SceneEntities)>()
        .iter(app.world())
        .map(|(e, p)| (e, *p))
        .collect();
    scenes.sort_by_key(|(e, _)| *e);
    scenes
}

/// Turns the spikes of `gripper`'s scene on or off, as the demo's P key does.
pub fn toggle_spikes(app: &mut App, gripper: Entity) {
    let scene = app.world().get::<adof_sim::InScene>(gripper).unwrap().0;
    let mut spikes = app.world_mut().get_mut::<adof_sim::Spikes>(scene).unwrap();
    spikes.0 = !spikes.0;
}

/// The only (first) scene.
pub fn first_scene(app: &mut App) -> (Entity, SceneEntities) {
    scenes(app)[0]
}

/// Sets the gripper command of `parts`' gripper (it persists until changed).
pub fn command(app: &mut App, parts: &SceneEntities, command: [f32; 4]) {
    app.world_mut()
        .get_mut::<GripperCommand>(parts.gripper)
        .expect("gripper has a command")
        .0 = command;
}

/// Runs `steps` fixed steps.
pub fn step(app: &mut App, steps: usize) {
    for _ in 0..steps {
        app.update();
    }
}

/// Moves the scene to `layout` (applied at the next step).
pub fn reset(app: &mut App, scene: Entity, layout: Layout) {
    app.world_mut().trigger(ResetScene {
        entity: scene,
        layout,
    });
}

/// The 2D pose of an entity.
pub fn pose(app: &App, entity: Entity) -> adof_sim::frames::Pose2 {
    adof_sim::frames::Pose2::from_transform(app.world().get::<Transform>(entity).unwrap())
}

/// Runs `steps` fixed steps and returns every message `M` sent meanwhile.
pub fn step_collecting<M: bevy::ecs::message::Message + Clone>(
    app: &mut App,
    steps: usize,
) -> Vec<M> {
    use bevy::ecs::message::Messages;
    let mut cursor = app.world().resource::<Messages<M>>().get_cursor_current();
    let mut seen = Vec::new();
    for _ in 0..steps {
        app.update();
        seen.extend(cursor.read(app.world().resource::<Messages<M>>()).cloned());
    }
    seen
}

/// Tests that run work on Bevy's async compute pool take turns: the pool is one per
/// process with a single thread on two cores, and a test that holds it on purpose (a
/// model that waits for a gate) would starve the others.
pub static ASYNC_POOL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Takes this test's turn on the async compute pool.
pub fn async_pool_turn() -> std::sync::MutexGuard<'static, ()> {
    ASYNC_POOL.lock().unwrap_or_else(|e| e.into_inner())
}

/// A fresh folder for one test, removed when the value is dropped (also when the test
/// fails), through `tempfile`: use it as a `PathBuf`.
pub struct ScratchDir {
    path: PathBuf,
    _folder: tempfile::TempDir,
}

impl std::ops::Deref for ScratchDir {
    type Target = PathBuf;

    fn deref(&self) -> &PathBuf {
        &self.path
    }
}

impl AsRef<std::path::Path> for ScratchDir {
    fn as_ref(&self) -> &std::path::Path {
        &self.path
    }
}

/// A [`ScratchDir`] whose name starts with `adof-NAME-`.
pub fn scratch_dir(name: &str) -> ScratchDir {
    let folder = tempfile::Builder::new()
        .prefix(&format!("adof-{name}-"))
        .tempdir()
        .expect("a scratch folder");
    ScratchDir {
        path: folder.path().to_path_buf(),
        _folder: folder,
    }
}

/// The unordered pairs of systems in `label` of `app` (after its first update) that touch
/// one of the `watched` components or resources, as the names of what they share, sorted
/// (a build without Bevy's `debug` feature does not name systems).
pub fn ambiguities_on(
    app: &App,
    label: impl bevy::ecs::schedule::ScheduleLabel,
    watched: &[Watched],
) -> Vec<&'static str> {
    let schedule = app
        .world()
        .resource::<Schedules>()
        .get(label)
        .expect("the schedule exists");
    let mut shared: Vec<&'static str> = schedule
        .graph()
        .conflicting_systems()
        .iter()
        .flat_map(|(_, _, data)| {
            watched
                .iter()
                .filter(|w| w.id.is_some_and(|id| data.contains(&id)))
                .map(|w| w.name)
        })
        .collect();
    shared.sort_unstable();
    shared
}

/// Fails naming the schedule and the data when any of `app`'s main schedules (`FixedUpdate`,
/// `PreUpdate`, `Update`, `PostUpdate`, `Last`) has an unordered pair of systems sharing
/// one of the `watched` components or resources.
pub fn assert_schedules_ordered(app: &App, watched: &[Watched]) {
    for (name, found) in [
        ("FixedUpdate", ambiguities_on(app, FixedUpdate, watched)),
        ("PreUpdate", ambiguities_on(app, PreUpdate, watched)),
        ("Update", ambiguities_on(app, Update, watched)),
        ("PostUpdate", ambiguities_on(app, PostUpdate, watched)),
        ("Last", ambiguities_on(app, Last, watched)),
    ] {
        assert!(found.is_empty(), "{name}: {found:?}");
    }
}

/// A component or resource whose accesses [`ambiguities_on`] checks.
pub struct Watched {
    name: &'static str,
    id: Option<bevy::ecs::component::ComponentId>,
}

/// Component (or resource: one kind in Bevy 0.19) `T` of `app`, watched.
pub fn component<T: Component>(app: &App) -> Watched {
    Watched {
        name: std::any::type_name::<T>(),
        id: app.world().components().component_id::<T>(),
    }
}

/// adof's components and resources of the scene, control and models.
pub fn adof_data(app: &App) -> Vec<Watched> {
    vec![
        component::<adof_sim::GripperCommand>(app),
        component::<adof_sim::GripperState>(app),
        component::<adof_sim::TaskProgress>(app),
        component::<adof_sim::SceneClock>(app),
        component::<adof_sim::Spikes>(app),
        component::<adof_sim::GripperObservation>(app),
        component::<adof_gripper::DeviceInput>(app),
        component::<adof_gripper::Controller>(app),
        component::<adof_gripper::DofControl>(app),
        component::<adof_gripper::DofInput>(app),
        component::<adof_gripper::DofSourceSlot>(app),
        component::<adof_infer::SceneModelSource>(app),
        component::<adof_gripper::ControlSettings>(app),
        component::<adof_infer::InferenceQueue>(app),
        component::<adof_sim::ObservationSettings>(app),
        component::<adof::demo_actions::DemoRequests>(app),
        component::<adof::settings::DemoSettings>(app),
        component::<adof_record::HostSettings>(app),
    ]
}
