//! A trained model on disk and in use: the files of a model folder, loading with clear
//! errors (missing, unreadable, mismatched), and prediction of checked covariances.

use std::path::Path;
use std::sync::Arc;

use adof_core::dataset::LabelWeighting;
use adof_core::reference_data::ReferenceRow;
use adof_core::{CompleteDofSet, Covariance, DMatrix, FileError, SignRule};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use crate::compiled::{CompiledNet, NetInput};
use crate::data::InputEncoder;
use crate::encoded_input::EncodedInput;
use crate::error::ModelError;
use crate::location::ModelLocation;
use crate::model::{CovarianceNet, DOFS, InputKind, ModelConfig};
use crate::observation::Observation;

pub use crate::folder::{CARD_FILE, FORMAT, HASHED_FILES, PLOT_FILE, SPEC_FILE, WEIGHTS_FILE};

/// What `model.json` holds: enough to rebuild the network and read its output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSpec {
    /// Folder layout version ([`FORMAT`]).
    pub format: u32,
    /// The architecture.
    pub model: ModelConfig,
    /// The label space of the output covariance.
    pub weighting: LabelWeighting,
}

/// Reads a [`SPEC_FILE`].
/// Parses `model.json`'s text (options written before they existed get their defaults).
pub fn parse_spec(text: &str) -> Result<ModelSpec, serde_json::Error> {
    let mut value: serde_json::Value = serde_json::from_str(text)?;
    if let Some(model) = value.get_mut("model") {
        fill_config_defaults(model);
    }
    serde_json::from_value(value)
}

/// Parses and checks a [`SPEC_FILE`]'s text read from `location` (errors name the file):
/// this build's format and an architecture that validates.
fn checked_spec(location: &ModelLocation, text: &str) -> Result<ModelSpec, ModelError> {
    let path = location.file_path(SPEC_FILE);
    let unreadable = |message: String| ModelError::Unreadable {
        path: path.clone(),
        message,
    };
    let spec = parse_spec(text).map_err(|e| unreadable(e.to_string()))?;
    if spec.format != FORMAT {
        return Err(unreadable(format!(
            "format {} (this build reads {FORMAT})",
            spec.format
        )));
    }
    spec.model
        .validate()
        .map_err(|error| ModelError::InvalidSpec {
            path: path.clone(),
            error,
        })?;
    Ok(spec)
}

/// Gives a [`ModelConfig`] written before an option existed that option's default: every
/// key a file lacks is taken from `ModelConfig::new(input)` (burn's `Config` has no serde
/// defaults), so model files of earlier versions keep loading.
pub(crate) fn fill_config_defaults(model: &mut serde_json::Value) {
    let input = model.get("input").cloned().map(serde_json::from_value);
    if let Some(Ok(input)) = input {
        fill_missing_keys(model, &ModelConfig::new(input));
    }
}

/// Adds to the JSON object `value` every top-level key of `defaults` it lacks.
pub(crate) fn fill_missing_keys(value: &mut serde_json::Value, defaults: &impl serde::Serialize) {
    let (Some(fields), Ok(serde_json::Value::Object(defaults))) =
        (value.as_object_mut(), serde_json::to_value(defaults))
    else {
        return;
    };
    for (key, default) in defaults {
        fields.entry(key).or_insert(default);
    }
}

/// What a model predicts from.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelInput {
    /// A gripper-relative state: the model encodes it itself (rasterized image or polar
    /// features).
    State(ReferenceRow),
    /// A ready gripper-centric image (e.g. a camera's readback), for image models, with
    /// the fingers' closure (0 open, 1 closed) for models that read it.
    Image {
        /// The picture (shared with whoever drew it).
        image: Arc<Observation>,
        /// The fingers' closure.
        fingers: f64,
    },
}

/// A loaded model: network on the CPU device, its input encoder and label space.
#[derive(Debug, Clone)]
pub struct TrainedModel {
    spec: ModelSpec,
    network: CovarianceNet,
    /// The network compiled for inference, which every prediction of an image model runs
    /// on; `None` for the MLPs (burn's forward pass is faster there) and where the
    /// architecture does not compile (then burn's forward pass runs).
    compiled: Option<CompiledNet>,
    encoder: InputEncoder,
    device: Device,
}

impl TrainedModel {
    /// Wraps a trained network (moved to the plain CPU device, validation mode).
    pub fn new(spec: ModelSpec, network: CovarianceNet) -> Self {
        let device = Device::flex();
        let network = network.valid().for_inference(true).to_device(&device);
        Self {
            encoder: InputEncoder::new(&spec.model),
            // Only the CNN: for the MLP ensembles burn's batched matrix products are faster
            // (`adof bench infer --model square-mlp`: the compiled pass 0.15-0.63x their speed).
            compiled: (spec.model.input == InputKind::Cnn)
                .then(|| CompiledNet::new(&network).ok())
                .flatten(),
            network,
            spec,
            device,
        }
    }

    /// Loads the model folder `dir` ([`SPEC_FILE`] and [`WEIGHTS_FILE`]).
    pub fn load(dir: &Path) -> Result<Self, ModelError> {
        Self::load_from(&ModelLocation::Folder(dir.to_path_buf()))
    }

