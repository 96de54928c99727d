//! Spatial search: a kd-tree (kiddo) over points answering "all points within r", with an
//! exact, inclusive predicate `|x_j − q| ≤ r`, for the static queries of setup (bonds within
//! the horizon, crossovers); a cell list ([`cells`]) for the Verlet lists rebuilt during a
//! run; and the O(N²) oracle the tests hold both to.
//!
//! Fibre networks are membranes: a few nm thick and hundreds wide. kiddo splits its dimensions
//! in turn, and in a set thinner than the search radius every z-split sends a query down both
//! branches. So a set whose z-extent is below [`THIN`] search radii is indexed by (x, y) only;
//! the exact 3-D test on the candidates keeps the answer the same.

pub mod cells;
pub mod clusters;
pub mod slack;

use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use nalgebra::Vector3;

/// A set is indexed in 2-D when its z-extent is below this many search radii.
pub const THIN: f64 = 4.0;

enum Tree {
    Empty,
    Plane(ImmutableKdTree<f64, u32, 2, 32>),
    Space(ImmutableKdTree<f64, u32, 3, 32>),
}

/// A static kd-tree over a set of points.
pub struct PointIndex {
    tree: Tree,
}

impl PointIndex {
    /// Indexes `points` for queries of radius about `radius` (which picks 2-D or 3-D).
    pub fn new_for_radius(points: &[Vector3<f64>], radius: f64) -> Self {
        if points.is_empty() {
            return PointIndex { tree: Tree::Empty };
        }
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.z), hi.max(p.z))
            });
        let tree = if hi - lo < THIN * radius {
            let raw: Vec<[f64; 2]> = points.iter().map(|p| [p.x, p.y]).collect();
            Tree::Plane(ImmutableKdTree::new_from_slice(&raw))
        } else {
            let raw: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
            Tree::Space(ImmutableKdTree::new_from_slice(&raw))
        };
        PointIndex { tree }
    }

    /// Indexes `points` in 3-D.
    pub fn new(points: &[Vector3<f64>]) -> Self {
        Self::new_for_radius(points, 0.0)
    }

    /// Appends to `out` the indices j with `|points[j] − q|² ≤ r²`, in increasing order.
    /// `points` must be the slice the index was built from.
    pub fn within(&self, points: &[Vector3<f64>], q: &Vector3<f64>, r: f64, out: &mut Vec<u32>) {
        let r2 = r * r;
        // kiddo's test is strict and its distance rounding is its own: ask for a slightly
        // larger ball and decide membership with our own arithmetic.
        let probe = r2 * (1.0 + 1e-6) + 1e-12;
        let start = out.len();
        let mut keep = |j: u32| {
            if (points[j as usize] - q).norm_squared() <= r2 {
                out.push(j);
            }
        };
        match &self.tree {
            Tree::Empty => return,
            Tree::Plane(t) => t
                .within_unsorted::<SquaredEuclidean>(&[q.x, q.y], probe)
                .into_iter()
                .for_each(|nn| keep(nn.item)),
            Tree::Space(t) => t
                .within_unsorted::<SquaredEuclidean>(&[q.x, q.y, q.z], probe)
                .into_iter()
                .for_each(|nn| keep(nn.item)),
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
    let index = PointIndex::new_for_radius(points, r);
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// kd-tree and brute force agree in a thin (2-D indexed) and a thick (3-D) cloud, also for
    /// points placed at r(1 ± 1e-9) from a query.
    #[test]
    fn index_equals_oracle() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for thick in [2.0, 80.0] {
            let mut pts: Vec<Vector3<f64>> = (0..1500)
                .map(|_| {
                    Vector3::new(
                        rng.gen_range(-40.0..40.0),
                        rng.gen_range(-40.0..40.0),
                        rng.gen_range(0.0..thick),
                    )
                })
                .collect();
            let r = 3.0;
            for k in 0..50 {
                let c = pts[k];
                let dir = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                )
                .normalize();
                pts.push(c + dir * r * (1.0 - 1e-9));
                pts.push(c + dir * r * (1.0 + 1e-9));
            }
            assert_eq!(
                pairs_within(&pts, r),
                pairs_within_brute(&pts, r),
                "thickness {thick}"
            );
        }
    }
}
