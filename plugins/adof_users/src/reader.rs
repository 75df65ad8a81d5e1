//! A user who reads the arrows and presses the input that gains most.
//!
//! A user who reads the arrows: each decision it previews, for every input the device
//! offers (each -/0/+ combination of the buttons, stick deflections), the pose the
//! arrows show that input reaching ([`crate::preview`]), and takes the one that brings the
//! gripper furthest along its task phase's cost-to-go per second, at full speed or, near
//! the target, tapped at a share of it. It rests only when no input makes progress (then
//! the idle switch or new DoFs come, as for a person). Buttons and stick are judged alike
//! for standard and adaptive options: the only difference is the DoFs the arrows show.

use adof_core::DofMap;
use adof_gripper::{ControlOption, DeviceInput};
use rand::Rng;

use crate::policy::drags_the_box;
use crate::preview::{CostToGo, Gain, gain};

/// Progress below which an input does not count as helping, px of cost-to-go per second.
pub const MIN_PROGRESS_PX_PER_S: f32 = 1.0;

/// Smallest gain worth a press, px of cost-to-go, unless it is most of what is left: a
/// person does not chase a pixel (and chasing it with DoFs that cannot reach it is a
/// limit cycle that never lets the idle switch come).
pub const MIN_GAIN_PX: f32 = 2.0;

/// Grasp command above which an input squeezes the held box.
const SQUEEZE: f32 = 0.2;

/// What squeezing a held box is worth, px of cost-to-go per second: the fingers hold a
/// box only while they press on it (without, it slips out as the gripper moves), so a
/// person carrying a box keeps the close input on where the DoFs offer it, and takes a
/// slightly slower way that squeezes over a faster one that does not.
pub const SQUEEZE_PX_PER_S: f32 = 10.0;

/// Stick directions tried (evenly spaced).
const STICK_DIRECTIONS: usize = 16;

/// What the hands do until the next decision: the device values and the share of full
/// speed (buttons tap at it; the stick's deflection already includes it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Press {
    /// The device's values: the option's buttons or stick.
    pub input: DeviceValues,
    /// Share of each tap period the buttons are held (1 for the stick and at rest).
    pub share: f32,
}

/// The values one control option reads from the device.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeviceValues {
    /// The 8 cardinal buttons as -1/0/+1 per axis (option 1).
    pub cardinal_buttons: [f32; 4],
    /// The 4 DoF buttons as -1/0/+1 per DoF (options 2 and 4).
    pub dof_buttons: [f32; 2],
    /// The stick on the two offered DoFs (option 5).
    pub stick: [f32; 2],
}

impl DeviceValues {
    /// Whether `other` is the same input: the same buttons, the stick the same way.
    pub fn same_input(&self, other: &Self) -> bool {
        let way = |stick: [f32; 2]| bevy::math::Vec2::from(stick).normalize_or_zero();
        self.cardinal_buttons == other.cardinal_buttons
            && self.dof_buttons == other.dof_buttons
            && way(self.stick).distance(way(other.stick)) < 1e-3
    }

    /// Whether nothing is pressed.
    pub fn is_rest(&self) -> bool {
        self.same_input(&Self::default())
    }
}

impl Press {
    /// Nothing pressed.
    pub fn rest() -> Self {
        Self::default()
    }

    /// Writes this press into the device at a step where `down` says whether tapped
    /// buttons are held.
    pub fn apply(&self, down: bool, input: &mut DeviceInput) {
        input.cardinal_buttons = [0.0; 4];
        input.dof_buttons = [0.0; 2];
        input.axes = [0.0; 4];
        if down {
            input.cardinal_buttons = self.input.cardinal_buttons;
            input.dof_buttons = self.input.dof_buttons;
        }
        input.axes[..2].copy_from_slice(&self.input.stick);
    }
}

/// One input the device offers: its values and the DoF inputs u it gives.
struct Candidate {
    values: DeviceValues,
    u: Vec<f32>,
}

/// Every -/0/+ combination of `n` buttons but all released.
fn button_combinations(n: usize) -> Vec<Vec<f32>> {
    let mut all = vec![Vec::new()];
    for _ in 0..n {
        all = all
            .into_iter()
            .flat_map(|prefix| {
                [-1.0, 0.0, 1.0].map(|v| {
                    let mut next = prefix.clone();
                    next.push(v);
                    next
                })
            })
            .collect();
    }
    all.retain(|u| u.iter().any(|&v| v != 0.0));
    all
}

/// The inputs of `option` (none for the gamepad, which takes the intention as it is).
fn candidates(option: ControlOption) -> Vec<Candidate> {
    match option {
        ControlOption::CardinalButtons => button_combinations(4)
            .into_iter()
            .map(|u| Candidate {
                values: DeviceValues {
                    cardinal_buttons: [u[0], u[1], u[2], u[3]],
                    ..DeviceValues::default()
                },
                u,
            })
            .collect(),
        ControlOption::CardinalPairs | ControlOption::AdaptiveButtons => button_combinations(2)
            .into_iter()
            .map(|u| Candidate {
                values: DeviceValues {
                    dof_buttons: [u[0], u[1]],
                    ..DeviceValues::default()
                },
                u,
            })
            .collect(),
        ControlOption::AdaptiveStick => (0..STICK_DIRECTIONS)
            .map(|k| {
                let angle = k as f32 * std::f32::consts::TAU / STICK_DIRECTIONS as f32;
                let u = vec![angle.cos(), angle.sin()];
                Candidate {
                    values: DeviceValues {
                        stick: [u[0], u[1]],
                        ..DeviceValues::default()
                    },
                    u,
                }
            })
            .collect(),
        ControlOption::Gamepad => Vec::new(),
    }
}

