//! The zero-padded input of a conv layer, kept from call to call.
//!
//! The zero-padded input of a conv layer, kept from call to call and refilled only where
//! the kernel reads.

use super::{BLOCK, PixelRun};

/// A layer's input with a border of zeros, `[channels, side + 2, side + 2]` and `BLOCK`
/// more zeros at the end (a kernel step reads a whole vector), kept from call to call: the
/// border is written once per layout, and rows no run reads keep what they held (a read
/// past a run's end lands only in lanes that are not stored).
#[derive(Debug, Default)]
pub(super) struct PaddedInput {
    /// The `(channels, side)` the values are laid out for.
    layout: (usize, usize),
    values: Vec<f32>,
}

impl PaddedInput {
    /// Copies the rows of `input[channels, side, side]` the kernel reads for `runs`
    /// (sorted by row) in; starts from zeros when the layout is another one's.
    pub(super) fn fill_rows(
        &mut self,
        input: &[f32],
        channels: usize,
        side: usize,
        runs: &[PixelRun],
    ) -> &[f32] {
        let wide = side + 2;
        if self.layout != (channels, side) || self.values.is_empty() {
            self.layout = (channels, side);
            self.values.clear();
            self.values.resize(channels * wide * wide + BLOCK, 0.0);
        }
        let mut copied = 0;
        for run in runs {
            let rows = run.y.saturating_sub(1).max(copied)..(run.y + 2).min(side);
            for y in rows.clone() {
                for (plane, source) in self
                    .values
                    .chunks_exact_mut(wide * wide)
                    .zip(input.chunks_exact(side * side))
                {
                    let at = (y + 1) * wide + 1;
                    plane[at..at + side].copy_from_slice(&source[y * side..(y + 1) * side]);
                }
            }
            copied = copied.max(rows.end);
        }
        &self.values
    }
}
