//! An episode's frames recorded in the reference CSV format as it runs.
//!
//! An episode's frames in the reference CSV format, recorded as the runner steps it (for
//! `adof eval --record`): each row the poses a step began from and the command applied
//! during it, as the study's recorder and the original's files hold them.

use adof_sim::frames::Pose2;
use adof_sim::{GripperCommand, GripperState, SceneEntities};
use bevy::prelude::*;

/// The poses a row is made of: gripper, goal position, both boxes.
type RowPoses = (Pose2, Vec2, [Pose2; 2]);

/// Collects one episode's reference rows.
#[derive(Debug, Default)]
pub(crate) struct FrameRecorder {
    /// The rows so far.
    pub(crate) rows: Vec<[f32; 12]>,
    /// The poses the next step begins from (its row waits for that step's command).
    before: Option<RowPoses>,
}

impl FrameRecorder {
    /// After a step: the row of the step just taken (the poses it began from, the command
    /// it applied; the first step, whose start the runner does not see, gives none), and
    /// the poses the next one begins from.
    pub(crate) fn after_step(&mut self, world: &World, parts: &SceneEntities) {
        let command = world
            .get::<GripperCommand>(parts.gripper)
            .map_or([0.0; 4], |c| c.0);
        if let Some((gripper, goal, boxes)) = self.before.take() {
            let state = GripperState::from_world(command, gripper, goal, boxes);
            self.rows.push(state.to_row());
        }
        let pose = |entity: Entity| world.get::<Transform>(entity).map(Pose2::from_transform);
        if let (Some(gripper), Some(goal), Some(box_a), Some(box_b)) = (
            pose(parts.gripper),
            pose(parts.goal),
            pose(parts.boxes[0]),
            pose(parts.boxes[1]),
        ) {
            self.before = Some((gripper, goal.position, [box_a, box_b]));
        }
    }
}
