//! People's recorded runs as intents: layout, path, box order and key poses.
//!
//! A person's run in the reference format ([`adof_data::reference_data`]) becomes a
//! [`PersonRun`]: the scene laid out as at its first row (the absolute pose, which the
//! format does not record, chosen so that the whole recorded path fits the arena) and the
//! person's [`Intent`] in that scene: the path (gripper pose, finger closure, command and
//! box positions per frame, in the world), the order in which the boxes were first held,
//! the gripper's pose towards each box as the fingers closed on it and
//! [`adof_data::grasp_approach::LOOK_BACK_PX`] out on the way in, and where each box lay
//! towards the goal when it was let go.

use std::path::Path;
use std::sync::Arc;

use adof_core::scene::ROTATION_SPEED;
use adof_data::fingers::{NOMINAL_FRAME_S, estimate_frame_time};
use adof_data::grasp_approach::held_grasps;
use adof_data::motion::ACTIVE_COMPONENT;
use adof_data::reference_data::{DataError, MIN_RUN_ROWS, ReferenceRow, read_paths};
use adof_sim::frames::{Pose2, mirror};
use adof_sim::{ARENA_LIMIT, DEFAULT_DELIVERY_RADIUS, Layout};
use bevy::math::Vec2;

/// One frame of a person's run, in the world of the scene laid out from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// The gripper's world pose.
    pub gripper: Pose2,
    /// The fingers' closure (estimated from the commands, 0 open to 1 closed).
    pub fingers: f32,
    /// The command the person gave in this frame (forward, sideways, rotation, grasp).
    pub command: [f32; 4],
    /// The small and large box's world positions.
    pub boxes: [Vec2; 2],
}

/// How the person stood towards a box it grasped: the gripper's pose in the box's frame
/// (the data's mirrored frame, as [`adof_sim::GripperState`] gives the boxes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspPoses {
    /// As the fingers began to close.
    pub close: Pose2,
    /// Where the box last lay [`adof_data::grasp_approach::LOOK_BACK_PX`] from the grasp
    /// point before that, if it did.
    pub way_in: Option<Pose2>,
}

/// What a person wanted in one run: the path and the key poses a simulated user takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Intent {
    /// Seconds between the recorded frames.
    pub frame_s: f32,
    /// The person's frames, in order.
    pub path: Vec<PathPoint>,
    /// The boxes in the order the person first held them (a box never held is missing).
    pub box_order: Vec<usize>,
    /// Per box, the poses of the person's last grasp of it that held.
    pub grasps: [Option<GraspPoses>; 2],
    /// Per box, where it lay from the goal (world offset) as the fingers began to open
    /// after the person's last grasp of it, if within the delivery radius.
    pub releases: [Option<Vec2>; 2],
}

impl Intent {
    /// The boxes the person's run asks for: those the person held, but for a box that
    /// lies delivered as the run starts (`delivered_at_start`); both where none is left
    /// (a run that shows no task of its own).
    pub fn task_boxes(&self, delivered_at_start: [bool; 2]) -> [bool; 2] {
        let asked = [0, 1].map(|b| self.box_order.contains(&b) && !delivered_at_start[b]);
        if asked.contains(&true) {
            asked
        } else {
            [true; 2]
        }
    }
}

/// One recorded run of a person, ready to be run again by a simulated user.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonRun {
    /// The file it was read from.
    pub file: String,
    /// Which run of the file (from 1; a row of zeros separates them).
    pub sequence: usize,
    /// The scene as at the run's first row.
    pub layout: Layout,
    /// What the person did.
    pub intent: Arc<Intent>,
}

/// Every run in the reference CSV files under `path` (a file or a folder), in file order;
/// runs of fewer than [`MIN_RUN_ROWS`] rows are left out.
pub fn person_runs(path: &Path) -> Result<Vec<PersonRun>, DataError> {
    let mut runs = Vec::new();
    for file in read_paths(&[path.to_path_buf()])? {
        let frame_s = estimate_frame_time(&file.sequences).unwrap_or(NOMINAL_FRAME_S);
        for (k, sequence) in file.sequences.iter().enumerate() {
            if sequence.rows.len() < MIN_RUN_ROWS {
                continue;
            }
            let (layout, intent) = intent_of(&sequence.rows, frame_s);
            runs.push(PersonRun {
                file: file.path.display().to_string(),
                sequence: k + 1,
                layout,
                intent: Arc::new(intent),
            });
        }
    }
    Ok(runs)
}

/// The gripper's world angle over `rows` from `start_angle`: each row's rotation command
/// turns it during the next frame (positive towards data +y, clockwise in the world).
fn angles(rows: &[ReferenceRow], start_angle: f32, frame_s: f32) -> Vec<f32> {
    let mut angle = start_angle;
    rows.iter()
        .map(|row| {
            let now = angle;
            angle -= row.command[2].clamp(-1.0, 1.0) as f32 * ROTATION_SPEED * frame_s;
            now
        })
        .collect()
}

/// The goal's position relative to the gripper in `row`, in the world's orientation.
fn goal_offset(row: &ReferenceRow, angle: f32) -> Vec2 {
    let relative = mirror(Pose2::new(
        Vec2::new(row.target[0] as f32, row.target[1] as f32),
        0.0,
    ));
    Vec2::from_angle(angle).rotate(relative.position)
}

