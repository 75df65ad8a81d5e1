//! Boxes that start inside the gripper, found and moved clear of it.
//!
//! A recorded first row can put a box (or its spike) inside the gripper's body or an open
//! finger: the original's physics pushed such a box out in the first frames, while a spike
//! caught between the body and a finger jointed to it stays hooked in ours.
//! [`Layout::with_boxes_clear_of_the_gripper`] moves each such box by the shortest
//! translation that frees it.

use bevy::math::Vec2;

use crate::arena::ARENA_LIMIT;
use crate::constants::{BOX_SIZES, FINGER_SIZE, GRIPPER_SIZE, SPIKE_SIZE};
use crate::frames::Pose2;
use crate::layout::{Layout, finger_pose};

/// Directions tried for the way out (evenly spaced, nearest to straight away first).
const DIRECTIONS: usize = 16;

/// The farthest a box is moved to clear the gripper, px (more than any part's length).
const MAX_SHIFT_PX: u32 = 120;

/// A rectangle in the world: centre, half extents and angle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    centre: Vec2,
    half: Vec2,
    angle: f32,
}

impl Rect {
    /// A rectangle of `size` at `offset` in the frame of `pose`.
    fn at(pose: Pose2, offset: Vec2, size: Vec2) -> Self {
        Self {
            centre: pose.transform_point(offset),
            half: size / 2.0,
            angle: pose.angle,
        }
    }

    fn axes(&self) -> [Vec2; 2] {
        let x = Vec2::from_angle(self.angle);
        [x, x.perp()]
    }

    /// Half the rectangle's extent along `axis` (a unit vector).
    fn reach(&self, axis: Vec2) -> f32 {
        let [x, y] = self.axes();
        self.half.x * x.dot(axis).abs() + self.half.y * y.dot(axis).abs()
    }

    /// Whether the two rectangles share interior (touching does not count): no axis of
    /// either separates them.
    fn overlaps(&self, other: &Rect) -> bool {
        let offset = other.centre - self.centre;
        self.axes()
            .into_iter()
            .chain(other.axes())
            .all(|axis| offset.dot(axis).abs() < self.reach(axis) + other.reach(axis) - 1e-3)
    }
}

/// The gripper's body and its two fingers, open.
fn gripper_parts(gripper: Pose2) -> [Rect; 3] {
    let finger = |side: f32| {
        Rect::at(
            finger_pose(gripper, side),
            Vec2::ZERO,
            Vec2::from(FINGER_SIZE),
        )
    };
    [
        Rect::at(gripper, Vec2::ZERO, Vec2::from(GRIPPER_SIZE)),
        finger(1.0),
        finger(-1.0),
    ]
}

/// Box `index` at `pose`, and its spike if it has one.
fn box_parts(index: usize, pose: Pose2, spiked: bool) -> Vec<Rect> {
    let size = BOX_SIZES[index];
    let mut parts = vec![Rect::at(pose, Vec2::ZERO, Vec2::splat(size))];
    if spiked {
        let ahead = Vec2::new(size / 2.0 + SPIKE_SIZE[0] / 2.0, 0.0);
        parts.push(Rect::at(pose, ahead, Vec2::from(SPIKE_SIZE)));
    }
    parts
}

fn any_overlap(a: &[Rect], b: &[Rect]) -> bool {
    a.iter().any(|r| b.iter().any(|s| r.overlaps(s)))
}

impl Layout {
    /// Whether box `index` (with its spike if `spikes`) overlaps the gripper's body or an
    /// open finger.
    pub fn box_inside_the_gripper(&self, index: usize, spikes: bool) -> bool {
        any_overlap(
            &box_parts(index, self.boxes[index], spikes),
            &gripper_parts(self.gripper),
        )
    }

