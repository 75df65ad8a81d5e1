//! [`EncodedInput`]: a model's input as the network reads it, an image where it lies.

use crate::compiled::NetInput;

/// An input ready for the network ([`crate::TrainedModel::predict_batch`]).
pub(crate) enum EncodedInput<'a> {
    /// A flat row, `[input_len]`.
    Row(Vec<f32>),
    /// An image's pixels and the first `extras` of its extra inputs.
    Image {
        pixels: &'a [f32],
        fingers: [f32; 1],
        extras: usize,
    },
}

impl EncodedInput<'_> {
    /// The network's parts of it (`main` values of image or features, then the extras).
    pub(crate) fn parts(&self, main: usize) -> NetInput<'_> {
        match self {
            Self::Row(row) => NetInput::of_row(row, main),
            Self::Image {
                pixels,
                fingers,
                extras,
            } => NetInput {
                main: pixels,
                extra: &fingers[..*extras],
            },
        }
    }
}