    /// Loads a model from its folder or from the files built into the program; errors
    /// name the file ([`ModelLocation::file_path`]).
    pub fn load_from(location: &ModelLocation) -> Result<Self, ModelError> {
        let spec = checked_spec(location, &location.read_text(SPEC_FILE)?)?;
        let weights = location.read(WEIGHTS_FILE)?;
        Self::with_weights(location, spec, weights.into_owned())
    }

    /// Builds a model from the text of its [`SPEC_FILE`] and the bytes of its
    /// [`WEIGHTS_FILE`], read from `location` (which errors name).
    pub fn from_files(
        location: &ModelLocation,
        spec_text: &str,
        weights: Vec<u8>,
    ) -> Result<Self, ModelError> {
        Self::with_weights(location, checked_spec(location, spec_text)?, weights)
    }

    /// The network of `spec` with the burnpack `weights`.
    fn with_weights(
        location: &ModelLocation,
        spec: ModelSpec,
        weights: Vec<u8>,
    ) -> Result<Self, ModelError> {
        let mismatch = |message: String| ModelError::Mismatch {
            path: location.file_path(WEIGHTS_FILE),
            message,
        };
        let bytes = burn::tensor::Bytes::from_bytes_vec(weights);
        let record =
            burn::store::ModuleRecord::from_bytes(bytes).map_err(|e| mismatch(e.to_string()))?;
        let device = Device::flex();
        let network = spec
            .model
            .init(&device)
            .try_load_record(record)
            .map_err(|e| mismatch(e.to_string()))?;
        Ok(Self::new(spec, network))
    }

    /// Loads a model for a robot with `robot_dofs` DoFs: as [`TrainedModel::load_from`],
    /// and an error naming the spec file when the model's label space (the 2D gripper's
    /// four DoFs) has another size.
    pub fn load_for_robot(location: &ModelLocation, robot_dofs: usize) -> Result<Self, ModelError> {
        Self::load_from(location)?.for_robot(location, robot_dofs)
    }

    /// This model if it predicts the DoFs of a robot with `robot_dofs` DoFs, else
    /// [`ModelError::OtherRobot`] naming `location`'s spec file.
    pub fn for_robot(
        self,
        location: &ModelLocation,
        robot_dofs: usize,
    ) -> Result<Self, ModelError> {
        let model_dofs = self.robot_dofs();
        if model_dofs != robot_dofs {
            return Err(ModelError::OtherRobot {
                path: location.file_path(SPEC_FILE),
                model_dofs,
                robot_dofs,
            });
        }
        Ok(self)
    }

    /// The robot DoFs of the DoF sets it predicts.
    pub fn robot_dofs(&self) -> usize {
        DOFS
    }

    /// Writes [`SPEC_FILE`] and [`WEIGHTS_FILE`] into `dir` (created if needed).
    pub fn save(&self, dir: &Path) -> Result<(), FileError> {
        adof_core::files::create_folder(dir)?;
        let spec_path = dir.join(SPEC_FILE);
        adof_core::files::write_json(&spec_path, &self.spec)?;
        let weights = dir.join(WEIGHTS_FILE);
        self.network
            .clone()
            .save_file(&weights)
            .map_err(|e| FileError::unwritable(&weights, e.to_string()))
    }

    /// The architecture and label space.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// Number of trained parameters.
    pub fn parameters(&self) -> usize {
        self.network.num_params()
    }

    /// The device the network runs on (inputs must be made there).
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// The network (burn's forward pass, the reference of [`Self::compiled`]).
    pub fn network(&self) -> &CovarianceNet {
        &self.network
    }

    /// The network compiled for inference, which predictions run on where there is one (see
    /// [`CompiledNet`]).
    pub fn compiled(&self) -> Option<&CompiledNet> {
        self.compiled.as_ref()
    }

    /// The input encoder of this model.
    pub fn encoder(&self) -> &InputEncoder {
        &self.encoder
    }

    /// Predicted covariances of `rows`' states in the model's label space, in batches.
    pub fn covariances(&self, rows: &[ReferenceRow]) -> Result<Vec<Covariance>, ModelError> {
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
        Ok((0..batch)
            .map(|b| {
                let at = |i: usize, j: usize| f64::from(values[(b * DOFS + i) * DOFS + j]);
                Covariance::new(DMatrix::from_fn(DOFS, DOFS, at))
                    .map_err(|e| ModelError::BadOutput(e.to_string()))
            })
            .collect())
    }

    /// The DoFs of one input as gripper commands, largest weight first (what a DoF source
    /// offers): the eigenvectors of [`Self::predict`]'s label-space covariance, taken as
    /// commands unchanged, as the original drove its gripper. Labels are unit directions,
    /// so no linear change of the covariance gives command-space directions: under the
    /// original weighting ([`LabelWeighting::convert`] to unit weights) the grasp, weighted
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
    pub fn predict_batch(&self, inputs: &[ModelInput]) -> Vec<Result<Covariance, ModelError>> {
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
        let main = self.spec.model.observation_len();
        for chunk in encoded.chunks(256) {
            let parts: Vec<NetInput> = chunk.iter().map(|(_, e)| e.parts(main)).collect();
            match self.forward_inputs(&parts) {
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
                    pixels: &image.data,
                    fingers: [*fingers as f32],
                    extras: usize::from(config.fingers),
                })
            }
        }
    }
}
