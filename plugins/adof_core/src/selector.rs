//! The mode state machine: which DoFs the inputs drive, and when new ones apply.
//!
//! The DoF state machine of the original's adaptive control (and of its standard control,
//! which ran the same machine over the cardinal pairs): which DoFs of the complete set
//! the m inputs drive, idle switching, next/first, and how new DoFs are taken in.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::{CompleteDofSet, DofMap, SignRule, apply_sign_rule, track_dofs};

/// How a new complete DoF set from the source replaces the current one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpdatePolicy {
    /// Keep the DoFs frozen while any input is non-zero; apply the newest set at zero
    /// input (the original's default and the study's setting).
    #[default]
    #[serde(alias = "ApplyAtZeroInput")]
    ApplyAtZeroInput,
    /// Apply at once, reordered so each chosen index keeps following the DoF it best
    /// matches (either sign).
    #[serde(alias = "TrackPermutation")]
    TrackPermutation,
    /// Apply at once at the same indices.
    #[serde(alias = "KeepIndex")]
    KeepIndex,
    /// AdaptiX's threshold policy: as [`Self::ApplyAtZeroInput`], and during input too
    /// when a chosen DoF of the new set, matched as [`Self::TrackPermutation`] matches it,
    /// lies more than [`UPDATE_THRESHOLD_DEG`] from the current one (the next zero-input
    /// step then brings the set in its own order).
    #[serde(alias = "Threshold")]
    Threshold,
}

/// The angle past which [`UpdatePolicy::Threshold`] takes a new set during input.
pub const UPDATE_THRESHOLD_DEG: f64 = 30.0;

impl UpdatePolicy {
    /// The policies' names as the command line takes them, in declaration order.
    pub const NAMES: [&'static str; 4] = [
        "at-zero-input",
        "track-permutation",
        "keep-index",
        "threshold",
    ];

    /// The policy by its command-line name (one of [`UpdatePolicy::NAMES`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "at-zero-input" => Some(Self::ApplyAtZeroInput),
            "track-permutation" => Some(Self::TrackPermutation),
            "keep-index" => Some(Self::KeepIndex),
            "threshold" => Some(Self::Threshold),
            _ => None,
        }
    }

    /// The policy's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::ApplyAtZeroInput => Self::NAMES[0],
            Self::TrackPermutation => Self::NAMES[1],
            Self::KeepIndex => Self::NAMES[2],
            Self::Threshold => Self::NAMES[3],
        }
    }
}

/// Settings of a [`DofSelector`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SelectorConfig {
    /// Number of input DoFs m (1 or 2 buttons pairs in the study).
    pub input_dofs: usize,
    /// Seconds without input before the chosen DoFs advance; `None` disables the switch.
    pub idle_switch_s: Option<f64>,
    /// How new DoF sets are taken in.
    pub policy: UpdatePolicy,
    /// How new DoFs are oriented.
    pub sign_rule: SignRule,
}

impl Default for SelectorConfig {
    fn default() -> Self {
        Self {
            input_dofs: 2,
            idle_switch_s: Some(5.0),
            policy: UpdatePolicy::default(),
            sign_rule: SignRule::default(),
        }
    }
}

/// Chooses which m DoFs of the current complete set the inputs drive.
///
/// - The chosen indices start at (0, .., m-1).
/// - After `idle_switch_s` without input each chosen index advances to the next index not
///   already chosen, cycling through all n: (0, 1) -> (2, 3) -> (0, 1). Any input restarts
///   the timer. The first idle switch after input returns to the first DoFs instead, unless
///   they are already chosen (then it advances as usual).
/// - [`DofSelector::next`] advances at once, [`DofSelector::first`] returns at once.
/// - Zero input always gives exactly zero motion.
#[derive(Debug, Clone, PartialEq)]
pub struct DofSelector {
    config: SelectorConfig,
    set: CompleteDofSet,
    pending: Option<CompleteDofSet>,
    chosen: Vec<usize>,
    idle_s: f64,
    input_since_switch: bool,
    mode_switches: u64,
    idle_total_s: f64,
    active_total_s: f64,
}

impl DofSelector {
    /// A selector over `set` starting at the first DoFs. `input_dofs` is clamped to 1..=n.
    pub fn new(set: CompleteDofSet, config: SelectorConfig) -> Self {
        let mut config = config;
        config.input_dofs = config.input_dofs.clamp(1, set.dim().max(1));
        Self {
            chosen: (0..config.input_dofs).collect(),
            config,
            set,
            pending: None,
            idle_s: 0.0,
            input_since_switch: false,
            mode_switches: 0,
            idle_total_s: 0.0,
            active_total_s: 0.0,
        }
    }