/// The gripper command the offered DoFs give for DoF inputs `u`: D u.
fn command_of(offered: &DofMap, u: &[f32]) -> [f32; 4] {
    let matrix = offered.matrix();
    std::array::from_fn(|r| {
        (0..matrix.ncols().min(u.len()))
            .map(|c| matrix[(r, c)] as f32 * u[c])
            .sum()
    })
}

/// The press with the most progress towards `goal` per second among the inputs of
/// `option` on the `offered` DoFs (fingers at `fingers`), each input's progress misjudged
/// by a factor within 1 +- `noise`; rest when none gains [`MIN_GAIN_PX`] at
/// [`MIN_PROGRESS_PX_PER_S`]. Holding a box, an input that squeezes it counts
/// [`SQUEEZE_PX_PER_S`] more (only if it drags the box, with
/// [`CostToGo::squeeze_only_to_drag`]). No button is pressed that adds nothing (its combination
/// without it does as well, and squeezes if it does), and none of the `futile` inputs (pressed a while without
/// the progress their arrows promised: something blocks them). The input runs at full
/// speed, or at the share that takes `settle_s` to its best point where full speed would
/// get there sooner (tapped buttons, a smaller deflection: fine positioning).
pub fn read_arrows(
    option: ControlOption,
    offered: &DofMap,
    goal: &CostToGo,
    fingers: f32,
    (noise, settle_s): (f32, f32),
    futile: &[DeviceValues],
    rng: &mut impl Rng,
) -> Press {
    let stick = option == ControlOption::AdaptiveStick;
    let inputs = candidates(option);
    let commands: Vec<[f32; 4]> = inputs.iter().map(|c| command_of(offered, &c.u)).collect();
    let gains: Vec<Gain> = commands.iter().map(|c| gain(goal, fingers, *c)).collect();
    let holding = goal.carried.is_some();
    let needs = |c: &[f32; 4]| !goal.squeeze_only_to_drag || drags_the_box(c);
    let squeezes: Vec<bool> = commands
        .iter()
        .map(|c| holding && c[3] > SQUEEZE && needs(c))
        .collect();
    let adds_nothing = |i: usize| {
        !stick
            && inputs
                .iter()
                .zip(&gains)
                .enumerate()
                .any(|(j, (other, g))| {
                    let fewer = other
                        .u
                        .iter()
                        .zip(&inputs[i].u)
                        .all(|(o, u)| *o == 0.0 || o == u)
                        && other.u.iter().filter(|v| **v != 0.0).count() + 1
                            == inputs[i].u.iter().filter(|v| **v != 0.0).count();
                    fewer && g.rate() >= gains[i].rate() - 1e-3 && (squeezes[j] || !squeezes[i])
                })
    };
    let mut best: Option<(usize, f32)> = None;
    for (i, (candidate, found)) in inputs.iter().zip(&gains).enumerate() {
        let rate = found.rate();
        let squeeze = if squeezes[i] { SQUEEZE_PX_PER_S } else { 0.0 };
        let judged = rate * (1.0 + rng.random_range(-1.0..=1.0) * noise) + squeeze;
        // Worth a press: a real gain, or most of what is left.
        let worth = found.px >= MIN_GAIN_PX.min(0.5 * (found.px + found.left_px));
        // However slow, a press that gets there is worth it (the last fraction of a
        // pixel before the tolerance gains little per second, yet ends the phase).
        let arrives = found.px > 0.0 && found.left_px <= 0.0;
        let floor = if arrives { 0.0 } else { MIN_PROGRESS_PX_PER_S };
        let blocked = futile.iter().any(|f| f.same_input(&candidate.values));
        let better = judged > best.map_or(floor, |(_, b)| b);
        if worth && !blocked && rate >= floor && better && !adds_nothing(i) {
            best = Some((i, judged));
        }
    }
    let Some((i, _)) = best else {
        return Press::rest();
    };
    let share = (gains[i].time_s / settle_s.max(1e-3)).clamp(0.0, 1.0);
    let values = inputs[i].values;
    if !stick {
        return Press {
            input: values,
            share,
        };
    }
    // A smaller deflection is a press of its own, previewed again: kept where it still
    // gains (its slower path is sampled more finely and may meet a box the full-speed
    // preview stepped over), else the stick goes all the way.
    let slow = commands[i].map(|v| v * share);
    let deflection = if gain(goal, fingers, slow).px > 0.0 {
        share
    } else {
        1.0
    };
    Press {
        input: DeviceValues {
            stick: values.stick.map(|v| v * deflection),
            ..values
        },
        share: 1.0,
    }
}

/// The DoF inputs u a press gives `option`.
pub fn press_inputs(option: ControlOption, press: &Press) -> Vec<f32> {
    match option {
        ControlOption::CardinalButtons => press.input.cardinal_buttons.to_vec(),
        ControlOption::AdaptiveStick => press.input.stick.to_vec(),
        _ => press.input.dof_buttons.to_vec(),
    }
}

/// How far a press gets towards `goal` on `offered` (its inputs at full speed).
pub fn press_gain(
    option: ControlOption,
    offered: &DofMap,
    goal: &CostToGo,
    fingers: f32,
    press: &Press,
) -> Gain {
    gain(
        goal,
        fingers,
        command_of(offered, &press_inputs(option, press)),
    )
}