/// The gripper's world pose at the first of `rows` (frames `frame_s` apart) for which its
/// recorded path stays inside the arena, the goal fixed in the world: of 72 start angles
/// those whose path's bounding box overflows the arena least, and of the places that keep
/// the path inside, the one that centres the first row's gripper, boxes and goal as far
/// as it can; of those angles, the one that leaves these the most room to the walls (a
/// box against a wall with its only graspable side towards it cannot be taken).
pub fn start_pose(rows: &[ReferenceRow], frame_s: f32) -> Pose2 {
    let path = |start_angle: f32| -> Vec<Vec2> {
        rows.iter()
            .zip(angles(rows, start_angle, frame_s))
            .map(|(row, angle)| -goal_offset(row, angle))
            .collect()
    };
    // The first row's gripper, boxes and goal, relative to the goal, at `angle`.
    let objects = |points: &[Vec2], angle: f32| -> Vec<Vec2> {
        let gripper = Pose2::new(points[0], angle);
        let placed = Layout::from_reference_row(&rows[0], gripper);
        vec![
            gripper.position,
            placed.boxes[0].position,
            placed.boxes[1].position,
            Vec2::ZERO,
        ]
    };
    let bounds = |points: &[Vec2]| {
        let min = points.iter().fold(Vec2::MAX, |a, p| a.min(*p));
        let max = points.iter().fold(Vec2::MIN, |a, p| a.max(*p));
        (min, max)
    };
    // (overflow, goal position, room left to the walls) at `angle`.
    let placement = |angle: f32| {
        let points = path(angle);
        let (min, max) = bounds(&points);
        let overflow = ((max - min) - 2.0 * ARENA_LIMIT).max(Vec2::ZERO).length();
        let (low, high) = (-ARENA_LIMIT - min, ARENA_LIMIT - max);
        let things = objects(&points, angle);
        let (omin, omax) = bounds(&things);
        let centred = -(omin + omax) / 2.0;
        let goal = if overflow > 0.0 {
            -(min + max) / 2.0
        } else {
            centred.clamp(low, high)
        };
        let room = things
            .iter()
            .map(|o| (ARENA_LIMIT - (*o + goal).abs()).min_element())
            .fold(f32::INFINITY, f32::min);
        (overflow, goal, room)
    };
    let (angle, (_, goal, _)) = (0..72)
        .map(|i| i as f32 * std::f32::consts::TAU / 72.0)
        .map(|angle| (angle, placement(angle)))
        .min_by(|a, b| a.1.0.total_cmp(&b.1.0).then(b.1.2.total_cmp(&a.1.2)))
        .unwrap_or((0.0, (0.0, Vec2::ZERO, 0.0)));
    Pose2::new(path(angle)[0] + goal, angle)
}

/// The gripper's pose in the frame of a box at `box_pose` (both in the data's frame).
fn gripper_in_box_frame(box_pose: [f64; 3]) -> Pose2 {
    let [x, y, angle] = box_pose.map(|v| v as f32);
    let back = Vec2::from_angle(-angle).rotate(-Vec2::new(x, y));
    Pose2::new(back, -angle)
}

/// Box `b`'s pose in `row` (the data's frame).
fn box_pose(row: &ReferenceRow, b: usize) -> [f64; 3] {
    if b == 0 { row.box1 } else { row.box2 }
}

/// The layout at the first of `rows` and the person's intent over them.
fn intent_of(rows: &[ReferenceRow], frame_s: f64) -> (Layout, Intent) {
    let dt = frame_s as f32;
    let start = start_pose(rows, dt);
    let layout = Layout::from_reference_row(&rows[0], start);
    let path: Vec<PathPoint> = rows
        .iter()
        .zip(angles(rows, start.angle, dt))
        .map(|(row, angle)| {
            let gripper = Pose2::new(layout.goal - goal_offset(row, angle), angle);
            let placed = Layout::from_reference_row(row, gripper);
            PathPoint {
                gripper,
                fingers: row.fingers as f32,
                command: row.command.map(|c| c as f32),
                boxes: placed.boxes.map(|b| b.position),
            }
        })
        .collect();
    let grasps = held_grasps(rows, frame_s);
    let mut box_order = Vec::new();
    let mut poses = [None; 2];
    let mut releases = [None; 2];
    for grasp in &grasps {
        let b = grasp.box_index;
        if !box_order.contains(&b) {
            box_order.push(b);
        }
        poses[b] = Some(GraspPoses {
            close: gripper_in_box_frame(box_pose(&rows[grasp.close_row], b)),
            way_in: grasp
                .way_in_row
                .map(|s| gripper_in_box_frame(box_pose(&rows[s], b))),
        });
        releases[b] = (grasp.close_row..rows.len())
            .find(|&r| rows[r].command[3] < -ACTIVE_COMPONENT)
            .map(|r| path[r].boxes[b] - layout.goal)
            .filter(|offset| offset.length() <= DEFAULT_DELIVERY_RADIUS);
    }
    let intent = Intent {
        frame_s: dt,
        path,
        box_order,
        grasps: poses,
        releases,
    };
    (layout, intent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gripper_in_a_box_frame_composes_back_to_the_box() {
        let box_pose = [40.0, -12.0, 0.7];
        let g = gripper_in_box_frame(box_pose);
        let b = Pose2::new(Vec2::new(40.0, -12.0), 0.7);
        // The box composed with the gripper's pose in its frame is the gripper (origin).
        let back = b.transform_point(g.position);
        assert!(back.length() < 1e-4, "{back}");
        assert!((b.angle + g.angle).abs() < 1e-6);
    }
}
