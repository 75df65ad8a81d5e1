//! The oracle DoF source: the user's own intention as the first DoF.
//!
//! [`OracleSource`]: the bound an adaptive DoF source can reach at best, a source whose
//! first DoF is the simulated user's own intended motion (read through a
//! [`SharedIntention`]): S = v v^T + eps I for the unit intention v, so the other DoFs
//! span its orthogonal complement; or, as the bound of DoFs that only pair the cardinal
//! axes anew, the cardinal axes ordered by how much of the intention lies along each.

use std::sync::{Arc, Mutex, PoisonError};

pub use adof_core::ORACLE_EPS;
use adof_core::{CompleteDofSet, Covariance, DMatrix, SignRule};
use adof_gripper::{DofSource, SourceInput};

/// The latest intention a simulated user formed, shared with an [`OracleSource`].
pub type SharedIntention = Arc<Mutex<Option<[f32; 4]>>>;

/// A DoF source that offers the user's intention as its first DoF (or the cardinal axes
/// in its order).
#[derive(Debug, Clone)]
pub struct OracleSource {
    intention: SharedIntention,
    last: Option<[f32; 4]>,
    /// The DoF set offered for an intention: [`oracle_set`] or [`cardinal_oracle_set`].
    set_for: fn([f32; 4]) -> Option<CompleteDofSet>,
    /// What the source is called.
    name: &'static str,
}

impl OracleSource {
    /// An oracle reading `intention`.
    pub fn new(intention: SharedIntention) -> Self {
        Self {
            intention,
            last: None,
            set_for: oracle_set,
            name: "oracle (the user's intention)",
        }
    }

    /// An oracle reading `intention` that offers the cardinal axes in its order.
    pub fn cardinal(intention: SharedIntention) -> Self {
        Self {
            set_for: cardinal_oracle_set,
            name: "oracle (cardinal axes in the order of the user's intention)",
            ..Self::new(intention)
        }
    }
}

/// The oracle's DoF set for `intention`, `None` for a zero intention.
pub fn oracle_set(intention: [f32; 4]) -> Option<CompleteDofSet> {
    let v: Vec<f64> = intention.iter().map(|&x| f64::from(x)).collect();
    Covariance::along(&v, ORACLE_EPS).map(|c| c.dof_set(SignRule::default(), None))
}

/// The cardinal axes ordered by how much of `intention` lies along each (ties by axis):
/// the DoF set of the oracle's S without its off-diagonal terms, whose eigenvectors are the
/// axes and eigenvalues their shares of the intention plus [`ORACLE_EPS`]; `None` for a
/// zero intention.
pub fn cardinal_oracle_set(intention: [f32; 4]) -> Option<CompleteDofSet> {
    let v: Vec<f64> = intention.iter().map(|&x| f64::from(x)).collect();
    let along = Covariance::along(&v, ORACLE_EPS)?;
    let diagonal = DMatrix::from_diagonal(&along.matrix().diagonal());
    Covariance::new(diagonal)
        .ok()
        .map(|c| c.dof_set(SignRule::default(), None))
}

impl DofSource<SourceInput<'_>> for OracleSource {
    fn name(&self) -> String {
        self.name.into()
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        let intention = *self
            .intention
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let intention = intention.filter(|i| Some(*i) != self.last)?;
        self.last = Some(intention);
        (self.set_for)(intention)
    }
}
