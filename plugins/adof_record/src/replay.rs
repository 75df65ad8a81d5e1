//! A recorded session fed back into the scene and its poses compared.
//!
//! Replay: a recorded session's commands fed back into the scene step by step, each run
//! starting from its recorded layout, with the simulated poses compared against the
//! recorded ones.

use adof_sim::frames::{Pose2, wrap_angle};
use adof_sim::headless::headless_app;
use adof_sim::{GripperCommand, Layout, ResetScene, SceneEntities, SimPlugin, Spikes};
use bevy::prelude::*;
use serde::Serialize;

use crate::log::{LayoutRecord, RecordedSession, WorldPose};

/// How far the replayed poses may stray from the recorded ones and still count as
/// reproduced.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplayTolerance {
    /// Position, px.
    pub position_px: f32,
    /// Angle, rad.
    pub angle_rad: f32,
}

impl Default for ReplayTolerance {
    fn default() -> Self {
        Self {
            position_px: 1e-3,
            angle_rad: 1e-4,
        }
    }
}

/// Where the replay stands and the worst differences so far.
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Debug, Clone, PartialEq)]
pub struct ReplayReport {
    /// Runs in the session.
    pub runs: usize,
    /// Steps replayed.
    pub steps: u64,
    /// Steps whose poses were compared (all but each run's first, which is the layout).
    pub compared: u64,
    /// Largest position difference of any body, px.
    pub worst_position_px: f32,
    /// Largest angle difference of any body, rad.
    pub worst_angle_rad: f32,
    /// The first (run, step) outside the tolerance.
    pub first_divergence: Option<(u32, u64)>,
    /// The tolerance applied.
    pub tolerance: ReplayTolerance,
    /// Every step has been replayed.
    pub done: bool,
}

impl ReplayReport {
    /// Whether every compared pose was within the tolerance.
    pub fn reproduced(&self) -> bool {
        self.done && self.first_divergence.is_none()
    }

    /// A one-line summary.
    pub fn summary(&self) -> String {
        let verdict = match self.first_divergence {
            None if self.done => "reproduced".to_string(),
            None => "not finished".to_string(),
            Some((run, step)) => format!("diverged first at run {run}, step {step}"),
        };
        format!(
            "replayed {} runs, {} steps ({} compared): worst position difference {:.6} px, angle {:.6} rad: {verdict}",
            self.runs, self.steps, self.compared, self.worst_position_px, self.worst_angle_rad
        )
    }
}

/// The session being replayed and the cursor into it.
#[derive(Resource, Debug, Clone)]
struct ReplayCursor {
    session: RecordedSession,
    run: usize,
    step: usize,
}

/// Ordering of the replay's system.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReplaySystems {
    /// `FixedUpdate`, in `SimSystems::Input` after the controller: the recorded command
    /// replaces whatever the devices asked for.
    Feed,
}

/// Feeds a recorded session into the app's scene. Add it next to [`SimPlugin`] (and, in
/// the window, the demo's plugins) with the session's step rate.
#[derive(Debug, Clone)]
pub struct ReplayPlugin {
    /// The session.
    pub session: RecordedSession,
    /// What counts as reproduced.
    pub tolerance: ReplayTolerance,
}

impl Plugin for ReplayPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(ReplayCursor {
            session: self.session.clone(),
            run: 0,
            step: 0,
        })
        .insert_resource(ReplayReport {
            runs: self.session.runs.len(),
            steps: 0,
            compared: 0,
            worst_position_px: 0.0,
            worst_angle_rad: 0.0,
            first_divergence: None,
            tolerance: self.tolerance,
            done: self.session.runs.iter().all(|r| r.steps.is_empty()),
        })
        .register_type::<ReplayReport>()
        .configure_sets(
            FixedUpdate,
            ReplaySystems::Feed
                .in_set(adof_sim::SimSystems::Input)
                .after(adof_gripper::ControlSystems::Decide),
        )
        .add_systems(FixedUpdate, feed_step.in_set(ReplaySystems::Feed));
    }
}

fn pose(record: WorldPose) -> Pose2 {
    Pose2::new(Vec2::new(record[0], record[1]), record[2])
}

