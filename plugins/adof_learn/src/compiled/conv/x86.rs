//! The x86-64 kernels of the compiled conv on AVX2, FMA and AVX-512F.
//!
//! The x86-64 kernels of the compiled 3x3 conv: register tiles of output channels x
//! pixel runs on AVX2 with FMA, and on AVX-512F where the CPU has it, each sum the same
//! multiply-adds in the same order as the portable kernel's fused path (bit for bit).

use std::arch::x86_64::*;

use super::{BLOCK, PixelRun, tap_offsets};

/// Pixels of a 512-bit run.
const WIDE_RUN: usize = 2 * BLOCK;

/// The direct convolution on AVX2 with fused multiply-adds: the same sums as
/// [`super::convolve_blocks`] with `FUSED`, tiled as 4 output channels x 2 runs of 8
/// pixels in registers where a row has room for two runs (6 vector loads for 8
/// multiply-adds, where an 8 x 8 tile loads 9), else as 8 channels x 1 run.
#[target_feature(enable = "avx2,fma")]
pub(super) fn convolve_avx2(
    packed: &[f32],
    channels: usize,
    side: usize,
    padded: &[f32],
    runs: &[PixelRun],
    sums: &mut [f32],
) {
    convolve_tiled::<false>(packed, channels, side, padded, runs, sums);
}

/// [`convolve_avx2`] with 512-bit tiles (8 channels x 2 or 1 runs of 16 pixels) where a
/// row has room for a run of 16: the same sums bit for bit.
#[target_feature(enable = "avx512f,avx2,fma")]
pub(super) fn convolve_avx512(
    packed: &[f32],
    channels: usize,
    side: usize,
    padded: &[f32],
    runs: &[PixelRun],
    sums: &mut [f32],
) {
    convolve_tiled::<true>(packed, channels, side, padded, runs, sums);
}

/// The tiled convolution at the pixels of `runs`, in `sums[blocks * 8, side, side]`, from
/// `padded[channels, side + 2, side + 2]`; 512-bit tiles first when `AVX512` (only
/// inlined into a caller with the features of the tiles it runs).
#[inline(always)]
fn convolve_tiled<const AVX512: bool>(
    packed: &[f32],
    channels: usize,
    side: usize,
    padded: &[f32],
    runs: &[PixelRun],
    sums: &mut [f32],
) {
    let wide = side + 2;
    let taps = channels * 9;
    let pixels = side * side;
    let blocks = packed.len() / (taps * BLOCK);
    // Every vector a tile reads or writes lies inside the buffers (`pad` leaves BLOCK spare
    // zeros past the last plane for a short run's full-vector read).
    assert!(padded.len() >= channels * wide * wide + BLOCK);
    assert!(sums.len() >= blocks * BLOCK * pixels && packed.len() == blocks * taps * BLOCK);
    assert!(
        runs.iter()
            .all(|r| r.y < side && r.x0 < r.x1 && r.x1 <= side)
    );
    let offsets = tap_offsets(channels, side);
    let tile = ConvTile {
        offsets: &offsets,
        padded,
        pixels,
    };
    for block in 0..blocks {
        let weights = &packed[block * taps * BLOCK..(block + 1) * taps * BLOCK];
        let first = block * BLOCK;
        for &PixelRun { y, x0, x1 } in runs {
            let (source, target) = (y * wide, y * side);
            let mut x0 = x0;
            if AVX512 {
                while x0 + 2 * WIDE_RUN <= x1 {
                    // SAFETY: two runs of 16 inside row y, in the bounds checked above; the
                    // CPU has AVX-512F (this function is inlined only where it does).
                    unsafe { tile.run512::<2>(weights, source + x0, first, target + x0, sums) };
                    x0 += 2 * WIDE_RUN;
                }
                while x0 + WIDE_RUN <= x1 {
                    // SAFETY: as above, one run of 16.
                    unsafe { tile.run512::<1>(weights, source + x0, first, target + x0, sums) };
                    x0 += WIDE_RUN;
                }
            }
            while x0 + 2 * BLOCK <= x1 {
                for quad in [0, 4] {
                    // SAFETY: a pair of runs of 8 inside row y, in the bounds checked above.
                    unsafe {
                        tile.run::<4, 2>(
                            weights,
                            quad,
                            source + x0,
                            first + quad,
                            target + x0,
                            2 * BLOCK,
                            sums,
                        )
                    };
                }
                x0 += 2 * BLOCK;
            }
            while x0 < x1 {
                let run = BLOCK.min(x1 - x0);
                // SAFETY: one run inside row y (its read may pass the row's end, at most
                // into the spare zeros; only `run` lanes are stored).
                unsafe { tile.run::<8, 1>(weights, 0, source + x0, first, target + x0, run, sums) };
                x0 += BLOCK;
            }
        }
    }
}

