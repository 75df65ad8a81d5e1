//! The CPU rasterizer as the producer of each gripper's observation.
//!
//! The CPU rasterizer as an observation producer: at the configured rate it draws the
//! image each gripper's [`ObservationRequest`] asks for into its [`GripperObservation`],
//! from the gripper-relative state (the same picture the models were trained on). Under
//! inline and batched inference it draws only at steps where the DoFs it leads to are
//! taken in (a due image waits for such a step; at the default rate, one image a step,
//! the model sees the same pictures as if every step were drawn). A picture is drawn only
//! when what it shows changed: a still scene keeps its image and revision, so the model's
//! source sees no new input without comparing pixels; a new revision that looks the same
//! (poses moved less than a pixel, the fingers moved) keeps the image's `Arc`
//! ([`GripperObservation::replace`]).

use std::time::Duration;

use adof_data::reference_data::ReferenceRow;
use adof_gripper::{Controller, DeviceInput, DofControl};
use adof_learn::observation::Rasterizer;
use adof_sim::{
    GripperObservation, GripperState, InScene, ObservationRequest, ObservationSettings,
    ObservationSource, Spikes,
};
use bevy::prelude::*;

use crate::InferenceMode;

/// When a gripper's next rasterized image is due (fixed-time clock), and what its last
/// one was drawn from.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, Clone)]
pub struct RasterizerClock {
    next_due: Duration,
    drawn_from: Option<(Rasterizer, ReferenceRow)>,
}

/// A gripper that asks for images: what it is drawn from, where they go, and its control
/// (whether its next image is used).
type ObservedGripper = (
    &'static GripperState,
    &'static InScene,
    &'static ObservationRequest,
    &'static mut GripperObservation,
    &'static mut RasterizerClock,
    Option<(
        &'static Controller,
        &'static DofControl,
        &'static DeviceInput,
    )>,
);

pub(crate) fn rasterize_observations(
    settings: Res<ObservationSettings>,
    mode: Res<InferenceMode>,
    time: Res<Time>,
    scenes: Query<&Spikes>,
    mut grippers: Query<ObservedGripper>,
) {
    if settings.source != ObservationSource::Rasterizer {
        return;
    }
    let now = time.elapsed();
    let period = Duration::from_secs_f64(1.0 / settings.rate_hz.max(1e-3));
    for (state, in_scene, request, mut observation, mut clock, control) in &mut grippers {
        if observation.revision > 0 && now < clock.next_due {
            continue;
        }
        let unused = control.is_some_and(|(controller, control, input)| {
            !controller.takes_new_dofs_at(control, input)
        });
        if observation.revision > 0 && *mode != InferenceMode::Background && unused {
            continue;
        }
        let rasterizer = Rasterizer {
            size: request.size,
            spikes: scenes.get(in_scene.0).is_ok_and(|s| s.0),
        };
        let row = state.to_reference_row();
        clock.next_due = now + period;
        let unchanged = clock.drawn_from == Some((rasterizer, row));
        if observation.revision > 0 && unchanged {
            continue;
        }
        observation.replace(rasterizer.render(&row), ObservationSource::Rasterizer);
        clock.drawn_from = Some((rasterizer, row));
    }
}