/// The scene layout of a run line.
pub fn layout_of(record: &LayoutRecord) -> Layout {
    Layout {
        gripper: pose(record.gripper),
        boxes: record.boxes.map(pose),
        goal: Vec2::from(record.goal),
    }
}

fn feed_step(
    mut cursor: ResMut<ReplayCursor>,
    mut report: ResMut<ReplayReport>,
    scene: Single<(Entity, &SceneEntities, &mut Spikes)>,
    transforms: Query<&Transform>,
    mut commands: Commands,
) -> Result {
    if report.done {
        return Ok(());
    }
    let (scene, parts, mut spikes) = scene.into_inner();
    let (run_number, run_steps) = {
        let run = &cursor.session.runs[cursor.run];
        (run.header.run, run.steps.len())
    };
    let recorded = cursor.session.runs[cursor.run].steps[cursor.step].clone();
    // Toggled spikes take effect where they did in the recording.
    spikes.set_if_neq(Spikes(recorded.spikes));
    if cursor.step == 0 {
        // The first run was recorded in a fresh scene from its seed, as the replay's scene
        // is; later runs started with a reset.
        let layout = &cursor.session.runs[cursor.run].header.layout;
        if cursor.run > 0 || !layout_matches(&transforms, parts, layout) {
            commands.trigger(ResetScene {
                entity: scene,
                layout: layout_of(layout),
            });
        }
    } else {
        let bodies = [
            parts.gripper,
            parts.fingers[0],
            parts.fingers[1],
            parts.boxes[0],
            parts.boxes[1],
        ];
        for (entity, expected) in bodies.iter().zip(recorded.poses) {
            let actual = Pose2::from_transform(transforms.get(*entity)?);
            let expected = pose(expected);
            let position = actual.position.distance(expected.position);
            let angle = wrap_angle(actual.angle - expected.angle).abs();
            report.worst_position_px = report.worst_position_px.max(position);
            report.worst_angle_rad = report.worst_angle_rad.max(angle);
            let tolerance = report.tolerance;
            if report.first_divergence.is_none()
                && (position > tolerance.position_px || angle > tolerance.angle_rad)
            {
                report.first_divergence = Some((run_number, recorded.step));
            }
        }
        report.compared += 1;
    }
    // Queued after the reset, whose observer clears the command.
    commands
        .entity(parts.gripper)
        .insert(GripperCommand(recorded.command));
    report.steps += 1;
    cursor.step += 1;
    if cursor.step == run_steps {
        cursor.step = 0;
        cursor.run += 1;
        while cursor.run < cursor.session.runs.len()
            && cursor.session.runs[cursor.run].steps.is_empty()
        {
            cursor.run += 1;
        }
        report.done = cursor.run == cursor.session.runs.len();
    }
    Ok(())
}

/// Whether the scene's bodies stand where `layout` says.
fn layout_matches(
    transforms: &Query<&Transform>,
    parts: &SceneEntities,
    layout: &LayoutRecord,
) -> bool {
    let at = |entity: Entity, expected: WorldPose| {
        transforms.get(entity).is_ok_and(|t| {
            let pose = Pose2::from_transform(t);
            pose.position.distance(Vec2::new(expected[0], expected[1])) < 1e-4
                && wrap_angle(pose.angle - expected[2]).abs() < 1e-5
        })
    };
    at(parts.gripper, layout.gripper)
        && at(parts.boxes[0], layout.boxes[0])
        && at(parts.boxes[1], layout.boxes[1])
}

/// Replays `session` in a headless app of its own (its scene from the first run's seed)
/// and returns the report.
pub fn replay_headless(session: &RecordedSession, tolerance: ReplayTolerance) -> ReplayReport {
    let first = session.runs.first().map(|r| &r.header);
    let mut app = headless_app(
        (
            SimPlugin {
                step_hz: Some(session.session.step_hz),
                seed: first.map_or(0, |r| r.seed),
                spikes: first.is_some_and(|r| r.spikes),
                ..SimPlugin::original_rate()
            },
            ReplayPlugin {
                session: session.clone(),
                tolerance,
            },
        ),
        1,
    );
    while !app.world().resource::<ReplayReport>().done {
        app.update();
    }
    app.world().resource::<ReplayReport>().clone()
}
