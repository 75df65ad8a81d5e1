//! How a simulated person behaves: timing, noise, policy gains and hands.
//!
//! [`UserProfile`]: the reaction time, decision interval, noise and tap period of a
//! simulated person, the task policy's gains, whether the hands read the arrows, the
//! weight of a recorded person's path, and how the hands shape each command; the presets
//! (`expert`, `novice`, `arrow-expert`, `arrow-novice`) and the people users.

use serde::{Deserialize, Serialize};

use crate::hands::{Hands, PEOPLE_DEAD_ZONE};
use crate::policy_config::{LOOP_GAIN, PolicyConfig};

/// How a simulated person behaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UserProfile {
    /// The preset's name.
    pub name: String,
    /// Time from seeing to acting, s.
    pub reaction_s: f64,
    /// Time between decisions, s (the input is held in between).
    pub decision_interval_s: f64,
    /// Uniform noise added to each component of the intention.
    pub noise: f32,
    /// Period of button taps for less than full speed, s (see [`crate::device::Tapping`]).
    pub tap_period_s: f64,
    /// The task policy's gains.
    pub policy: PolicyConfig,
    /// Whether the hands read the arrows (the input whose previewed pose makes the most
    /// progress) rather than follow the one planned direction.
    #[serde(default)]
    pub reads_arrows: bool,
    /// For a user following a person's run ([`crate::SimulatedUser::following`]): how much a
    /// pixel of deviation from the person's path costs against a pixel of the task's
    /// cost-to-go (lambda). 0 takes only the person's box order and key poses; a large
    /// weight follows the person's path through the device.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub path_weight: f32,
    /// How the hands shape each command: dead zone, single axes, pauses (as intended
    /// for the presets).
    #[serde(default, skip_serializing_if = "Hands::is_as_intended")]
    pub hands: Hands,
}

fn is_zero(value: &f32) -> bool {
    *value == 0.0
}

/// The path weight (lambda) of the primary people user, fixed before any run of options
/// 2, 4 and 5: 0, the time-optimal user towards the person's goals (box order, grasp and
/// release poses), as Herlant et al.'s model of mode switching is.
pub const PRIMARY_PATH_WEIGHT: f32 = 0.0;

impl UserProfile {
    /// A practised user: quick, steady.
    pub fn expert() -> Self {
        Self {
            name: "expert".into(),
            reaction_s: 0.2,
            decision_interval_s: 0.1,
            noise: 0.05,
            tap_period_s: 0.2,
            policy: PolicyConfig::default(),
            reads_arrows: false,
            path_weight: 0.0,
            hands: Hands::default(),
        }
        .with_gains_for_its_delay()
    }

    /// A new user: slower and noisier.
    pub fn novice() -> Self {
        Self {
            name: "novice".into(),
            reaction_s: 0.5,
            decision_interval_s: 0.3,
            noise: 0.2,
            tap_period_s: 0.4,
            policy: PolicyConfig::default(),
            reads_arrows: false,
            path_weight: 0.0,
            hands: Hands::default(),
        }
        .with_gains_for_its_delay()
    }

    /// The time from seeing to acting on average: the reaction time plus half the
    /// decision interval.
    pub fn delay_s(&self) -> f64 {
        self.reaction_s + self.decision_interval_s / 2.0
    }

    /// How long a person takes to close in on a target near by: the delay over the loop
    /// gain that keeps a delayed loop from overshooting ([`PolicyConfig::for_delay`]).
    pub fn settle_s(&self) -> f32 {
        self.delay_s() as f32 / LOOP_GAIN
    }

    /// This profile with the policy's gains set for its delay ([`PolicyConfig::for_delay`]).
    pub fn with_gains_for_its_delay(self) -> Self {
        Self {
            policy: PolicyConfig::for_delay(self.delay_s()),
            ..self
        }
    }

    /// This profile's person reading the arrows, named `arrow-<name>`, with the
    /// attention to the boxes that goes with it ([`PolicyConfig::attentive`]).
    pub fn reading_arrows(self) -> Self {
        Self {
            name: format!("arrow-{}", self.name),
            reads_arrows: true,
            policy: PolicyConfig {
                attentive: true,
                ..self.policy
            },
            ..self
        }
    }

    /// A user who follows a person's run ([`crate::SimulatedUser::following`]) with path weight
    /// `path_weight` (lambda): an `arrow-expert`'s limits and arrow reading, the task's
    /// cost-to-go plus lambda times the deviation from the person's path, and, like the
    /// people recorded, no command below a dead zone of 0.1 (other [`Hands`]:
    /// [`UserProfile::with_hands`]). Named `people` at [`PRIMARY_PATH_WEIGHT`], else
    /// `people-l<lambda>`.
    pub fn person(path_weight: f32) -> Self {
        let arrow_expert = Self::expert().reading_arrows();
        let policy = PolicyConfig {
            straight_way_in: true,
            stays_on_the_line: true,
            ..arrow_expert.policy
        };
        let name = if path_weight == PRIMARY_PATH_WEIGHT {
            "people".to_string()
        } else {
            format!("people-l{path_weight}")
        };
        Self {
            name,
            path_weight,
            policy,
            hands: Hands {
                dead_zone: PEOPLE_DEAD_ZONE,
                ..Hands::default()
            },
            ..arrow_expert
        }
    }

    /// This profile with `hands`.
    pub fn with_hands(self, hands: Hands) -> Self {
        Self { hands, ..self }
    }

    /// This profile holding a box without squeezing it unless pulling it back or turning
    /// it ([`PolicyConfig::holds_without_squeezing`]), named with `-hold` after its name.
    pub fn holding_without_squeezing(self) -> Self {
        Self {
            name: format!("{}-hold", self.name),
            policy: PolicyConfig {
                holds_without_squeezing: true,
                ..self.policy
            },
            ..self
        }
    }

    /// This profile trying the person's way in again after it failed, up to
    /// [`crate::PERSONS_WAY_TRIES`] times ([`PolicyConfig::keeps_the_persons_way`]),
    /// named with `-keep` after its name.
    pub fn keeping_the_persons_way(self) -> Self {
        Self {
            name: format!("{}-keep", self.name),
            policy: PolicyConfig {
                keeps_the_persons_way: true,
                ..self.policy
            },
            ..self
        }
    }

    /// This profile turning as it moves in on the person's way
    /// ([`PolicyConfig::turns_on_the_way_in`]), named with `-turn` after its name.
    pub fn turning_on_the_way_in(self) -> Self {
        Self {
            name: format!("{}-turn", self.name),
            policy: PolicyConfig {
                turns_on_the_way_in: true,
                ..self.policy
            },
            ..self
        }
    }

    /// The preset names [`UserProfile::preset`] knows.
    pub const PRESETS: [&str; 4] = ["expert", "novice", "arrow-expert", "arrow-novice"];

    /// A preset by name, or an error that lists the presets.
    pub fn named(name: &str) -> Result<Self, UnknownUser> {
        Self::preset(name).ok_or_else(|| UnknownUser(name.to_string()))
    }

    /// A preset by name (one of [`UserProfile::PRESETS`]).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "expert" => Some(Self::expert()),
            "novice" => Some(Self::novice()),
            "arrow-expert" => Some(Self::expert().reading_arrows()),
            "arrow-novice" => Some(Self::novice().reading_arrows()),
            _ => None,
        }
    }
}

/// A user name that is none of [`UserProfile::PRESETS`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown user `{0}` (the presets: {presets})", presets = UserProfile::PRESETS.join(", "))]
pub struct UnknownUser(pub String);
