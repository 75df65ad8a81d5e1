//! The compiled network's dense layers on the whole batch at once.
//!
//! The compiled network's dense layers: `y = x W + b` on the whole batch, each row of
//! `W` read once for all inputs, vectorised with AVX2 and FMA where the CPU has them.

use crate::error::CompileError;

use super::values;

/// A dense layer `y = x W + b`.
#[derive(Debug, Clone)]
pub(super) struct DenseLayer {
    /// `[inputs, outputs]`, row-major (burn's `Linear` layout).
    weights: Vec<f32>,
    /// `[outputs]`.
    bias: Vec<f32>,
    /// Whether every weight is finite, so that a zero input adds nothing (`0 * w` is a
    /// zero) and can be skipped.
    finite: bool,
}

impl DenseLayer {
    /// Reads a burn `Linear` (weight `[d_input, d_output]`, optional bias).
    pub(super) fn from_linear(linear: &burn::nn::Linear) -> Result<Self, CompileError> {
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

    /// Number of outputs.
    pub(super) fn width(&self) -> usize {
        self.bias.len()
    }

    /// `outputs[batch, outputs] = inputs[batch, inputs] W + b`, then ReLU when `relu`.
    /// Each output is the sum its input alone gives, in the same order (the batch shares
    /// each row of `W` as it is read, nothing else).
    pub(super) fn forward(&self, inputs: &[f32], batch: usize, outputs: &mut Vec<f32>, relu: bool) {
        self.start(batch, outputs);
        self.add(inputs, 0..self.weights.len() / self.width().max(1), outputs);
        if relu {
            relu_in_place(outputs);
        }
    }

    /// `outputs[batch, outputs] = b`, the start of each output's sum.
    pub(super) fn start(&self, batch: usize, outputs: &mut Vec<f32>) {
        outputs.clear();
        for _ in 0..batch {
            outputs.extend_from_slice(&self.bias);
        }
    }

    /// `outputs[b] += inputs[b] W[rows]`: the terms of the input rows `rows` of `W`, in
    /// order (`inputs`: `[batch, rows.len()]`). Adding a sum's terms in two calls, the first
    /// rows then the rest, gives the bits of one call over all of them.
    pub(super) fn add(&self, inputs: &[f32], rows: std::ops::Range<usize>, outputs: &mut [f32]) {
        let width = self.width();
        let weights = &self.weights[rows.start * width..rows.end * width];
        multiply_add(inputs, weights, outputs, width, self.finite);
    }
}

/// ReLU on every value.
pub(super) fn relu_in_place(values: &mut [f32]) {
    for value in values.iter_mut() {
        *value = value.max(0.0);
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
pub(super) fn has_avx2_fma() -> bool {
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
