//! The Kinova Jaco 2's kinematics: known poses, the Jacobian, twists, limits, singularities.
//!
//! `adof_arm` against numbers that do not come from it: the candle pose's height is the
//! sum of the URDF's link lengths, the other poses were computed from the URDF's origins
//! with plain 4x4 matrices in numpy (roll, pitch, yaw as Rz Ry Rx); the Jacobian against
//! finite differences of the forward kinematics; damped least squares follows a twist,
//! stays bounded at a singular pose and keeps every joint within its speed and range.

use std::f64::consts::PI;

use adof_arm::jaco::{HOME, j2s7s300};
use adof_arm::nalgebra::{DVector, Vector3, Vector6};
use proptest::prelude::*;

const CANDLE: [f64; 7] = [0.0, PI, 0.0, PI, 0.0, PI, 0.0];

#[test]
fn forward_kinematics_gives_the_urdfs_poses() {
    let arm = j2s7s300();
    assert_eq!(arm.len(), 7);
    // Straight up: 0.15675 + 0.11875 + 0.205 + 0.205 + 0.2073 + 0.10375 + 0.10375 + 0.16 m
    // above the base, 0.0016 - 0.0114 m to the side.
    let candle = arm.forward(&CANDLE).translation.vector;
    assert!(
        (candle - Vector3::new(0.0, -0.0098, 1.2603)).norm() < 1e-9,
        "{candle}"
    );
    // Folded at zero (outside joints 2, 4 and 6's ranges, but the maths does not mind).
    let zero = arm.forward(&[0.0; 7]).translation.vector;
    assert!(
        (zero - Vector3::new(0.0, -0.0098, -0.0872)).norm() < 1e-9,
        "{zero}"
    );
    // Kinova's home pose, from numpy.
    let home = arm.forward(&HOME);
    let expected = Vector3::new(0.265873, -0.212123, 0.503074);
    assert!((home.translation.vector - expected).norm() < 1e-6, "{home}");
    let rotation = home.rotation.to_rotation_matrix();
    let column_z = Vector3::new(0.96955, -0.242183, -0.036328);
    assert!(
        (rotation.matrix().column(2) - column_z).norm() < 1e-5,
        "{rotation}"
    );
}

/// Joint angles inside every joint's range (continuous ones within one turn).
fn angles() -> impl Strategy<Value = Vec<f64>> {
    let arm = j2s7s300();
    let ranges: Vec<(f64, f64)> = arm
        .joints
        .iter()
        .map(|j| {
            j.limits
                .map_or((-PI, PI), |l| (l.lower + 0.1, l.upper - 0.1))
        })
        .collect();
    ranges
        .into_iter()
        .map(|(low, high)| low..high)
        .collect::<Vec<_>>()
}

proptest! {
    #[test]
    fn the_jacobian_is_the_forward_kinematics_derivative(q in angles()) {
        let arm = j2s7s300();
        let jacobian = arm.jacobian(&q);
        let h = 1e-6;
        for i in 0..7 {
            let mut plus = q.clone();
            let mut minus = q.clone();
            plus[i] += h;
            minus[i] -= h;
            let (a, b) = (arm.forward(&plus), arm.forward(&minus));
            let linear = (a.translation.vector - b.translation.vector) / (2.0 * h);
            let angular = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                prop_assert!((jacobian[(k, i)] - linear[k]).abs() < 1e-6, "joint {i} linear {k}");
                prop_assert!((jacobian[(3 + k, i)] - angular[k]).abs() < 1e-6, "joint {i} angular {k}");
            }
        }
    }

    #[test]
    fn joint_limits_and_rates_hold_under_any_twist(
        q in angles(),
        twist in proptest::array::uniform6(-5.0f64..5.0),
        steps in 1usize..60,
    ) {
        let arm = j2s7s300();
        let twist = Vector6::from_row_slice(&twist);
        let mut q = q;
        for _ in 0..steps {
            let rates = arm.joint_rates(&q, &twist, 0.05);
            let next = arm.step(&q, &rates, 1.0 / 30.0);
            for ((joint, before), after) in arm.joints.iter().zip(&q).zip(&next) {
                prop_assert!((after - before).abs() <= joint.max_rate / 30.0 + 1e-12, "{}", joint.name);
                if let Some(limits) = joint.limits {
                    prop_assert!(limits.lower <= *after && *after <= limits.upper, "{}", joint.name);
                }
            }
            q = next;
        }
    }
}

