//! The CPU rasterizer of the original's gripper-centric observation.
//!
//! The gripper-centric observation of the original: a square image of the scene seen from
//! the gripper, which sits at the middle of the left edge looking along +x (right), the
//! data's +y pointing down. Channel 0 holds the goal disc, channel 2 the boxes and their
//! spikes; channel 1 stays empty. The field of view is 600 scene pixels whatever the
//! resolution, so a 150 x 150 image is the 600 x 600 one at a quarter of the scale.

use adof_core::scene::{BOX_SIZES, GOAL_RADIUS, SPIKE_SIZE};
use adof_data::reference_data::ReferenceRow;

pub use adof_core::observation::{
    BOX_CHANNEL, CHANNELS, FIELD_OF_VIEW_PX, GOAL_CHANNEL, Observation,
};

/// Renders observations of one resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rasterizer {
    /// Side length of the image in pixels (the original: 600).
    pub size: usize,
    /// Whether the boxes carry spikes.
    pub spikes: bool,
}

/// A shape in the gripper frame, tested at each pixel centre.
enum Shape {
    Disc {
        centre: [f32; 2],
        radius: f32,
    },
    Rect {
        centre: [f32; 2],
        angle: f32,
        half: [f32; 2],
    },
}

impl Shape {
    fn contains(&self, p: [f32; 2]) -> bool {
        match *self {
            Shape::Disc { centre, radius } => {
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                dx * dx + dy * dy <= radius * radius
            }
            Shape::Rect {
                centre,
                angle,
                half,
            } => {
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                let (sin, cos) = angle.sin_cos();
                // Into the rectangle's own frame (rotate by -angle).
                let local = [cos * dx + sin * dy, -sin * dx + cos * dy];
                local[0].abs() <= half[0] && local[1].abs() <= half[1]
            }
        }
    }

    fn radius(&self) -> f32 {
        match *self {
            Shape::Disc { radius, .. } => radius,
            Shape::Rect { half, .. } => half[0].hypot(half[1]),
        }
    }

    fn centre(&self) -> [f32; 2] {
        match *self {
            Shape::Disc { centre, .. } | Shape::Rect { centre, .. } => centre,
        }
    }
}

impl Rasterizer {
    /// The image of `row`'s relative poses (its command is ignored).
    pub fn render(&self, row: &ReferenceRow) -> Observation {
        let size = self.size.max(1);
        let mut image = Observation {
            size,
            data: vec![0.0; CHANNELS * size * size],
        };
        let f = |v: f64| v as f32;
        let goal = Shape::Disc {
            centre: [f(row.target[0]), f(row.target[1])],
            radius: GOAL_RADIUS,
        };
        self.fill(&mut image, GOAL_CHANNEL, &goal);
        for (pose, side) in [(row.box1, BOX_SIZES[0]), (row.box2, BOX_SIZES[1])] {
            let (centre, angle) = ([f(pose[0]), f(pose[1])], f(pose[2]));
            let body = Shape::Rect {
                centre,
                angle,
                half: [side / 2.0; 2],
            };
            self.fill(&mut image, BOX_CHANNEL, &body);
            if self.spikes {
                // Along the box's +x, outside its face. The data's angles turn from +x
                // towards +y, the same sense as this image's axes.
                let offset = side / 2.0 + SPIKE_SIZE[0] / 2.0;
                let spike = Shape::Rect {
                    centre: [
                        centre[0] + offset * angle.cos(),
                        centre[1] + offset * angle.sin(),
                    ],
                    angle,
                    half: [SPIKE_SIZE[0] / 2.0, SPIKE_SIZE[1] / 2.0],
                };
                self.fill(&mut image, BOX_CHANNEL, &spike);
            }
        }
        image
    }

    /// Scene pixels per image pixel.
    fn scale(&self) -> f32 {
        FIELD_OF_VIEW_PX / self.size.max(1) as f32
    }

