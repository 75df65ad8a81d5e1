//! The latest gripper-centric image of each gripper, and who draws it.
//!
//! [`GripperObservation`]: the latest gripper-centric image of a gripper, written by an
//! observation producer (the CPU rasterizer of adof_infer or the camera readback of
//! adof_camera) for grippers with an [`ObservationRequest`], and read by DoF sources that
//! look at the scene. [`ObservationSettings`] says which producer draws.

use std::sync::Arc;
use std::time::Instant;

use adof_core::observation::Observation;
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

/// Who draws the observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, Reflect)]
#[serde(rename_all = "lowercase")]
pub enum ObservationSource {
    /// The CPU rasterizer from the gripper-relative poses (headless runs, training).
    #[default]
    Rasterizer,
    /// A camera riding on the gripper renders into a texture that is read back.
    Camera,
}

impl ObservationSource {
    /// The name in settings files and the HUD (`rasterizer`, `camera`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Rasterizer => "rasterizer",
            Self::Camera => "camera",
        }
    }
}

/// The latest observation of one gripper.
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct GripperObservation {
    /// The image, shared: a DoF source keeps it as its model's input without a copy.
    pub image: Arc<Observation>,
    /// Grows by one with every new image (0: none yet).
    pub revision: u64,
    /// Who drew it.
    pub source: ObservationSource,
    /// When it became available (after the readback, for the camera).
    pub captured: Instant,
}

impl GripperObservation {
    /// A new image replacing this one: the revision grows, the time is now. The same
    /// picture as before keeps its `Arc`, so a reader tells an unchanged picture by
    /// [`Arc::ptr_eq`] without comparing pixels (a new `Arc` is a new picture).
    pub fn replace(&mut self, image: Observation, source: ObservationSource) {
        if !self.image.same_picture(&image) {
            self.image = Arc::new(image);
        }
        self.revision += 1;
        self.source = source;
        self.captured = Instant::now();
    }
}

impl Default for GripperObservation {
    fn default() -> Self {
        Self {
            image: Arc::new(Observation::blank(0)),
            revision: 0,
            source: ObservationSource::default(),
            captured: Instant::now(),
        }
    }
}

/// The image a gripper's DoF source wants, for the observation producers (its
/// [`GripperObservation`] starts empty, revision 0).
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, PartialEq)]
#[require(GripperObservation)]
pub struct ObservationRequest {
    /// Side of the image in pixels.
    pub size: usize,
}

/// How observations are made.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct ObservationSettings {
    /// Who draws them.
    pub source: ObservationSource,
    /// New images per second at most.
    pub rate_hz: f64,
}

impl Default for ObservationSettings {
    fn default() -> Self {
        Self {
            source: ObservationSource::Rasterizer,
            rate_hz: 30.0,
        }
    }
}
