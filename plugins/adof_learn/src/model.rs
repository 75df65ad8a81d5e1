//! The covariance networks, CNN and MLP, their covariance layer and loss.
//!
//! The covariance networks: a CNN on the gripper-centric image or an MLP on the 8 polar
//! features (either optionally with the fingers' closure), both ending in the paper's
//! covariance layer, and the loss v^T S^-1 v.

use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, Linear, LinearConfig, PaddingConfig2d, Relu};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::SpecError;
use crate::observation::CHANNELS;

/// Number of polar features of the MLP's input.
pub const POLAR_FEATURES: usize = 8;

/// Number of cardinal DoFs of the planar gripper (forward, sideways, rotation, grasp).
pub const DOFS: usize = 4;

/// What the network looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InputKind {
    /// The gripper-centric image ([`crate::observation::Rasterizer`]).
    Cnn,
    /// The original's 8 polar features ([`adof_data::reference_data::ReferenceRow::polar_features`]).
    Mlp,
}

impl InputKind {
    /// The name used on the command line and in files (`cnn`, `mlp`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Cnn => "cnn",
            Self::Mlp => "mlp",
        }
    }
}

/// Architecture of a covariance network.
#[derive(Config, Debug, PartialEq)]
pub struct ModelConfig {
    /// Image or features.
    pub input: InputKind,
    /// Whether the scene's boxes carry spikes (drawn into the image).
    #[config(default = false)]
    pub spikes: bool,
    /// Side of the input image in pixels (the field of view is always 600 scene pixels).
    #[config(default = 64)]
    pub image_size: usize,
    /// Output channels of each conv block (3x3 conv, batch norm, ReLU, 2x2 max-pool).
    #[config(default = "vec![8, 16, 16, 32]")]
    pub conv_channels: Vec<usize>,
    /// Widths of the dense ReLU layers before the output layer.
    #[config(default = "vec![64, 64]")]
    pub hidden: Vec<usize>,
    /// Number k of output vectors averaged by the covariance layer.
    #[config(default = 12)]
    pub vectors: usize,
    /// The covariance layer's eps (S = (mean of outer products + eps I) / (1 + 4 eps)):
    /// the share of the uninformed I / 4 mixed into every prediction.
    #[config(default = 0.05)]
    pub eps: f64,
    /// Independently trained members whose covariances are averaged (an ensemble; each
    /// member has its own encoder, dense layers and k vectors).
    #[config(default = 1)]
    pub members: usize,
    /// Whether the network also reads the fingers' closure (0 open, 1 closed; appended to
    /// the image or the features, and fed to the dense layers).
    #[config(default = false)]
    pub fingers: bool,
    /// Whether predictions are exactly symmetric under the scene's mirror across the
    /// gripper's forward axis: S is the mean of the input's S and its mirror's mapped back
    /// (M S' M, M = diag(1, -1, -1, 1)). Applied at inference; training is unchanged.
    #[config(default = false)]
    pub symmetric: bool,
}

impl ModelConfig {
    /// Length of one flattened input: `[3 * size * size]` for images, `[POLAR_FEATURES]` for features.
    pub fn input_len(&self) -> usize {
        self.observation_len() + self.extra_len()
    }

    /// Length of the image or the features alone: `[3 * size * size]` or `[POLAR_FEATURES]`.
    pub fn observation_len(&self) -> usize {
        match self.input {
            InputKind::Cnn => CHANNELS * self.image_size * self.image_size,
            InputKind::Mlp => POLAR_FEATURES,
        }
    }

    /// Inputs after the observation that go straight to the dense layers (the finger closure).
    fn extra_len(&self) -> usize {
        usize::from(self.fingers)
    }

    /// Width of the dense layers' input: the flattened conv output (or the features) and
    /// the extra inputs.
    fn encoded_len(&self) -> usize {
        let observation = match self.input {
            InputKind::Cnn => {
                let side = self.image_size >> self.conv_channels.len();
                self.conv_channels.last().copied().unwrap_or(CHANNELS) * side * side
            }
            InputKind::Mlp => POLAR_FEATURES,
        };
        observation + self.extra_len()
    }

    /// Checks the sizes before any tensor is made.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.vectors == 0 {
            return Err(SpecError::NoVectors);
        }
        if self.members == 0 {
            return Err(SpecError::NoMembers);
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(SpecError::Eps(self.eps));
        }
        if self.input == InputKind::Cnn {
            let blocks = self.conv_channels.len();
            if self.image_size == 0 || !self.image_size.is_multiple_of(1 << blocks) {
                return Err(SpecError::ImageSize {
                    image_size: self.image_size,
                    blocks,
                });
            }
        }
        Ok(())
    }

    /// A network with freshly initialised weights on `device` (all its members).
    pub fn init(&self, device: &Device) -> CovarianceNet {
        CovarianceNet {
            members: (0..self.members)
                .map(|_| self.init_member(device))
                .collect(),
            input: self.input,
            image_size: self.image_size,
            extra_inputs: self.extra_len(),
            vectors: self.vectors,
            eps: self.eps,
        }
    }

    /// One member's layers, freshly initialised.
    fn init_member(&self, device: &Device) -> Member {
        let mut blocks = Vec::new();
        if self.input == InputKind::Cnn {
            let mut channels = CHANNELS;
            for &out in &self.conv_channels {
                blocks.push(ConvBlock {
                    conv: Conv2dConfig::new([channels, out], [3, 3])
                        .with_padding(PaddingConfig2d::Same)
                        .init(device),
                    norm: BatchNormConfig::new(out).init(device),
                    pool: MaxPool2dConfig::new([2, 2]).init(),
                    activation: Relu::new(),
                    strided_pool: false,
                });
                channels = out;
            }
        }
        let mut width = self.encoded_len();
        let mut dense = Vec::new();
        for &hidden in &self.hidden {
            dense.push(LinearConfig::new(width, hidden).init(device));
            width = hidden;
        }
        Member {
            blocks,
            dense,
            output: LinearConfig::new(width, self.vectors * DOFS).init(device),
            activation: Relu::new(),
        }
    }
}

