#![doc = include_str!("../README.md")]

pub mod chain;
pub mod jaco;
pub mod motion;

pub use chain::{Chain, Joint, JointLimits};
pub use nalgebra;
