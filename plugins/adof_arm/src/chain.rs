//! A chain of revolute joints as a URDF gives it, and its forward kinematics.
//!
//! Each [`Joint`] turns about its own z axis, placed in its parent link by the URDF's
//! `origin` (`xyz`, then `rpy`: roll about x, pitch about y, yaw about z, all about the
//! parent's fixed axes); the tool sits at a fixed pose in the last link. The geometric
//! Jacobian maps joint rates to the tool's twist in the base frame (linear, then angular).

use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3};

/// A revolute joint's range, rad (`None` for a continuous joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// The lowest angle.
    pub lower: f64,
    /// The highest angle.
    pub upper: f64,
}

/// One revolute joint about its own z axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Its name in the source.
    pub name: &'static str,
    /// Its frame in the parent link's at angle 0.
    pub origin: Isometry3<f64>,
    /// Its range, if limited.
    pub limits: Option<JointLimits>,
    /// Its fastest rate, rad/s.
    pub max_rate: f64,
}

impl Joint {
    /// A joint placed as a URDF's `<origin xyz="..." rpy="..."/>` says.
    pub fn from_urdf(
        name: &'static str,
        xyz: [f64; 3],
        rpy: [f64; 3],
        limits: Option<JointLimits>,
        max_rate: f64,
    ) -> Self {
        Self {
            name,
            origin: urdf_pose(xyz, rpy),
            limits,
            max_rate,
        }
    }
}

/// The pose a URDF `origin` describes.
pub fn urdf_pose(xyz: [f64; 3], [roll, pitch, yaw]: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// A serial arm: its joints from the base out, and the tool's pose in the last link.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// The joints, base first.
    pub joints: Vec<Joint>,
    /// The tool frame in the last joint's frame.
    pub tool: Isometry3<f64>,
}

impl Chain {
    /// How many joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether it has no joint.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Each joint's frame in the base at joint angles `q` (its z axis is the joint's
    /// axis), and the tool's last.
    pub fn frames(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        assert_eq!(q.len(), self.len(), "one angle per joint");
        let mut frames = Vec::with_capacity(self.len() + 1);
        let mut pose = Isometry3::identity();
        for (joint, &angle) in self.joints.iter().zip(q) {
            pose *= joint.origin;
            frames.push(pose);
            pose *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        }
        frames.push(pose * self.tool);
        frames
    }

    /// The tool's pose in the base at joint angles `q`.
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        *self.frames(q).last().expect("the tool's frame")
    }

    /// The geometric Jacobian at `q`: 6 rows (the tool's linear velocity, then its angular
    /// velocity, both in the base frame) by one column per joint.
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let frames = self.frames(q);
        let tool = frames[self.len()].translation.vector;
        let mut jacobian = DMatrix::zeros(6, self.len());
        for (i, frame) in frames[..self.len()].iter().enumerate() {
            let axis = frame.rotation * Vector3::z();
            let linear = axis.cross(&(tool - frame.translation.vector));
            jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&axis);
        }
        jacobian
    }
}
