//! A trained model's predictions, alone or in batches, compiled or on burn.
//!
//! Predictions of a [`TrainedModel`]: checked covariances and DoF sets of states and
//! images, one at a time or in batches, on the compiled network where there is one (which
//! reuses the encoding of an image sent again) or on burn's.

use adof_core::{CompleteDofSet, Covariance, DMatrix, SignRule};
use adof_data::reference_data::{MIRROR_SIGNS, ReferenceRow};
use burn::prelude::*;

use crate::compiled::NetInput;
use crate::encoded_input::EncodedInput;
use crate::encoding_cache::EncodingCache;
use crate::error::ModelError;
use crate::inference::{ModelInput, TrainedModel};
use crate::model::{DOFS, InputKind};

impl TrainedModel {
    /// Predicted covariances of `rows`' states in the model's label space, in batches.
    pub fn covariances(&self, rows: &[ReferenceRow]) -> Result<Vec<Covariance>, ModelError> {
        if !self.spec.model.symmetric {
            return self.network_covariances(rows);
        }
        let mirrors: Vec<ReferenceRow> = rows.iter().map(ReferenceRow::mirrored).collect();
        let own = self.network_covariances(rows)?;
        let mirrored = self.network_covariances(&mirrors)?;
        own.iter()
            .zip(&mirrored)
            .map(|(s, m)| symmetrized(s, m))
            .collect()
    }

    /// The network's covariances of `rows`, in batches of 256 (no symmetry enforced).
    fn network_covariances(&self, rows: &[ReferenceRow]) -> Result<Vec<Covariance>, ModelError> {
        let mut out = Vec::with_capacity(rows.len());
        for chunk in rows.chunks(256) {
            let refs: Vec<&ReferenceRow> = chunk.iter().collect();
            let inputs = self.encoder.encode_batch(&refs, &self.device);
            out.extend(self.forward(inputs)?);
        }
        Ok(out)
    }

    /// Runs the network on encoded `inputs` (`[batch, input_len]`) and checks each S.
    pub fn forward(&self, inputs: Tensor<2>) -> Result<Vec<Covariance>, ModelError> {
        self.forward_each(inputs)?.into_iter().collect()
    }

    /// Runs the network on encoded `inputs` (`[batch, input_len]`); each row's S checked on
    /// its own (a non-finite row does not spoil the others).
    pub fn forward_each(
        &self,
        inputs: Tensor<2>,
    ) -> Result<Vec<Result<Covariance, ModelError>>, ModelError> {
        let [batch, _] = inputs.dims();
        let rows: Vec<f32> = inputs
            .into_data()
            .try_to_vec()
            .map_err(|e| ModelError::BadInput(format!("{e:?}")))?;
        self.forward_rows(&rows, batch)
    }

    /// Runs the network on `batch` flat input rows (`[batch, input_len]`) and checks each S
    /// on its own.
    fn forward_rows(
        &self,
        rows: &[f32],
        batch: usize,
    ) -> Result<Vec<Result<Covariance, ModelError>>, ModelError> {
        let width = self.spec.model.input_len();
        if rows.len() != batch * width {
            return Err(ModelError::BadInput(format!(
                "{} values for {batch} rows of {width}",
                rows.len()
            )));
        }
        let main = self.spec.model.observation_len();
        let inputs: Vec<NetInput> = rows
            .chunks_exact(width.max(1))
            .map(|row| NetInput::of_row(row, main))
            .collect();
        self.forward_inputs(&inputs)
    }

    /// Runs the network on `inputs` and checks each S on its own: on the compiled network,
    /// which reads each input where it lies, or burn's where there is none.
    fn forward_inputs(
        &self,
        inputs: &[NetInput],
    ) -> Result<Vec<Result<Covariance, ModelError>>, ModelError> {
        let batch = inputs.len();
        // [batch, 4, 4]
        let values: Vec<f32> = match &self.compiled {
            Some(compiled) => compiled
                .forward_inputs(inputs)
                .map_err(|e| ModelError::BadInput(e.to_string()))?,
            None => {
                let width = self.spec.model.input_len();
                let mut rows = Vec::with_capacity(batch * width);
                for input in inputs {
                    rows.extend_from_slice(input.main);
                    rows.extend_from_slice(input.extra);
                }
                if rows.len() != batch * width {
                    return Err(ModelError::BadInput(format!(
                        "{} values for {batch} rows of {width}",
                        rows.len()
                    )));
                }
                let data = TensorData::new(rows, [batch, width]);
                self.network
                    .forward(Tensor::from_data(data, &self.device))
                    .into_data()
                    .try_to_vec()
                    .map_err(|e| ModelError::BadOutput(format!("{e:?}")))?
            }
        };
        Ok(Self::checked_covariances(&values, batch))
    }

