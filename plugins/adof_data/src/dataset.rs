//! Training labels from recorded sequences, their weighting and seeded splits.
//!
//! Training data from recorded sequences: labelled rows, every k-th row, a seeded split by
//! whole sequences, and the label weighting that turns a command into a unit label.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::reference_data::{ReferenceRow, Sequence};
use adof_core::Covariance;

/// Scales each cardinal command component before normalising it to a unit label.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LabelWeighting(pub [f64; 4]);

impl LabelWeighting {
    /// The original training's weighting: (1, 1, 50/70, 5000) for forward, sideways,
    /// rotation and grasp (the paper's figures are computed with it).
    pub const ORIGINAL: Self = Self([1.0, 1.0, 50.0 / 70.0, 5000.0]);
    /// No weighting: the unit command vector.
    pub const UNIT: Self = Self([1.0; 4]);

    /// The unit label of `command`, or `None` for a command without input.
    pub fn label(&self, command: [f64; 4]) -> Option<[f64; 4]> {
        let weighted: [f64; 4] = std::array::from_fn(|i| command[i] * self.0[i]);
        let norm = weighted.iter().map(|v| v * v).sum::<f64>().sqrt();
        (norm > 0.0 && norm.is_finite()).then(|| weighted.map(|v| v / norm))
    }

    /// `covariance` (a covariance of labels under `self`) as a covariance of labels under
    /// `target`: S' = T S T with T = diag(target / self), scaled back to the trace of S.
    /// Converting to [`LabelWeighting::UNIT`] gives the covariance in command space, whose
    /// eigenvectors are gripper commands. Fails only where a weight is zero or not finite.
    pub fn convert(
        &self,
        covariance: &Covariance,
        target: &LabelWeighting,
    ) -> Result<Covariance, adof_core::CovarianceError> {
        let scale = DVector::from_iterator(4, (0..4).map(|i| target.0[i] / self.0[i]));
        let transform = DMatrix::from_diagonal(&scale);
        let matrix = covariance.matrix();
        let converted = &transform * matrix * &transform;
        let factor = matrix.trace() / converted.trace();
        Covariance::new(converted * factor)
    }
}

/// The second moment of the unit labels of `rows` under `weighting` (the mean of their
/// outer products, + `eps * I`): the static covariance a model without input would learn.
/// `None` when no row carries a label.
pub fn label_covariance<'a>(
    rows: impl IntoIterator<Item = &'a ReferenceRow>,
    weighting: &LabelWeighting,
    eps: f64,
) -> Option<Covariance> {
    let labels: Vec<DVector<f64>> = rows
        .into_iter()
        .filter_map(|row| weighting.label(row.command))
        .map(|label| DVector::from_row_slice(&label))
        .collect();
    Covariance::from_vectors(&labels, eps).ok()
}

/// Which rows of the recorded sequences become examples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleOptions {
    /// Keep every k-th row of each sequence (the original: 10); 1 keeps all.
    pub step: usize,
    /// Drop rows without input (they carry no label; the original dropped them).
    pub drop_unlabelled: bool,
    /// Stick components of the command (forward, sideways, rotation) of a smaller
    /// magnitude read as 0 before labelling ([`ReferenceRow::with_dead_zone`]; 0: the
    /// commands as recorded).
    pub dead_zone: f64,
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            step: 1,
            drop_unlabelled: true,
            dead_zone: 0.0,
        }
    }
}

/// The rows of `sequence` chosen by `options`, in order.
pub fn sample_rows(sequence: &Sequence, options: SampleOptions) -> Vec<ReferenceRow> {
    sequence
        .rows
        .iter()
        .step_by(options.step.max(1))
        .map(|row| row.with_dead_zone(options.dead_zone))
        .filter(|row| !options.drop_unlabelled || row.is_labelled())
        .collect()
}