    fn fill(&self, image: &mut Observation, channel: usize, shape: &Shape) {
        let size = image.size;
        let scale = self.scale();
        // Gripper at the left edge's middle: scene (x, y) is image (col, row) =
        // (x / scale, size / 2 + y / scale).
        let to_col = |x: f32| x / scale;
        let to_row = |y: f32| size as f32 / 2.0 + y / scale;
        let [cx, cy] = shape.centre();
        let reach = shape.radius() / scale + 1.0;
        let clamp = |v: f32| v.clamp(0.0, size as f32) as usize;
        let (col0, col1) = (clamp(to_col(cx) - reach), clamp(to_col(cx) + reach + 1.0));
        let (row0, row1) = (clamp(to_row(cy) - reach), clamp(to_row(cy) + reach + 1.0));
        let plane = &mut image.data[channel * size * size..(channel + 1) * size * size];
        for r in row0..row1 {
            let y = (r as f32 + 0.5 - size as f32 / 2.0) * scale;
            for c in col0..col1 {
                let x = (c as f32 + 0.5) * scale;
                if shape.contains([x, y]) {
                    plane[r * size + c] = 1.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(target: [f64; 2], box1: [f64; 3], box2: [f64; 3]) -> ReferenceRow {
        ReferenceRow {
            command: [0.0; 4],
            target,
            box1,
            box2,
            fingers: 0.0,
        }
    }

    #[test]
    fn goal_disc_sits_ahead_of_the_gripper_in_channel_zero() {
        // Everything else far outside the view.
        let scene = row([300.0, 0.0], [-900.0, 0.0, 0.0], [-900.0, 0.0, 0.0]);
        let image = Rasterizer {
            size: 600,
            spikes: false,
        }
        .render(&scene);
        assert_eq!(image.get(GOAL_CHANNEL, 300, 300), 1.0);
        assert_eq!(image.get(GOAL_CHANNEL, 300, 315), 0.0);
        let area = std::f32::consts::PI * GOAL_RADIUS * GOAL_RADIUS;
        assert!((image.lit(GOAL_CHANNEL) as f32 - area).abs() < 0.05 * area);
        assert_eq!(image.lit(1), 0);
        assert_eq!(image.lit(BOX_CHANNEL), 0);
    }

    #[test]
    fn boxes_below_are_at_positive_y_and_scale_with_resolution() {
        // The large box 100 px ahead and 100 px to the gripper's +y (image: down).
        let scene = row([-900.0, 0.0], [-900.0, 0.0, 0.0], [100.0, 100.0, 0.0]);
        let full = Rasterizer {
            size: 600,
            spikes: false,
        }
        .render(&scene);
        assert_eq!(full.get(BOX_CHANNEL, 400, 100), 1.0);
        assert_eq!(full.get(BOX_CHANNEL, 200, 100), 0.0);
        assert_eq!(full.lit(BOX_CHANNEL), 900);
        let quarter = Rasterizer {
            size: 150,
            spikes: false,
        }
        .render(&scene);
        assert_eq!(quarter.get(BOX_CHANNEL, 100, 25), 1.0);
        assert!((quarter.lit(BOX_CHANNEL) as i64 - 900 / 16).abs() <= 8);
    }

    #[test]
    fn spikes_extend_along_the_boxs_x() {
        let scene = row(
            [-900.0, 0.0],
            [200.25, 0.25, std::f64::consts::FRAC_PI_2],
            [-900.0, 0.0, 0.0],
        );
        let plain = Rasterizer {
            size: 600,
            spikes: false,
        }
        .render(&scene);
        let spiked = Rasterizer {
            size: 600,
            spikes: true,
        }
        .render(&scene);
        assert_eq!(spiked.lit(BOX_CHANNEL) - plain.lit(BOX_CHANNEL), 150);
        // Turned a quarter towards +y: the spike points down the image from the box.
        assert_eq!(spiked.get(BOX_CHANNEL, 300 + 30, 200), 1.0);
        assert_eq!(plain.get(BOX_CHANNEL, 300 + 30, 200), 0.0);
    }
}
