//! Properties of the DoF maths (adof_core), checked on random inputs.

use adof_core::cardinal::{self, KINOVA_JACO_DOFS};
use adof_core::{
    CompleteDofSet, Covariance, CovarianceError, DMatrix, DVector, DofMap, ModeSet, SignRule,
    best_matching_permutation, track_dofs,
};
use proptest::prelude::*;

fn matrix(rows: usize, cols: usize) -> impl Strategy<Value = DMatrix<f64>> {
    proptest::collection::vec(-10.0f64..10.0, rows * cols)
        .prop_map(move |v| DMatrix::from_vec(rows, cols, v))
}

fn sized_matrix() -> impl Strategy<Value = DMatrix<f64>> {
    (1usize..8, 1usize..5).prop_flat_map(|(n, m)| matrix(n, m))
}

/// n x m with orthonormal columns (m <= n), from the QR decomposition of a random matrix.
fn orthonormal(n: usize, m: usize) -> impl Strategy<Value = DMatrix<f64>> {
    matrix(n, m).prop_filter_map("rank deficient", move |a| {
        let q = a.qr().q();
        let q = q.columns(0, m).into_owned();
        let gram = q.transpose() * &q;
        ((gram - DMatrix::identity(m, m)).amax() < 1e-9).then_some(q)
    })
}

/// A random SPD matrix A A^T + 0.01 I of size n.
fn spd(n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    matrix(n, n).prop_map(move |a| &a * a.transpose() + DMatrix::identity(n, n) * 0.01)
}

