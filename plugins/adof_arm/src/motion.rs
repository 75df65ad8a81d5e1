//! Joint rates for an end-effector twist: damped least squares within the limits.
//!
//! `q' = J^T (J J^T + lambda^2 I)^-1 v`: exact for a reachable twist far from a singular
//! pose, and bounded near one (the damping trades accuracy for rates that do not blow
//! up). [`Chain::step`] then keeps each joint within its speed and range.

use nalgebra::{DMatrix, DVector, Vector6};

use crate::chain::Chain;

impl Chain {
    /// Joint rates, rad/s, that move the tool by `twist` (linear m/s, then angular rad/s,
    /// in the base frame) at `q`, with damping `lambda` (0 for the plain pseudo-inverse
    /// of a full-rank Jacobian). A zero twist gives exactly zero rates.
    pub fn joint_rates(&self, q: &[f64], twist: &Vector6<f64>, lambda: f64) -> DVector<f64> {
        if twist.iter().all(|v| *v == 0.0) {
            return DVector::zeros(self.len());
        }
        let jacobian = self.jacobian(q);
        let damped: DMatrix<f64> =
            &jacobian * jacobian.transpose() + DMatrix::identity(6, 6) * lambda * lambda;
        let solved = damped
            .lu()
            .solve(&DVector::from_column_slice(twist.as_slice()))
            .unwrap_or_else(|| DVector::zeros(6));
        jacobian.transpose() * solved
    }

    /// `q` after `dt` seconds at `rates`, scaled down together so that no joint passes its
    /// fastest rate, and each limited joint stopped at its range.
    pub fn step(&self, q: &[f64], rates: &DVector<f64>, dt: f64) -> Vec<f64> {
        let over = self
            .joints
            .iter()
            .zip(rates.iter())
            .map(|(joint, rate)| rate.abs() / joint.max_rate)
            .fold(1.0, f64::max);
        self.joints
            .iter()
            .zip(q)
            .zip(rates.iter())
            .map(|((joint, &angle), rate)| {
                let next = angle + rate / over * dt;
                match joint.limits {
                    Some(limits) => next.clamp(limits.lower, limits.upper),
                    None => next,
                }
            })
            .collect()
    }
}
