//! adof_learn: the learning half of adaptive DoF mapping. So far: the gripper-centric
//! observation image rendered on the CPU from the relative poses of the data format
//! ([`observation`]). Models, training and inference in burn follow.
#![warn(missing_docs)]

pub mod observation;