    /// The settings in force.
    pub fn config(&self) -> &SelectorConfig {
        &self.config
    }

    /// The current complete DoF set.
    pub fn dof_set(&self) -> &CompleteDofSet {
        &self.set
    }

    /// The indices of the DoFs the inputs drive, input axis order.
    pub fn chosen(&self) -> &[usize] {
        &self.chosen
    }

    /// The map D of the chosen DoFs (n x m).
    pub fn map(&self) -> DofMap {
        let chosen: Vec<Option<usize>> = self.chosen.iter().copied().map(Some).collect();
        self.set.map_for(&chosen)
    }

    /// Idle switches, next and first presses that changed the chosen DoFs.
    pub fn mode_switches(&self) -> u64 {
        self.mode_switches
    }

    /// Seconds spent with zero input, and seconds in all.
    pub fn idle_and_total_s(&self) -> (f64, f64) {
        (self.idle_total_s, self.idle_total_s + self.active_total_s)
    }

    /// Seconds until the next idle switch, if one is due.
    pub fn time_to_switch_s(&self) -> Option<f64> {
        self.config
            .idle_switch_s
            .map(|limit| (limit - self.idle_s).max(0.0))
    }

    /// Whether a proposed set waits for zero input.
    pub fn has_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Offers a new complete set (from a model, say). Sets of another size are ignored.
    /// Under [`UpdatePolicy::ApplyAtZeroInput`] it waits for the next zero-input step.
    pub fn propose(&mut self, new: CompleteDofSet) {
        if new.dim() != self.set.dim() {
            return;
        }
        let oriented = apply_sign_rule(new, self.config.sign_rule, Some(&self.set));
        match self.config.policy {
            UpdatePolicy::ApplyAtZeroInput => self.pending = Some(oriented),
            UpdatePolicy::TrackPermutation => self.set = track_dofs(&self.set, &oriented),
            UpdatePolicy::KeepIndex => self.set = oriented,
            UpdatePolicy::Threshold => {
                let tracked = track_dofs(&self.set, &oriented);
                if self.largest_turn_deg(&tracked) > UPDATE_THRESHOLD_DEG {
                    self.set = tracked;
                }
                self.pending = Some(oriented);
            }
        }
    }

    /// The largest angle in degrees between a chosen DoF and the same index of `new`
    /// (either sign).
    fn largest_turn_deg(&self, new: &CompleteDofSet) -> f64 {
        self.chosen
            .iter()
            .map(|&i| {
                let (a, b) = (self.set.matrix().column(i), new.matrix().column(i));
                let cos = a.dot(&b).abs() / (a.norm() * b.norm()).max(1e-12);
                cos.clamp(0.0, 1.0).acos().to_degrees()
            })
            .fold(0.0, f64::max)
    }

    /// Advances the chosen DoFs now (the E key).
    pub fn next(&mut self) {
        let next = advance(&self.chosen, self.set.dim());
        if next == self.chosen {
            self.idle_s = 0.0;
        } else {
            self.chosen = next;
            self.after_switch();
        }
    }

    /// Returns to the first DoFs now (the Q key); no switch is counted if already there.
    pub fn first(&mut self) {
        if self.is_first() {
            self.idle_s = 0.0;
        } else {
            self.chosen = (0..self.config.input_dofs).collect();
            self.after_switch();
        }
    }

    fn is_first(&self) -> bool {
        self.chosen.iter().copied().eq(0..self.config.input_dofs)
    }

    fn after_switch(&mut self) {
        self.mode_switches += 1;
        self.idle_s = 0.0;
        self.input_since_switch = false;
    }

    /// The m input values a step reads from `u`: missing and non-finite ones count as
    /// zero, extra ones are ignored.
    fn read_input(&self, u: &[f64]) -> impl Iterator<Item = f64> {
        (0..self.config.input_dofs)
            .map(|i| u.get(i).copied().filter(|v| v.is_finite()).unwrap_or(0.0))
    }

    /// Whether a set proposed now would be taken in by a step with input `u`: at once
    /// under [`UpdatePolicy::TrackPermutation`], [`UpdatePolicy::KeepIndex`] and
    /// [`UpdatePolicy::Threshold`] (where it may be), only at zero input under
    /// [`UpdatePolicy::ApplyAtZeroInput`] (else a later set replaces it before it is used).
    pub fn takes_new_set_at(&self, u: &[f64]) -> bool {
        self.config.policy != UpdatePolicy::ApplyAtZeroInput || self.read_input(u).all(|v| v == 0.0)
    }