    /// Runs the network on `inputs` as [`Self::forward_inputs`] does; on the compiled
    /// network an image whose encoding this thread kept (the very `Arc`, as a DoF source
    /// sends an unchanged picture again) skips the convs, with the same bits, and each new
    /// image's encoding is kept.
    fn forward_reusing(
        &self,
        inputs: &[&EncodedInput],
    ) -> Result<Vec<Result<Covariance, ModelError>>, ModelError> {
        let main = self.spec.model.observation_len();
        let Some(compiled) = self.compiled.as_ref().filter(|c| c.encoding_len() > 0) else {
            let parts: Vec<NetInput> = inputs.iter().map(|e| e.parts(main)).collect();
            return self.forward_inputs(&parts);
        };
        EncodingCache::with(|cache| {
            let kept: Vec<Option<usize>> = inputs
                .iter()
                .map(|e| e.image().and_then(|image| cache.find(compiled.id(), image)))
                .collect();
            let mut encodings = Vec::new();
            let parts: Vec<NetInput> = inputs
                .iter()
                .zip(&kept)
                .map(|(e, kept)| NetInput {
                    encoding: kept.map(|index| cache.encoding(index)),
                    ..e.parts(main)
                })
                .collect();
            let values = compiled
                .forward_encoded(&parts, &mut encodings)
                .map_err(|e| ModelError::BadInput(e.to_string()))?;
            drop(parts);
            let rows = encodings.chunks_exact(compiled.encoding_len());
            for ((input, kept), encoding) in inputs.iter().zip(&kept).zip(rows) {
                if let (Some(image), None) = (input.image(), kept) {
                    cache.insert(compiled.id(), image, encoding);
                }
            }
            Ok(Self::checked_covariances(&values, inputs.len()))
        })
    }

    /// The checked covariances of `batch` outputs (`values`: `[batch, 4, 4]`).
    fn checked_covariances(values: &[f32], batch: usize) -> Vec<Result<Covariance, ModelError>> {
        (0..batch)
            .map(|b| {
                let at = |i: usize, j: usize| f64::from(values[(b * DOFS + i) * DOFS + j]);
                Covariance::new(DMatrix::from_fn(DOFS, DOFS, at))
                    .map_err(|e| ModelError::BadOutput(e.to_string()))
            })
            .collect()
    }

    /// The DoFs of one input as gripper commands, largest weight first (what a DoF source
    /// offers): the eigenvectors of [`Self::predict`]'s label-space covariance, taken as
    /// commands unchanged, as the original drove its gripper. Labels are unit directions,
    /// so no linear change of the covariance gives command-space directions: under the
    /// original weighting ([`adof_data::dataset::LabelWeighting::convert`] to unit weights) the grasp, weighted
    /// 5000, would always come last, whatever the model predicts. Taken as they are, the
    /// forward and sideways parts are exact, the rotation part is 50/70 of the label's.
    pub fn predict_dofs(&self, input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        Ok(self.predict(input)?.dof_set(SignRule::default(), None))
    }

    /// [`Self::predict_dofs`] of many inputs, in one forward pass per 256.
    pub fn predict_dofs_batch(
        &self,
        inputs: &[ModelInput],
    ) -> Vec<Result<CompleteDofSet, ModelError>> {
        self.predict_batch(inputs)
            .into_iter()
            .map(|s| s.map(|s| s.dof_set(SignRule::default(), None)))
            .collect()
    }

    /// The covariance of one input in the model's label space. An image must come with an
    /// image model of its size.
    pub fn predict(&self, input: &ModelInput) -> Result<Covariance, ModelError> {
        self.predict_batch(std::slice::from_ref(input))
            .pop()
            .ok_or_else(|| ModelError::BadOutput("no output".into()))?
    }

