#![doc = include_str!("../README.md")]

mod action;
mod controller;
mod device;
mod group;
mod option;
mod settings;
pub mod settings_file;
mod source;

use adof_control::DofControlPlugin;
use adof_sim::{GripperCommand, SimSystems};
use bevy::prelude::*;
use leafwing_input_manager::plugin::InputManagerPlugin;

pub use action::ControlAction;
pub use adof_control::{DofControl, DofControlSystems, DofInput};
pub use controller::Controller;
pub use device::{DeviceInput, shape_axis};
pub use group::ControlledScenePlugins;
pub use option::ControlOption;
pub use settings::{ControlSettings, GamepadSettings, bindings_map, one_each};
pub use settings_file::{SettingsError, SettingsReader, settings_line, toml_error_line};
pub use source::{
    CardinalSource, DofSetFileError, DofSetProblem, DofSource, DofSourceNotice, DofSourceSlot,
    GripperDofSource, SourceInput, StaticSource, StoredDofSet, label_covariance,
};

/// What a host needs to drive the gripper through its control options.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        ControlOption, ControlPlugin, ControlSettings, ControlSystems, ControlledScenePlugins,
        Controller, DeviceInput, DofSourceSlot,
    };
}

/// Ordering of the control plugin's systems.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControlSystems {
    /// `PreUpdate`, after leafwing: devices into [`DeviceInput`].
    ReadDevices,
    /// `FixedUpdate`: write [`DeviceInput`] here to drive a gripper without devices.
    DeviceInput,
    /// `FixedUpdate`: DoF sources propose, requests are applied.
    Sources,
    /// `FixedUpdate`, inside [`ControlSystems::Sources`] between the step's two polls:
    /// work the sources handed off in the first poll runs here (one batched forward pass
    /// for all scenes of an app), and the second poll takes the results up in the same step.
    SourceWork,
    /// `PreUpdate`: DoF sources are polled once more per frame, so a result or an
    /// observation that arrived at the end of the last frame (a GPU readback lands at
    /// extract) is taken up at once instead of at the next fixed step.
    EarlySources,
    /// `Last`: and once at the end of the frame, so a result that finished during the
    /// frame reaches the controller (and the arrows) in the same frame.
    LateSources,
    /// `FixedUpdate`, inside [`ControlSystems::Sources`] after the second poll: an option
    /// the user selected ([`DeviceInput::select_option`]) applies. An application's own
    /// requests that reset a controller (a new run) go after it.
    Requests,
    /// `FixedUpdate`: the command is decided (inside `SimSystems::Input`): the option's
    /// input, then `adof_control`'s [`DofControlSystems`].
    Decide,
}

/// The control options, DoF state machine and (optionally) real input devices.
#[derive(Debug, Clone)]
pub struct ControlPlugin {
    /// Settings at start (option, DoF behaviour, bindings).
    pub settings: ControlSettings,
    /// Read keyboard and gamepads through leafwing; off for headless runs, where
    /// [`DeviceInput`] is written directly.
    pub devices: bool,
}

impl Default for ControlPlugin {
    fn default() -> Self {
        Self {
            settings: ControlSettings::default(),
            devices: true,
        }
    }
}

impl ControlPlugin {
    /// Without real devices: tests and simulated users write [`DeviceInput`].
    pub fn headless(settings: ControlSettings) -> Self {
        Self {
            settings,
            devices: false,
        }
    }
}

impl Plugin for ControlPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<DofControlPlugin<GripperCommand>>() {
            app.add_plugins(DofControlPlugin::<GripperCommand>::default());
        }
        app.insert_resource(self.settings.clone())
            .register_type::<DeviceInput>()
            .register_type::<ControlOption>()
            .register_type::<Controller>()
            .register_type::<ControlSettings>()
            .register_type::<DofSourceSlot>()
            .add_message::<DofSourceNotice>()
            .add_observer(controller::attach_controller)
            .configure_sets(
                FixedUpdate,
                (
                    ControlSystems::DeviceInput,
                    ControlSystems::Sources,
                    ControlSystems::Decide,
                )
                    .chain()
                    .in_set(SimSystems::Input),
            )
            .configure_sets(
                FixedUpdate,
                (
                    ControlSystems::SourceWork.in_set(ControlSystems::Sources),
                    ControlSystems::Requests
                        .in_set(ControlSystems::Sources)
                        .after(ControlSystems::SourceWork),
                    (DofControlSystems::Input, DofControlSystems::Decide)
                        .in_set(ControlSystems::Decide),
                ),
            )
            .add_systems(
                FixedUpdate,
                (
                    (controller::apply_settings, controller::poll_sources)
                        .chain()
                        .in_set(ControlSystems::Sources)
                        .before(ControlSystems::SourceWork),
                    controller::collect_from_sources
                        .in_set(ControlSystems::Sources)
                        .after(ControlSystems::SourceWork)
                        .before(ControlSystems::Requests),
                    controller::handle_requests.in_set(ControlSystems::Requests),
                    controller::write_dof_inputs.in_set(DofControlSystems::Input),
                ),
            );
        app.configure_sets(
            PreUpdate,
            ControlSystems::EarlySources.after(ControlSystems::ReadDevices),
        )
        .add_systems(
            PreUpdate,
            controller::poll_sources_between_steps.in_set(ControlSystems::EarlySources),
        )
        .add_systems(
            Last,
            controller::poll_sources_between_steps.in_set(ControlSystems::LateSources),
        );
        if self.devices {
            app.add_plugins(InputManagerPlugin::<ControlAction>::default())
                .add_observer(controller::attach_input_map)
                .configure_sets(
                    PreUpdate,
                    ControlSystems::ReadDevices
                        .after(leafwing_input_manager::plugin::InputManagerSystem::Update),
                )
                .add_systems(
                    PreUpdate,
                    device::read_devices.in_set(ControlSystems::ReadDevices),
                );
        }
    }
}
