//! [`OracleSource`]: the bound an adaptive DoF source can reach at best, a source whose
//! first DoF is the simulated user's own intended motion (read through a
//! [`SharedIntention`]): S = v v^T + eps I for the unit intention v, so the other DoFs
//! span its orthogonal complement.

use std::sync::{Arc, Mutex, PoisonError};

use adof_control::{DofSource, SourceInput};
use adof_core::{CompleteDofSet, Covariance, SignRule};

/// The latest intention a simulated user formed, shared with an [`OracleSource`].
pub type SharedIntention = Arc<Mutex<Option<[f32; 4]>>>;

/// The weight of the complement in the oracle's S (the first DoF's weight is 1 + this).
pub const ORACLE_EPS: f64 = 0.01;

/// A DoF source that offers the user's intention as its first DoF.
#[derive(Debug, Clone, Default)]
pub struct OracleSource {
    intention: SharedIntention,
    last: Option<[f32; 4]>,
}

impl OracleSource {
    /// An oracle reading `intention`.
    pub fn new(intention: SharedIntention) -> Self {
        Self {
            intention,
            last: None,
        }
    }
}

/// The oracle's DoF set for `intention`, `None` for a zero intention.
pub fn oracle_set(intention: [f32; 4]) -> Option<CompleteDofSet> {
    let v: Vec<f64> = intention.iter().map(|&x| f64::from(x)).collect();
    Covariance::along(&v, ORACLE_EPS).map(|c| c.dof_set(SignRule::default(), None))
}

impl DofSource<SourceInput<'_>> for OracleSource {
    fn name(&self) -> String {
        "oracle (the user's intention)".into()
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        let intention = *self
            .intention
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let intention = intention.filter(|i| Some(*i) != self.last)?;
        self.last = Some(intention);
        oracle_set(intention)
    }
}