    /// One time step of `dt_s` seconds with input `u` (m values; missing ones count as
    /// zero, extra ones are ignored): returns the motion v = D u (n values).
    pub fn step(&mut self, u: &[f64], dt_s: f64) -> DVector<f64> {
        let input: Vec<f64> = self.read_input(u).collect();
        let zero_input = input.iter().all(|&v| v == 0.0);
        if zero_input {
            if let Some(pending) = self.pending.take() {
                self.set = pending;
            }
            self.idle_s += dt_s;
            self.idle_total_s += dt_s;
            if let Some(limit) = self.config.idle_switch_s
                && self.idle_s >= limit
            {
                if self.input_since_switch && !self.is_first() {
                    self.first();
                } else {
                    self.next();
                }
            }
            return DVector::zeros(self.set.dim());
        }
        self.idle_s = 0.0;
        self.input_since_switch = true;
        self.active_total_s += dt_s;
        self.map()
            .apply(&input)
            .unwrap_or_else(|_| DVector::zeros(self.set.dim()))
    }
}

/// Each chosen index moves to the next index (mod n) that is neither chosen now nor
/// already taken by an earlier axis.
fn advance(chosen: &[usize], n: usize) -> Vec<usize> {
    if chosen.len() >= n {
        return chosen.to_vec();
    }
    let mut next: Vec<usize> = Vec::with_capacity(chosen.len());
    for &index in chosen {
        let mut candidate = (index + 1) % n;
        for _ in 0..n {
            if !chosen.contains(&candidate) && !next.contains(&candidate) {
                break;
            }
            candidate = (candidate + 1) % n;
        }
        next.push(candidate);
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_cycles_through_all_dofs() {
        assert_eq!(advance(&[0, 1], 4), [2, 3]);
        assert_eq!(advance(&[2, 3], 4), [0, 1]);
        assert_eq!(advance(&[3], 4), [0]);
        assert_eq!(advance(&[0, 1, 2], 7), [3, 4, 5]);
        assert_eq!(advance(&[0, 1, 2, 3], 4), [0, 1, 2, 3]);
    }

    #[test]
    fn each_update_policy_is_found_by_its_name() {
        for policy in [
            UpdatePolicy::ApplyAtZeroInput,
            UpdatePolicy::TrackPermutation,
            UpdatePolicy::KeepIndex,
            UpdatePolicy::Threshold,
        ] {
            assert_eq!(UpdatePolicy::from_name(policy.name()), Some(policy));
        }
        assert_eq!(UpdatePolicy::from_name("at zero input"), None);
    }

    /// The cardinal set with DoFs 0 and 1 turned by `degrees` in their plane.
    fn turned(degrees: f64) -> CompleteDofSet {
        let (sin, cos) = degrees.to_radians().sin_cos();
        let mut m = nalgebra::DMatrix::identity(4, 4);
        m[(0, 0)] = cos;
        m[(1, 0)] = sin;
        m[(0, 1)] = -sin;
        m[(1, 1)] = cos;
        CompleteDofSet::from_columns(m, nalgebra::DVector::from_vec(vec![4.0, 3.0, 2.0, 1.0]))
            .unwrap()
    }

    #[test]
    fn the_threshold_policy_takes_a_set_during_input_only_past_its_angle() {
        let config = SelectorConfig {
            policy: UpdatePolicy::Threshold,
            sign_rule: SignRule::MatchPrevious,
            ..SelectorConfig::default()
        };
        let mut selector = DofSelector::new(turned(0.0), config);
        let pressing = [1.0, 0.0];
        selector.step(&pressing, 0.1);
        // A small turn waits for zero input.
        selector.propose(turned(UPDATE_THRESHOLD_DEG - 10.0));
        let motion = selector.step(&pressing, 0.1);
        assert!((motion[0] - 1.0).abs() < 1e-12 && motion[1].abs() < 1e-12);
        selector.step(&[0.0, 0.0], 0.1);
        assert!((selector.dof_set().matrix()[(1, 0)] - 20f64.to_radians().sin()).abs() < 1e-9);
        // A large one is taken while pressing.
        selector.step(&pressing, 0.1);
        selector.propose(turned(UPDATE_THRESHOLD_DEG + 30.0));
        let motion = selector.step(&pressing, 0.1);
        assert!(
            (motion[1] - 60f64.to_radians().sin()).abs() < 1e-9,
            "{motion}"
        );
        assert!(selector.takes_new_set_at(&pressing));
    }
}
