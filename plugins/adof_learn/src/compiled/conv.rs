//! The compiled 3x3 conv block: folded batch norm, a register-blocked convolution.
//!
//! The compiled 3x3 conv block: batch norm folded into the weights, a direct convolution
//! blocked as 8 output channels x 8 pixels in registers (vectorised with AVX2 and FMA
//! where the CPU has them, chosen at run time), then bias, ReLU and 2x2 max-pool. Pixels
//! whose whole input is the layer's background take its precomputed sums ([`background`]).

use super::values;
use crate::error::CompileError;

mod background;
mod padded;
#[cfg(target_arch = "x86_64")]
mod x86;

use std::sync::atomic::{AtomicU64, Ordering};

use background::{PixelRun, dirty_runs, pooled_bits};
use padded::PaddedInput;

/// Output channels (and pixels of a row) a kernel step holds in registers.
const BLOCK: usize = 8;

/// A 3x3 conv (same padding) with its batch norm folded in.
#[derive(Debug, Clone)]
pub(super) struct ConvLayer {
    in_channels: usize,
    out_channels: usize,
    /// `[blocks of 8 output channels][in_channels * 9][8]`, each output channel scaled by
    /// its norm's factor, channels past `out_channels` zero. Tap `(c * 3 + dy) * 3 + dx`.
    packed: Vec<f32>,
    /// `[out_channels]`: conv bias and norm shift together.
    bias: Vec<f32>,
    /// `[in_channels, side, side]`: the layer's input for an empty observation (zero for
    /// the first layer, the previous layer's [`ConvLayer::background_out`] after it);
    /// empty when not known (then every pixel is computed).
    background_in: Vec<f32>,
    /// `[out_channels, side / 2, side / 2]`: the layer's output for it.
    background_out: Vec<f32>,
    /// Tells this layer's output buffers from other layers' (a new one for each background).
    id: u64,
}

/// The next [`ConvLayer::id`].
static NEXT_LAYER_ID: AtomicU64 = AtomicU64::new(1);

fn next_layer_id() -> u64 {
    NEXT_LAYER_ID.fetch_add(1, Ordering::Relaxed)
}

/// Scratch space of one conv layer, reused across inputs.
#[derive(Debug, Default)]
pub(super) struct ConvScratch {
    /// The zero-padded input.
    padded: PaddedInput,
    /// The sums before pooling.
    sums: Vec<f32>,
    /// Per row, a bit per pixel that must be computed.
    rows: Vec<u64>,
    /// The output pixels the kernel computes.
    runs: Vec<PixelRun>,
    /// The output, kept from call to call: the background's except where `written` says.
    output: Vec<f32>,
    /// The [`ConvLayer::id`] whose background `output` holds.
    owner: u64,
    /// Per output row, a bit per pixel the last call wrote (elsewhere the output is the
    /// background's): where the next layer's input may differ from its background.
    written: Vec<u64>,
}

impl ConvScratch {
    /// The last output, `[out_channels, side / 2, side / 2]`.
    pub(super) fn output(&self) -> &[f32] {
        &self.output
    }

    /// Per row of the last output, a bit per pixel that may differ from the background's.
    pub(super) fn written(&self) -> &[u64] {
        &self.written
    }
}

impl ConvLayer {
    /// Folds a conv block's batch norm (inference statistics) into its 3x3 conv.
    pub(super) fn from_block(
        conv: &burn::nn::conv::Conv2d,
        norm: &burn::nn::BatchNorm,
    ) -> Result<Self, CompileError> {
        let weight = conv.weight.val();
        let [out_channels, in_channels, kh, kw] = weight.dims();
        if [kh, kw] != [3, 3]
            || conv.stride != [1, 1]
            || conv.dilation != [1, 1]
            || conv.groups != 1
        {
            return Err(CompileError::UnsupportedConv {
                kernel: [kh, kw],
                stride: conv.stride,
                dilation: conv.dilation,
                groups: conv.groups,
            });
        }
        let conv_bias = match &conv.bias {
            Some(bias) => values(bias.val())?,
            None => vec![0.0; out_channels],
        };
        let gamma = values(norm.gamma.val())?;
        let beta = values(norm.beta.val())?;
        let mean = values(norm.running_mean.value())?;
        let var = values(norm.running_var.value())?;
        let weights = values(weight)?;
        let taps = in_channels * 9;
        let blocks = out_channels.div_ceil(BLOCK);
        let mut packed = vec![0.0f32; blocks * taps * BLOCK];
        let mut bias = Vec::with_capacity(out_channels);
        for c in 0..out_channels {
            let scale = f64::from(gamma[c]) / (f64::from(var[c]) + norm.epsilon).sqrt();
            for tap in 0..taps {
                let w = f64::from(weights[c * taps + tap]) * scale;
                packed[((c / BLOCK) * taps + tap) * BLOCK + c % BLOCK] = w as f32;
            }
            let shift = (f64::from(conv_bias[c]) - f64::from(mean[c])) * scale + f64::from(beta[c]);
            bias.push(shift as f32);
        }
        Ok(Self {
            in_channels,
            out_channels,
            bias,
            background_in: Vec::new(),
            background_out: Vec::new(),
            id: next_layer_id(),
            packed,
        })
    }

