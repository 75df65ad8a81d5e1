//! The CPU rasterizer as an observation producer: at the configured rate it draws the
//! image each gripper's [`ObservationRequest`] asks for into its [`GripperObservation`],
//! from the gripper-relative state (the same picture the models were trained on).

use std::time::Duration;

use adof_learn::observation::Rasterizer;
use adof_sim::{
    GripperObservation, GripperState, InScene, ObservationRequest, ObservationSettings,
    ObservationSource, Spikes,
};
use bevy::prelude::*;

/// When a gripper's next rasterized image is due (fixed-time clock).
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct RasterizerClock {
    next_due: Duration,
}

pub(crate) fn rasterize_observations(
    settings: Res<ObservationSettings>,
    time: Res<Time>,
    scenes: Query<&Spikes>,
    mut grippers: Query<(
        &GripperState,
        &InScene,
        &ObservationRequest,
        &mut GripperObservation,
        &mut RasterizerClock,
    )>,
) {
    if settings.source != ObservationSource::Rasterizer {
        return;
    }
    let now = time.elapsed();
    let period = Duration::from_secs_f64(1.0 / settings.rate_hz.max(1e-3));
    for (state, in_scene, request, mut observation, mut clock) in &mut grippers {
        if observation.revision > 0 && now < clock.next_due {
            continue;
        }
        let rasterizer = Rasterizer {
            size: request.size,
            spikes: scenes.get(in_scene.0).is_ok_and(|s| s.0),
        };
        observation.replace(
            rasterizer.render(&state.to_reference_row()),
            ObservationSource::Rasterizer,
        );
        clock.next_due = now + period;
    }
}