/// Splits items into (train, test) with `test_fraction` of them (rounded, at least one
/// when there are two or more) in the test part, chosen by a seeded shuffle: the same
/// seed gives the same split. Used with whole sequences or whole files.
pub fn split_by_seed<T>(items: Vec<T>, test_fraction: f64, seed: u64) -> (Vec<T>, Vec<T>) {
    let count = items.len();
    let fraction = test_fraction.clamp(0.0, 1.0);
    let mut tests = (count as f64 * fraction).round() as usize;
    if count >= 2 && fraction > 0.0 {
        tests = tests.clamp(1, count - 1);
    }
    let order = seeded_order(count, seed);
    partition(items, &order[..tests])
}

/// One part of a k-fold split: fold `index` (0-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fold {
    /// Which fold is held out, from 0.
    pub index: usize,
    /// Number of folds.
    pub count: usize,
}

/// Splits items into (train, test) for cross-validation: after the seeded shuffle of
/// [`split_by_seed`], the item at shuffled position p belongs to fold p mod `fold.count`,
/// and fold `fold.index` is the test part. The folds of one seed cover every item once;
/// with a test share of 1 / count, fold 0 holds out what [`split_by_seed`] holds out.
pub fn split_by_fold<T>(items: Vec<T>, fold: Fold, seed: u64) -> (Vec<T>, Vec<T>) {
    let order = seeded_order(items.len(), seed);
    let held: Vec<usize> = order
        .into_iter()
        .enumerate()
        .filter(|(position, _)| position % fold.count.max(1) == fold.index)
        .map(|(_, item)| item)
        .collect();
    partition(items, &held)
}

/// The indices `0..count` in a seeded order (SplitMix64 driving a Fisher-Yates shuffle:
/// stable across platforms and versions).
fn seeded_order(count: usize, seed: u64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..count).collect();
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    for i in (1..count).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    order
}

