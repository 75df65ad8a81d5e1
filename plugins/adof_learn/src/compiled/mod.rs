//! The inference-only CPU forward pass of a trained covariance network.
//!
//! The inference-only forward pass of a trained [`CovarianceNet`] on the CPU, without
//! burn's tensor operations: batch norm folded into the conv weights, each 3x3 conv a
//! register-blocked direct convolution (`conv`), the dense layers and the covariance
//! layer on plain slices, vectorised with AVX2 and FMA where the CPU has them. A conv
//! computes only the pixels whose input differs from what an empty observation gives it
//! (an observation is mostly empty); the others keep the empty observation's output, the
//! same bits. Each input runs on its own with buffers reused across the batch (and kept
//! per thread), so a row's result does not depend on the batch it is in. An input may
//! come with its image's *encoding* from an earlier pass (the first dense layer's sums over
//! the convs' output, [`CompiledNet::forward_encoded`]): it then skips the convs and those
//! sums, with the same bits, which pays when only the fingers changed.
//! Same values as [`CovarianceNet::forward`] to about 1e-6 (summation order and the
//! folding round differently).

use crate::error::CompileError;
use burn::prelude::*;

mod conv;
mod dense;

use conv::{ConvLayer, ConvScratch};
use dense::DenseLayer;
#[cfg(target_arch = "x86_64")]
use dense::has_avx2_fma;

use crate::model::{CovarianceNet, DOFS, InputKind, POLAR_FEATURES};
use crate::observation::CHANNELS;

/// A [`CovarianceNet`] compiled for fast inference on the CPU ([`Self::forward_rows`]).
#[derive(Debug, Clone)]
pub struct CompiledNet {
    members: Vec<CompiledMember>,
    /// Length of one flat input row.
    input_len: usize,
    image_size: usize,
    extra_inputs: usize,
    vectors: usize,
    eps: f64,
    /// This compilation's number in the process (clones share it): what cached encodings
    /// of its inputs are kept under.
    id: u64,
}

/// Numbers the compiled networks of the process.
static COMPILED_NETS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// One member: conv blocks (images only), dense ReLU layers, the output layer.
#[derive(Debug, Clone)]
struct CompiledMember {
    convs: Vec<ConvLayer>,
    /// Width of the first dense layer, the member's part of an input's encoding (0
    /// without convs): the layer's sums over the convs' output.
    encoding_len: usize,
    dense: Vec<DenseLayer>,
    output: DenseLayer,
}

/// A tensor's values as `f32` in row-major order.
pub(crate) fn values<const D: usize>(tensor: Tensor<D>) -> Result<Vec<f32>, CompileError> {
    tensor
        .into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .map_err(|e| CompileError::Values(format!("{e:?}")))
}

thread_local! {
    /// Each thread's scratch buffers, kept from call to call (no allocation or zeroing of
    /// the large conv buffers per batch).
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// Scratch buffers of forward passes, reused across inputs and calls.
#[derive(Default)]
struct Scratch {
    /// Each conv layer's own (its output among them).
    convs: Vec<ConvScratch>,
    /// The batch's inputs of the current dense layer, `[batch, inputs]`.
    features: Vec<f32>,
    /// The batch's outputs of the current dense layer, `[batch, outputs]`.
    hidden: Vec<f32>,
    /// The batch's extra inputs, `[batch, extras]`.
    extras: Vec<f32>,
    /// Each member's output vectors, `[members][batch, k * 4]`.
    vectors: Vec<Vec<f32>>,
}

/// One input of [`CompiledNet::forward_inputs`]: its image (`[3, side, side]`) or
/// features, and the extra inputs that follow them in a flat row (the fingers).
#[derive(Debug, Clone, Copy)]
pub struct NetInput<'a> {
    /// The image or the features.
    pub main: &'a [f32],
    /// The extra inputs.
    pub extra: &'a [f32],
    /// This image's encoding from an earlier pass of the same network
    /// ([`CompiledNet::encoding_len`] values, as [`CompiledNet::forward_encoded`] gives
    /// them), which then stands in for the convs and most of the first dense layer;
    /// `None`: run them.
    pub encoding: Option<&'a [f32]>,
}

impl<'a> NetInput<'a> {
    /// A flat row's parts: its first `main` values, then the extras.
    pub fn of_row(row: &'a [f32], main: usize) -> Self {
        let (main, extra) = row.split_at(main.min(row.len()));
        Self {
            main,
            extra,
            encoding: None,
        }
    }
}

