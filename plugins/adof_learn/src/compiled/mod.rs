//! The inference-only forward pass of a trained [`CovarianceNet`] on the CPU, without
//! burn's tensor operations: batch norm folded into the conv weights, each 3x3 conv a
//! register-blocked direct convolution ([`conv`]), the dense layers and the covariance
//! layer on plain slices, vectorised with AVX2 and FMA where the CPU has them. A conv
//! computes only the pixels whose input differs from what an empty observation gives it
//! (an observation is mostly empty); the others keep the empty observation's output, the
//! same bits. Each input runs on its own with buffers reused across the batch (and kept
//! per thread), so a row's result does not depend on the batch it is in.
//! Same values as [`CovarianceNet::forward`] to about 1e-6 (summation order and the
//! folding round differently).

use crate::error::CompileError;
use burn::prelude::*;

mod conv;

use conv::{ConvLayer, ConvScratch};

use crate::model::{CovarianceNet, DOFS, InputKind, POLAR_FEATURES};
use crate::observation::CHANNELS;

/// A [`CovarianceNet`] compiled for fast inference on the CPU ([`Self::forward_rows`]).
#[derive(Debug, Clone)]
pub struct CompiledNet {
    members: Vec<CompiledMember>,
    /// Length of one flat input row.
    input_len: usize,
    input: InputKind,
    image_size: usize,
    extra_inputs: usize,
    vectors: usize,
    eps: f64,
}

/// One member: conv blocks (images only), dense ReLU layers, the output layer.
#[derive(Debug, Clone)]
struct CompiledMember {
    convs: Vec<ConvLayer>,
    dense: Vec<DenseLayer>,
    output: DenseLayer,
}

/// A dense layer `y = x W + b`.
#[derive(Debug, Clone)]
struct DenseLayer {
    /// `[inputs, outputs]`, row-major (burn's `Linear` layout).
    weights: Vec<f32>,
    /// `[outputs]`.
    bias: Vec<f32>,
    /// Whether every weight is finite, so that a zero input adds nothing (`0 * w` is a
    /// zero) and can be skipped.
    finite: bool,
}

/// A tensor's values as `f32` in row-major order.
pub(crate) fn values<const D: usize>(tensor: Tensor<D>) -> Result<Vec<f32>, CompileError> {
    tensor
        .into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .map_err(|e| CompileError::Values(format!("{e:?}")))
}

impl DenseLayer {
    /// Reads a burn `Linear` (weight `[d_input, d_output]`, optional bias).
    fn from_linear(linear: &burn::nn::Linear) -> Result<Self, CompileError> {
        let weight = linear.weight.val();
        let [_, outputs] = weight.dims();
        let bias = match &linear.bias {
            Some(bias) => values(bias.val())?,
            None => vec![0.0; outputs],
        };
        let weights = values(weight)?;
        Ok(Self {
            finite: weights.iter().all(|w| w.is_finite()),
            weights,
            bias,
        })
    }

    /// `outputs[batch, outputs] = inputs[batch, inputs] W + b`, then ReLU when `relu`.
    /// Each output is the sum its input alone gives, in the same order (the batch shares
    /// each row of `W` as it is read, nothing else).
    fn forward(&self, inputs: &[f32], batch: usize, outputs: &mut Vec<f32>, relu: bool) {
        outputs.clear();
        for _ in 0..batch {
            outputs.extend_from_slice(&self.bias);
        }
        multiply_add(inputs, &self.weights, outputs, self.bias.len(), self.finite);
        if relu {
            for value in outputs.iter_mut() {
                *value = value.max(0.0);
            }
        }
    }
}

/// `outputs[b] += inputs[b] W` for each of the batch's rows, `W[inputs, width]` row-major,
/// on the widest vector unit the CPU has. `skip_zeros`: a zero input's row of `W` is not
/// added (only for finite weights, where it adds zeros: a sum that is not zero keeps its
/// bits, a zero one at most its sign, which the next ReLU or sum erases).
fn multiply_add(
    inputs: &[f32],
    weights: &[f32],
    outputs: &mut [f32],
    width: usize,
    skip_zeros: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { multiply_add_avx2(inputs, weights, outputs, width, skip_zeros) };
        return;
    }
    multiply_add_rows::<false>(inputs, weights, outputs, width, skip_zeros);
}

