//! Training examples, their split by files and sequences, and the batcher.
//!
//! Training data: examples (state + unit label) from the reference files, the split held
//! out by whole files (test) and whole sequences (validation), and the batcher that turns
//! examples into input and label tensors.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use adof_data::dataset::{
    Fold, LabelWeighting, SampleOptions, sample_rows, split_by_fold, split_by_seed,
};
use adof_data::reference_data::{DataFile, MIRROR_SIGNS, ReferenceRow, Sequence, person_of};
use burn::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::model::{DOFS, InputKind, ModelConfig};
use crate::observation::Rasterizer;

/// One training example: the state of a frame and its unit label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Example {
    /// The frame (its command is the unweighted label).
    pub row: ReferenceRow,
    /// The command under the label weighting, normalised to unit length.
    pub label: [f32; DOFS],
}

impl Example {
    /// The example mirrored across the gripper's forward axis ([`ReferenceRow::mirrored`],
    /// the label's sideways and rotation parts negated too): the task is symmetric under
    /// this mirror, so it doubles the training data.
    pub fn mirrored(&self) -> Self {
        Self {
            row: self.row.mirrored(),
            label: std::array::from_fn(|i| MIRROR_SIGNS[i] as f32 * self.label[i]),
        }
    }
}

/// The examples of `sequences`: every `step`-th row, stick commands within `dead_zone`
/// of 0 read as 0, unlabelled rows dropped.
pub fn examples<'a>(
    sequences: impl IntoIterator<Item = &'a Sequence>,
    step: usize,
    dead_zone: f64,
    weighting: &LabelWeighting,
) -> Vec<Example> {
    let options = SampleOptions {
        step,
        drop_unlabelled: true,
        dead_zone,
    };
    sequences
        .into_iter()
        .flat_map(|sequence| sample_rows(sequence, options))
        .filter_map(|row| {
            weighting.label(row.command).map(|label| Example {
                row,
                label: label.map(|v| v as f32),
            })
        })
        .collect()
}

/// How the data are divided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SplitOptions {
    /// Share of the files held out as the test set (at least one file of two or more).
    pub test_fraction: f64,
    /// Hold out this fold of the files instead (cross-validation; `test_fraction` unused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fold: Option<Fold>,
    /// Share of the remaining sequences used for early stopping.
    pub validation_fraction: f64,
    /// Seed of both shuffles.
    pub seed: u64,
    /// Keep every k-th row (the original: 10).
    pub step: usize,
    /// Stick commands (forward, sideways, rotation) of a smaller magnitude read as no
    /// input (gamepad drift; 0: the commands as recorded). Applies to all three parts.
    #[serde(default)]
    pub dead_zone: f64,
    /// Give every demonstrator (the folder a file lies in) the same share of the training
    /// examples: each person's examples are repeated (whole copies, then a seeded draw of
    /// the rest) up to the most prolific person's count.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub balance_people: bool,
}

/// Train, validation and test examples, and which files were held out.
#[derive(Debug, Clone, Default)]
pub struct DataSplit {
    /// Examples to fit.
    pub train: Vec<Example>,
    /// Examples for early stopping (whole sequences of the training files).
    pub validation: Vec<Example>,
    /// Examples of the held-out files (the figures of the model card).
    pub test: Vec<Example>,
    /// The held-out files.
    pub test_files: Vec<PathBuf>,
    /// Files in the training part.
    pub train_files: usize,
}

impl DataSplit {
    /// Splits `files`: whole files to the test set (a share of them, or one fold), then
    /// whole sequences of the rest to validation, with the same seed giving the same split.
    pub fn new(files: Vec<DataFile>, options: &SplitOptions, weighting: &LabelWeighting) -> Self {
        let (train_files, test_files) = match options.fold {
            Some(fold) => split_by_fold(files, fold, options.seed),
            None => split_by_seed(files, options.test_fraction, options.seed),
        };
        let sequences: Vec<(&Path, &Sequence)> = train_files
            .iter()
            .flat_map(|f| f.sequences.iter().map(|s| (f.path.as_path(), s)))
            .collect();
        let (train, validation) = split_by_seed(
            sequences,
            options.validation_fraction,
            options.seed.wrapping_add(1),
        );
        let validation = validation.into_iter().map(|(_, s)| s);
        let train_examples = if options.balance_people {
            balanced_by_person(&train, options, weighting)
        } else {
            let train = train.into_iter().map(|(_, s)| s);
            examples(train, options.step, options.dead_zone, weighting)
        };
        Self {
            train: train_examples,
            validation: examples(validation, options.step, options.dead_zone, weighting),
            test: examples(
                test_files.iter().flat_map(|f| &f.sequences),
                options.step,
                options.dead_zone,
                weighting,
            ),
            test_files: test_files.into_iter().map(|f| f.path).collect(),
            train_files: train_files.len(),
        }
    }
}

