//! A trained model's folder, loaded with clear errors.
//!
//! A trained model on disk and in use: the files of a model folder, loading with clear
//! errors (missing, unreadable, mismatched); its predictions are in `prediction`.

use std::path::Path;
use std::sync::Arc;

use adof_data::FileError;
use adof_data::dataset::LabelWeighting;
use adof_data::reference_data::ReferenceRow;
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use crate::compiled::CompiledNet;
use crate::data::InputEncoder;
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

impl ModelInput {
    /// The input mirrored across the gripper's forward axis: the mirrored state, or the
    /// image flipped about its middle row (the fingers unchanged).
    pub fn mirrored(&self) -> Self {
        match self {
            Self::State(row) => Self::State(row.mirrored()),
            Self::Image { image, fingers } => Self::Image {
                image: Arc::new(image.mirrored()),
                fingers: *fingers,
            },
        }
    }
}

/// A loaded model: network on the CPU device, its input encoder and label space.
#[derive(Debug, Clone)]
pub struct TrainedModel {
    pub(crate) spec: ModelSpec,
    pub(crate) network: CovarianceNet,
    /// The network compiled for inference, which every prediction of an image model runs
    /// on; `None` for the MLPs (burn's forward pass is faster there) and where the
    /// architecture does not compile (then burn's forward pass runs).
    pub(crate) compiled: Option<CompiledNet>,
    pub(crate) encoder: InputEncoder,
    pub(crate) device: Device,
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
        adof_data::files::create_folder(dir)?;
        let spec_path = dir.join(SPEC_FILE);
        adof_data::files::write_json(&spec_path, &self.spec)?;
        let weights = dir.join(WEIGHTS_FILE);
        self.network
            .clone()
            .save_file(&weights)
            .map_err(|e| FileError::unwritable(&weights, e.to_string()))
    }

    /// This model with [`ModelConfig::symmetric`] set to `symmetric`: the mirror symmetry
    /// enforced at inference or not, whatever the model was saved with.
    pub fn with_symmetry(mut self, symmetric: bool) -> Self {
        self.spec.model.symmetric = symmetric;
        self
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
}