    /// The layer with `input` (`[in_channels, side, side]`, what an empty observation
    /// gives it) as its background: its output for it is computed here, whole.
    pub(super) fn with_background(mut self, input: Vec<f32>, side: usize) -> Self {
        // Without a background every pixel is computed.
        self.background_in.clear();
        self.background_out.clear();
        let mut scratch = ConvScratch::default();
        self.forward(&input, side, None, &mut scratch);
        let output = std::mem::take(&mut scratch.output);
        self.background_in = input;
        self.background_out = output;
        // A new background: buffers that hold the old one's output are not this layer's.
        self.id = next_layer_id();
        self
    }

    /// The output where the observation is empty: the next layer's background.
    pub(super) fn background_out(&self) -> &[f32] {
        &self.background_out
    }

    /// `input[in_channels, side, side]` -> `[out_channels, side / 2, side / 2]`: conv,
    /// bias, ReLU, 2x2 max-pool; the kernel and the pool run only where the input is not
    /// all background around a pool window, the rest is the background's output (the same
    /// bits the kernel and pool would give). `changed`: per input row, a bit per pixel
    /// where the input may differ from the background (the previous layer's
    /// [`ConvScratch::written`]); `None`: anywhere. The output stays in `scratch`
    /// ([`ConvScratch::output`]).
    pub(super) fn forward(
        &self,
        input: &[f32],
        side: usize,
        changed: Option<&[u64]>,
        scratch: &mut ConvScratch,
    ) {
        let ConvScratch {
            padded,
            sums,
            rows,
            runs,
            output,
            owner,
            written,
        } = scratch;
        let half = side / 2;
        self.restore_background(output, owner, written, half);
        let computed = dirty_runs(input, side, &self.background_in, changed, rows, runs);
        pooled_bits(rows, written);
        if computed == 0 {
            return;
        }
        let padded = padded.fill_rows(input, self.in_channels, side, runs);
        let blocks = self.out_channels.div_ceil(BLOCK);
        // The kernel writes the sums of the runs, and only those are read.
        let len = blocks * BLOCK * side * side;
        if sums.len() < len {
            sums.resize(len, 0.0);
        }
        let sums = &mut sums[..len];
        convolve(&self.packed, self.in_channels, side, padded, runs, sums);
        // Each run's pool windows: relu(max + bias) (ReLU and a common bias commute with
        // the max, so pool first).
        let pixels = side * side;
        let pooled = output.chunks_exact_mut(half * half);
        for ((plane, bias), target) in sums.chunks_exact(pixels).zip(&self.bias).zip(pooled) {
            // The runs come in pairs of rows: the upper row's runs cover both.
            for run in runs.iter().filter(|run| run.y % 2 == 0 && run.y + 1 < side) {
                let upper = &plane[run.y * side + run.x0..run.y * side + run.x1];
                let lower = &plane[(run.y + 1) * side + run.x0..(run.y + 1) * side + run.x1];
                let at = run.y / 2 * half + run.x0 / 2;
                let pooled = upper
                    .chunks_exact(2)
                    .zip(lower.chunks_exact(2))
                    .map(|(u, l)| (u[0].max(u[1]).max(l[0].max(l[1])) + bias).max(0.0));
                for (out, value) in target[at..].iter_mut().zip(pooled) {
                    *out = value;
                }
            }
        }
    }

