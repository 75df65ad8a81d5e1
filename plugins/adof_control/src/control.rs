//! One robot's DoF control state and the components the host writes.
//!
//! [`DofControl`]: one robot's control state, generic in its n DoFs and the device's m
//! inputs, with the components the host writes ([`DofInput`], [`ProposedDofs`]).

use adof_core::{
    CompleteDofSet, DVector, DimensionError, DofMap, DofSelector, ModeSet, SelectorConfig,
};
use bevy::prelude::*;

/// The device's values this step: one per input DoF (missing values count as zero, extra
/// ones are ignored), and the two mode requests.
#[derive(Component, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct DofInput {
    /// The m input values in [-1, 1].
    pub axes: Vec<f32>,
    /// Go to the next mode (cardinal) or the next DoFs of the set (adaptive).
    pub next: bool,
    /// Go back to the first mode or DoFs.
    pub first: bool,
}

/// A complete DoF set for an adaptive [`DofControl`] to take in at the next step (a
/// source, a model, an oracle writes it; the plugin empties it).
#[derive(Component, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, Clone)]
pub struct ProposedDofs(pub Option<CompleteDofSet>);

/// How the inputs reach the robot's DoFs.
#[derive(Debug, Clone, PartialEq)]
enum Scheme {
    /// Cardinal modes, switched by the user.
    Modes {
        /// The modes (at least one).
        modes: ModeSet,
        /// The one in use.
        index: usize,
        /// Mode switches so far.
        switches: u64,
        /// Seconds with zero input, and with input.
        idle_s: f64,
        active_s: f64,
    },
    /// The DoF state machine over a complete set.
    StateMachine {
        selector: Box<DofSelector>,
        /// Whether proposed sets are taken in (adaptive control) or ignored (a fixed set,
        /// as the original's standard control ran the machine over the cardinal pairs).
        adaptive: bool,
    },
}

/// One robot's DoF control: cardinal mode switching or adaptive DoFs, n robot DoFs, m
/// inputs. Zero input always gives zero motion.
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
#[require(DofInput, ProposedDofs)]
pub struct DofControl {
    scheme: Scheme,
}

impl DofControl {
    /// Cardinal mode switching over `modes` (e.g. the Kinova Jaco's three joystick modes,
    /// `adof_core::cardinal::kinova_jaco_modes`); an error when there are none.
    pub fn modes(modes: ModeSet) -> Result<Self, DimensionError> {
        if modes.is_empty() {
            return Err(DimensionError {
                what: "cardinal modes",
                expected: 1,
                actual: 0,
            });
        }
        Ok(Self {
            scheme: Scheme::Modes {
                modes,
                index: 0,
                switches: 0,
                idle_s: 0.0,
                active_s: 0.0,
            },
        })
    }

    /// Adaptive control: the inputs drive `config.input_dofs` DoFs of `set` (the first at
    /// start), with idle switching, next/first and the update policy of `config`; proposed
    /// sets replace `set`.
    pub fn adaptive(set: CompleteDofSet, config: SelectorConfig) -> Self {
        Self::state_machine(set, config, true)
    }

    /// The same DoF state machine over a set that proposals do not change (the original's
    /// standard control: its cardinal pairs with idle switching and next/first).
    pub fn fixed(set: CompleteDofSet, config: SelectorConfig) -> Self {
        Self::state_machine(set, config, false)
    }

    fn state_machine(set: CompleteDofSet, config: SelectorConfig, adaptive: bool) -> Self {
        Self {
            scheme: Scheme::StateMachine {
                selector: Box::new(DofSelector::new(set, config)),
                adaptive,
            },
        }
    }

    /// The robot's DoFs n.
    pub fn robot_dofs(&self) -> usize {
        match &self.scheme {
            Scheme::Modes { modes, .. } => modes.iter().next().map_or(0, DofMap::robot_dofs),
            Scheme::StateMachine { selector, .. } => selector.dof_set().dim(),
        }
    }

