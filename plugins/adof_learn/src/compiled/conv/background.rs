//! Where a conv can skip its work: pixels whose input is the empty picture's.
//!
//! Where a conv can skip its work: an observation is mostly empty, and wherever a pixel's
//! whole 3x3 input equals the input an empty observation gives the layer (its
//! *background*), its sum is the empty observation's sum there, bit for bit (the kernels
//! add the same products in the same order at every pixel), and so is every 2x2 pool of
//! such pixels. [`dirty_runs`] finds the runs of pixels that must be computed, as whole
//! pool windows; the rest of the output is the background's.

use super::BLOCK;

/// The widest image [`dirty_runs`] finds runs in (a row's pixels are the bits of a `u64`);
/// a wider one is computed whole.
pub(crate) const MAX_SIDE: usize = 64;

/// Output pixels `x0..x1` of row `y` that a kernel computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PixelRun {
    /// The row.
    pub y: usize,
    /// The first pixel.
    pub x0: usize,
    /// One past the last pixel.
    pub x1: usize,
}

/// Every pixel of a `side` x `side` output.
pub(crate) fn all_pixels(side: usize, runs: &mut Vec<PixelRun>) {
    runs.clear();
    runs.extend((0..side).map(|y| PixelRun { y, x0: 0, x1: side }));
}

/// The runs of output pixels of `input[channels, side, side]` whose 3x3 input is not all
/// `background` (the same shape), grown to whole 2x2 pool windows (rows in pairs, runs
/// from an even pixel to an even end), row by row, stretches closer than a vector merged;
/// `rows` is left with their bits (a bit per pixel of each row; all set for an image too
/// wide for them). `changed`: per input row, a bit per pixel where it may differ from the
/// background (a row without one is not compared); `None`: anywhere. Returns how many
/// pixels the runs hold. A NaN differs from everything; `-0.0` equals `0.0` (either gives
/// the same sums).
pub(crate) fn dirty_runs(
    input: &[f32],
    side: usize,
    background: &[f32],
    changed: Option<&[u64]>,
    rows: &mut Vec<u64>,
    runs: &mut Vec<PixelRun>,
) -> usize {
    if side > MAX_SIDE || side == 0 || background.len() != input.len() {
        rows.clear();
        rows.resize(side, u64::MAX);
        all_pixels(side, runs);
        return side * side;
    }
    let full = u64::MAX >> (64 - side);
    rows.clear();
    rows.resize(side, 0);
    let changed = changed.filter(|c| c.len() == side);
    mark_differing(input, side, background, changed, rows);
    // Each differing pixel dirties its 3x3 neighbourhood, grown to pool windows.
    const EVEN: u64 = 0x5555_5555_5555_5555;
    for bits in rows.iter_mut() {
        let grown = (*bits | *bits << 1 | *bits >> 1) & full;
        *bits = (grown | (grown & EVEN) << 1 | (grown & !EVEN) >> 1) & full;
    }
    // Then each row takes its neighbours' (as they were before this pass).
    let mut above = 0;
    for y in 0..side {
        let here = rows[y];
        let below = rows.get(y + 1).copied().unwrap_or(0);
        rows[y] = above | here | below;
        above = here;
    }
    for pair in rows.chunks_exact_mut(2) {
        let both = pair[0] | pair[1];
        pair.fill(both);
    }
    runs.clear();
    let mut count = 0;
    for (y, &bits) in rows.iter().enumerate() {
        let mut rest = bits;
        while rest != 0 {
            let x0 = rest.trailing_zeros() as usize;
            let mut x1 = x0 + (rest >> x0).trailing_ones() as usize;
            rest = clear_below(rest, x1);
            // Stretches closer than a vector run as one.
            while rest != 0 && (rest.trailing_zeros() as usize) < x1 + BLOCK {
                let start = rest.trailing_zeros() as usize;
                x1 = start + (rest >> start).trailing_ones() as usize;
                rest = clear_below(rest, x1);
            }
            runs.push(PixelRun { y, x0, x1 });
            count += x1 - x0;
        }
    }
    count
}

/// Sets in `rows` the bit of each pixel where some channel of `input` differs from
/// `background`, on the widest vector unit the CPU has.
fn mark_differing(
    input: &[f32],
    side: usize,
    background: &[f32],
    changed: Option<&[u64]>,
    rows: &mut [u64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has the feature the function is compiled for.
        unsafe { mark_differing_avx2(input, side, background, changed, rows) };
        return;
    }
    mark_differing_rows(input, side, background, changed, rows);
}

