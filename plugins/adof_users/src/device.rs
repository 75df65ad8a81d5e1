//! How a simulated user works each control option's input device.
//!
//! How a simulated user works the input device of a control option, seeing only what a
//! person sees (the offered DoFs, as the arrows show them): with buttons it presses the
//! combination of -/0/+ per offered DoF whose motion best serves its intention, or nothing
//! when no combination helps (then it waits for new DoFs or the idle switch); where the
//! intention asks for less than full speed it taps ([`Tapping`]: pressed for that share
//! of each tap period), as people do for fine positioning; with a stick it projects its
//! intention onto the offered DoFs.

use adof_core::DofMap;
use adof_gripper::{ControlOption, DeviceInput};

/// Smallest share of the intention a button combination must serve to be pressed.
pub const HELPS: f32 = 0.5;

fn unit(v: [f32; 4]) -> Option<[f32; 4]> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    (n > 1e-6).then(|| v.map(|x| x / n))
}

/// The column `i` of `offered` as a 4-vector (zero where it has no column `i`).
fn column(offered: &DofMap, i: usize) -> [f32; 4] {
    let matrix = offered.matrix();
    if i >= matrix.ncols() {
        return [0.0; 4];
    }
    std::array::from_fn(|r| matrix[(r, i)] as f32)
}

/// Button taps: a button that should give a share `s` of full speed is held for `s` of
/// each tap period (at least one step), released for the rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tapping {
    /// The scene step now.
    pub step: u64,
    /// Steps per tap period (1: no tapping, every press is held).
    pub period_steps: u64,
}

impl Tapping {
    /// Whether a button wanted at `share` of full speed is down at this step.
    pub fn pressed(&self, share: f32) -> bool {
        let period = self.period_steps.max(1);
        let down = (share.clamp(0.0, 1.0) * period as f32).round().max(1.0) as u64;
        self.step % period < down
    }
}

/// The best -/0/+ combination of the `m` offered DoFs for `intention`: the one whose
/// motion has the largest cosine with it, if that reaches [`HELPS`].
pub fn best_buttons(offered: &DofMap, intention: [f32; 4]) -> [f32; 2] {
    best_buttons_with_share(offered, intention).0
}

/// [`best_buttons`] and the share of full speed the combination should run at: the
/// intention's projection on its motion over the motion's length (at most 1).
pub fn best_buttons_with_share(offered: &DofMap, intention: [f32; 4]) -> ([f32; 2], f32) {
    let Some(want) = unit(intention) else {
        return ([0.0; 2], 0.0);
    };
    let columns = [column(offered, 0), column(offered, 1)];
    let mut best = ([0.0; 2], HELPS, 0.0);
    for a in [-1.0, 0.0, 1.0] {
        for b in [-1.0, 0.0, 1.0] {
            let motion: [f32; 4] = std::array::from_fn(|r| a * columns[0][r] + b * columns[1][r]);
            let Some(direction) = unit(motion) else {
                continue;
            };
            let cosine: f32 = direction.iter().zip(want).map(|(d, w)| d * w).sum();
            if cosine > best.1 {
                let length_squared: f32 = motion.iter().map(|m| m * m).sum();
                let along: f32 = motion.iter().zip(intention).map(|(m, w)| m * w).sum();
                best = ([a, b], cosine, (along / length_squared).min(1.0));
            }
        }
    }
    (best.0, best.2)
}

/// The stick deflection for `intention` on the offered DoFs: its projection, clipped;
/// released (zero) when the projection keeps less than [`HELPS`] of the intention (the
/// cosine between intention and projection), as with buttons.
pub fn stick(offered: &DofMap, intention: [f32; 4]) -> [f32; 2] {
    let projection: [f32; 2] = std::array::from_fn(|i| {
        let c = column(offered, i);
        c.iter().zip(intention).map(|(d, w)| d * w).sum::<f32>()
    });
    let motion: [f32; 4] =
        std::array::from_fn(|r| (0..2).map(|i| projection[i] * column(offered, i)[r]).sum());
    let served = match (unit(motion), unit(intention)) {
        (Some(m), Some(w)) => m.iter().zip(w).map(|(a, b)| a * b).sum::<f32>(),
        _ => 0.0,
    };
    if served < HELPS {
        return [0.0; 2];
    }
    projection.map(|p| p.clamp(-1.0, 1.0))
}

/// Writes the device state of `option` that serves `intention`, given the DoFs offered
/// now, tapping buttons as `tapping` says.
pub fn operate(
    option: ControlOption,
    offered: &DofMap,
    intention: [f32; 4],
    tapping: Tapping,
    input: &mut DeviceInput,
) {
    input.cardinal_buttons = [0.0; 4];
    input.dof_buttons = [0.0; 2];
    input.axes = [0.0; 4];
    match option {
        ControlOption::CardinalButtons => {
            // Eight buttons: press the axes that carry a real part of the intention.
            let biggest = intention.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
            input.cardinal_buttons = intention.map(|v| {
                if biggest > 0.0 && v.abs() >= 0.3 * biggest && tapping.pressed(v.abs()) {
                    v.signum()
                } else {
                    0.0
                }
            });
        }
        ControlOption::Gamepad => input.axes = intention.map(|v| v.clamp(-1.0, 1.0)),
        ControlOption::CardinalPairs | ControlOption::AdaptiveButtons => {
            let (buttons, share) = best_buttons_with_share(offered, intention);
            if tapping.pressed(share) {
                input.dof_buttons = buttons;
            }
        }
        ControlOption::AdaptiveStick => {
            let [a, b] = stick(offered, intention);
            input.axes = [a, b, 0.0, 0.0];
        }
    }
}
