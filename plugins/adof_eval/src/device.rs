//! How a simulated user works the input device of a control option, seeing only what a
//! person sees (the offered DoFs, as the arrows show them): with buttons it presses the
//! combination of -/0/+ per offered DoF whose motion best serves its intention, or nothing
//! when no combination helps (then it waits for new DoFs or the idle switch); with a
//! stick it projects its intention onto the offered DoFs.

use adof_control::{ControlOption, DeviceInput};
use adof_core::DofMap;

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

/// The best -/0/+ combination of the `m` offered DoFs for `intention`: the one whose
/// motion has the largest cosine with it, if that reaches [`HELPS`].
pub fn best_buttons(offered: &DofMap, intention: [f32; 4]) -> [f32; 2] {
    let Some(want) = unit(intention) else {
        return [0.0; 2];
    };
    let columns = [column(offered, 0), column(offered, 1)];
    let mut best = ([0.0; 2], HELPS);
    for a in [-1.0, 0.0, 1.0] {
        for b in [-1.0, 0.0, 1.0] {
            let motion: [f32; 4] = std::array::from_fn(|r| a * columns[0][r] + b * columns[1][r]);
            let Some(direction) = unit(motion) else {
                continue;
            };
            let cosine: f32 = direction.iter().zip(want).map(|(d, w)| d * w).sum();
            if cosine > best.1 {
                best = ([a, b], cosine);
            }
        }
    }
    best.0
}

/// The stick deflection for `intention` on the offered DoFs: its projection, clipped.
pub fn stick(offered: &DofMap, intention: [f32; 4]) -> [f32; 2] {
    std::array::from_fn(|i| {
        let c = column(offered, i);
        c.iter()
            .zip(intention)
            .map(|(d, w)| d * w)
            .sum::<f32>()
            .clamp(-1.0, 1.0)
    })
}

/// Writes the device state of `option` that serves `intention`, given the DoFs offered now.
pub fn operate(
    option: ControlOption,
    offered: &DofMap,
    intention: [f32; 4],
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
                if biggest > 0.0 && v.abs() >= 0.3 * biggest {
                    v.signum()
                } else {
                    0.0
                }
            });
        }
        ControlOption::Gamepad => input.axes = intention.map(|v| v.clamp(-1.0, 1.0)),
        ControlOption::CardinalPairs | ControlOption::AdaptiveButtons => {
            input.dof_buttons = best_buttons(offered, intention);
        }
        ControlOption::AdaptiveStick => {
            let [a, b] = stick(offered, intention);
            input.axes = [a, b, 0.0, 0.0];
        }
    }
}