impl CompiledNet {
    /// Compiles a network (its weights copied out once); an error names what does not compile.
    pub fn new(network: &CovarianceNet) -> Result<Self, CompileError> {
        let members = network
            .members
            .iter()
            .map(|member| {
                // Each layer's output for an empty observation is the next one's background.
                let mut side = network.image_size;
                let mut background = vec![0.0; CHANNELS * side * side];
                let mut convs: Vec<ConvLayer> = Vec::new();
                for block in &member.blocks {
                    let layer = ConvLayer::from_block(&block.conv, &block.norm)?
                        .with_background(background, side);
                    background = layer.background_out().to_vec();
                    side /= 2;
                    convs.push(layer);
                }
                let dense: Vec<DenseLayer> = member
                    .dense
                    .iter()
                    .map(DenseLayer::from_linear)
                    .collect::<Result<_, CompileError>>()?;
                let output = DenseLayer::from_linear(&member.output)?;
                let first = dense.first().unwrap_or(&output);
                let cnn = network.input == InputKind::Cnn && !convs.is_empty();
                Ok(CompiledMember {
                    encoding_len: if cnn { first.width() } else { 0 },
                    convs,
                    dense,
                    output,
                })
            })
            .collect::<Result<Vec<_>, CompileError>>()?;
        let input_len = match network.input {
            InputKind::Cnn => CHANNELS * network.image_size * network.image_size,
            InputKind::Mlp => POLAR_FEATURES,
        } + network.extra_inputs;
        Ok(Self {
            members,
            input_len,
            image_size: network.image_size,
            extra_inputs: network.extra_inputs,
            vectors: network.vectors,
            eps: network.eps,
            id: COMPILED_NETS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// This compilation's number in the process (clones share it, nothing else does).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Length of an input's encoding: each member's first dense layer's sums over its
    /// convs' output, in turn, what that layer adds the extras to (0 without convs).
    pub fn encoding_len(&self) -> usize {
        self.members.iter().map(|m| m.encoding_len).sum()
    }

    /// Length of an input's main part (the image or the features).
    pub fn main_len(&self) -> usize {
        self.input_len - self.extra_inputs
    }

    /// The covariances of `batch` flat input rows (`rows`: `[batch, input_len]`), as
    /// `[batch, 4, 4]` row-major values, each S of trace 1; an error when `rows` does not
    /// hold `batch` rows of the network's input length.
    pub fn forward_rows(&self, rows: &[f32], batch: usize) -> Result<Vec<f32>, CompileError> {
        if rows.len() != batch * self.input_len {
            return Err(CompileError::InputLength {
                values: rows.len(),
                batch,
                row_len: self.input_len,
            });
        }
        let inputs: Vec<NetInput> = rows
            .chunks_exact(self.input_len.max(1))
            .map(|row| NetInput::of_row(row, self.main_len()))
            .collect();
        self.forward_inputs(&inputs)
    }

    /// The covariances of `inputs` as [`Self::forward_rows`] gives them, read where they
    /// lie; an error when an input's parts have other lengths than the network's.
    pub fn forward_inputs(&self, inputs: &[NetInput]) -> Result<Vec<f32>, CompileError> {
        self.forward_encoded(inputs, &mut Vec::new())
    }

    /// [`Self::forward_inputs`], leaving each input's encoding in `encodings` (`[batch,
    /// encoding_len]`): an input given with its encoding skips the convs and the first
    /// layer's sums over their output, with the same bits as run through them.
    pub fn forward_encoded(
        &self,
        inputs: &[NetInput],
        encodings: &mut Vec<f32>,
    ) -> Result<Vec<f32>, CompileError> {
        let encoding_len = self.encoding_len();
        if let Some(wrong) = inputs.iter().find(|i| {
            i.main.len() != self.main_len()
                || i.extra.len() != self.extra_inputs
                || i.encoding.is_some_and(|e| e.len() != encoding_len)
        }) {
            return Err(CompileError::InputLength {
                values: wrong.main.len() + wrong.extra.len(),
                batch: 1,
                row_len: self.input_len,
            });
        }
        let mut out = Vec::with_capacity(inputs.len() * DOFS * DOFS);
        let mut vectors = Vec::with_capacity(self.members.len() * self.vectors * DOFS);
        let width = self.vectors * DOFS;
        encodings.clear();
        encodings.resize(inputs.len() * encoding_len, 0.0);
        SCRATCH.with_borrow_mut(|scratch| {
            scratch.vectors.resize_with(self.members.len(), Vec::new);
            let mut offset = 0;
            for (index, member) in self.members.iter().enumerate() {
                let part = Encodings {
                    values: encodings,
                    width: encoding_len,
                    offset,
                };
                self.member_vectors(member, inputs, part, scratch);
                offset += member.encoding_len;
                std::mem::swap(&mut scratch.vectors[index], &mut scratch.hidden);
            }
            for b in 0..inputs.len() {
                vectors.clear();
                for member in &scratch.vectors {
                    vectors.extend_from_slice(&member[b * width..(b + 1) * width]);
                }
                out.extend(covariance_of(&vectors, self.eps));
            }
        });
        Ok(out)
    }

    /// One member's k vectors of each input, left in `scratch.hidden` (`[batch, k * 4]`):
    /// the dense layers on the whole batch, after the convs of each image (see
    /// [`Self::encoded_first_layer`]).
    fn member_vectors(
        &self,
        member: &CompiledMember,
        inputs: &[NetInput],
        encodings: Encodings,
        scratch: &mut Scratch,
    ) {
        let batch = inputs.len();
        let rest = if member.encoding_len > 0 {
            self.encoded_first_layer(member, inputs, encodings, scratch);
            1
        } else {
            scratch.features.clear();
            for input in inputs {
                scratch.features.extend_from_slice(input.main);
                scratch.features.extend_from_slice(input.extra);
            }
            0
        };
        let layers = member.dense.iter().map(|l| (l, true));
        for (layer, relu) in layers.chain([(&member.output, false)]).skip(rest) {
            layer.forward(&scratch.features, batch, &mut scratch.hidden, relu);
            std::mem::swap(&mut scratch.features, &mut scratch.hidden);
        }
        // The last layer's output, in `hidden` as the caller takes it.
        std::mem::swap(&mut scratch.features, &mut scratch.hidden);
    }

    /// The member's first layer on every image input, left in `scratch.features` (`[batch,
    /// width]`): its sums over the convs' output (`[c * side * side]`, as burn's flatten,
    /// then the extras) are the input's encoding. An input given with its encoding skips
    /// the convs and those sums; the others' are computed and copied to `encodings`. The
    /// extras' terms then follow in the same order, so either way each sum has the bits of
    /// one pass over the whole row.
    fn encoded_first_layer(
        &self,
        member: &CompiledMember,
        inputs: &[NetInput],
        encodings: Encodings,
        scratch: &mut Scratch,
    ) {
        if scratch.convs.len() < member.convs.len() {
            scratch
                .convs
                .resize_with(member.convs.len(), ConvScratch::default);
        }
        let first = member.dense.first().unwrap_or(&member.output);
        let features_len = member.convs.last().map_or(0, |l| l.background_out().len());
        scratch.features.clear();
        let mut computed = 0;
        for input in inputs.iter().filter(|i| i.encoding.is_none()) {
            let mut side = self.image_size;
            // The first conv reads the input's image where it lies, each next one the last
            // one's output, where it may differ from its background only where the last
            // one wrote.
            let (first_scratch, rest) = scratch.convs.split_at_mut(1);
            member.convs[0].forward(input.main, side, None, &mut first_scratch[0]);
            let mut last = &first_scratch[0];
            for (conv, layer_scratch) in member.convs[1..].iter().zip(rest) {
                side /= 2;
                conv.forward(last.output(), side, Some(last.written()), layer_scratch);
                last = layer_scratch;
            }
            scratch.features.extend_from_slice(last.output());
            computed += 1;
        }
        first.start(computed, &mut scratch.hidden);
        if computed > 0 {
            first.add(&scratch.features, 0..features_len, &mut scratch.hidden);
        }
        let width = first.width();
        let part = encodings.part(member.encoding_len);
        scratch.features.clear();
        scratch.extras.clear();
        let mut computed_rows = scratch.hidden.chunks_exact(width.max(1));
        for (b, input) in inputs.iter().enumerate() {
            let sums = match input.encoding {
                Some(encoding) => &encoding[part.clone()],
                None => computed_rows.next().unwrap_or_default(),
            };
            scratch.features.extend_from_slice(sums);
            encodings.values[b * encodings.width..][part.clone()].copy_from_slice(sums);
            scratch.extras.extend_from_slice(input.extra);
        }
        let extras = features_len..features_len + self.extra_inputs;
        first.add(&scratch.extras, extras, &mut scratch.features);
        if !member.dense.is_empty() {
            dense::relu_in_place(&mut scratch.features);
        }
    }
}

/// Where [`CompiledNet::member_vectors`] leaves one member's part of the encodings:
/// `values[b * width + offset..][..member's length]` for input `b`.
struct Encodings<'a> {
    values: &'a mut [f32],
    width: usize,
    offset: usize,
}

impl Encodings<'_> {
    /// The member's range within an encoding.
    fn part(&self, len: usize) -> std::ops::Range<usize> {
        self.offset..self.offset + len
    }
}

/// The covariance layer on `vectors` (`[k * 4]`): normalise each vector, average the outer
/// products, add `eps * I`, divide by the trace `1 + 4 eps` -> `[4 * 4]`.
fn covariance_of(vectors: &[f32], eps: f64) -> [f32; DOFS * DOFS] {
    let k = vectors.len() / DOFS;
    let mut sum = [0.0f32; DOFS * DOFS];
    for vector in vectors.chunks_exact(DOFS) {
        let norm = (vector.iter().map(|v| v * v).sum::<f32>() + 1e-12).sqrt();
        let unit: [f32; DOFS] = std::array::from_fn(|i| vector[i] / norm);
        for i in 0..DOFS {
            for j in 0..DOFS {
                sum[i * DOFS + j] += unit[i] * unit[j];
            }
        }
    }
    // As burn's scalar operations: eps as f32, the trace computed in f64.
    let trace = (1.0 + DOFS as f64 * eps) as f32;
    let eps = eps as f32;
    let mut out = [0.0f32; DOFS * DOFS];
    for i in 0..DOFS {
        for j in 0..DOFS {
            let identity = if i == j { eps } else { 0.0 };
            out[i * DOFS + j] = (sum[i * DOFS + j] / k as f32 + identity) / trace;
        }
    }
    out
}
