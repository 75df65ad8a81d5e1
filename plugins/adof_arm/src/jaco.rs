//! The 7-joint Kinova Jaco 2 (j2s7s300), with the numbers of Kinova's own URDF.
//!
//! From `kinova_description/urdf/j2s7s300.xacro` in Kinovarobotics/kinova-ros (commit
//! 924781d3): each joint's origin, axis z, range and speed; joints 1, 3, 5 and 7 are
//! continuous (the source bounds them at +-2 pi, which is kept), 2, 4 and 6 limited; the
//! tool frame is the source's `end_effector` (0.16 m past joint 7's frame, between the
//! fingers).

use std::f64::consts::PI;

use crate::chain::{Chain, Joint, JointLimits, urdf_pose};

/// Degrees to radians.
fn deg(value: f64) -> f64 {
    value / 180.0 * PI
}

/// One joint of the source: name, origin xyz (m) and rpy (rad), range in degrees (the
/// continuous joints' +-360 as the source bounds them) and fastest rate in degrees a second.
type JointRow = (&'static str, [f64; 3], [f64; 3], [f64; 2], f64);

/// The source's joints, base first: one row per joint, as the URDF lists them.
#[rustfmt::skip]
const JOINTS: [JointRow; 7] = [
    ("joint_1", [0.0, 0.0, 0.15675],     [0.0, PI, 0.0],         [-360.0, 360.0], 36.0),
    ("joint_2", [0.0, 0.0016, -0.11875], [-PI / 2.0, 0.0, PI],   [47.0, 313.0],   36.0),
    ("joint_3", [0.0, -0.205, 0.0],      [-PI / 2.0, 0.0, 0.0],  [-360.0, 360.0], 36.0),
    ("joint_4", [0.0, 0.0, -0.205],      [PI / 2.0, 0.0, PI],    [30.0, 330.0],   36.0),
    ("joint_5", [0.0, 0.2073, -0.0114],  [-PI / 2.0, 0.0, PI],   [-360.0, 360.0], 48.0),
    ("joint_6", [0.0, 0.0, -0.10375],    [PI / 2.0, 0.0, PI],    [65.0, 295.0],   48.0),
    ("joint_7", [0.0, 0.10375, 0.0],     [-PI / 2.0, 0.0, PI],   [-360.0, 360.0], 48.0),
];

/// The Kinova Jaco 2, 7 joints, spherical wrist, three fingers.
pub fn j2s7s300() -> Chain {
    let joints = JOINTS
        .iter()
        .map(|&(name, xyz, rpy, [lower, upper], rate)| {
            let limits = JointLimits {
                lower: deg(lower),
                upper: deg(upper),
            };
            Joint::from_urdf(name, xyz, rpy, Some(limits), deg(rate))
        })
        .collect();
    Chain {
        joints,
        tool: urdf_pose([0.0, 0.0, -0.16], [PI, 0.0, PI / 2.0]),
    }
}

/// Kinova's home pose of the 7-joint Jaco 2, rad (its documentation's "home position").
pub const HOME: [f64; 7] = [4.71, 2.84, 0.0, 0.75, 4.62, 4.48, 4.88];
