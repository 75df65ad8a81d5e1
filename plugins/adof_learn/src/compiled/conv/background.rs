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
/// `rows` is scratch space. Returns how many pixels the runs hold. A NaN differs from
/// everything; `-0.0` equals `0.0` (either gives the same sums).
pub(crate) fn dirty_runs(
    input: &[f32],
    side: usize,
    background: &[f32],
    rows: &mut Vec<u64>,
    runs: &mut Vec<PixelRun>,
) -> usize {
    if side > MAX_SIDE || side == 0 || background.len() != input.len() {
        all_pixels(side, runs);
        return side * side;
    }
    let pixels = side * side;
    let full = u64::MAX >> (64 - side);
    rows.clear();
    rows.resize(side, 0);
    for (plane, empty) in input
        .chunks_exact(pixels)
        .zip(background.chunks_exact(pixels))
    {
        for ((row, empty), bits) in plane
            .chunks_exact(side)
            .zip(empty.chunks_exact(side))
            .zip(rows.iter_mut())
        {
            // Most rows are the background's: one branch-free pass finds them.
            let any = row
                .iter()
                .zip(empty)
                .fold(false, |any, (v, e)| any | (v != e));
            if any {
                *bits |= differing(row, empty);
            }
        }
    }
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
        let count = dirty_runs(&input, side, &empty, &mut rows, &mut runs);
        // Rows 4-6 and pixels 8-10 around it, as whole pool windows: rows 4-7, pixels 8-11.
        let expected: Vec<PixelRun> = (4..8).map(|y| PixelRun { y, x0: 8, x1: 12 }).collect();
        assert_eq!((runs.clone(), count), (expected, 16));

        // A second pixel 6 to the left: its windows (pixels 2-5) and the first's merge.
        input[side * side + 5 * side + 3] = f32::NAN;
        dirty_runs(&input, side, &empty, &mut rows, &mut runs);
        assert_eq!(
            runs[0],
            PixelRun {
                y: 4,
                x0: 2,
                x1: 12
            }
        );
        // The background is an image: where the input equals it, nothing is dirty.
        let count = dirty_runs(&empty, side, &empty, &mut rows, &mut runs);
        assert_eq!((count, runs.len()), (0, 0));
        let mut corner = empty.clone();
        corner[side * side - 1] = -0.0;
        assert_eq!(dirty_runs(&corner, side, &empty, &mut rows, &mut runs), 0);
        corner[side * side - 1] = 2.0;
        dirty_runs(&corner, side, &empty, &mut rows, &mut runs);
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
        }
    }

    /// Skipping the background gives the very bits of computing every pixel, in the first
    /// layer (a zero background) and in the next (the first one's output for an empty
    /// image: not zero, and not even constant near the border), for objects anywhere,
    /// at the border included, and for a NaN.
    #[test]
    fn skipping_the_background_gives_the_same_bits_as_computing_everything() {
        use super::super::ConvScratch;
        let side = 32;
        let dense = [layer(3, 8, 0.37), layer(8, 16, 0.71)];
        let mut background = vec![0.0; 3 * side * side];
        let mut sparse = Vec::new();
        for (index, layer) in dense.iter().enumerate() {
            let with = layer.clone().with_background(background, side >> index);
            background = with.background_out().to_vec();
            sparse.push(with);
        }
        let mut scratch = [ConvScratch::default(), ConvScratch::default()];
        for objects in [
            &[][..],
            &[(0, 0, 0)],
            &[(2, 5, 9), (0, 31, 31)],
            &[(1, 14, 3)],
        ] {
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
            let (mut expected, mut got) = (image.clone(), image.clone());
            for (index, (dense, sparse)) in dense.iter().zip(&sparse).enumerate() {
                let at = side >> index;
                let mut out = Vec::new();
                dense.forward(&expected, at, &mut ConvScratch::default(), &mut out);
                expected = out;
                let mut out = Vec::new();
                sparse.forward(&got, at, &mut scratch[index], &mut out);
                got = out;
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(&expected), "{objects:?}, layer {index}");
            }
        }
    }
}