/// (items not in `held`, items in `held`), each in the original order.
fn partition<T>(items: Vec<T>, held: &[usize]) -> (Vec<T>, Vec<T>) {
    let test_set: std::collections::HashSet<usize> = held.iter().copied().collect();
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for (index, item) in items.into_iter().enumerate() {
        if test_set.contains(&index) {
            test.push(item);
        } else {
            train.push(item);
        }
    }
    (train, test)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converting_to_command_space_and_back_is_identity() {
        let rows: Vec<ReferenceRow> = [[1.0, 0.2, 0.0, 0.0], [0.0, 0.5, 0.7, 0.001]]
            .into_iter()
            .map(|command| ReferenceRow {
                command,
                ..Default::default()
            })
            .collect();
        let original = label_covariance(&rows, &LabelWeighting::ORIGINAL, 1e-3).unwrap();
        let unit = LabelWeighting::ORIGINAL
            .convert(&original, &LabelWeighting::UNIT)
            .unwrap();
        // In command space the grasp share shrinks by the weight ratio 1 / 5000.
        assert!(unit.matrix()[(3, 3)] < original.matrix()[(3, 3)] * 1e-3);
        let back = LabelWeighting::UNIT
            .convert(&unit, &LabelWeighting::ORIGINAL)
            .unwrap();
        assert!((back.matrix() - original.matrix()).abs().max() < 1e-9);
    }

    #[test]
    fn original_weighting_makes_unit_labels() {
        let label = LabelWeighting::ORIGINAL
            .label([0.0, 0.0, 0.7, 0.0])
            .unwrap();
        assert_eq!(label, [0.0, 0.0, 1.0, 0.0]);
        let mixed = LabelWeighting::ORIGINAL
            .label([1.0, 0.0, 0.0, 0.001])
            .unwrap();
        let norm: f64 = mixed.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12);
        // 0.001 grasp weighs 5 against 1 forward.
        assert!((mixed[3] / mixed[0] - 5.0).abs() < 1e-9);
        assert_eq!(LabelWeighting::UNIT.label([0.0; 4]), None);
    }

    #[test]
    fn sampling_steps_and_drops_unlabelled_rows() {
        let row = |c: f64| ReferenceRow {
            command: [c, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let sequence = Sequence {
            first_line: 2,
            rows: vec![row(1.0), row(0.0), row(2.0), row(3.0), row(0.0), row(5.0)],
        };
        let kept = sample_rows(
            &sequence,
            SampleOptions {
                step: 2,
                ..SampleOptions::default()
            },
        );
        assert_eq!(
            kept.iter().map(|r| r.command[0]).collect::<Vec<_>>(),
            [1.0, 2.0]
        );
        let all = sample_rows(
            &sequence,
            SampleOptions {
                drop_unlabelled: false,
                ..SampleOptions::default()
            },
        );
        assert_eq!(all.len(), 6);
    }

    #[test]
    fn a_dead_zone_turns_drift_into_no_input_and_keeps_the_rest() {
        let row = |command: [f64; 4]| ReferenceRow {
            command,
            fingers: 0.4,
            ..Default::default()
        };
        let sequence = Sequence {
            first_line: 2,
            rows: vec![
                row([0.0, 0.09, 0.0, 0.0]),
                row([1.0, -0.15, 0.0, 0.0]),
                row([0.0, 0.2, -0.05, 0.0]),
                row([0.0, 0.0, 0.0, -0.1]),
            ],
        };
        let sampled = |dead_zone| {
            let options = SampleOptions {
                dead_zone,
                ..SampleOptions::default()
            };
            sample_rows(&sequence, options)
        };
        assert_eq!(sampled(0.0), sequence.rows, "no dead zone: as recorded");
        let kept = sampled(0.2);
        let commands: Vec<[f64; 4]> = kept.iter().map(|r| r.command).collect();
        // Drift alone is no input; with a real command it is dropped from the command; a
        // component at the dead zone's edge stays; the grasp (triggers) is not touched.
        assert_eq!(
            commands,
            [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 0.2, 0.0, 0.0],
                [0.0, 0.0, 0.0, -0.1]
            ],
            "{kept:?}"
        );
        assert!(kept.iter().all(|r| r.fingers == 0.4));
    }

    #[test]
    fn split_is_seeded_complete_and_disjoint() {
        let items: Vec<u32> = (0..40).collect();
        let (train, test) = split_by_seed(items.clone(), 0.05, 7);
        assert_eq!((train.len(), test.len()), (38, 2));
        let (train_again, test_again) = split_by_seed(items.clone(), 0.05, 7);
        assert_eq!((&train, &test), (&train_again, &test_again));
        let (_, other) = split_by_seed(items.clone(), 0.05, 8);
        assert_ne!(test, other);
        let mut joined: Vec<u32> = train.into_iter().chain(test).collect();
        joined.sort();
        assert_eq!(joined, items);
        let (one_train, one_test) = split_by_seed(vec![1, 2], 0.01, 0);
        assert_eq!((one_train.len(), one_test.len()), (1, 1));
    }

    #[test]
    fn folds_cover_every_item_once_and_fold_zero_is_the_default_hold_out() {
        let items: Vec<u32> = (0..23).collect();
        let mut held_out = Vec::new();
        for index in 0..5 {
            let fold = Fold { index, count: 5 };
            let (train, test) = split_by_fold(items.clone(), fold, 3);
            assert_eq!(train.len() + test.len(), items.len());
            assert!(
                test.len() == 4 || test.len() == 5,
                "{} in fold {index}",
                test.len()
            );
            assert!(test.iter().all(|item| !train.contains(item)));
            held_out.extend(test);
        }
        held_out.sort();
        assert_eq!(held_out, items);
        let twelve: Vec<u32> = (0..12).collect();
        let (_, first_fold) = split_by_fold(
            twelve.clone(),
            Fold {
                index: 0,
                count: 12,
            },
            42,
        );
        let (_, default_test) = split_by_seed(twelve, 0.1, 42);
        assert_eq!(first_fold, default_test);
    }
}