/// [`mark_differing_rows`] on AVX2: eight pixels a compare, their bits by a move mask
/// (rows of a multiple of 8 pixels; others as the portable pass).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn mark_differing_avx2(
    input: &[f32],
    side: usize,
    background: &[f32],
    changed: Option<&[u64]>,
    rows: &mut [u64],
) {
    use std::arch::x86_64::{_CMP_NEQ_UQ, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_movemask_ps};
    if !side.is_multiple_of(8) {
        return mark_differing_rows(input, side, background, changed, rows);
    }
    for_each_compared_row(input, side, background, changed, rows, |row, empty| {
        let mut bits = 0;
        for (k, (row, empty)) in row.chunks_exact(8).zip(empty.chunks_exact(8)).enumerate() {
            // SAFETY: each chunk holds 8 values, the width of one load; the CPU has AVX2.
            // Unordered not-equal: a NaN differs, -0.0 equals 0.0, as `!=`.
            let mask = unsafe {
                let (v, e) = (
                    _mm256_loadu_ps(row.as_ptr()),
                    _mm256_loadu_ps(empty.as_ptr()),
                );
                _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_NEQ_UQ>(v, e))
            };
            bits |= u64::from(mask as u8) << (8 * k);
        }
        bits
    });
}

/// The portable pass of [`mark_differing`].
#[inline(always)]
fn mark_differing_rows(
    input: &[f32],
    side: usize,
    background: &[f32],
    changed: Option<&[u64]>,
    rows: &mut [u64],
) {
    for_each_compared_row(input, side, background, changed, rows, |row, empty| {
        // Most rows are the background's: one branch-free pass finds them.
        let any = row
            .iter()
            .zip(empty)
            .fold(false, |any, (v, e)| any | (v != e));
        if any { differing(row, empty) } else { 0 }
    });
}

/// Adds to `rows` the bits `compare` gives each row of each plane of `input` with its
/// row of `background`, skipping rows `changed` has no bit in.
#[inline(always)]
fn for_each_compared_row(
    input: &[f32],
    side: usize,
    background: &[f32],
    changed: Option<&[u64]>,
    rows: &mut [u64],
    mut compare: impl FnMut(&[f32], &[f32]) -> u64,
) {
    let pixels = side * side;
    for (plane, empty) in input
        .chunks_exact(pixels)
        .zip(background.chunks_exact(pixels))
    {
        for (y, ((row, empty), bits)) in plane
            .chunks_exact(side)
            .zip(empty.chunks_exact(side))
            .zip(rows.iter_mut())
            .enumerate()
        {
            if changed.is_none_or(|changed| changed[y] != 0) {
                *bits |= compare(row, empty);
            }
        }
    }
}

/// Per row of a layer's pooled output, the bits of its pixels whose pool window has a bit
/// in `rows` (pool-aligned bits of the rows before pooling, as [`dirty_runs`] leaves them).
pub(crate) fn pooled_bits(rows: &[u64], pooled: &mut Vec<u64>) {
    pooled.clear();
    pooled.extend(rows.chunks_exact(2).map(|pair| {
        let bits = pair[0] | pair[1];
        if bits == u64::MAX {
            return u64::MAX;
        }
        (0..32).fold(0u64, |out, x| out | ((bits >> (2 * x)) & 1) << x)
    }));
}

/// A bit per pixel of `row` that differs from `empty` (at most 64 pixels), eight at a time.
fn differing(row: &[f32], empty: &[f32]) -> u64 {
    let mut bits = 0;
    for (i, (row, empty)) in row.chunks(8).zip(empty.chunks(8)).enumerate() {
        let byte = row
            .iter()
            .zip(empty)
            .enumerate()
            .fold(0u64, |byte, (k, (&v, &e))| byte | u64::from(v != e) << k);
        bits |= byte << (8 * i);
    }
    bits
}