    /// Makes `output` (`[out_channels, half, half]`) the background's output again: whole
    /// when it holds another layer's (or none), else only the rows the last call wrote.
    /// Without a known background every pixel is computed, so nothing needs restoring.
    fn restore_background(
        &self,
        output: &mut Vec<f32>,
        owner: &mut u64,
        written: &[u64],
        half: usize,
    ) {
        let len = self.out_channels * half * half;
        if self.background_out.len() != len {
            output.clear();
            output.resize(len, 0.0);
            *owner = 0;
            return;
        }
        if *owner != self.id || output.len() != len || written.len() != half {
            output.clear();
            output.extend_from_slice(&self.background_out);
            *owner = self.id;
            return;
        }
        for (plane, empty) in output
            .chunks_exact_mut(half * half)
            .zip(self.background_out.chunks_exact(half * half))
        {
            for (y, &bits) in written.iter().enumerate() {
                if bits != 0 {
                    let x0 = (bits.trailing_zeros() as usize).min(half);
                    let x1 = (64 - bits.leading_zeros() as usize).min(half);
                    let row = y * half;
                    plane[row + x0..row + x1].copy_from_slice(&empty[row + x0..row + x1]);
                }
            }
        }
    }
}

/// The sums of the conv at the pixels of `runs`, in `sums[blocks * 8, side, side]`, from
/// `padded[channels, side + 2, side + 2]`, on the widest vector unit the CPU has.
fn convolve(
    packed: &[f32],
    channels: usize,
    side: usize,
    padded: &[f32],
    runs: &[PixelRun],
    sums: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if super::has_avx2_fma() {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has the features the function is compiled for.
            unsafe { x86::convolve_avx512(packed, channels, side, padded, runs, sums) };
        } else {
            // SAFETY: as above.
            unsafe { x86::convolve_avx2(packed, channels, side, padded, runs, sums) };
        }
        return;
    }
    convolve_blocks::<false>(packed, channels, side, padded, runs, sums);
}

/// Each tap's offset in `padded[channels, side + 2, side + 2]` from the top-left source
/// pixel of an output pixel: tap `(c * 3 + dy) * 3 + dx`.
fn tap_offsets(channels: usize, side: usize) -> Vec<usize> {
    let wide = side + 2;
    (0..channels * 9)
        .map(|tap| {
            let (c, dy, dx) = (tap / 9, tap / 3 % 3, tap % 3);
            c * wide * wide + dy * wide + dx
        })
        .collect()
}

