//! [`Controller`]: one gripper's control state. Each fixed step it takes new DoFs from the
//! source, applies the user's requests (option, next/first, restart, spikes) and turns the
//! device input into the gripper command v = D u of the selected option.

use adof_core::{CompleteDofSet, DofMap, DofSelector, cardinal};
use adof_sim::{
    GripperCommand, GripperObservation, GripperState, InScene, Layout, ResetScene, SimScene, Spikes,
};
use bevy::prelude::*;

use crate::device::DeviceInput;
use crate::option::ControlOption;
use crate::settings::ControlSettings;
use crate::source::{DofSourceNotice, DofSourceSlot, SourceInput};

/// The control state of one gripper: option, DoF state machine, latest adaptive DoFs.
#[derive(Component, Debug, Clone)]
#[require(DeviceInput, DofSourceSlot)]
pub struct Controller {
    option: ControlOption,
    selector: DofSelector,
    adaptive_set: CompleteDofSet,
}

impl Controller {
    /// A controller for `option` under `settings`, with cardinal DoFs until a source
    /// proposes others.
    pub fn new(option: ControlOption, settings: &ControlSettings) -> Self {
        let adaptive_set = cardinal::planar_gripper();
        Self {
            option,
            selector: Self::selector_for(option, settings, &adaptive_set),
            adaptive_set,
        }
    }

    fn selector_for(
        option: ControlOption,
        settings: &ControlSettings,
        adaptive_set: &CompleteDofSet,
    ) -> DofSelector {
        let n = adaptive_set.dim();
        match option {
            ControlOption::CardinalButtons | ControlOption::Gamepad => DofSelector::new(
                cardinal::planar_gripper(),
                adof_core::SelectorConfig {
                    input_dofs: n,
                    idle_switch_s: None,
                    ..settings.selector_config(n)
                },
            ),
            ControlOption::CardinalPairs => {
                DofSelector::new(cardinal::planar_gripper(), settings.selector_config(2))
            }
            ControlOption::AdaptiveButtons | ControlOption::AdaptiveStick => DofSelector::new(
                adaptive_set.clone(),
                settings.selector_config(settings.adaptive_dofs),
            ),
        }
    }

    /// The option in use.
    pub fn option(&self) -> ControlOption {
        self.option
    }

    /// Switches to `option` (or re-applies `settings`), starting at the first DoFs.
    pub fn set_option(&mut self, option: ControlOption, settings: &ControlSettings) {
        self.option = option;
        self.selector = Self::selector_for(option, settings, &self.adaptive_set);
    }

    /// The DoF state machine (chosen DoFs, idle timer, mode switches, idle time).
    pub fn selector(&self) -> &DofSelector {
        &self.selector
    }

    /// The DoFs the inputs drive now, n x m, in command units.
    pub fn offered(&self) -> DofMap {
        self.selector.map()
    }

    /// The latest DoF set from the source, used by the adaptive options.
    pub fn adaptive_set(&self) -> &CompleteDofSet {
        &self.adaptive_set
    }

    /// Takes a new complete DoF set from the source.
    pub fn propose(&mut self, set: CompleteDofSet) {
        if set.dim() != self.adaptive_set.dim() {
            return;
        }
        self.adaptive_set = set.clone();
        if self.option.is_adaptive() {
            self.selector.propose(set);
        }
    }

    /// The gripper command for `input` over a step of `dt_s` seconds.
    pub fn command(&mut self, input: &DeviceInput, dt_s: f64) -> [f32; 4] {
        if input.next_dofs {
            self.selector.next();
        }
        if input.first_dofs {
            self.selector.first();
        }
        let u = self.input_values(input);
        let motion = self.selector.step(&u, dt_s);
        std::array::from_fn(|i| motion.get(i).copied().unwrap_or(0.0) as f32)
    }

    /// Whether a DoF set proposed now is used at a step with `input`: the option is
    /// adaptive and the update policy takes new sets at this input (by default only at
    /// zero input).
    pub fn takes_new_dofs_at(&self, input: &DeviceInput) -> bool {
        self.option.is_adaptive() && self.selector.takes_new_set_at(&self.input_values(input))
    }

    /// The values u the option's inputs give the DoF state machine.
    fn input_values(&self, input: &DeviceInput) -> Vec<f64> {
        match self.option {
            ControlOption::CardinalButtons => input.cardinal_buttons.map(f64::from).to_vec(),
            ControlOption::CardinalPairs | ControlOption::AdaptiveButtons => {
                input.dof_buttons.map(f64::from).to_vec()
            }
            // The continuous options also take the matching keys (digital values) while the
            // stick is at rest, so every option works on a keyboard.
            ControlOption::Gamepad => or_keys(&input.axes, &input.cardinal_buttons),
            ControlOption::AdaptiveStick => or_keys(&input.axes[..2], &input.dof_buttons),
        }
    }
}

/// The stick values, or the keys' values where every stick value is zero.
fn or_keys(stick: &[f32], keys: &[f32]) -> Vec<f64> {
    let source = if stick.iter().all(|&v| v == 0.0) {
        keys
    } else {
        stick
    };
    source.iter().map(|&v| f64::from(v)).collect()
}

pub(crate) fn attach_controller(
    add: On<Add, adof_sim::Gripper>,
    settings: Res<ControlSettings>,
    mut commands: Commands,
) {
    commands
        .entity(add.entity)
        .insert(Controller::new(settings.option, &settings));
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
    mut controllers: Query<&mut Controller>,
) {
    if settings.is_changed() && !settings.is_added() {
        for mut controller in &mut controllers {
            let option = controller.option;
            controller.set_option(option, &settings);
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
    for (gripper, mut source, state, observation, device, mut controller) in &mut grippers {
        let input = SourceInput {
            state,
            observation,
            applies_now: in_step && controller.takes_new_dofs_at(device),
        };
        if let Some(set) = source.0.poll(&input) {
            controller.propose(set);
        }
        while let Some(notice) = source.0.take_notice() {
            let message = format!("DoF source {}: {notice}", source.0.name());
            warn!("{message}");
            notices.write(DofSourceNotice { gripper, message });
        }
    }
}

pub(crate) fn handle_requests(
    settings: Res<ControlSettings>,
    mut grippers: Query<(&mut DeviceInput, &mut Controller, &InScene)>,
    mut scenes: Query<(&mut SimScene, &mut Spikes)>,
    mut commands: Commands,
) {
    for (mut input, mut controller, in_scene) in &mut grippers {
        if let Some(option) = input.select_option.take() {
            controller.set_option(option, &settings);
        }
        let Ok((mut scene, mut spikes)) = scenes.get_mut(in_scene.0) else {
            continue;
        };
        if std::mem::take(&mut input.toggle_spikes) {
            spikes.0 = !spikes.0;
        }
        if std::mem::take(&mut input.restart) {
            scene.seed = scene.seed.wrapping_add(1);
            commands.trigger(ResetScene {
                entity: in_scene.0,
                layout: Layout::random(scene.seed),
            });
            let option = controller.option;
            controller.set_option(option, &settings);
        }
    }
}

pub(crate) fn decide(
    time: Res<Time>,
    mut grippers: Query<(&mut DeviceInput, &mut Controller, &mut GripperCommand)>,
) {
    let dt = f64::from(time.delta_secs());
    for (mut input, mut controller, mut command) in &mut grippers {
        command.0 = controller.command(&input, dt);
        input.next_dofs = false;
        input.first_dofs = false;
    }
}
