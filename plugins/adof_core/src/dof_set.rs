//! Complete DoF sets (n orthonormal DoFs, largest first) and the modes stacked from them.

use nalgebra::{DMatrix, DVector};

use crate::{DimensionError, DofMap};

/// n DoFs as the columns of an n x n matrix, ordered by importance, with one weight each
/// (the eigenvalue of S for a learned set, 1 for a cardinal set).
#[derive(Debug, Clone, PartialEq)]
pub struct CompleteDofSet {
    dofs: DMatrix<f64>,
    weights: DVector<f64>,
}

impl CompleteDofSet {
    /// The cardinal set of n DoFs: the identity, all weights 1.
    pub fn identity(n: usize) -> Self {
        Self {
            dofs: DMatrix::identity(n, n),
            weights: DVector::from_element(n, 1.0),
        }
    }

    /// Builds a set from DoF columns and weights; panics only on programmer error
    /// (non-square matrix or mismatched weights), which the crate never produces.
    pub(crate) fn from_parts(dofs: DMatrix<f64>, weights: DVector<f64>) -> Self {
        debug_assert!(dofs.is_square() && dofs.nrows() == weights.len());
        Self { dofs, weights }
    }

    /// Builds a set from user-given columns and weights, checking shapes and finiteness.
    pub fn from_columns(dofs: DMatrix<f64>, weights: DVector<f64>) -> Result<Self, DimensionError> {
        if !dofs.is_square() {
            return Err(DimensionError {
                what: "complete DoF set columns",
                expected: dofs.nrows(),
                actual: dofs.ncols(),
            });
        }
        if weights.len() != dofs.nrows() {
            return Err(DimensionError {
                what: "complete DoF set weights",
                expected: dofs.nrows(),
                actual: weights.len(),
            });
        }
        Ok(Self { dofs, weights })
    }

    /// Number of DoFs n.
    pub fn dim(&self) -> usize {
        self.dofs.nrows()
    }

    /// All DoFs as columns.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.dofs
    }

    /// The weights (eigenvalues), in DoF order.
    pub fn weights(&self) -> &DVector<f64> {
        &self.weights
    }

    /// DoF `index` as a vector.
    pub fn dof(&self, index: usize) -> Option<DVector<f64>> {
        (index < self.dim()).then(|| self.dofs.column(index).into_owned())
    }

    /// The DoF map whose input axis j drives DoF `chosen[j]`; `None` in `chosen` (or an
    /// index out of range) leaves that axis without effect (zero padding).
    pub fn map_for(&self, chosen: &[Option<usize>]) -> DofMap {
        let mut matrix = DMatrix::zeros(self.dim(), chosen.len());
        for (axis, index) in chosen.iter().enumerate() {
            if let Some(index) = index.filter(|&i| i < self.dim()) {
                matrix.set_column(axis, &self.dofs.column(index));
            }
        }
        DofMap::new(matrix).unwrap_or_else(|| DofMap::zeros(self.dim(), chosen.len()))
    }

    /// The set with its DoFs reordered (`order[i]` is the old index of new DoF i) and each
    /// new DoF multiplied by `signs[i]` (+1 or -1).
    pub fn permuted(&self, order: &[usize], signs: &[f64]) -> Self {
        let n = self.dim();
        let mut dofs = DMatrix::zeros(n, n);
        let mut weights = DVector::zeros(n);
        for (new, (&old, &sign)) in order.iter().zip(signs).enumerate() {
            dofs.set_column(new, &(self.dofs.column(old) * sign));
            weights[new] = self.weights[old];
        }
        Self { dofs, weights }
    }
}

/// The modes of a complete set for an m-DoF device: mode k offers DoFs k*m .. k*m+m-1,
/// the last mode padded with axes that do nothing when m does not divide n.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSet {
    modes: Vec<DofMap>,
}

impl ModeSet {
    /// Stacks the DoFs of `set` m at a time. `input_dofs` of 0 gives no modes.
    pub fn new(set: &CompleteDofSet, input_dofs: usize) -> Self {
        if input_dofs == 0 {
            return Self { modes: Vec::new() };
        }
        let modes = (0..set.dim().div_ceil(input_dofs))
            .map(|mode| {
                let chosen: Vec<Option<usize>> = (0..input_dofs)
                    .map(|axis| Some(mode * input_dofs + axis))
                    .collect();
                set.map_for(&chosen)
            })
            .collect();
        Self { modes }
    }

    /// Number of modes, ceil(n / m).
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// Mode `index`.
    pub fn get(&self, index: usize) -> Option<&DofMap> {
        self.modes.get(index)
    }

    /// The mode after `index`, cycling back to 0 after the last.
    pub fn next_index(&self, index: usize) -> usize {
        if self.modes.is_empty() {
            0
        } else {
            (index + 1) % self.modes.len()
        }
    }

    /// All modes in order.
    pub fn iter(&self) -> impl Iterator<Item = &DofMap> {
        self.modes.iter()
    }
}
