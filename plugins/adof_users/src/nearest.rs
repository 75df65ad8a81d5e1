//! A k-d tree that finds the nearest of many fixed points quickly.
//!
//! [`NearestPoints`]: points of `D` coordinates, each with a value, laid out as an
//! implicit k-d tree (each range split at its median along its widest coordinate), and
//! the `k` nearest to a query by Euclidean distance. It gives what a scan of every point
//! gives, in a few hundred distance computations instead of tens of thousands.

/// Ranges of at most this many points are scanned, not split.
const LEAF: usize = 8;

/// Fixed points with values, for nearest-neighbour queries.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NearestPoints<const D: usize, V> {
    /// The points and their values, in tree order.
    points: Vec<([f32; D], V)>,
    /// For a split range, at its middle index: the coordinate it was split along.
    split: Vec<u8>,
}

impl<const D: usize, V: Copy> NearestPoints<D, V> {
    /// The tree of `points`.
    pub(crate) fn new(mut points: Vec<([f32; D], V)>) -> Self {
        let mut split = vec![0; points.len()];
        build(&mut points, &mut split, 0);
        Self { points, split }
    }

    /// How many points it holds.
    pub(crate) fn len(&self) -> usize {
        self.points.len()
    }

    /// The values of the `k` points nearest to `query`, nearest first.
    pub(crate) fn nearest(&self, query: &[f32; D], k: usize) -> Vec<V> {
        let mut best = Vec::with_capacity(k + 1);
        if k > 0 {
            self.search(query, k, (0, self.points.len()), &mut best);
        }
        best.into_iter().map(|(_, i)| self.points[i].1).collect()
    }

    /// Adds the points of `lo..hi` nearer than the `k` in `best` (distance, index).
    fn search(
        &self,
        query: &[f32; D],
        k: usize,
        (lo, hi): (usize, usize),
        best: &mut Vec<(f32, usize)>,
    ) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                offer(best, k, distance(&self.points[i].0, query), i);
            }
            return;
        }
        let mid = (lo + hi) / 2;
        let along = usize::from(self.split[mid]);
        let gap = query[along] - self.points[mid].0[along];
        offer(best, k, distance(&self.points[mid].0, query), mid);
        let (near, far) = if gap < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(query, k, near, best);
        if best.len() < k || gap * gap < best[best.len() - 1].0 {
            self.search(query, k, far, best);
        }
    }
}

/// Splits `points` (a range starting at `offset` of the whole) at its median along its
/// widest coordinate, recording the coordinate in `split`, and each half likewise.
fn build<const D: usize, V>(points: &mut [([f32; D], V)], split: &mut [u8], offset: usize) {
    if points.len() <= LEAF {
        return;
    }
    let spread = |d: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.0[d]), hi.max(p.0[d]))
            });
        hi - lo
    };
    let along = (0..D)
        .max_by(|a, b| spread(*a).total_cmp(&spread(*b)))
        .unwrap_or(0);
    let mid = points.len() / 2;
    points.select_nth_unstable_by(mid, |a, b| a.0[along].total_cmp(&b.0[along]));
    split[offset + mid] = along as u8;
    let (left, right) = points.split_at_mut(mid);
    build(left, split, offset);
    build(&mut right[1..], split, offset + mid + 1);
}

/// Keeps `(d, i)` in `best` (sorted, at most `k`) if it is among the `k` nearest.
fn offer(best: &mut Vec<(f32, usize)>, k: usize, d: f32, i: usize) {
    if best.len() == k && d >= best[k - 1].0 {
        return;
    }
    let at = best.partition_point(|(b, _)| *b <= d);
    best.insert(at, (d, i));
    best.truncate(k);
}

/// The squared Euclidean distance of `a` and `b`.
fn distance<const D: usize>(a: &[f32; D], b: &[f32; D]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn finds_the_points_a_scan_of_all_finds() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let points: Vec<([f32; 3], usize)> = (0..2000)
            .map(|i| (std::array::from_fn(|_| rng.random_range(-1.0..1.0)), i))
            .collect();
        let tree = NearestPoints::new(points.clone());
        assert_eq!(tree.len(), 2000);
        for _ in 0..50 {
            let query: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.2..1.2));
            let mut scan: Vec<(f32, usize)> = points
                .iter()
                .map(|(p, i)| (distance(p, &query), *i))
                .collect();
            scan.sort_by(|a, b| a.0.total_cmp(&b.0));
            let expected: Vec<usize> = scan[..10].iter().map(|(_, i)| *i).collect();
            assert_eq!(tree.nearest(&query, 10), expected);
        }
        assert!(tree.nearest(&[0.0; 3], 0).is_empty());
    }
}