/// `bits` without its bits below `at`.
fn clear_below(bits: u64, at: usize) -> u64 {
    if at >= 64 { 0 } else { bits & (u64::MAX << at) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lone_pixel_dirties_its_pool_windows_and_close_stretches_merge() {
        let side = 16;
        let empty = vec![0.0f32; 2 * side * side];
        let mut input = empty.clone();
        input[side * side + 5 * side + 9] = 1.0;
        let (mut rows, mut runs) = (Vec::new(), Vec::new());
        let count = dirty_runs(&input, side, &empty, None, &mut rows, &mut runs);
        // Rows 4-6 and pixels 8-10 around it, as whole pool windows: rows 4-7, pixels 8-11.
        let expected: Vec<PixelRun> = (4..8).map(|y| PixelRun { y, x0: 8, x1: 12 }).collect();
        assert_eq!((runs.clone(), count), (expected, 16));

        // A second pixel 6 to the left: its windows (pixels 2-5) and the first's merge.
        input[side * side + 5 * side + 3] = f32::NAN;
        dirty_runs(&input, side, &empty, None, &mut rows, &mut runs);
        assert_eq!(
            runs[0],
            PixelRun {
                y: 4,
                x0: 2,
                x1: 12
            }
        );
        // The background is an image: where the input equals it, nothing is dirty.
        let count = dirty_runs(&empty, side, &empty, None, &mut rows, &mut runs);
        assert_eq!((count, runs.len()), (0, 0));
        let mut corner = empty.clone();
        corner[side * side - 1] = -0.0;
        assert_eq!(
            dirty_runs(&corner, side, &empty, None, &mut rows, &mut runs),
            0
        );
        corner[side * side - 1] = 2.0;
        dirty_runs(&corner, side, &empty, None, &mut rows, &mut runs);
        assert_eq!(runs, [14, 15].map(|y| PixelRun { y, x0: 14, x1: 16 }));
    }

    /// A layer that `seed` fills with weights and biases in [-0.5, 0.5).
    fn layer(in_channels: usize, out_channels: usize, seed: f32) -> super::super::ConvLayer {
        let mut value = seed;
        let mut next = move || {
            value = (value * 7.31 + 0.113).fract();
            value - 0.5
        };
        let taps = in_channels * 9;
        let packed = (0..out_channels.div_ceil(BLOCK) * taps * BLOCK)
            .map(|_| next())
            .collect();
        super::super::ConvLayer {
            in_channels,
            out_channels,
            packed,
            bias: (0..out_channels).map(|_| next()).collect(),
            background_in: Vec::new(),
            background_out: Vec::new(),
            id: super::super::next_layer_id(),
        }
    }

    /// Skipping the background gives the very bits of computing every pixel, in the first
    /// layer (a zero background) and in the next (the first one's output for an empty
    /// image: not zero, and not even constant near the border, whose input may differ
    /// only where the first layer wrote), for objects anywhere, at the border included,
    /// and for a NaN; with the output buffers kept from image to image (restored where
    /// the last image wrote) and shared with a second network,.
    #[test]
    fn skipping_the_background_gives_the_same_bits_as_computing_everything() {
        use super::super::ConvScratch;
        let side = 32;
        let networks = [[(3, 8, 0.37), (8, 16, 0.71)], [(3, 8, 0.53), (8, 16, 0.19)]].map(|net| {
            let dense = net.map(|(input, output, seed)| layer(input, output, seed));
            let mut background = vec![0.0; 3 * side * side];
            let mut sparse = Vec::new();
            for (index, layer) in dense.iter().enumerate() {
                let with = layer.clone().with_background(background, side >> index);
                background = with.background_out().to_vec();
                sparse.push(with);
            }
            (dense, sparse)
        });
        let mut scratch = [ConvScratch::default(), ConvScratch::default()];
        let images = [
            &[][..],
            &[(2, 5, 9), (0, 31, 31)],
            &[(0, 0, 0)],
            &[(1, 14, 3)],
            &[(1, 14, 3)],
            &[],
            &[(0, 16, 16)],
        ];
        for (number, objects) in images.into_iter().enumerate() {
            let mut image = vec![0.0f32; 3 * side * side];
            for &(channel, y, x) in objects {
                for (dy, dx) in [(0, 0), (0, 1), (1, 0)] {
                    let (y, x) = ((y + dy).min(side - 1), (x + dx).min(side - 1));
                    image[(channel * side + y) * side + x] = 1.0;
                }
            }
            if objects.len() == 1 && objects[0].0 == 1 {
                image[side * side + 20 * side + 20] = f32::NAN;
            }
            // The first network sees every image, the second every other one after it.
            for (net, (dense, sparse)) in networks.iter().enumerate().take(1 + number % 2) {
                let (mut expected, mut got) = (image.clone(), image.clone());
                let mut changed: Option<Vec<u64>> = None;
                for (index, (dense, sparse)) in dense.iter().zip(sparse).enumerate() {
                    let at = side >> index;
                    let mut whole = ConvScratch::default();
                    dense.forward(&expected, at, None, &mut whole);
                    expected = whole.output().to_vec();
                    let layer_scratch = &mut scratch[index];
                    sparse.forward(&got, at, changed.as_deref(), layer_scratch);
                    got = layer_scratch.output().to_vec();
                    changed = Some(layer_scratch.written().to_vec());
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&got),
                        bits(&expected),
                        "{objects:?}, network {net}, layer {index}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_vector_pass_marks_the_pixels_the_portable_pass_marks() {
        let side = 16;
        let background: Vec<f32> = (0..2 * side * side).map(|i| (i % 7) as f32).collect();
        let mut input = background.clone();
        for (at, value) in [(3, 9.0), (40, f32::NAN), (77, -0.0), (300, 0.5), (511, 1.0)] {
            input[at] = value;
        }
        input[0] = -0.0; // equals the background's 0.0
        let changed: Vec<u64> = (0..side as u64).map(|y| u64::from(y != 2)).collect();
        for changed in [None, Some(&changed[..])] {
            let (mut portable, mut dispatched) = (vec![0; side], vec![0; side]);
            mark_differing_rows(&input, side, &background, changed, &mut portable);
            mark_differing(&input, side, &background, changed, &mut dispatched);
            assert_eq!(portable, dispatched);
            assert_eq!(portable[0], 1 << 3, "{changed:?}");
        }
    }

    #[test]
    fn pooled_bits_keep_each_pool_window_that_has_a_bit() {
        let mut pooled = Vec::new();
        pooled_bits(&[0b0000_1100, 0b0000_1100, 0, 0b1_0000_0000], &mut pooled);
        assert_eq!(pooled, [0b10, 0b1_0000]);
        pooled_bits(&[u64::MAX, u64::MAX], &mut pooled);
        assert_eq!(pooled, [u64::MAX]);
    }
}
