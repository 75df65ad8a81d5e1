//! The gripper's control choice, bound to the robot-agnostic DoF control.
//!
//! [`Controller`]: the 2D gripper's binding to the robot-agnostic DoF control
//! (`adof_control`). It keeps the option and the latest adaptive set, builds the
//! gripper's [`DofControl`] for the option, turns the device input into the option's
//! [`DofInput`] and applies an option the user selects; the generic plugin writes
//! v = D u into `GripperCommand`.

use adof_control::{DofControl, DofInput};
use adof_core::{CompleteDofSet, cardinal};
use adof_sim::{GripperObservation, GripperState};
use bevy::prelude::*;

use crate::device::DeviceInput;
use crate::option::ControlOption;
use crate::settings::ControlSettings;
use crate::source::{DofSourceNotice, DofSourceSlot, SourceInput};

/// The 2D gripper's control choice: the option and the latest adaptive DoFs. Its
/// [`DofControl`] (the DoF state machine, on the same entity) does the rest.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
#[require(DeviceInput, DofSourceSlot)]
pub struct Controller {
    option: ControlOption,
    adaptive_set: CompleteDofSet,
}

impl Controller {
    /// A controller for `option`, with cardinal DoFs until a source proposes others.
    pub fn new(option: ControlOption) -> Self {
        Self {
            option,
            adaptive_set: cardinal::planar_gripper(),
        }
    }

    /// The gripper's DoF control for the option under `settings`, at its first DoFs:
    /// options 1 and 3 drive all four cardinal DoFs, option 2 the cardinal pairs with idle
    /// switching, options 4 and 5 the first DoFs of the latest adaptive set.
    pub fn dof_control(&self, settings: &ControlSettings) -> DofControl {
        let n = self.adaptive_set.dim();
        match self.option {
            ControlOption::CardinalButtons | ControlOption::Gamepad => DofControl::fixed(
                cardinal::planar_gripper(),
                adof_core::SelectorConfig {
                    input_dofs: n,
                    idle_switch_s: None,
                    ..settings.selector_config(n)
                },
            ),
            ControlOption::CardinalPairs => {
                DofControl::fixed(cardinal::planar_gripper(), settings.selector_config(2))
            }
            ControlOption::AdaptiveButtons | ControlOption::AdaptiveStick => DofControl::adaptive(
                self.adaptive_set.clone(),
                settings.selector_config(settings.adaptive_dofs),
            ),
        }
    }

    /// The option in use.
    pub fn option(&self) -> ControlOption {
        self.option
    }

    /// Switches to `option` (or re-applies `settings`): `control` starts again at the
    /// first DoFs.
    pub fn set_option(
        &mut self,
        option: ControlOption,
        settings: &ControlSettings,
        control: &mut DofControl,
    ) {
        self.option = option;
        *control = self.dof_control(settings);
    }

    /// The latest DoF set from the source, used by the adaptive options.
    pub fn adaptive_set(&self) -> &CompleteDofSet {
        &self.adaptive_set
    }

    /// Takes a new complete DoF set from the source (sets of another size are ignored);
    /// `control` takes it in under the adaptive options.
    pub fn propose(&mut self, set: CompleteDofSet, control: &mut DofControl) {
        if set.dim() != self.adaptive_set.dim() {
            return;
        }
        self.adaptive_set = set.clone();
        // The sizes match: the control of every option has the set's n.
        let _ = control.propose(set);
    }

    /// Whether a DoF set proposed now is used at a step with `input`: the option is
    /// adaptive and the update policy takes new sets at this input (by default only at
    /// zero input).
    pub fn takes_new_dofs_at(&self, control: &DofControl, input: &DeviceInput) -> bool {
        // At most the four axes of a device: on the stack (this runs at every poll).
        let values = self.input_values(input);
        let mut u = [0.0f64; 4];
        for (u, &v) in u.iter_mut().zip(values) {
            *u = f64::from(v);
        }
        control.takes_new_set_at(&u[..values.len().min(u.len())])
    }

    /// Writes the DoF control's input for this step into `into`: the option's values and
    /// the next/first requests (its buffer is reused).
    pub fn write_dof_input(&self, input: &DeviceInput, into: &mut DofInput) {
        into.axes.clear();
        into.axes.extend_from_slice(self.input_values(input));
        into.next = input.next_dofs;
        into.first = input.first_dofs;
    }