    /// This layout with every box that overlaps the gripper moved by the shortest
    /// translation (1 px steps, 16 directions, the one straight away from the
    /// gripper first) that clears the gripper and the other box and keeps the box's centre
    /// inside the arena. A box with no such way within 120 px stays where it is.
    pub fn with_boxes_clear_of_the_gripper(mut self, spikes: bool) -> Self {
        let gripper = gripper_parts(self.gripper);
        for index in 0..2 {
            let pose = self.boxes[index];
            if !any_overlap(&box_parts(index, pose, spikes), &gripper) {
                continue;
            }
            let other = box_parts(1 - index, self.boxes[1 - index], spikes);
            let away = (pose.position - self.gripper.position).normalize_or(Vec2::X);
            let turns = (0..DIRECTIONS as i32).map(|k| {
                // 0, +1, -1, +2, -2, ... steps of a full turn / DIRECTIONS.
                let step = (k + 1) / 2 * if k % 2 == 1 { 1 } else { -1 };
                step as f32 * std::f32::consts::TAU / DIRECTIONS as f32
            });
            let directions: Vec<Vec2> = turns.map(|t| Vec2::from_angle(t).rotate(away)).collect();
            let clear = (1..=MAX_SHIFT_PX).find_map(|shift| {
                directions.iter().find_map(|direction| {
                    let moved = Pose2::new(pose.position + *direction * shift as f32, pose.angle);
                    let parts = box_parts(index, moved, spikes);
                    let inside = moved.position.abs().cmple(ARENA_LIMIT).all();
                    (inside && !any_overlap(&parts, &gripper) && !any_overlap(&parts, &other))
                        .then_some(moved)
                })
            });
            if let Some(moved) = clear {
                self.boxes[index] = moved;
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout_with_box_at(position: Vec2, angle: f32) -> Layout {
        Layout {
            gripper: Pose2::default(),
            boxes: [
                Pose2::new(position, angle),
                Pose2::new(Vec2::new(-200.0, 150.0), 0.0),
            ],
            goal: Vec2::new(200.0, -150.0),
        }
    }

    #[test]
    fn rectangles_overlap_only_when_no_axis_separates_them() {
        let a = Rect::at(Pose2::default(), Vec2::ZERO, Vec2::splat(10.0));
        let near = |x: f32, angle: f32| {
            Rect::at(
                Pose2::new(Vec2::new(x, 0.0), angle),
                Vec2::ZERO,
                Vec2::splat(10.0),
            )
        };
        assert!(a.overlaps(&near(9.0, 0.0)));
        assert!(!a.overlaps(&near(10.0, 0.0)), "touching is not overlapping");
        // Turned 45 degrees, the square reaches 7.07 px: 12 px away it misses, 11 it meets.
        assert!(a.overlaps(&near(11.0, std::f32::consts::FRAC_PI_4)));
        assert!(!a.overlaps(&near(12.5, std::f32::consts::FRAC_PI_4)));
    }

    #[test]
    fn a_hooked_spike_is_moved_clear_and_a_clear_box_stays() {
        // FmP's run 8 of 2020.10.09_10.10.51.064: the small box beside the left finger,
        // its spike through the finger and the body.
        let hooked = layout_with_box_at(Vec2::new(22.4, 21.6), 2.05);
        assert!(hooked.box_inside_the_gripper(0, true));
        let cleared = hooked.with_boxes_clear_of_the_gripper(true);
        assert!(!cleared.box_inside_the_gripper(0, true), "{cleared:?}");
        let shift = cleared.boxes[0].position.distance(hooked.boxes[0].position);
        assert!(shift > 0.0 && shift < 60.0, "moved {shift} px");
        assert_eq!(cleared.boxes[0].angle, hooked.boxes[0].angle);
        assert_eq!(cleared.boxes[1], hooked.boxes[1]);
        // A box well ahead of the fingers stays where it is.
        let ahead = layout_with_box_at(Vec2::new(120.0, 0.0), 0.3);
        assert_eq!(ahead.with_boxes_clear_of_the_gripper(true), ahead);
        // Between the open fingers (30 px of room each side of the centre line) is clear.
        let between = layout_with_box_at(Vec2::new(25.0, 0.0), 0.0);
        assert!(!between.box_inside_the_gripper(0, false));
    }
}
