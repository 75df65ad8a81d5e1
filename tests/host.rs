//! The plugins inside a host app keep its physics and fixed rate.
//!
//! The plugins inside a host app: the host's own rapier and fixed rate kept, the scene
//! stepping as in an app of its own; the public components reflected.

use adof_sim::{SimPlugin, scene_hash};
use bevy::prelude::*;

use crate::common::*;

/// The scene inside a host that brought its own rapier (with its default context) and its
/// own fixed rate: the plugin keeps both, and the scene steps exactly as in an app of its
/// own at that rate.
#[test]
fn the_scene_runs_inside_a_host_with_its_own_physics_and_fixed_rate() {
    use adof_sim::StepRate;
    use adof_sim::headless::use_single_threaded_executors;
    use bevy::time::TimeUpdateStrategy;
    use bevy_rapier2d::prelude::{NoUserData, RapierPhysicsPlugin, TimestepMode};

    const HOST_HZ: f64 = 50.0;
    let host_timestep = TimestepMode::Fixed {
        dt: (1.0 / HOST_HZ) as f32,
        substeps: 1,
    };
    let mut host = App::new();
    host.add_plugins(MinimalPlugins)
        .insert_resource(Time::<Fixed>::from_hz(HOST_HZ))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .insert_resource(host_timestep)
        .add_plugins(SimPlugin {
            seed: 7,
            ..default()
        })
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    use_single_threaded_executors(&mut host);
    host.finish();
    host.cleanup();
    host.update();
    assert_eq!(
        host.world().resource::<Time<Fixed>>().timestep(),
        std::time::Duration::from_millis(20),
        "the host's fixed rate is kept"
    );
    assert_eq!(host.world().resource::<StepRate>().0, HOST_HZ);
    assert_eq!(*host.world().resource::<TimestepMode>(), host_timestep);

    let mut alone = app(SimPlugin {
        seed: 7,
        step_hz: Some(HOST_HZ),
        ..default()
    });
    let mut hashes = Vec::new();
    for app in [&mut host, &mut alone] {
        let (scene, parts) = first_scene(app);
        command(app, &parts, [0.8, 0.3, -0.5, 1.0]);
        let start = pose(app, parts.gripper);
        step(app, 60);
        let moved = pose(app, parts.gripper);
        assert!(
            moved.position.distance(start.position) > 10.0,
            "{start:?} -> {moved:?}"
        );
        hashes.push(scene_hash(app.world(), scene).unwrap());
    }
    assert_eq!(hashes[0], hashes[1], "the same steps as an app of its own");
}

/// The scene's and the control layer's public types are reflected and registered, so an
/// inspector or a scene file reads a gripper's command and state.
#[test]
fn public_components_are_reflected() {
    use adof_gripper::{ControlPlugin, ControlSettings, DeviceInput};
    use adof_sim::GripperCommand;
    use bevy::ecs::reflect::ReflectComponent;

    let mut app = app((
        SimPlugin::original_rate(),
        ControlPlugin::headless(ControlSettings::default()),
    ));
    let (_, parts) = first_scene(&mut app);
    let registry = app.world().resource::<AppTypeRegistry>().clone();
    let registry = registry.read();
    for path in [
        "adof_sim::components::GripperCommand",
        "adof_sim::state::GripperState",
        "adof_sim::task::TaskProgress",
        "adof_sim::StepRate",
        "adof_gripper::device::DeviceInput",
    ] {
        assert!(registry.get_with_type_path(path).is_some(), "{path}");
    }
    app.world_mut()
        .get_mut::<DeviceInput>(parts.gripper)
        .unwrap()
        .axes = [0.5, 0.0, 0.0, 0.0];
    let registration = registry.get(std::any::TypeId::of::<DeviceInput>()).unwrap();
    let reflected = registration
        .data::<ReflectComponent>()
        .unwrap()
        .reflect(app.world().entity(parts.gripper))
        .unwrap();
    assert_eq!(
        reflected.downcast_ref::<DeviceInput>().unwrap().axes,
        [0.5, 0.0, 0.0, 0.0]
    );
    let command = registry
        .get(std::any::TypeId::of::<GripperCommand>())
        .unwrap();
    assert!(command.data::<ReflectComponent>().is_some());
}
