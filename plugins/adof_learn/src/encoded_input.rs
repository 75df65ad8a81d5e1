//! [`EncodedInput`]: a model's input as the network reads it, an image where it lies.

use std::sync::Arc;

use adof_core::observation::Observation;

use crate::compiled::NetInput;

/// An input ready for the network ([`crate::TrainedModel::predict_batch`]).
pub(crate) enum EncodedInput<'a> {
    /// A flat row, `[input_len]`.
    Row(Vec<f32>),
    /// An image and the first `extras` of its extra inputs.
    Image {
        image: &'a Arc<Observation>,
        fingers: [f32; 1],
        extras: usize,
    },
}

impl<'a> EncodedInput<'a> {
    /// The network's parts of it (`main` values of image or features, then the extras).
    pub(crate) fn parts(&self, main: usize) -> NetInput<'_> {
        match self {
            Self::Row(row) => NetInput::of_row(row, main),
            Self::Image {
                image,
                fingers,
                extras,
            } => NetInput {
                main: &image.data,
                extra: &fingers[..*extras],
                encoding: None,
            },
        }
    }

    /// The image, for an image input.
    pub(crate) fn image(&self) -> Option<&'a Arc<Observation>> {
        match self {
            Self::Row(_) => None,
            Self::Image { image, .. } => Some(image),
        }
    }
}