    /// The device's inputs m.
    pub fn input_dofs(&self) -> usize {
        match &self.scheme {
            Scheme::Modes { modes, .. } => modes.iter().next().map_or(0, DofMap::input_dofs),
            Scheme::StateMachine { selector, .. } => selector.config().input_dofs,
        }
    }

    /// The DoFs the inputs drive now, n x m.
    pub fn offered(&self) -> DofMap {
        match &self.scheme {
            Scheme::Modes { modes, index, .. } => modes
                .get(*index)
                .cloned()
                .unwrap_or_else(|| DofMap::zeros(self.robot_dofs(), self.input_dofs())),
            Scheme::StateMachine { selector, .. } => selector.map(),
        }
    }

    /// Whether the DoFs come from proposed sets (adaptive control) rather than modes or
    /// a fixed set.
    pub fn is_adaptive(&self) -> bool {
        matches!(self.scheme, Scheme::StateMachine { adaptive: true, .. })
    }

    /// The DoF state machine (chosen DoFs, idle timer, pending set), unless the control
    /// switches cardinal modes.
    pub fn selector(&self) -> Option<&DofSelector> {
        match &self.scheme {
            Scheme::Modes { .. } => None,
            Scheme::StateMachine { selector, .. } => Some(selector),
        }
    }

    /// The cardinal mode in use (0 for the DoF state machine).
    pub fn mode(&self) -> usize {
        match &self.scheme {
            Scheme::Modes { index, .. } => *index,
            Scheme::StateMachine { .. } => 0,
        }
    }

    /// Mode (or DoF) switches so far, requested or after idle time.
    pub fn mode_switches(&self) -> u64 {
        match &self.scheme {
            Scheme::Modes { switches, .. } => *switches,
            Scheme::StateMachine { selector, .. } => selector.mode_switches(),
        }
    }

    /// Seconds spent with zero input, and seconds in all.
    pub fn idle_and_total_s(&self) -> (f64, f64) {
        match &self.scheme {
            Scheme::Modes {
                idle_s, active_s, ..
            } => (*idle_s, idle_s + active_s),
            Scheme::StateMachine { selector, .. } => selector.idle_and_total_s(),
        }
    }

    /// Whether a set proposed now is used at a step with inputs `u`: only by adaptive
    /// control, and under its update policy (by default only at zero input).
    pub fn takes_new_set_at(&self, u: &[f64]) -> bool {
        match &self.scheme {
            Scheme::StateMachine {
                selector,
                adaptive: true,
            } => selector.takes_new_set_at(u),
            _ => false,
        }
    }

    /// Takes a new complete set in (adaptive control; modes and fixed sets keep theirs).
    /// An error when it has another number of DoFs than the robot.
    pub fn propose(&mut self, set: CompleteDofSet) -> Result<(), DimensionError> {
        let robot_dofs = self.robot_dofs();
        if set.dim() != robot_dofs {
            return Err(DimensionError {
                what: "proposed DoF set",
                expected: robot_dofs,
                actual: set.dim(),
            });
        }
        if let Scheme::StateMachine {
            selector,
            adaptive: true,
        } = &mut self.scheme
        {
            selector.propose(set);
        }
        Ok(())
    }

