//! The DoF map D that turns an input u into a motion v.
//!
//! The DoF map D (n x m): an m-DoF input u becomes the robot motion v = D u.

use nalgebra::{DMatrix, DVector};

use crate::DimensionError;

/// An n x m matrix whose columns are the motions commanded by each input axis.
///
/// Entries are finite by construction, and [`DofMap::apply`] only reads the columns of
/// non-zero inputs, so zero input gives exactly zero motion.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    matrix: DMatrix<f64>,
}

impl DofMap {
    /// Wraps `matrix`; non-finite entries are rejected (returns `None`).
    pub fn new(matrix: DMatrix<f64>) -> Option<Self> {
        matrix
            .iter()
            .all(|v| v.is_finite())
            .then_some(Self { matrix })
    }

    /// The map with every column zero: what a mode offers in its padding slots.
    pub fn zeros(robot_dofs: usize, input_dofs: usize) -> Self {
        Self {
            matrix: DMatrix::zeros(robot_dofs, input_dofs),
        }
    }

    /// Robot DoFs n (rows).
    pub fn robot_dofs(&self) -> usize {
        self.matrix.nrows()
    }

    /// Input DoFs m (columns).
    pub fn input_dofs(&self) -> usize {
        self.matrix.ncols()
    }

    /// The matrix D.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// Column `axis` of D: the motion of input axis `axis` at +1.
    pub fn column(&self, axis: usize) -> Option<DVector<f64>> {
        (axis < self.input_dofs()).then(|| self.matrix.column(axis).into_owned())
    }

    /// Whether every DoF (column) lies within `max_angle_rad` of a cardinal axis: its
    /// largest component is at least cos(`max_angle_rad`) of its length. A zero column
    /// is not near any axis.
    pub fn is_near_cardinal(&self, max_angle_rad: f64) -> bool {
        let least = max_angle_rad.cos();
        self.matrix.column_iter().all(|column| {
            let length = column.norm();
            length > 0.0 && column.amax() >= least * length
        })
    }

    /// v = D u. Fails if `input` does not have m entries.
    pub fn apply(&self, input: &[f64]) -> Result<DVector<f64>, DimensionError> {
        if input.len() != self.input_dofs() {
            return Err(DimensionError {
                what: "DoF map input",
                expected: self.input_dofs(),
                actual: input.len(),
            });
        }
        let mut motion = DVector::zeros(self.robot_dofs());
        for (axis, &amount) in input.iter().enumerate() {
            if amount != 0.0 {
                motion.axpy(amount, &self.matrix.column(axis), 1.0);
            }
        }
        Ok(motion)
    }
}