/// The examples of the training `sequences` (each with its file), every person's (the
/// folder of the file) repeated up to the most prolific person's count: whole copies, then
/// a draw of the remainder seeded by `options.seed`. People in order of their names.
fn balanced_by_person(
    sequences: &[(&Path, &Sequence)],
    options: &SplitOptions,
    weighting: &LabelWeighting,
) -> Vec<Example> {
    let mut people: BTreeMap<String, Vec<&Sequence>> = BTreeMap::new();
    for (path, sequence) in sequences {
        people.entry(person_of(path)).or_default().push(*sequence);
    }
    let per_person: Vec<Vec<Example>> = people
        .into_values()
        .map(|theirs| examples(theirs, options.step, options.dead_zone, weighting))
        .collect();
    let most = per_person.iter().map(Vec::len).max().unwrap_or(0);
    let mut out = Vec::with_capacity(most * per_person.len());
    for (index, theirs) in per_person.iter().enumerate() {
        if theirs.is_empty() {
            continue;
        }
        for _ in 0..most / theirs.len() {
            out.extend_from_slice(theirs);
        }
        let seed = options.seed.wrapping_add(2 + index as u64);
        let (_, rest) = split_by_seed(
            theirs.clone(),
            (most % theirs.len()) as f64 / theirs.len() as f64,
            seed,
        );
        out.extend(rest);
    }
    out
}

/// Whether `file` is one of `held_out` (compared by path suffix, so a card written on one
/// machine finds its files under another data root).
pub fn is_held_out(file: &Path, held_out: &[PathBuf]) -> bool {
    held_out.iter().any(|h| {
        let mut held = h.components().rev();
        let mut here = file.components().rev();
        // The file name and its folder must match.
        (0..2).all(|_| match (held.next(), here.next()) {
            (Some(a), Some(b)) => a == b,
            (None, _) => true,
            _ => false,
        })
    })
}

/// Turns states into network inputs for one architecture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputEncoder {
    kind: InputKind,
    rasterizer: Rasterizer,
    fingers: bool,
    input_len: usize,
}

impl InputEncoder {
    /// The encoder `config`'s network expects.
    pub fn new(config: &ModelConfig) -> Self {
        Self {
            kind: config.input,
            rasterizer: Rasterizer {
                size: config.image_size,
                spikes: config.spikes,
            },
            fingers: config.fingers,
            input_len: config.input_len(),
        }
    }

    /// The flattened input of one state.
    pub fn encode(&self, row: &ReferenceRow) -> Vec<f32> {
        let mut values = match self.kind {
            InputKind::Cnn => self.rasterizer.render(row).data,
            InputKind::Mlp => row.polar_features().map(|v| v as f32).to_vec(),
        };
        if self.fingers {
            values.push(row.fingers as f32);
        }
        values
    }

    /// The inputs of `rows` as one tensor `[rows, input_len]` (encoded in parallel).
    pub fn encode_batch(&self, rows: &[&ReferenceRow], device: &Device) -> Tensor<2> {
        let values: Vec<f32> = rows
            .par_iter()
            .flat_map_iter(|row| self.encode(row))
            .collect();
        Tensor::from_data(
            TensorData::new(values, [rows.len(), self.input_len]),
            device,
        )
    }
}

/// One batch: inputs `[batch, input_len]` and unit labels `[batch, 4]`.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Network inputs.
    pub inputs: Tensor<2>,
    /// Unit labels.
    pub labels: Tensor<2>,
}

/// Builds a batch of `examples` on `device`.
pub fn batch(encoder: &InputEncoder, examples: &[&Example], device: &Device) -> Batch {
    let rows: Vec<&ReferenceRow> = examples.iter().map(|e| &e.row).collect();
    let labels: Vec<f32> = examples.iter().flat_map(|e| e.label).collect();
    Batch {
        inputs: encoder.encode_batch(&rows, device),
        labels: Tensor::from_data(TensorData::new(labels, [examples.len(), DOFS]), device),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of `person` with one run of `rows` labelled frames whose goal lies at `x`.
    fn file(person: &str, name: &str, rows: usize, x: f64) -> DataFile {
        let row = ReferenceRow {
            command: [1.0, 0.0, 0.0, 0.0],
            target: [x, 0.0],
            ..Default::default()
        };
        DataFile {
            path: PathBuf::from(format!("data/{person}/{name}.csv")),
            sequences: vec![Sequence {
                first_line: 2,
                rows: vec![row; rows],
            }],
        }
    }

    #[test]
    fn balanced_people_have_equal_shares_of_the_training_examples() {
        let files = vec![
            file("Ann", "a", 12, 1.0),
            file("Bob", "b1", 25, 2.0),
            file("Bob", "b2", 25, 2.0),
        ];
        let options = SplitOptions {
            test_fraction: 0.0,
            fold: None,
            validation_fraction: 0.0,
            seed: 7,
            step: 1,
            dead_zone: 0.0,
            balance_people: true,
        };
        let count =
            |split: &DataSplit, x: f64| split.train.iter().filter(|e| e.row.target[0] == x).count();
        let weighting = LabelWeighting::UNIT;
        let balanced = DataSplit::new(files.clone(), &options, &weighting);
        assert_eq!((count(&balanced, 1.0), count(&balanced, 2.0)), (50, 50));
        let plain = SplitOptions {
            balance_people: false,
            ..options
        };
        let as_recorded = DataSplit::new(files, &plain, &weighting);
        assert_eq!(
            (count(&as_recorded, 1.0), count(&as_recorded, 2.0)),
            (12, 50)
        );
    }
}
