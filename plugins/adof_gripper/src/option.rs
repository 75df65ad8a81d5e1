//! The five control options of the paper's study.

use bevy::reflect::Reflect;
use serde::{Deserialize, Serialize};

/// How the user's device drives the gripper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, Reflect)]
#[serde(rename_all = "snake_case")]
pub enum ControlOption {
    /// 1: eight buttons, one pair per cardinal DoF.
    #[serde(alias = "CardinalButtons")]
    CardinalButtons,
    /// 2: four buttons (two DoFs) over the cardinal pairs (forward, sideways) and
    /// (rotation, grasp), switched after an idle time (the study's standard control).
    #[default]
    #[serde(alias = "CardinalPairs")]
    CardinalPairs,
    /// 3: a gamepad: all four cardinal DoFs continuous (the data's recording mode).
    #[serde(alias = "Gamepad")]
    Gamepad,
    /// 4: adaptive: 1 or 2 DoFs on buttons from the current complete DoF set.
    #[serde(alias = "AdaptiveButtons")]
    AdaptiveButtons,
    /// 5: adaptive on a continuous stick.
    #[serde(alias = "AdaptiveStick")]
    AdaptiveStick,
}

impl ControlOption {
    /// All options, in the paper's numbering.
    pub const ALL: [ControlOption; 5] = [
        Self::CardinalButtons,
        Self::CardinalPairs,
        Self::Gamepad,
        Self::AdaptiveButtons,
        Self::AdaptiveStick,
    ];

    /// The option with the paper's number (1-5).
    pub fn from_number(number: u8) -> Option<Self> {
        Self::ALL.get(usize::from(number).checked_sub(1)?).copied()
    }

    /// The paper's number (1-5).
    pub fn number(self) -> u8 {
        Self::ALL
            .iter()
            .position(|&o| o == self)
            .map_or(0, |i| i as u8 + 1)
    }

    /// A short description for the HUD and the help text.
    pub fn label(self) -> &'static str {
        match self {
            Self::CardinalButtons => "1: 8 buttons, cardinal DoFs",
            Self::CardinalPairs => "2: 4 buttons, cardinal pairs, idle switch",
            Self::Gamepad => "3: gamepad, 4 DoFs continuous",
            Self::AdaptiveButtons => "4: adaptive DoFs on buttons",
            Self::AdaptiveStick => "5: adaptive DoFs on a stick",
        }
    }

    /// Whether the DoFs come from the DoF source (options 4 and 5).
    pub fn is_adaptive(self) -> bool {
        matches!(self, Self::AdaptiveButtons | Self::AdaptiveStick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for option in ControlOption::ALL {
            assert_eq!(ControlOption::from_number(option.number()), Some(option));
        }
        assert_eq!(ControlOption::from_number(0), None);
        assert_eq!(ControlOption::from_number(6), None);
    }
}
