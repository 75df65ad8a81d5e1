//! [`OracleSource`]: the bound an adaptive DoF source can reach at best, a source whose
//! first DoF is the simulated user's own intended motion (read through a
//! [`SharedIntention`]): S = v v^T + eps I for the unit intention v, so the other DoFs
//! span its orthogonal complement; or, as the bound of DoFs that only pair the cardinal
//! axes anew, the cardinal axes ordered by how much of the intention lies along each.

use std::sync::{Arc, Mutex, PoisonError};

use adof_control::{DofSource, SourceInput};
use adof_core::{CompleteDofSet, Covariance, DMatrix, DVector, SignRule};

/// The latest intention a simulated user formed, shared with an [`OracleSource`].
pub type SharedIntention = Arc<Mutex<Option<[f32; 4]>>>;

/// The weight of the complement in the oracle's S (the first DoF's weight is 1 + this).
pub const ORACLE_EPS: f64 = 0.01;

/// A DoF source that offers the user's intention as its first DoF.
#[derive(Debug, Clone, Default)]
pub struct OracleSource {
    intention: SharedIntention,
    last: Option<[f32; 4]>,
    /// Offer the cardinal axes ([`cardinal_oracle_set`]) rather than the intention.
    cardinal: bool,
}

impl OracleSource {
    /// An oracle reading `intention`.
    pub fn new(intention: SharedIntention) -> Self {
        Self {
            intention,
            last: None,
            cardinal: false,
        }
    }

    /// An oracle reading `intention` that offers the cardinal axes in its order.
    pub fn cardinal(intention: SharedIntention) -> Self {
        Self {
            cardinal: true,
            ..Self::new(intention)
        }
    }
}

/// The oracle's DoF set for `intention`, `None` for a zero intention.
pub fn oracle_set(intention: [f32; 4]) -> Option<CompleteDofSet> {
    let v: Vec<f64> = intention.iter().map(|&x| f64::from(x)).collect();
    Covariance::along(&v, ORACLE_EPS).map(|c| c.dof_set(SignRule::default(), None))
}

/// The cardinal axes ordered by how much of `intention` lies along each (ties by axis),
/// weighted by the squared components plus [`ORACLE_EPS`]; `None` for a zero intention.
pub fn cardinal_oracle_set(intention: [f32; 4]) -> Option<CompleteDofSet> {
    let share: Vec<f64> = intention.iter().map(|&x| f64::from(x).powi(2)).collect();
    if share.iter().all(|&s| s == 0.0) {
        return None;
    }
    let mut order: Vec<usize> = (0..share.len()).collect();
    order.sort_by(|&a, &b| share[b].total_cmp(&share[a]));
    let n = share.len();
    let axes = DMatrix::from_fn(n, n, |row, column| {
        f64::from(u8::from(row == order[column]))
    });
    let weights = DVector::from_fn(n, |column, _| share[order[column]] + ORACLE_EPS);
    CompleteDofSet::from_columns(axes, weights).ok()
}

impl DofSource<SourceInput<'_>> for OracleSource {
    fn name(&self) -> String {
        if self.cardinal {
            "oracle (cardinal axes in the order of the user's intention)".into()
        } else {
            "oracle (the user's intention)".into()
        }
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        let intention = *self
            .intention
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let intention = intention.filter(|i| Some(*i) != self.last)?;
        self.last = Some(intention);
        if self.cardinal {
            cardinal_oracle_set(intention)
        } else {
            oracle_set(intention)
        }
    }
}
