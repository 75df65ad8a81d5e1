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
        Ok(Self {
            weights: values(weight)?,
            bias,
        })
    }

    /// `output[outputs] = input[inputs] W + b`, then ReLU when `relu`.
    fn forward(&self, input: &[f32], output: &mut Vec<f32>, relu: bool) {
        output.clear();
        output.extend_from_slice(&self.bias);
        multiply_add(input, &self.weights, output);
        if relu {
            for value in output.iter_mut() {
                *value = value.max(0.0);
            }
        }
    }
}

/// `output += input W` for `W[input.len(), output.len()]` row-major, on the widest vector
/// unit the CPU has.
fn multiply_add(input: &[f32], weights: &[f32], output: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { multiply_add_avx2(input, weights, output) };
        return;
    }
    multiply_add_rows::<false>(input, weights, output);
}

/// Whether the CPU has AVX2 and FMA, which the `*_avx2` kernels are compiled for.
#[cfg(target_arch = "x86_64")]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// [`multiply_add_rows`] compiled for AVX2 with fused multiply-adds.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn multiply_add_avx2(input: &[f32], weights: &[f32], output: &mut [f32]) {
    multiply_add_rows::<true>(input, weights, output);
}

/// `output += input W`, one row of `W` at a time (contiguous, so it vectorises). `FUSED`:
/// multiply-adds with one rounding (only where the CPU has FMA).
#[inline(always)]
fn multiply_add_rows<const FUSED: bool>(input: &[f32], weights: &[f32], output: &mut [f32]) {
    for (&x, row) in input.iter().zip(weights.chunks_exact(output.len())) {
        for (out, &w) in output.iter_mut().zip(row) {
            *out = if FUSED {
                x.mul_add(w, *out)
            } else {
                *out + x * w
            };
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
    /// The current layer's input.
    image: Vec<f32>,
    /// The current layer's output.
    next: Vec<f32>,
    /// Each conv layer's own.
    convs: Vec<ConvScratch>,
    /// A member's output vectors.
    vectors: Vec<f32>,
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
        let mut out = Vec::with_capacity(batch * DOFS * DOFS);
        let mut vectors = Vec::with_capacity(self.members.len() * self.vectors * DOFS);
        SCRATCH.with_borrow_mut(|scratch| {
            for row in rows.chunks_exact(self.input_len.max(1)) {
                vectors.clear();
                for member in &self.members {
                    self.member_vectors(member, row, scratch);
                    vectors.extend_from_slice(&scratch.vectors);
                }
                out.extend(covariance_of(&vectors, self.eps));
            }
        });
        Ok(out)
    }

    /// One member's k vectors of one input row, left in `scratch.vectors` (`[k * 4]`).
    fn member_vectors(&self, member: &CompiledMember, row: &[f32], scratch: &mut Scratch) {
        let mut current = std::mem::take(&mut scratch.image);
        current.clear();
        match self.input {
            InputKind::Cnn => {
                let pixels = CHANNELS * self.image_size * self.image_size;
                let mut side = self.image_size;
                for (index, conv) in member.convs.iter().enumerate() {
                    // The first conv reads the row's image where it lies.
                    let input = if index == 0 { &row[..pixels] } else { &current };
                    if scratch.convs.len() <= index {
                        scratch.convs.resize_with(index + 1, ConvScratch::default);
                    }
                    let layer_scratch = &mut scratch.convs[index];
                    conv.forward(input, side, layer_scratch, &mut scratch.next);
                    std::mem::swap(&mut current, &mut scratch.next);
                    side /= 2;
                }
                if member.convs.is_empty() {
                    current.extend_from_slice(&row[..pixels]);
                }
                // [c * side * side + extra], as burn's flatten then concatenation.
                current.extend_from_slice(&row[pixels..pixels + self.extra_inputs]);
            }
            InputKind::Mlp => current.extend_from_slice(row),
        }
        for layer in &member.dense {
            layer.forward(&current, &mut scratch.next, true);
            std::mem::swap(&mut current, &mut scratch.next);
        }
        member.output.forward(&current, &mut scratch.vectors, false);
        scratch.image = current;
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