/// 3x3 conv (same padding), batch norm, ReLU, 2x2 max-pool: halves the image side.
#[derive(Module, Debug)]
pub struct ConvBlock {
    pub(crate) conv: Conv2d,
    pub(crate) norm: BatchNorm,
    pool: MaxPool2d,
    activation: Relu,
    /// Pool by the elementwise maximum of the four strided quarter images instead of
    /// `pool`: the same values, and a faster forward pass on the CPU backend (`adof bench
    /// infer`: 0.60-0.65 ms against 0.70-1.11 ms). Training keeps `MaxPool2d`, whose
    /// gradient picks one of tied inputs.
    #[module(skip)]
    strided_pool: bool,
}

impl ConvBlock {
    /// `[batch, c_in, h, w]` -> `[batch, c_out, h / 2, w / 2]`.
    fn forward(&self, input: Tensor<4>) -> Tensor<4> {
        let x = self.conv.forward(input);
        let x = self.activation.forward(self.norm.forward(x));
        if self.strided_pool {
            max_pool_by_quarters(x)
        } else {
            self.pool.forward(x)
        }
    }
}

/// 2x2 max-pool with stride 2 of `[batch, c, h, w]` (h and w even) as the maximum of the
/// four images `x[.., .., i..;2, j..;2]`: every output is the max of the same four inputs
/// as in `MaxPool2d`, and a max is exact, so the values are identical.
fn max_pool_by_quarters(x: Tensor<4>) -> Tensor<4> {
    let quarter = |i: usize, j: usize| x.clone().slice(burn::tensor::s![.., .., i..;2, j..;2]);
    quarter(0, 0)
        .max_pair(quarter(0, 1))
        .max_pair(quarter(1, 0).max_pair(quarter(1, 1)))
}

/// One member of a covariance network: encoder (conv blocks for images), dense ReLU
/// layers and the output layer of k vectors of 4.
#[derive(Module, Debug)]
pub struct Member {
    pub(crate) blocks: Vec<ConvBlock>,
    pub(crate) dense: Vec<Linear>,
    pub(crate) output: Linear,
    activation: Relu,
}

/// A covariance network: one or more [`Member`]s whose output vectors all enter the
/// covariance layer (with M members of k vectors, S is the mean of the members' S).
#[derive(Module, Debug)]
pub struct CovarianceNet {
    pub(crate) members: Vec<Member>,
    #[module(skip)]
    pub(crate) input: InputKind,
    #[module(skip)]
    pub(crate) image_size: usize,
    #[module(skip)]
    pub(crate) extra_inputs: usize,
    #[module(skip)]
    pub(crate) vectors: usize,
    #[module(skip)]
    pub(crate) eps: f64,
}

impl CovarianceNet {
    /// Joins separately trained networks of one architecture into an ensemble whose S is
    /// the mean of theirs. `None` when `nets` is empty.
    pub fn ensemble(nets: Vec<CovarianceNet>) -> Option<Self> {
        let mut nets = nets.into_iter();
        let mut joined = nets.next()?;
        for net in nets {
            joined.members.extend(net.members);
        }
        Some(joined)
    }

    /// The same network set up for inference (`true`: its conv blocks pool by quarters,
    /// the same values as `MaxPool2d`, faster; see [`ConvBlock`]) or for training (`false`).
    pub fn for_inference(mut self, inference: bool) -> Self {
        for block in self.members.iter_mut().flat_map(|m| m.blocks.iter_mut()) {
            block.strided_pool = inference;
        }
        self
    }

    /// Number of members.
    pub fn member_count(&self) -> usize {
        self.members.len()
    }

    /// Each member as a network of its own.
    pub fn members(&self) -> Vec<CovarianceNet> {
        self.members
            .iter()
            .map(|member| CovarianceNet {
                members: vec![member.clone()],
                input: self.input,
                image_size: self.image_size,
                extra_inputs: self.extra_inputs,
                vectors: self.vectors,
                eps: self.eps,
            })
            .collect()
    }