#[test]
fn no_twist_moves_no_joint() {
    let arm = j2s7s300();
    let rates = arm.joint_rates(&HOME, &Vector6::zeros(), 0.05);
    assert_eq!(rates, DVector::zeros(7));
    assert_eq!(arm.step(&HOME, &rates, 1.0 / 30.0), HOME.to_vec());
}

#[test]
fn a_twist_moves_the_tool_along_it_away_from_singular_poses() {
    let arm = j2s7s300();
    let start = arm.forward(&HOME);
    // 5 cm/s along x and 0.1 rad/s about z for one second, 30 steps, re-solved each step.
    let twist = Vector6::new(0.05, 0.0, 0.0, 0.0, 0.0, 0.1);
    let mut q = HOME.to_vec();
    for _ in 0..30 {
        let rates = arm.joint_rates(&q, &twist, 0.001);
        q = arm.step(&q, &rates, 1.0 / 30.0);
    }
    let end = arm.forward(&q);
    let moved = end.translation.vector - start.translation.vector;
    assert!(
        (moved - Vector3::new(0.05, 0.0, 0.0)).norm() < 2e-3,
        "{moved}"
    );
    let turned = (end.rotation * start.rotation.inverse()).scaled_axis();
    assert!(
        (turned - Vector3::new(0.0, 0.0, 0.1)).norm() < 5e-3,
        "{turned}"
    );
}

#[test]
fn at_a_singular_pose_damping_keeps_the_rates_bounded() {
    let arm = j2s7s300();
    // Straight up, asked to go further up: out of reach, the Jacobian loses a rank.
    let up = Vector6::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0);
    let damped = arm.joint_rates(&CANDLE, &up, 0.05);
    assert!(damped.iter().all(|r| r.is_finite()));
    assert!(damped.norm() < 2.0, "{damped}");
    // Near it, without damping, the rates grow without bound as the arm straightens.
    let mut near = CANDLE;
    near[3] = PI - 1e-4;
    let plain = arm.joint_rates(&near, &up, 0.0);
    let damped_near = arm.joint_rates(&near, &up, 0.05);
    assert!(
        plain.norm() > 100.0 * damped_near.norm(),
        "{} against {}",
        plain.norm(),
        damped_near.norm()
    );
}

#[test]
fn a_joint_at_its_range_end_is_held_and_the_others_make_the_twist() {
    let arm = j2s7s300();
    let lower = arm.joints[3].limits.unwrap().lower;
    let mut q = HOME.to_vec();
    q[3] = lower;
    // A twist whose rates would fold the elbow (joint 4) past its range.
    let mut twist = Vector6::new(0.03, -0.02, -0.04, 0.0, 0.1, 0.0);
    let free = arm.jacobian(&q).transpose()
        * (arm.jacobian(&q) * arm.jacobian(&q).transpose())
            .try_inverse()
            .unwrap()
        * twist;
    if free[3] > 0.0 {
        twist = -twist;
    }
    let rates = arm.joint_rates(&q, &twist, 0.0);
    assert_eq!(rates[3], 0.0, "the elbow is held at its range end");
    // The other six joints still make the twist.
    let made = arm.jacobian(&q) * &rates;
    assert!(
        (&made - DVector::from_column_slice(twist.as_slice())).norm() < 1e-9,
        "{made}"
    );
}