/// What every tile of one conv shares.
struct ConvTile<'a> {
    /// Each tap's offset in `padded` from the tile's top-left source pixel.
    offsets: &'a [usize],
    padded: &'a [f32],
    /// Pixels of one output channel's plane.
    pixels: usize,
}

impl ConvTile<'_> {
    /// The sums of output channels `first_channel..+CHANNELS` (lanes `lane..+CHANNELS` of
    /// each tap's 8 in the block's `weights`) at `RUNS` runs of 8 pixels from `source` in
    /// `padded` and `target` in each channel's plane of `sums`; the first `store` pixels
    /// are stored.
    ///
    /// # Safety
    /// The CPU has AVX2 and FMA; `source + offset + 8 * RUNS <= padded.len()` for every
    /// tap's offset; `(first_channel + CHANNELS - 1) * pixels + target + store <=
    /// sums.len()`; `store` is `8 * RUNS` or at most 8.
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn run<const CHANNELS: usize, const RUNS: usize>(
        &self,
        weights: &[f32],
        lane: usize,
        source: usize,
        first_channel: usize,
        target: usize,
        store: usize,
        sums: &mut [f32],
    ) {
        // SAFETY: the reads and writes stay inside the bounds the caller guarantees; the
        // weights' reads inside `weights` (checked).
        unsafe {
            let mut acc = [[_mm256_setzero_ps(); RUNS]; CHANNELS];
            let padded = self.padded.as_ptr();
            for (tap_weights, &offset) in weights.chunks_exact(BLOCK).zip(self.offsets) {
                let at = padded.add(source + offset);
                let inputs: [__m256; RUNS] =
                    std::array::from_fn(|r| _mm256_loadu_ps(at.add(r * BLOCK)));
                for (lanes, w) in acc.iter_mut().zip(&tap_weights[lane..lane + CHANNELS]) {
                    let w = _mm256_broadcast_ss(w);
                    for (a, &input) in lanes.iter_mut().zip(&inputs) {
                        *a = _mm256_fmadd_ps(w, input, *a);
                    }
                }
            }
            for (c, lanes) in acc.iter().enumerate() {
                let plane = (first_channel + c) * self.pixels + target;
                if store == RUNS * BLOCK {
                    for (r, lane) in lanes.iter().enumerate() {
                        _mm256_storeu_ps(sums.as_mut_ptr().add(plane + r * BLOCK), *lane);
                    }
                } else {
                    // The first `store` lanes only (a masked store, no copy through memory).
                    let lanes_stored = _mm256_cmpgt_epi32(
                        _mm256_set1_epi32(store as i32),
                        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                    );
                    _mm256_maskstore_ps(sums.as_mut_ptr().add(plane), lanes_stored, lanes[0]);
                }
            }
        }
    }

    /// The sums of the block's 8 output channels from `first_channel` at `RUNS` runs of 16
    /// pixels from `source` in `padded` and `target` in each channel's plane of `sums`.
    ///
    /// # Safety
    /// The CPU has AVX-512F; `source + offset + 16 * RUNS <= padded.len()` for every tap's
    /// offset; `(first_channel + 7) * pixels + target + 16 * RUNS <= sums.len()`.
    #[target_feature(enable = "avx512f")]
    unsafe fn run512<const RUNS: usize>(
        &self,
        weights: &[f32],
        source: usize,
        first_channel: usize,
        target: usize,
        sums: &mut [f32],
    ) {
        // SAFETY: the reads and writes stay inside the bounds the caller guarantees.
        unsafe {
            let mut acc = [[_mm512_setzero_ps(); RUNS]; BLOCK];
            let padded = self.padded.as_ptr();
            for (tap_weights, &offset) in weights.chunks_exact(BLOCK).zip(self.offsets) {
                let at = padded.add(source + offset);
                let inputs: [__m512; RUNS] =
                    std::array::from_fn(|r| _mm512_loadu_ps(at.add(r * WIDE_RUN)));
                for (lanes, &w) in acc.iter_mut().zip(tap_weights) {
                    let w = _mm512_set1_ps(w);
                    for (a, &input) in lanes.iter_mut().zip(&inputs) {
                        *a = _mm512_fmadd_ps(w, input, *a);
                    }
                }
            }
            for (c, lanes) in acc.iter().enumerate() {
                let plane = (first_channel + c) * self.pixels + target;
                for (r, lane) in lanes.iter().enumerate() {
                    _mm512_storeu_ps(sums.as_mut_ptr().add(plane + r * WIDE_RUN), *lane);
                }
            }
        }
    }
}
