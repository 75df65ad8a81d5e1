//! How a person's hands shape a command: dead zones, single axes, pauses.
//!
//! [`Hands`]: what the people recorded on the gamepad do that a task policy does not, on
//! every device alike: no command below a dead zone, a control left at exactly 0 when it
//! adds little to the main one ([`Hands::single_axis`]), and a pause with no input at each
//! change of task phase (a person plans the next move: [`Hands::phase_pause_s`]). All 0 for
//! the presets, which keep their behaviour.

use serde::{Deserialize, Serialize};

/// The dead zone of the recorded people's gamepads: commands below it read as exact 0.
pub const PEOPLE_DEAD_ZONE: f32 = 0.1;

/// How a user's hands shape the command it intends (0 everywhere: as intended).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Hands {
    /// Command components below this are given as exactly 0 (a gamepad's dead zone).
    #[serde(default)]
    pub dead_zone: f32,
    /// Forward, sideways and rotation components below this share of the largest of
    /// them are given as exactly 0: a person moves one control at a time unless the
    /// others matter.
    #[serde(default)]
    pub single_axis: f32,
    /// Seconds without input after each change of task phase (and at the start).
    #[serde(default)]
    pub phase_pause_s: f32,
}

impl Hands {
    /// Whether the hands give every command as intended.
    pub fn is_as_intended(&self) -> bool {
        *self == Self::default()
    }

    /// `command` as these hands give it.
    pub fn shape(&self, command: [f32; 4]) -> [f32; 4] {
        let largest = command[..3].iter().fold(0.0f32, |m, v| m.max(v.abs()));
        let mut shaped = command;
        for v in &mut shaped[..3] {
            if v.abs() < self.single_axis * largest {
                *v = 0.0;
            }
        }
        shaped.map(|v| if v.abs() < self.dead_zone { 0.0 } else { v })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_components_and_those_beside_a_larger_one_become_exact_zeros() {
        let hands = Hands {
            dead_zone: 0.1,
            single_axis: 0.5,
            phase_pause_s: 0.0,
        };
        assert_eq!(hands.shape([0.8, 0.3, 0.05, 0.3]), [0.8, 0.0, 0.0, 0.3]);
        assert_eq!(hands.shape([0.6, 0.5, 0.0, 0.0]), [0.6, 0.5, 0.0, 0.0]);
        assert_eq!(
            Hands::default().shape([0.8, 0.3, 0.05, 0.3]),
            [0.8, 0.3, 0.05, 0.3]
        );
    }
}
