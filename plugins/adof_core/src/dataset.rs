//! Training data from recorded sequences: labelled rows, every k-th row, a seeded split by
//! whole sequences, and the label weighting that turns a command into a unit label.

use crate::reference_data::{ReferenceRow, Sequence};

/// Scales each cardinal command component before normalising it to a unit label.
#[derive(Debug, Clone, Copy, PartialEq)]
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
