//! The demo's own keys: a new run, the spikes, the HUD and the options.
//!
//! The demo's own keys at work ([`DemoActionsPlugin`]): a new run, the spikes, the HUD
//! and the option keys, read from [`DemoAction`]s into each gripper's [`DemoRequests`] (and
//! the control's option request) and carried out in the fixed step after the control's
//! own requests.

use adof_gripper::{ControlSettings, ControlSystems, Controller, DeviceInput, DofControl};
use adof_sim::{InScene, Layout, ResetScene, SimScene, Spikes};
use bevy::prelude::*;
use leafwing_input_manager::plugin::{InputManagerPlugin, InputManagerSystem};
use leafwing_input_manager::prelude::*;

use crate::settings::{DemoAction, DemoSettings};

/// What the user asked of the demo for a gripper's scene, latched until the next fixed
/// step takes it (scripts and tests write it directly).
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Component)]
pub struct DemoRequests {
    /// Start a new run (the next layout seed).
    pub restart: bool,
    /// Spikes on or off.
    pub toggle_spikes: bool,
}

/// Ordering of the demo's own systems.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DemoActionSystems {
    /// `PreUpdate`, after the control reads its devices: the demo's actions into
    /// [`DemoRequests`], the option keys into `DeviceInput::select_option`.
    Read,
    /// `FixedUpdate`, after the control's requests: new runs and spikes.
    CarryOut,
}

/// The demo's actions; every gripper gets [`DemoRequests`]. The bindings are the
/// [`DemoSettings`] resource's (its defaults unless the host inserted it first).
#[derive(Debug, Clone)]
pub struct DemoActionsPlugin {
    /// Read keyboard and gamepads (off: only [`DemoRequests`] written by hand apply).
    pub devices: bool,
}

impl Plugin for DemoActionsPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<DemoSettings>()
            .register_type::<DemoRequests>()
            .register_required_components::<Controller, DemoRequests>()
            .configure_sets(
                FixedUpdate,
                DemoActionSystems::CarryOut
                    .in_set(ControlSystems::Sources)
                    .after(ControlSystems::Requests),
            )
            .add_systems(
                FixedUpdate,
                carry_out_requests.in_set(DemoActionSystems::CarryOut),
            );
        if self.devices {
            app.add_plugins(InputManagerPlugin::<DemoAction>::default())
                .add_observer(attach_input_map)
                .configure_sets(
                    PreUpdate,
                    DemoActionSystems::Read
                        .after(InputManagerSystem::Update)
                        .after(ControlSystems::ReadDevices)
                        .before(ControlSystems::EarlySources),
                )
                .add_systems(PreUpdate, read_actions.in_set(DemoActionSystems::Read));
        }
    }
}

fn attach_input_map(add: On<Add, Controller>, settings: Res<DemoSettings>, mut commands: Commands) {
    commands.entity(add.entity).insert(settings.input_map());
}

fn read_actions(
    mut grippers: Query<(
        &ActionState<DemoAction>,
        &mut DemoRequests,
        &mut DeviceInput,
    )>,
    #[cfg(feature = "window")] hud: Option<ResMut<adof_viz::HudVisible>>,
) {
    let mut toggle_hud = false;
    for (actions, mut requests, mut input) in &mut grippers {
        // Written only when pressed: requests are not marked changed every frame.
        if actions.just_pressed(&DemoAction::Restart) {
            requests.restart = true;
        }
        if actions.just_pressed(&DemoAction::ToggleSpikes) {
            requests.toggle_spikes = true;
        }
        toggle_hud |= actions.just_pressed(&DemoAction::ToggleHud);
        for (action, option) in DemoAction::OPTIONS
            .into_iter()
            .zip(adof_gripper::ControlOption::ALL)
        {
            if actions.just_pressed(&action) {
                input.select_option = Some(option);
            }
        }
    }
    #[cfg(feature = "window")]
    if toggle_hud && let Some(mut hud) = hud {
        hud.0 = !hud.0;
    }
    #[cfg(not(feature = "window"))]
    let _ = toggle_hud;
}

/// Spikes toggled, then a new run: the scene is reset to the next seed's layout and the
/// controller starts again at its first DoFs (each request counts once).
fn carry_out_requests(
    settings: Res<ControlSettings>,
    mut grippers: Query<(
        &mut DemoRequests,
        &mut Controller,
        &mut DofControl,
        &InScene,
    )>,
    mut scenes: Query<(&mut SimScene, &mut Spikes)>,
    mut commands: Commands,
) {
    for (mut requests, mut controller, mut control, in_scene) in &mut grippers {
        // Taken only when asked: a gripper's requests are not marked changed every step.
        if *requests == DemoRequests::default() {
            continue;
        }
        let DemoRequests {
            restart,
            toggle_spikes,
        } = std::mem::take(&mut *requests);
        let Ok((mut scene, mut spikes)) = scenes.get_mut(in_scene.0) else {
            continue;
        };
        if toggle_spikes {
            spikes.0 = !spikes.0;
        }
        if restart {
            scene.seed = scene.seed.wrapping_add(1);
            commands.trigger(ResetScene {
                entity: in_scene.0,
                layout: Layout::random(scene.seed),
            });
            let option = controller.option();
            controller.set_option(option, &settings, &mut control);
        }
    }
}
