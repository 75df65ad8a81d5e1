//! The process's learned models, loaded once and shared by every app.
//!
//! [`ModelLibrary`]: the learned models of a process, loaded once and shared by every app
//! and thread (with the `models` feature), and the figures of their batched forward
//! passes ([`InferenceStatistics`]).

#[cfg(feature = "models")]
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
#[cfg(feature = "models")]
use std::sync::{Mutex, PoisonError};

#[cfg(feature = "models")]
use adof_infer::{
    InferPlugin, InferenceMode, InferenceQueue, ModelLocation, ModelSlot, SceneModelLocations,
    SceneModels, load_slot,
};
#[cfg(feature = "models")]
use adof_sim::ObservationSettings;
use bevy::prelude::*;

/// The models of a process, each read once and shared (the same `Arc`)
/// by every app and thread that runs it (empty without the `models` feature).
#[derive(Default)]
pub struct ModelLibrary {
    #[cfg(feature = "models")]
    slots: Mutex<HashMap<ModelLocation, ModelSlot>>,
    loads: AtomicUsize,
}

#[cfg(feature = "models")]
impl ModelLibrary {
    /// The models of both scenes, loading each the first time it is asked for.
    pub fn scene_models(&self, paths: &SceneModelLocations) -> SceneModels {
        SceneModels {
            square: self.slot(&paths.square),
            spikes: self.slot(&paths.spikes),
        }
    }

    fn slot(&self, location: &ModelLocation) -> ModelSlot {
        let mut slots = self.slots.lock().unwrap_or_else(PoisonError::into_inner);
        slots
            .entry(location.clone())
            .or_insert_with(|| {
                self.loads.fetch_add(1, Ordering::Relaxed);
                let slot = load_slot(location);
                if let Err(reason) = &slot {
                    warn!("{reason}");
                }
                slot
            })
            .clone()
    }

    /// The model plugin of an app whose episodes run `paths`' models from this library,
    /// batched over all scenes of a step.
    pub(crate) fn batched_plugin(&self, paths: &SceneModelLocations) -> InferPlugin {
        InferPlugin {
            models: paths.clone(),
            loaded: Some(self.scene_models(paths)),
            observation: ObservationSettings::default(),
            attach_to_grippers: true,
            mode: InferenceMode::Batched,
        }
    }
}

impl ModelLibrary {
    /// Models read so far.
    pub fn loads(&self) -> usize {
        self.loads.load(Ordering::Relaxed)
    }
}

/// The batched forward passes of a run's models.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InferenceStatistics {
    /// Forward passes (one per model per step that had requests).
    pub batches: u64,
    /// Inputs predicted.
    pub inputs: u64,
    /// The largest batch.
    pub largest_batch: usize,
    /// Inputs whose image's kept encoding stood in for the convs.
    pub reused_encodings: u64,
}

impl InferenceStatistics {
    /// The figures of the app's inference queue (none without models).
    #[cfg_attr(not(feature = "models"), allow(unused_variables))]
    pub(crate) fn of(world: &World) -> Self {
        #[cfg(feature = "models")]
        if let Some(queue) = world.get_resource::<InferenceQueue>() {
            let stats = queue.statistics();
            return Self {
                batches: stats.batches,
                inputs: stats.inputs,
                largest_batch: stats.largest_batch,
                reused_encodings: stats.reused_encodings,
            };
        }
        Self::default()
    }

    /// The sum of two runs' figures (the largest batch is the larger).
    pub(crate) fn combined(self, other: Self) -> Self {
        Self {
            batches: self.batches + other.batches,
            inputs: self.inputs + other.inputs,
            largest_batch: self.largest_batch.max(other.largest_batch),
            reused_encodings: self.reused_encodings + other.reused_encodings,
        }
    }
}
