//! Joint rates for an end-effector twist: damped least squares within the limits.
//!
//! `q' = J^T (J J^T + lambda^2 I)^-1 v`: exact for a reachable twist far from a singular
//! pose, and bounded near one (the damping trades accuracy for rates that do not blow
//! up); a joint held at the end of its range leaves the twist to the others.
//! [`Chain::step`] then keeps each joint within its speed and range.

use nalgebra::{DMatrix, DVector, Vector6};

use crate::chain::Chain;

impl Chain {
    /// Joint rates, rad/s, that move the tool by `twist` (linear m/s, then angular rad/s,
    /// in the base frame) at `q`, with damping `lambda` (0 for the plain pseudo-inverse
    /// of a full-rank Jacobian). A joint at the end of its range that the solution would
    /// drive further is held, and the others solved again without it, so the twist is
    /// made by the joints that can move. A zero twist gives exactly zero rates.
    pub fn joint_rates(&self, q: &[f64], twist: &Vector6<f64>, lambda: f64) -> DVector<f64> {
        if twist.iter().all(|v| *v == 0.0) {
            return DVector::zeros(self.len());
        }
        let jacobian = self.jacobian(q);
        let mut held = vec![false; self.len()];
        loop {
            let mut free = jacobian.clone();
            for (i, _) in held.iter().enumerate().filter(|(_, h)| **h) {
                free.column_mut(i).fill(0.0);
            }
            let rates = damped_solution(&free, twist, lambda);
            let mut more = false;
            for (i, joint) in self.joints.iter().enumerate() {
                let Some(limits) = joint.limits else { continue };
                let pushing = (q[i] >= limits.upper && rates[i] > 0.0)
                    || (q[i] <= limits.lower && rates[i] < 0.0);
                if pushing && !held[i] {
                    held[i] = true;
                    more = true;
                }
            }
            if !more {
                return rates;
            }
        }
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

/// `J^T (J J^T + lambda^2 I)^-1 v` (zero where the system does not solve).
fn damped_solution(jacobian: &DMatrix<f64>, twist: &Vector6<f64>, lambda: f64) -> DVector<f64> {
    let damped: DMatrix<f64> =
        jacobian * jacobian.transpose() + DMatrix::identity(6, 6) * lambda * lambda;
    let solved = damped
        .lu()
        .solve(&DVector::from_column_slice(twist.as_slice()))
        .unwrap_or_else(|| DVector::zeros(6));
    jacobian.transpose() * solved
}
