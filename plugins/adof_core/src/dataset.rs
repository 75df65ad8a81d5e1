//! Training data from recorded sequences: labelled rows, every k-th row, a seeded split by
//! whole sequences, and the label weighting that turns a command into a unit label.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::Covariance;
use crate::reference_data::{ReferenceRow, Sequence};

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
    ) -> Result<Covariance, crate::CovarianceError> {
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
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            step: 1,
            drop_unlabelled: true,
        }
    }
}

/// The rows of `sequence` chosen by `options`, in order.
pub fn sample_rows(sequence: &Sequence, options: SampleOptions) -> Vec<ReferenceRow> {
    sequence
        .rows
        .iter()
        .step_by(options.step.max(1))
        .filter(|row| !options.drop_unlabelled || row.is_labelled())
        .copied()
        .collect()
}

/// Splits items into (train, test) with `test_fraction` of them (rounded, at least one
/// when there are two or more) in the test part, chosen by a seeded shuffle: the same
/// seed gives the same split. Used with whole sequences or whole files.
pub fn split_by_seed<T>(items: Vec<T>, test_fraction: f64, seed: u64) -> (Vec<T>, Vec<T>) {
    let count = items.len();
    let mut order: Vec<usize> = (0..count).collect();
    // SplitMix64 drives a Fisher-Yates shuffle: stable across platforms and versions.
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
    let fraction = test_fraction.clamp(0.0, 1.0);
    let mut tests = (count as f64 * fraction).round() as usize;
    if count >= 2 && fraction > 0.0 {
        tests = tests.clamp(1, count - 1);
    }
    let test_set: std::collections::HashSet<usize> = order[..tests].iter().copied().collect();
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
                drop_unlabelled: true,
            },
        );
        assert_eq!(
            kept.iter().map(|r| r.command[0]).collect::<Vec<_>>(),
            [1.0, 2.0]
        );
        let all = sample_rows(
            &sequence,
            SampleOptions {
                step: 1,
                drop_unlabelled: false,
            },
        );
        assert_eq!(all.len(), 6);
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
}
