//! Spatial search: a kd-tree (kiddo) over points answering "all points within r", with an
//! exact, inclusive predicate `|x_j − q| ≤ r`, and the O(N²) oracle the tests hold it to.

use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use nalgebra::Vector3;

/// A static kd-tree over a set of points.
pub struct PointIndex {
    tree: Option<ImmutableKdTree<f64, u32, 3, 32>>,
}

impl PointIndex {
    pub fn new(points: &[Vector3<f64>]) -> Self {
        if points.is_empty() {
            return PointIndex { tree: None };
        }
        let raw: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        PointIndex {
            tree: Some(ImmutableKdTree::new_from_slice(&raw)),
        }
    }

    /// Appends to `out` the indices j with `|points[j] − q|² ≤ r²`, in increasing order.
    /// `points` must be the slice the index was built from.
    pub fn within(&self, points: &[Vector3<f64>], q: &Vector3<f64>, r: f64, out: &mut Vec<u32>) {
        let Some(tree) = &self.tree else { return };
        let r2 = r * r;
        // kiddo's test is strict and its distance rounding is its own: ask for a slightly
        // larger ball and decide membership with our own arithmetic.
        let probe = r2 * (1.0 + 1e-6) + 1e-12;
        let start = out.len();
        for nn in tree.within_unsorted::<SquaredEuclidean>(&[q.x, q.y, q.z], probe) {
            let j = nn.item;
            if (points[j as usize] - q).norm_squared() <= r2 {
                out.push(j);
            }
        }
        out[start..].sort_unstable();
    }
}

/// All pairs i < j with `|x_i − x_j| ≤ r` by brute force: the oracle for tests.
pub fn pairs_within_brute(points: &[Vector3<f64>], r: f64) -> Vec<(u32, u32)> {
    let r2 = r * r;
    let mut out = Vec::new();
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            if (points[j] - points[i]).norm_squared() <= r2 {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

/// All pairs i < j with `|x_i − x_j| ≤ r` through the kd-tree.
pub fn pairs_within(points: &[Vector3<f64>], r: f64) -> Vec<(u32, u32)> {
    let index = PointIndex::new(points);
    let mut out = Vec::new();
    let mut buf = Vec::new();
    for (i, p) in points.iter().enumerate() {
        buf.clear();
        index.within(points, p, r, &mut buf);
        out.extend(
            buf.iter()
                .filter(|&&j| j as usize > i)
                .map(|&j| (i as u32, j)),
        );
    }
    out
}