/// The direct convolution: for each block of 8 output channels and each 8 pixels of a
/// run (or fewer at its end), 64 sums in registers over all `channels * 9` taps. `FUSED`:
/// multiply-adds with one rounding (`f32::mul_add`, only where the CPU has FMA).
#[inline(always)]
fn convolve_blocks<const FUSED: bool>(
    packed: &[f32],
    channels: usize,
    side: usize,
    padded: &[f32],
    runs: &[PixelRun],
    sums: &mut [f32],
) {
    let wide = side + 2;
    let taps = channels * 9;
    let offsets = tap_offsets(channels, side);
    let pixels = side * side;
    for (block, weights) in packed.chunks_exact(taps * BLOCK).enumerate() {
        for &PixelRun { y, x0, x1 } in runs {
            for x0 in (x0..x1).step_by(BLOCK) {
                let run = BLOCK.min(x1 - x0);
                let base = y * wide + x0;
                let mut acc = [[0.0f32; BLOCK]; BLOCK];
                for (tap_weights, &offset) in weights.chunks_exact(BLOCK).zip(&offsets) {
                    let start = base + offset;
                    // A full vector even for a shorter run: `pad` leaves BLOCK spare zeros
                    // at the end, and lanes past `run` are not stored.
                    let source: &[f32; BLOCK] = padded[start..start + BLOCK].try_into().unwrap();
                    let tap_weights: &[f32; BLOCK] = tap_weights.try_into().unwrap();
                    for (lane, &w) in acc.iter_mut().zip(tap_weights) {
                        for (a, &s) in lane.iter_mut().zip(source) {
                            *a = if FUSED { w.mul_add(s, *a) } else { *a + w * s };
                        }
                    }
                }
                for (c, lane) in acc.iter().enumerate() {
                    let at = (block * BLOCK + c) * pixels + y * side + x0;
                    sums[at..at + run].copy_from_slice(&lane[..run]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::background::all_pixels;
    use super::*;

    /// The plain sums of a 3x3 conv with zero padding, straight from the definition.
    fn reference(
        weights: &[f32],
        channels: usize,
        outputs: usize,
        side: usize,
        input: &[f32],
    ) -> Vec<f32> {
        let mut sums = vec![0.0f32; outputs * side * side];
        for o in 0..outputs {
            for y in 0..side {
                for x in 0..side {
                    let mut sum = 0.0;
                    for c in 0..channels {
                        for dy in 0..3 {
                            for dx in 0..3 {
                                let (sy, sx) = ((y + dy) as isize - 1, (x + dx) as isize - 1);
                                if (0..side as isize).contains(&sy)
                                    && (0..side as isize).contains(&sx)
                                {
                                    let w = weights[((o * channels + c) * 3 + dy) * 3 + dx];
                                    sum += w * input[(c * side + sy as usize) * side + sx as usize];
                                }
                            }
                        }
                    }
                    sums[(o * side + y) * side + x] = sum;
                }
            }
        }
        sums
    }

    #[test]
    fn both_kernels_give_the_definitions_sums_for_any_channel_count_and_side() {
        // 5 outputs leave a block part empty; side 6 leaves a run of 6 pixels; rows of 24,
        // 30 and 64 take every tile (runs of 32, 16 and 8 pixels and a short run).
        for (channels, outputs, side) in [
            (3usize, 8usize, 16usize),
            (2, 5, 6),
            (4, 12, 8),
            (3, 16, 24),
            (2, 9, 30),
            (3, 8, 64),
            (2, 8, 62),
        ] {
            let taps = channels * 9;
            let mut value = 0.37f32;
            let mut next = || {
                value = (value * 7.31 + 0.113).fract();
                value - 0.5
            };
            let weights: Vec<f32> = (0..outputs * taps).map(|_| next()).collect();
            let input: Vec<f32> = (0..channels * side * side).map(|_| next()).collect();
            let blocks = outputs.div_ceil(BLOCK);
            let mut packed = vec![0.0f32; blocks * taps * BLOCK];
            for o in 0..outputs {
                for tap in 0..taps {
                    packed[((o / BLOCK) * taps + tap) * BLOCK + o % BLOCK] =
                        weights[o * taps + tap];
                }
            }
            let mut runs = Vec::new();
            all_pixels(side, &mut runs);
            let mut padding = PaddedInput::default();
            let padded = padding.fill_rows(&input, channels, side, &runs);
            let expected = reference(&weights, channels, outputs, side, &input);
            let mut plain = vec![0.0f32; blocks * BLOCK * side * side];
            convolve_blocks::<false>(&packed, channels, side, padded, &runs, &mut plain);
            let mut dispatched = plain.clone();
            convolve(&packed, channels, side, padded, &runs, &mut dispatched);
            #[cfg(target_arch = "x86_64")]
            if crate::compiled::has_avx2_fma() {
                // Each x86 kernel does the same multiply-adds in the same order: the same bits.
                let mut fused = vec![0.0f32; blocks * BLOCK * side * side];
                convolve_blocks::<true>(&packed, channels, side, padded, &runs, &mut fused);
                assert_eq!(fused, dispatched, "{channels} {outputs} {side}");
                let mut tiled = vec![0.0f32; fused.len()];
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                unsafe { x86::convolve_avx2(&packed, channels, side, padded, &runs, &mut tiled) };
                assert_eq!(fused, tiled, "AVX2 {channels} {outputs} {side}");
                if std::arch::is_x86_feature_detected!("avx512f") {
                    tiled.fill(0.0);
                    // SAFETY: the CPU has AVX-512F too.
                    unsafe {
                        x86::convolve_avx512(&packed, channels, side, padded, &runs, &mut tiled)
                    };
                    assert_eq!(fused, tiled, "AVX-512 {channels} {outputs} {side}");
                }
            }
            for (i, e) in expected.iter().enumerate() {
                assert!(
                    (plain[i] - e).abs() < 1e-5,
                    "{channels} {outputs} {side} at {i}"
                );
                assert!(
                    (dispatched[i] - e).abs() < 1e-5,
                    "{channels} {outputs} {side} at {i}"
                );
            }
        }
    }
}