    /// The raw output vectors of every member: `[batch, input_len]` -> `[batch, M * k, 4]`.
    pub fn vectors(&self, input: Tensor<2>) -> Tensor<3> {
        let outputs: Vec<Tensor<3>> = self
            .members
            .iter()
            .map(|member| self.member_vectors(member, input.clone()))
            .collect();
        Tensor::cat(outputs, 1)
    }

    /// One member's k vectors: `[batch, input_len]` -> `[batch, k, 4]`.
    fn member_vectors(&self, member: &Member, input: Tensor<2>) -> Tensor<3> {
        let [batch, width] = input.dims();
        let mut x = match self.input {
            InputKind::Cnn => {
                let size = self.image_size;
                let pixels = width - self.extra_inputs;
                // [batch, 3, size, size]
                let mut image = input
                    .clone()
                    .narrow(1, 0, pixels)
                    .reshape([batch, CHANNELS, size, size]);
                for block in &member.blocks {
                    image = block.forward(image);
                }
                // [batch, c * side * side + extra]
                let encoded = image.flatten(1, 3);
                if self.extra_inputs == 0 {
                    encoded
                } else {
                    Tensor::cat(vec![encoded, input.narrow(1, pixels, self.extra_inputs)], 1)
                }
            }
            InputKind::Mlp => input,
        };
        for layer in &member.dense {
            x = member.activation.forward(layer.forward(x));
        }
        // [batch, k * 4] -> [batch, k, 4]
        member
            .output
            .forward(x)
            .reshape([batch, self.vectors, DOFS])
    }

    /// The predicted covariances: `[batch, input_len]` -> `[batch, 4, 4]`, each symmetric
    /// positive definite with trace 1.
    pub fn forward(&self, input: Tensor<2>) -> Tensor<3> {
        covariance_layer(self.vectors(input), self.eps)
    }
}

/// The paper's covariance layer: normalise each vector, average the outer products, add
/// `eps * I`, then divide by the trace `1 + n eps` (so S has trace 1 whatever eps).
/// `[batch, k, n]` -> `[batch, n, n]`.
pub fn covariance_layer(vectors: Tensor<3>, eps: f64) -> Tensor<3> {
    let [_, k, n] = vectors.dims();
    let device = vectors.device();
    // [batch, k, 1]; the small offset keeps the gradient of a zero vector finite.
    let norms = (vectors.clone().square().sum_dim(2) + 1e-12).sqrt();
    let unit = vectors / norms;
    // [batch, n, k] x [batch, k, n] -> [batch, n, n]
    let mean = unit.clone().swap_dims(1, 2).matmul(unit) / k as f64;
    let identity: Tensor<3> = Tensor::<2>::eye(n, &device).unsqueeze_dim(0);
    // Trace 1, so L is comparable across eps: a mix of the prediction and I / n.
    (mean + identity * eps) / (1.0 + n as f64 * eps)
}

/// The loss per example, `v^T S^-1 v + log_det_weight * ln|S|`, via an unrolled Cholesky
/// factorisation S = L L^T (so v^T S^-1 v = |L^-1 v|^2 and ln|S| = 2 sum ln L_ii).
/// `covariances`: `[batch, n, n]`, `labels`: `[batch, n]` -> `[batch]`.
pub fn covariance_loss(
    covariances: Tensor<3>,
    labels: Tensor<2>,
    log_det_weight: f64,
) -> Tensor<1> {
    let [batch, n, _] = covariances.dims();
    let entry = |i: usize, j: usize| -> Tensor<1> {
        covariances
            .clone()
            .narrow(1, i, 1)
            .narrow(2, j, 1)
            .reshape([batch])
    };
    // lower[i][j] for j <= i, each [batch].
    let mut lower: Vec<Vec<Tensor<1>>> = Vec::with_capacity(n);
    for i in 0..n {
        let mut row: Vec<Tensor<1>> = Vec::with_capacity(i + 1);
        for (j, above) in lower.iter().enumerate() {
            // L_ij = (S_ij - sum_k<j L_ik L_jk) / L_jj; `row` holds L_ik for k < j.
            let mut value = entry(i, j);
            for (a, b) in row.iter().zip(above) {
                value = value - a.clone() * b.clone();
            }
            row.push(value / above[j].clone());
        }
        // L_ii = sqrt(S_ii - sum_k<i L_ik^2); S is positive definite by construction, the
        // floor guards rounding.
        let mut diagonal = entry(i, i);
        for a in &row {
            diagonal = diagonal - a.clone().square();
        }
        row.push(diagonal.clamp_min(1e-12).sqrt());
        lower.push(row);
    }
    // Forward substitution L y = v; the loss is |y|^2.
    let mut solved: Vec<Tensor<1>> = Vec::with_capacity(n);
    let mut loss = Tensor::<1>::zeros([batch], &covariances.device());
    for (i, row) in lower.iter().enumerate() {
        let mut value = labels.clone().narrow(1, i, 1).reshape([batch]);
        for (l, y) in row.iter().zip(&solved) {
            value = value - l.clone() * y.clone();
        }
        let y = value / row[i].clone();
        loss = loss + y.clone().square();
        if log_det_weight != 0.0 {
            loss = loss + row[i].clone().log() * (2.0 * log_det_weight);
        }
        solved.push(y);
    }
    loss
}