/// Whether the CPU has AVX2 and FMA, which the `*_avx2` kernels are compiled for.
#[cfg(target_arch = "x86_64")]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// [`multiply_add_rows`] compiled for AVX2 with fused multiply-adds.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn multiply_add_avx2(
    inputs: &[f32],
    weights: &[f32],
    outputs: &mut [f32],
    width: usize,
    skip_zeros: bool,
) {
    multiply_add_rows::<true>(inputs, weights, outputs, width, skip_zeros);
}

/// `outputs[b] += inputs[b] W`, one row of `W` at a time (contiguous, so it vectorises)
/// for the whole batch. `FUSED`: multiply-adds with one rounding (only where the CPU has
/// FMA).
#[inline(always)]
fn multiply_add_rows<const FUSED: bool>(
    inputs: &[f32],
    weights: &[f32],
    outputs: &mut [f32],
    width: usize,
    skip_zeros: bool,
) {
    let depth = weights.len() / width.max(1);
    debug_assert_eq!(inputs.len(), outputs.len() / width.max(1) * depth);
    for (i, row) in weights.chunks_exact(width).enumerate() {
        for (b, output) in outputs.chunks_exact_mut(width).enumerate() {
            let x = inputs[b * depth + i];
            if skip_zeros && x == 0.0 {
                continue;
            }
            for (out, &w) in output.iter_mut().zip(row) {
                *out = if FUSED {
                    x.mul_add(w, *out)
                } else {
                    *out + x * w
                };
            }
        }
    }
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
}

impl<'a> NetInput<'a> {
    /// A flat row's parts: its first `main` values, then the extras.
    pub fn of_row(row: &'a [f32], main: usize) -> Self {
        let (main, extra) = row.split_at(main.min(row.len()));
        Self { main, extra }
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
                Ok(CompiledMember {
                    convs,
                    dense: member
                        .dense
                        .iter()
                        .map(DenseLayer::from_linear)
                        .collect::<Result<_, CompileError>>()?,
                    output: DenseLayer::from_linear(&member.output)?,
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
            input: network.input,
            image_size: network.image_size,
            extra_inputs: network.extra_inputs,
            vectors: network.vectors,
            eps: network.eps,
        })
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
        if let Some(wrong) = inputs
            .iter()
            .find(|i| i.main.len() != self.main_len() || i.extra.len() != self.extra_inputs)
        {
            return Err(CompileError::InputLength {
                values: wrong.main.len() + wrong.extra.len(),
                batch: 1,
                row_len: self.input_len,
            });
        }
        let mut out = Vec::with_capacity(inputs.len() * DOFS * DOFS);
        let mut vectors = Vec::with_capacity(self.members.len() * self.vectors * DOFS);
        let width = self.vectors * DOFS;
        SCRATCH.with_borrow_mut(|scratch| {
            scratch.vectors.resize_with(self.members.len(), Vec::new);
            for (index, member) in self.members.iter().enumerate() {
                self.member_vectors(member, inputs, scratch);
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
    /// the convs input by input, then the dense layers on the whole batch.
    fn member_vectors(&self, member: &CompiledMember, inputs: &[NetInput], scratch: &mut Scratch) {
        scratch.features.clear();
        for input in inputs {
            match self.input {
                InputKind::Cnn if !member.convs.is_empty() => {
                    if scratch.convs.len() < member.convs.len() {
                        scratch
                            .convs
                            .resize_with(member.convs.len(), ConvScratch::default);
                    }
                    let mut side = self.image_size;
                    // The first conv reads the input's image where it lies, each next one
                    // the last one's output, where it may differ from its background only
                    // where the last one wrote.
                    let (first, rest) = scratch.convs.split_at_mut(1);
                    member.convs[0].forward(input.main, side, None, &mut first[0]);
                    let mut last = &first[0];
                    for (conv, layer_scratch) in member.convs[1..].iter().zip(rest) {
                        side /= 2;
                        conv.forward(last.output(), side, Some(last.written()), layer_scratch);
                        last = layer_scratch;
                    }
                    // [c * side * side + extra], as burn's flatten then concatenation.
                    scratch.features.extend_from_slice(last.output());
                }
                InputKind::Cnn | InputKind::Mlp => scratch.features.extend_from_slice(input.main),
            }
            scratch.features.extend_from_slice(input.extra);
        }
        let batch = inputs.len();
        for layer in &member.dense {
            layer.forward(&scratch.features, batch, &mut scratch.hidden, true);
            std::mem::swap(&mut scratch.features, &mut scratch.hidden);
        }
        member
            .output
            .forward(&scratch.features, batch, &mut scratch.hidden, false);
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