proptest! {
    #[test]
    fn a_dof_counts_as_cardinal_exactly_within_its_angle_of_an_axis(
        (n, axis, other) in (2usize..8).prop_flat_map(|n| (Just(n), 0..n, 1..n)),
        turn in 0.0f64..0.78,
        scale in prop_oneof![-10.0f64..-0.1, 0.1f64..10.0],
        limit in 0.05f64..0.7,
    ) {
        prop_assume!((turn - limit).abs() > 1e-9);
        // A DoF turned by `turn` from `axis` towards another, beside an exact axis.
        let mut d = DMatrix::zeros(n, 2);
        d[(axis, 0)] = turn.cos() * scale;
        d[(( axis + other) % n, 0)] = turn.sin() * scale;
        d[((axis + 1) % n, 1)] = -scale;
        let map = DofMap::new(d).unwrap();
        prop_assert_eq!(map.is_near_cardinal(limit), turn < limit);
        prop_assert!(!DofMap::zeros(n, 1).is_near_cardinal(limit), "a zero DoF is no axis");
    }

    #[test]
    fn zero_input_gives_exactly_zero_motion(d in sized_matrix()) {
        let map = DofMap::new(d.clone()).unwrap();
        let motion = map.apply(&vec![0.0; d.ncols()]).unwrap();
        prop_assert!(motion.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn orthonormal_maps_never_amplify(
        (d, u) in (2usize..8).prop_flat_map(|n| (1..=n).prop_map(move |m| (n, m)))
            .prop_flat_map(|(n, m)| (orthonormal(n, m), proptest::collection::vec(-1.0f64..1.0, m)))
    ) {
        let map = DofMap::new(d).unwrap();
        let v = map.apply(&u).unwrap();
        let u_norm = DVector::from_vec(u).norm();
        prop_assert!(v.norm() <= u_norm * (1.0 + 1e-9) + 1e-12);
    }

    #[test]
    fn top_eigenvectors_capture_at_least_as_much_as_any_orthonormal_map(
        (s, d, m) in (2usize..7).prop_flat_map(|n| (1..=n).prop_map(move |m| (n, m)))
            .prop_flat_map(|(n, m)| (spd(n), orthonormal(n, m), Just(m)))
    ) {
        let covariance = Covariance::new(s).unwrap();
        let set = covariance.dof_set(SignRule::default(), None);
        let chosen: Vec<Option<usize>> = (0..m).map(Some).collect();
        let best = set.map_for(&chosen);
        let best_captured = covariance.captured_variance(best.matrix());
        let other = covariance.captured_variance(&d);
        // eq. 12-13: the top-m eigenvectors maximise tr(D^T S D) over orthonormal D, and the
        // maximum is the sum of the m largest eigenvalues.
        prop_assert!(best_captured >= other - 1e-9 * best_captured.abs().max(1.0));
        let top_sum: f64 = set.weights().iter().take(m).sum();
        prop_assert!((best_captured - top_sum).abs() <= 1e-8 * top_sum.max(1.0));
    }

    #[test]
    fn covariance_from_vectors_is_spd_with_trace_one_plus_n_eps(
        (vectors, eps) in (1usize..7, 1usize..16).prop_flat_map(|(n, k)| (
            proptest::collection::vec(
                proptest::collection::vec(-5.0f64..5.0, n)
                    .prop_filter("non-zero", |v| v.iter().any(|x| x.abs() > 1e-3)),
                k,
            ),
            1e-7f64..1e-2,
        ))
    ) {
        let n = vectors[0].len();
        let vectors: Vec<DVector<f64>> = vectors.into_iter().map(DVector::from_vec).collect();
        let s = Covariance::from_vectors(&vectors, eps).unwrap();
        let matrix = s.matrix();
        prop_assert!((matrix - matrix.transpose()).amax() == 0.0);
        prop_assert!((matrix.trace() - (1.0 + n as f64 * eps)).abs() < 1e-9);
        prop_assert!(matrix.clone().symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn any_matrix_is_accepted_or_rejected_without_panic(
        (m, poison) in (1usize..6).prop_flat_map(|n| (matrix(n, n), 0usize..4))
    ) {
        let mut m = m;
        match poison {
            1 => m[(0, 0)] = f64::NAN,
            2 => m[(0, 0)] = f64::INFINITY,
            _ => {}
        }
        if let Ok(s) = Covariance::new(m) {
            let set = s.dof_set(SignRule::default(), None);
            prop_assert!(set.matrix().iter().all(|v| v.is_finite()));
            prop_assert!(set.weights().iter().all(|&w| w > 0.0));
        }
    }

    /// Symmetric positive-definite matrices are accepted; each way of failing that is
    /// rejected with its own error, naming the entry at fault.
    #[test]
    fn matrices_are_accepted_exactly_when_finite_symmetric_and_positive_definite(
        (a, kind) in (1usize..6).prop_flat_map(|n| (matrix(n, n), 0usize..5))
    ) {
        let n = a.nrows();
        let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.01;
        let mut m = spd.clone();
        match kind {
            1 => m = -spd.clone(),
            2 => m[(0, n - 1)] += 1.0 + spd.amax(),
            3 => m[(0, 0)] = f64::NAN,
            4 => m[(0, 0)] = f64::INFINITY,
            _ => {}
        }
        match (kind, Covariance::new(m)) {
            (0, Ok(s)) => {
                prop_assert!((s.matrix() - &spd).amax() < 1e-12);
                let set = s.dof_set(SignRule::default(), None);
                prop_assert!(set.weights().iter().all(|&w| w > 0.0));
            }
            (1, Err(CovarianceError::NotPositiveDefinite { smallest_eigenvalue })) => {
                prop_assert!(smallest_eigenvalue < 0.0);
            }
            (2, Err(CovarianceError::NotSymmetric { row, col, .. })) => {
                prop_assert_eq!((row, col), (0, n - 1));
            }
            // A 1 x 1 matrix is symmetric whatever its entry: the larger entry stays valid.
            (2, Ok(_)) if n == 1 => {}
            (3 | 4, Err(CovarianceError::NotFinite { row: 0, col: 0, .. })) => {}
            (kind, other) => prop_assert!(false, "case {kind} of n = {n}: {other:?}"),
        }
    }

    #[test]
    fn dof_sets_are_orthonormal_sorted_and_signed(s in (1usize..7).prop_flat_map(spd)) {
        let set = Covariance::new(s).unwrap().dof_set(SignRule::LargestComponentPositive, None);
        let n = set.dim();
        let gram = set.matrix().transpose() * set.matrix();
        prop_assert!((gram - DMatrix::identity(n, n)).amax() < 1e-9);
        let w = set.weights();
        prop_assert!(w.as_slice().windows(2).all(|p| p[0] >= p[1]));
        for column in set.matrix().column_iter() {
            let largest = column.iter().copied().fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
            prop_assert!(largest > 0.0);
        }
    }

    #[test]
    fn tracking_undoes_any_permutation_and_sign_flip(
        (s, order, flips) in (2usize..7).prop_flat_map(|n| (
            spd(n),
            Just((0..n).collect::<Vec<usize>>()).prop_shuffle(),
            proptest::collection::vec(any::<bool>(), n),
        ))
    ) {
        let previous = Covariance::new(s).unwrap().dof_set(SignRule::default(), None);
        let signs: Vec<f64> = flips.iter().map(|&f| if f { -1.0 } else { 1.0 }).collect();
        let shuffled = previous.permuted(&order, &signs);
        let tracked = track_dofs(&previous, &shuffled);
        prop_assert!((tracked.matrix() - previous.matrix()).amax() < 1e-12);
        prop_assert_eq!(tracked.weights(), previous.weights());
        let permutation = best_matching_permutation(&previous, &shuffled).unwrap();
        for (i, &j) in permutation.iter().enumerate() {
            prop_assert_eq!(order[j], i);
        }
    }
}

#[test]
fn bad_covariances_get_the_right_error() {
    let asymmetric = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert!(matches!(
        Covariance::new(asymmetric),
        Err(CovarianceError::NotSymmetric { row: 0, col: 1, .. })
    ));
    let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(matches!(
        Covariance::new(indefinite),
        Err(CovarianceError::NotPositiveDefinite { .. })
    ));
    assert!(matches!(
        Covariance::new(DMatrix::zeros(2, 3)),
        Err(CovarianceError::NotSquare { rows: 2, cols: 3 })
    ));
    let zero_vector = [DVector::from_vec(vec![0.0, 0.0])];
    assert!(matches!(
        Covariance::from_vectors(&zero_vector, 1e-7),
        Err(CovarianceError::BadVectors(_))
    ));
}

#[test]
fn match_previous_sign_rule_follows_the_old_direction() {
    let s = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
    let covariance = Covariance::new(s).unwrap();
    let flipped_previous = CompleteDofSet::identity(2).permuted(&[0, 1], &[-1.0, 1.0]);
    let set = covariance.dof_set(SignRule::MatchPrevious, Some(&flipped_previous));
    assert_eq!(set.dof(0).unwrap()[0], -1.0);
    let default = covariance.dof_set(SignRule::LargestComponentPositive, Some(&flipped_previous));
    assert_eq!(default.dof(0).unwrap()[0], 1.0);
}

#[test]
fn modes_pad_with_zero_columns_and_cycle() {
    let set = CompleteDofSet::identity(7);
    let modes = ModeSet::new(&set, 3);
    assert_eq!(modes.len(), 3);
    let last = modes.get(2).unwrap();
    assert_eq!(last.column(0).unwrap(), set.dof(6).unwrap());
    assert!(last.column(1).unwrap().iter().all(|&v| v == 0.0));
    assert!(last.column(2).unwrap().iter().all(|&v| v == 0.0));
    assert_eq!(modes.next_index(0), 1);
    assert_eq!(modes.next_index(2), 0);
    assert!(ModeSet::new(&set, 0).is_empty());
    assert!(DofMap::new(DMatrix::from_element(2, 1, f64::NAN)).is_none());
    assert!(last.apply(&[1.0, 0.0]).is_err());
}

#[test]
fn cardinal_sets_are_the_papers() {
    let pairs = cardinal::planar_gripper_pairs();
    assert_eq!(pairs.len(), 2);
    // (forward, sideways) then (rotation, grasp).
    assert_eq!(
        pairs
            .get(0)
            .unwrap()
            .apply(&[1.0, -1.0])
            .unwrap()
            .as_slice(),
        &[1.0, -1.0, 0.0, 0.0]
    );
    assert_eq!(
        pairs.get(1).unwrap().apply(&[0.5, 1.0]).unwrap().as_slice(),
        &[0.0, 0.0, 0.5, 1.0]
    );

    // Figure 3: the Jaco's joystick drives translation, then the wrist, then the fingers.
    let jaco = cardinal::kinova_jaco_modes();
    assert_eq!(jaco.len(), cardinal::KINOVA_JACO_MODE_NAMES.len());
    let driven = |mode: usize| -> Vec<&str> {
        let map = jaco.get(mode).unwrap();
        let motion = map.apply(&[1.0, 1.0, 1.0]).unwrap();
        motion
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(i, _)| KINOVA_JACO_DOFS[i])
            .collect()
    };
    assert_eq!(driven(0), ["x", "y", "z"]);
    assert_eq!(driven(1), ["roll", "pitch", "yaw"]);
    assert_eq!(driven(2), ["fingers"]);
}

/// `Covariance::along` (the oracle's S in any n): its DoF set is orthonormal, with the
/// direction first; a zero direction has none.
#[test]
fn the_covariance_along_a_direction_has_it_as_the_first_dof() {
    let direction = DVector::from_vec(vec![0.3, -0.2, 0.9, 0.1, 0.0, 0.4, 0.2]);
    let set = Covariance::along(direction.as_slice(), 0.01)
        .unwrap()
        .dof_set(SignRule::default(), None);
    let m = set.matrix();
    assert!((m.transpose() * m - DMatrix::identity(7, 7)).amax() < 1e-12);
    assert!((m.column(0) - direction.normalize()).amax() < 1e-12);
    assert!(Covariance::along(&[0.0; 7], 0.01).is_none());
}