    /// The robot command v = D u for `input` over a step of `dt_s` seconds (n values;
    /// exactly zero when every input is zero).
    pub fn step(&mut self, input: &DofInput, dt_s: f64) -> DVector<f64> {
        let (robot_dofs, input_dofs) = (self.robot_dofs(), self.input_dofs());
        let u: Vec<f64> = (0..input_dofs)
            .map(|i| input.axes.get(i).map_or(0.0, |&v| f64::from(v)))
            .collect();
        match &mut self.scheme {
            Scheme::Modes {
                modes,
                index,
                switches,
                idle_s,
                active_s,
            } => {
                let requested = if input.first {
                    0
                } else if input.next {
                    modes.next_index(*index)
                } else {
                    *index
                };
                if requested != *index {
                    *index = requested;
                    *switches += 1;
                }
                if u.iter().all(|&v| v == 0.0) {
                    *idle_s += dt_s;
                    return DVector::zeros(robot_dofs);
                }
                *active_s += dt_s;
                modes
                    .get(*index)
                    .and_then(|map| map.apply(&u).ok())
                    .unwrap_or_else(|| DVector::zeros(robot_dofs))
            }
            Scheme::StateMachine { selector, .. } => {
                if input.next {
                    selector.next();
                }
                if input.first {
                    selector.first();
                }
                selector.step(&u, dt_s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use adof_core::cardinal::kinova_jaco_modes;
    use adof_core::{Covariance, SignRule};

    fn adaptive_jaco() -> DofControl {
        DofControl::adaptive(
            CompleteDofSet::identity(7),
            SelectorConfig {
                input_dofs: 3,
                ..Default::default()
            },
        )
    }

    #[test]
    fn zero_input_is_zero_motion_and_an_input_moves_along_the_offered_dof() {
        for mut control in [
            DofControl::modes(kinova_jaco_modes()).unwrap(),
            adaptive_jaco(),
        ] {
            let still = control.step(&DofInput::default(), 0.1);
            assert_eq!(still, DVector::zeros(7));
            let input = DofInput {
                axes: vec![0.0, 0.5],
                ..Default::default()
            };
            let motion = control.step(&input, 0.1);
            assert_eq!(motion, control.offered().column(1).unwrap() * 0.5);
        }
    }

    #[test]
    fn a_proposal_of_another_size_is_refused_and_one_of_n_is_taken() {
        let mut control = adaptive_jaco();
        let error = control.propose(CompleteDofSet::identity(4)).unwrap_err();
        assert_eq!((error.expected, error.actual), (7, 4));
        let towards = DVector::from_vec(vec![1.0, 2.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        let set = Covariance::along(towards.as_slice(), 0.01)
            .unwrap()
            .dof_set(SignRule::default(), None);
        control.propose(set).unwrap();
        control.step(&DofInput::default(), 0.1);
        let first = control.offered().column(0).unwrap();
        assert!((first.dot(&towards.normalize()).abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_fixed_set_ignores_proposals_and_reports_no_use_for_them() {
        let config = SelectorConfig {
            input_dofs: 3,
            ..Default::default()
        };
        let mut control = DofControl::fixed(CompleteDofSet::identity(7), config);
        let before = control.offered();
        let towards = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, -1.0];
        let set = Covariance::along(&towards, 0.01)
            .unwrap()
            .dof_set(SignRule::default(), None);
        assert!(!control.takes_new_set_at(&[0.0; 3]));
        control.propose(set.clone()).unwrap();
        control.step(&DofInput::default(), 0.1);
        assert_eq!(control.offered(), before);
        assert!(!control.is_adaptive());
        let mut adaptive = DofControl::adaptive(CompleteDofSet::identity(7), config);
        assert!(adaptive.takes_new_set_at(&[0.0; 3]));
        assert!(!adaptive.takes_new_set_at(&[1.0, 0.0, 0.0]));
        adaptive.propose(set).unwrap();
        adaptive.step(&DofInput::default(), 0.1);
        assert_ne!(adaptive.offered(), before);
    }

    #[test]
    fn idle_and_active_time_add_up_in_every_scheme() {
        let config = SelectorConfig {
            input_dofs: 3,
            ..Default::default()
        };
        for mut control in [
            DofControl::modes(kinova_jaco_modes()).unwrap(),
            DofControl::fixed(CompleteDofSet::identity(7), config),
        ] {
            let pressed = DofInput {
                axes: vec![1.0],
                ..Default::default()
            };
            control.step(&DofInput::default(), 0.25);
            control.step(&pressed, 0.5);
            assert_eq!(control.idle_and_total_s(), (0.25, 0.75));
        }
    }
}
