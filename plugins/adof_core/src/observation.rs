//! The gripper-centric observation image the networks look at.
//!
//! The gripper-centric observation image shared by its producers (the CPU rasterizer of
//! adof_learn, the render-to-texture camera of adof_camera) and its consumers (the
//! networks): channels first, the goal in one channel, boxes and spikes in another.

/// Scene pixels covered by the image's side, whatever its resolution (the original
/// rendered 600 x 600 at scale 1).
pub const FIELD_OF_VIEW_PX: f32 = 600.0;
/// Channel of the goal.
pub const GOAL_CHANNEL: usize = 0;
/// Channels of an observation (the middle one stays empty, as in the original).
pub const CHANNELS: usize = 3;
/// Channel of the boxes and spikes.
pub const BOX_CHANNEL: usize = 2;

/// A 3-channel float image, channels first: `data[(c * size + row) * size + col]`, each
/// value 0 or 1. Shape `[3, size, size]`, the layout burn's convolutions take.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Side length in pixels.
    pub size: usize,
    /// `3 * size * size` values.
    pub data: Vec<f32>,
}

impl Observation {
    /// An all-dark image of side `size`.
    pub fn blank(size: usize) -> Self {
        Self {
            size,
            data: vec![0.0; CHANNELS * size * size],
        }
    }

    /// The value at channel `c`, `row`, `col`.
    pub fn get(&self, c: usize, row: usize, col: usize) -> f32 {
        self.data[(c * self.size + row) * self.size + col]
    }

    /// Whether `other` shows the same picture: the same size and every value equal (as
    /// `==` compares them, so the same answer as `PartialEq`), compared a block at a time
    /// so that it vectorises.
    pub fn same_picture(&self, other: &Self) -> bool {
        const BLOCK: usize = 64;
        if self.size != other.size || self.data.len() != other.data.len() {
            return false;
        }
        let blocks = self.data.chunks(BLOCK).zip(other.data.chunks(BLOCK));
        blocks
            .into_iter()
            .all(|(a, b)| a.iter().zip(b).fold(true, |same, (x, y)| same & (x == y)))
    }

    /// The picture mirrored across the gripper's forward axis (the image's middle row):
    /// row `r` becomes row `size - 1 - r` in every channel. The rasterizer's pixel centres
    /// lie symmetrically about that axis, so the mirror of a rendered scene is the
    /// rendering of the mirrored scene.
    pub fn mirrored(&self) -> Self {
        let size = self.size;
        let mut data = Vec::with_capacity(self.data.len());
        for plane in self.data.chunks(size * size) {
            for row in plane.chunks(size).rev() {
                data.extend_from_slice(row);
            }
        }
        Self { size, data }
    }

    /// Number of lit pixels in channel `c`.
    pub fn lit(&self, c: usize) -> usize {
        let plane = self.size * self.size;
        self.data[c * plane..(c + 1) * plane]
            .iter()
            .filter(|&&v| v > 0.0)
            .count()
    }
}
