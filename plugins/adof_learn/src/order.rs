//! How often a model's first two DoFs swap places between consecutive frames.
//!
//! People in the paper's study complained that the first and second DoF swapped. Over
//! the consecutive frames of recorded runs, a *flip* is a frame whose first DoF lies
//! nearer the previous frame's second DoF than its first (either sign). The same runs under
//! `track-permutation` (each index follows the DoF it best matches, so the order never
//! flips) give the C1 that such tracking leaves: the label's share along the DoF then
//! offered first.

use adof_core::{CompleteDofSet, DVector, SignRule, track_dofs};
use adof_data::reference_data::ReferenceRow;
use serde::{Deserialize, Serialize};

use crate::error::ScoreError;
use crate::inference::TrainedModel;
use crate::scoring::SCORE_WEIGHTING;

/// The order stability of a model's DoFs over recorded runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct OrderFlips {
    /// Consecutive frame pairs compared.
    pub pairs: usize,
    /// Share of those pairs whose first DoF swapped with the second.
    pub rate: f64,
    /// Labelled frames scored for [`Self::tracked_c1`].
    pub rows: usize,
    /// Mean share of each labelled frame's label along the first DoF offered under
    /// `track-permutation`, from each run's first frame on.
    pub tracked_c1: f64,
}

/// Whether `next`'s first DoF lies nearer `previous`'s second DoF than its first.
pub fn swapped(previous: &CompleteDofSet, next: &CompleteDofSet) -> bool {
    let (Some(first), Some(old_first), Some(old_second)) =
        (next.dof(0), previous.dof(0), previous.dof(1))
    else {
        return false;
    };
    first.dot(&old_second).abs() > first.dot(&old_first).abs()
}

/// The order flips of `model` over `runs` (each the consecutive frames of one run), in
/// the scores' label space ([`SCORE_WEIGHTING`], as C1 is given).
pub fn order_flips(
    model: &TrainedModel,
    runs: &[&[ReferenceRow]],
) -> Result<OrderFlips, ScoreError> {
    let weighting = model.spec().weighting;
    let (mut pairs, mut flips, mut rows, mut tracked_c1) = (0usize, 0usize, 0usize, 0.0);
    for run in runs {
        let mut previous: Option<(CompleteDofSet, CompleteDofSet)> = None;
        for (row, covariance) in run.iter().zip(model.covariances(run)?) {
            let covariance = weighting.convert(&covariance, &SCORE_WEIGHTING)?;
            let set = covariance.dof_set(SignRule::default(), None);
            let tracked = match &previous {
                Some((last, last_tracked)) => {
                    pairs += 1;
                    flips += usize::from(swapped(last, &set));
                    track_dofs(last_tracked, &set)
                }
                None => set.clone(),
            };
            if let (Some(label), Some(first)) = (SCORE_WEIGHTING.label(row.command), tracked.dof(0))
            {
                rows += 1;
                tracked_c1 += first.dot(&DVector::from_row_slice(&label)).powi(2);
            }
            previous = Some((set, tracked));
        }
    }
    Ok(OrderFlips {
        pairs,
        rate: flips as f64 / pairs.max(1) as f64,
        rows,
        tracked_c1: tracked_c1 / rows.max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use adof_core::DMatrix;

    fn set(columns: &[[f64; 4]]) -> CompleteDofSet {
        let flat: Vec<f64> = columns.iter().flatten().copied().collect();
        let weights = DVector::from_fn(4, |i, _| 4.0 - i as f64);
        CompleteDofSet::from_columns(DMatrix::from_column_slice(4, 4, &flat), weights).unwrap()
    }

    #[test]
    fn a_swap_of_the_first_two_counts_and_a_sign_change_does_not() {
        let e = |i: usize| std::array::from_fn::<f64, 4, _>(|j| f64::from(u8::from(i == j)));
        let cardinal = set(&[e(0), e(1), e(2), e(3)]);
        let swapped_pair = set(&[e(1), e(0), e(2), e(3)]);
        let negated = set(&[e(0).map(|v| -v), e(1), e(2), e(3)]);
        let third_first = set(&[e(2), e(1), e(0), e(3)]);
        assert!(swapped(&cardinal, &swapped_pair));
        assert!(!swapped(&cardinal, &negated));
        assert!(!swapped(&cardinal, &cardinal));
        // A new first DoF that matches neither old one is no swap of the two.
        assert!(!swapped(&cardinal, &third_first));
    }
}