    /// The covariances of many inputs, one result per input in order: the inputs that fit
    /// the model run together, `[batch <= 256, input_len]` a forward pass; one that does
    /// not fit gets its own error. Each row's result is the same as that input alone
    /// gives (the network has no operation across the batch in validation mode).
    /// With [`crate::ModelConfig::symmetric`] each input's S is the mean of its own and its
    /// mirror's mapped back (M S' M, M = diag(1, -1, -1, 1)).
    pub fn predict_batch(&self, inputs: &[ModelInput]) -> Vec<Result<Covariance, ModelError>> {
        if !self.spec.model.symmetric {
            return self.network_batch(inputs);
        }
        let mut both: Vec<ModelInput> = inputs.to_vec();
        both.extend(inputs.iter().map(ModelInput::mirrored));
        let mut results = self.network_batch(&both);
        let mirrored = results.split_off(inputs.len());
        results
            .into_iter()
            .zip(mirrored)
            .map(|(own, mirror)| symmetrized(&own?, &mirror?))
            .collect()
    }

    /// [`Self::predict_batch`] on the network alone (no symmetry enforced).
    fn network_batch(&self, inputs: &[ModelInput]) -> Vec<Result<Covariance, ModelError>> {
        let mut results: Vec<Option<Result<Covariance, ModelError>>> = Vec::new();
        let mut encoded: Vec<(usize, EncodedInput)> = Vec::new();
        for (index, input) in inputs.iter().enumerate() {
            match self.encode_input(input) {
                Ok(values) => {
                    encoded.push((index, values));
                    results.push(None);
                }
                Err(e) => results.push(Some(Err(e))),
            }
        }
        for chunk in encoded.chunks(256) {
            let inputs: Vec<&EncodedInput> = chunk.iter().map(|(_, e)| e).collect();
            match self.forward_reusing(&inputs) {
                Ok(covariances) => {
                    for ((index, _), covariance) in chunk.iter().zip(covariances) {
                        results[*index] = Some(covariance);
                    }
                }
                Err(e) => {
                    for (index, _) in chunk {
                        results[*index] = Some(Err(e.clone()));
                    }
                }
            }
        }
        results
            .into_iter()
            .map(|r| r.unwrap_or_else(|| Err(ModelError::BadOutput("no output".into()))))
            .collect()
    }

    /// One input as the network takes it: a state encoded into a flat row (`[input_len]`),
    /// an image where it lies (no copy) with the fingers where the model reads them.
    fn encode_input<'a>(&self, input: &'a ModelInput) -> Result<EncodedInput<'a>, ModelError> {
        let config = &self.spec.model;
        match input {
            ModelInput::State(row) => Ok(EncodedInput::Row(self.encoder.encode(row))),
            ModelInput::Image { image, fingers } => {
                if config.input != InputKind::Cnn {
                    return Err(ModelError::BadInput(
                        "an MLP model reads the state, not an image".into(),
                    ));
                }
                if image.size != config.image_size || image.data.len() != config.observation_len() {
                    return Err(ModelError::BadInput(format!(
                        "the model takes {0} x {0} images, the observation is {1} x {1}",
                        config.image_size, image.size
                    )));
                }
                Ok(EncodedInput::Image {
                    image,
                    fingers: [*fingers as f32],
                    extras: usize::from(config.fingers),
                })
            }
        }
    }
}

/// The mean of `own` (an input's S) and `mirror` (its mirror's S) mapped back, M S' M: a
/// covariance that the mirror maps exactly onto its mirrored input's.
pub fn symmetrized(own: &Covariance, mirror: &Covariance) -> Result<Covariance, ModelError> {
    let (a, b) = (own.matrix(), mirror.matrix());
    let mean = DMatrix::from_fn(DOFS, DOFS, |i, j| {
        0.5 * (a[(i, j)] + MIRROR_SIGNS[i] * MIRROR_SIGNS[j] * b[(i, j)])
    });
    Covariance::new(mean).map_err(|e| ModelError::BadOutput(e.to_string()))
}
