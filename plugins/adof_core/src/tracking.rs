//! Sign rules and permutation tracking that keep DoFs stable across updates.
//!
//! Keeping DoFs stable across updates: the two sign rules of the original and tracking a
//! DoF by the best-matching permutation (either sign).

use nalgebra::{DVector, DVectorView};
use serde::{Deserialize, Serialize};

use crate::CompleteDofSet;

/// How each new DoF is oriented (an eigenvector's sign is arbitrary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignRule {
    /// Flip so the largest-magnitude component is positive (the original's default).
    #[default]
    #[serde(alias = "LargestComponentPositive")]
    LargestComponentPositive,
    /// Flip so the DoF points the same way as the previous DoF at the same index
    /// (falls back to the first rule where there is no previous set of the same size).
    #[serde(alias = "MatchPrevious")]
    MatchPrevious,
}

/// Orients every DoF of `set` by `rule`.
pub fn apply_sign_rule(
    set: CompleteDofSet,
    rule: SignRule,
    previous: Option<&CompleteDofSet>,
) -> CompleteDofSet {
    let n = set.dim();
    let previous = previous.filter(|p| p.dim() == n);
    let signs: Vec<f64> = (0..n)
        .map(|i| {
            let dof = set.matrix().column(i);
            match (rule, previous) {
                (SignRule::MatchPrevious, Some(previous)) => {
                    if dof.dot(&previous.matrix().column(i)) < 0.0 {
                        -1.0
                    } else {
                        1.0
                    }
                }
                _ => largest_component_sign(dof),
            }
        })
        .collect();
    let order: Vec<usize> = (0..n).collect();
    set.permuted(&order, &signs)
}

fn largest_component_sign(dof: DVectorView<'_, f64>) -> f64 {
    let mut largest = 0.0_f64;
    for &value in dof.iter() {
        if value.abs() > largest.abs() {
            largest = value;
        }
    }
    if largest < 0.0 { -1.0 } else { 1.0 }
}

/// Distance between two DoFs up to sign: min(|a - b|, |a + b|).
fn signless_distance(a: DVectorView<'_, f64>, b: DVectorView<'_, f64>) -> f64 {
    let difference: DVector<f64> = a - b;
    let sum: DVector<f64> = a + b;
    difference.norm().min(sum.norm())
}

/// The permutation p that minimises the summed signless distance between previous DoF i
/// and new DoF p\[i\] (exact, by dynamic programming over subsets: O(n^2 2^n), instant for
/// the n <= 8 of real arms). Returns `None` when the sizes differ or n > 20.
pub fn best_matching_permutation(
    previous: &CompleteDofSet,
    new: &CompleteDofSet,
) -> Option<Vec<usize>> {
    let n = previous.dim();
    if new.dim() != n || n > 20 {
        return None;
    }
    let cost =
        |i: usize, j: usize| signless_distance(previous.matrix().column(i), new.matrix().column(j));
    // best[mask]: least cost of matching previous DoFs 0..popcount(mask) to the new DoFs in mask.
    let states = 1usize << n;
    let mut best = vec![f64::INFINITY; states];
    let mut choice = vec![usize::MAX; states];
    best[0] = 0.0;
    for mask in 0..states {
        if !best[mask].is_finite() {
            continue;
        }
        let i = mask.count_ones() as usize;
        if i == n {
            continue;
        }
        for j in (0..n).filter(|j| mask & (1 << j) == 0) {
            let next = mask | (1 << j);
            let total = best[mask] + cost(i, j);
            if total < best[next] {
                best[next] = total;
                choice[next] = j;
            }
        }
    }
    let mut permutation = vec![0; n];
    let mut mask = states - 1;
    for i in (0..n).rev() {
        let j = choice[mask];
        permutation[i] = j;
        mask &= !(1 << j);
    }
    Some(permutation)
}

/// Reorders `new` so each DoF follows the previous DoF it best matches (either sign) and
/// points the same way, so a user holding a button keeps the same motion. Sizes that
/// differ return `new` unchanged.
pub fn track_dofs(previous: &CompleteDofSet, new: &CompleteDofSet) -> CompleteDofSet {
    let Some(order) = best_matching_permutation(previous, new) else {
        return new.clone();
    };
    let signs: Vec<f64> = order
        .iter()
        .enumerate()
        .map(|(i, &j)| {
            if previous.matrix().column(i).dot(&new.matrix().column(j)) < 0.0 {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    new.permuted(&order, &signs)
}