    /// The values u the option's inputs give the DoF state machine.
    fn input_values<'a>(&self, input: &'a DeviceInput) -> &'a [f32] {
        match self.option {
            ControlOption::CardinalButtons => &input.cardinal_buttons,
            ControlOption::CardinalPairs | ControlOption::AdaptiveButtons => &input.dof_buttons,
            // The continuous options also take the matching keys (digital values) while the
            // stick is at rest, so every option works on a keyboard.
            ControlOption::Gamepad => or_keys(&input.axes, &input.cardinal_buttons),
            ControlOption::AdaptiveStick => or_keys(&input.axes[..2], &input.dof_buttons),
        }
    }
}

/// The stick values, or the keys' values where every stick value is zero.
fn or_keys<'a>(stick: &'a [f32], keys: &'a [f32]) -> &'a [f32] {
    if stick.iter().all(|&v| v == 0.0) {
        keys
    } else {
        stick
    }
}

pub(crate) fn attach_controller(
    add: On<Add, adof_sim::Gripper>,
    settings: Res<ControlSettings>,
    mut commands: Commands,
) {
    let controller = Controller::new(settings.option);
    let control = controller.dof_control(&settings);
    commands.entity(add.entity).insert((controller, control));
}

pub(crate) fn attach_input_map(
    add: On<Add, Controller>,
    settings: Res<ControlSettings>,
    mut commands: Commands,
) {
    commands.entity(add.entity).insert(settings.input_map());
}

pub(crate) fn apply_settings(
    settings: Res<ControlSettings>,
    mut controllers: Query<(&mut Controller, &mut DofControl)>,
) {
    if settings.is_changed() && !settings.is_added() {
        for (mut controller, mut control) in &mut controllers {
            let option = controller.option;
            controller.set_option(option, &settings, &mut control);
        }
    }
}

/// The grippers' DoF sources with what they read.
type SourceQuery<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static mut DofSourceSlot,
        &'static GripperState,
        Option<&'static GripperObservation>,
        &'static DeviceInput,
        &'static mut Controller,
        &'static mut DofControl,
    ),
>;

/// The fixed step's poll, before [`crate::ControlSystems::SourceWork`]: a set returned
/// now is used if the controller takes new DoFs at this step's input.
pub(crate) fn poll_sources(grippers: SourceQuery, notices: MessageWriter<DofSourceNotice>) {
    poll_each(grippers, notices, true);
}

/// The fixed step's second poll, after [`crate::ControlSystems::SourceWork`]: takes up
/// the results of work done there (a batched forward pass).
pub(crate) fn collect_from_sources(grippers: SourceQuery, notices: MessageWriter<DofSourceNotice>) {
    poll_each(grippers, notices, true);
}

/// The polls at the start and the end of a frame: the next step's input is not known
/// yet, so no set returned now is known to be used.
pub(crate) fn poll_sources_between_steps(
    grippers: SourceQuery,
    notices: MessageWriter<DofSourceNotice>,
) {
    poll_each(grippers, notices, false);
}

fn poll_each(
    mut grippers: SourceQuery,
    mut notices: MessageWriter<DofSourceNotice>,
    in_step: bool,
) {
    for (gripper, mut source, state, observation, device, mut controller, mut control) in
        &mut grippers
    {
        let input = SourceInput {
            state,
            observation,
            applies_now: in_step && controller.takes_new_dofs_at(&control, device),
        };
        if let Some(set) = source.0.poll(&input) {
            controller.propose(set, &mut control);
        }
        while let Some(notice) = source.0.take_notice() {
            let message = format!("DoF source {}: {notice}", source.0.name());
            warn!("{message}");
            notices.write(DofSourceNotice { gripper, message });
        }
    }
}

/// Applies an option the user selected (the request is taken: it counts once).
pub(crate) fn handle_requests(
    settings: Res<ControlSettings>,
    mut grippers: Query<(&mut DeviceInput, &mut Controller, &mut DofControl)>,
) {
    for (mut input, mut controller, mut control) in &mut grippers {
        // Taken only when there is one: the input is not marked changed every step.
        if let Some(option) = input.select_option {
            input.select_option = None;
            controller.set_option(option, &settings, &mut control);
        }
    }
}

/// The option's values and this step's next/first requests into the gripper's
/// [`DofInput`] (the requests are taken: each counts once).
pub(crate) fn write_dof_inputs(
    mut grippers: Query<(&mut DeviceInput, &Controller, &mut DofInput)>,
) {
    for (mut device, controller, mut input) in &mut grippers {
        controller.write_dof_input(&device, &mut input);
        device.next_dofs = false;
        device.first_dofs = false;
    }
}
