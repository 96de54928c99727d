//! The full build's pair search by clusters: runs of up to [`SIZE`] consecutive nodes of one
//! label (a fibre's nodes are consecutive), each with the box that bounds its nodes. A
//! cluster's partners are the clusters of other labels whose boxes come within the search
//! radius: every pair of nodes within the radius lies in a cluster and one of its partners,
//! so the nodes of the partners are the candidates of a node's row. The search visits a
//! quarter as many points as a search by nodes, and a node's row comes out whole and
//! increasing (the partners in increasing order, each a run of increasing nodes): no pairs
//! to scatter into rows, nor rows to sort. How GROMACS keeps its lists, used here for the
//! search only: the kernel still sums each node's own row.

use super::cells::{pairs_of, CellList};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Nodes per cluster at most: the size `scripts/cluster-fill.py` and the cluster-kernel
/// probe looked at (other sizes are not timed for the build).
pub const SIZE: usize = 4;

/// Clusters with their partners.
pub struct Clusters {
    /// First node of each cluster, and one more (the end).
    start: Vec<u32>,
    /// Each cluster's partners, increasing (CSR: `off` has one more entry than clusters).
    off: Vec<u32>,
    partners: Vec<u32>,
}

impl Clusters {
    /// Groups the nodes at `x` into clusters: runs of at most [`SIZE`] consecutive nodes of
    /// one `label` whose box has a half-diagonal of at most `radius / 2` (a broken fibre's
    /// ends, far apart, fall in clusters of their own), and finds each cluster's partners:
    /// the clusters of other labels whose boxes are within `radius` of its box.
    pub fn search(x: &[Vector3<f64>], label: &[u32], radius: f64) -> Self {
        let n = x.len();
        let mut start = Vec::with_capacity(n / SIZE + 1);
        // (lower corner, upper corner) of each cluster's box.
        let mut boxes: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(n / SIZE + 1);
        let limit2 = (0.5 * radius).powi(2);
        for (i, p) in x.iter().enumerate() {
            if let (Some(&s), Some(b)) = (start.last(), boxes.last_mut()) {
                let (lo, hi) = (b.0.inf(p), b.1.sup(p));
                let joins = (i - s as usize) < SIZE
                    && label[i] == label[i - 1]
                    && 0.25 * (hi - lo).norm_squared() <= limit2;
                if joins {
                    *b = (lo, hi);
                    continue;
                }
            }
            start.push(i as u32);
            boxes.push((*p, *p));
        }
        start.push(n as u32);
        let clusters = boxes.len();
        let centre: Vec<Vector3<f64>> = boxes.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect();
        let half = boxes
            .iter()
            .map(|(lo, hi)| 0.5 * (hi - lo).norm())
            .fold(0.0, f64::max);
        let own: Vec<u32> = start[..clusters]
            .iter()
            .map(|&s| label[s as usize])
            .collect();
        // Centres within radius + both half-diagonals hold every pair of boxes within the
        // radius (with a margin for rounding); the boxes' gap then decides, never larger
        // than the distance of any two of their nodes (rounding is monotone), with a margin
        // too: a partner too many only adds candidates.
        let cells = CellList::for_search(&centre, &own, (radius + 2.0 * half) * (1.0 + 1e-9));
        let r2 = radius * radius * (1.0 + 1e-9);
        let found = pairs_of(&cells, |a, b| {
            let ((la, ha), (lb, hb)) = (boxes[a], boxes[b as usize]);
            let gap = (lb - ha).sup(&(la - hb)).sup(&Vector3::zeros());
            (gap.norm_squared() <= r2).then_some(0)
        });
        // Every pair in the rows of both its clusters, each row then sorted.
        let mut off = vec![0u32; clusters + 1];
        for &(a, b, _) in found.iter().flatten() {
            off[a as usize + 1] += 1;
            off[b as usize + 1] += 1;
        }
        for c in 0..clusters {
            off[c + 1] += off[c];
        }
        let mut next = off.clone();
        let mut partners = vec![0u32; off[clusters] as usize];
        for &(a, b, _) in found.iter().flatten() {
            for (c, d) in [(a, b), (b, a)] {
                partners[next[c as usize] as usize] = d;
                next[c as usize] += 1;
            }
        }
        let mut rows = Vec::with_capacity(clusters);
        let mut rest = &mut partners[..];
        for w in off.windows(2) {
            let (row, tail) = std::mem::take(&mut rest).split_at_mut((w[1] - w[0]) as usize);
            rows.push(row);
            rest = tail;
        }
        rows.into_par_iter()
            .with_min_len(256)
            .for_each(|r| r.sort_unstable());
        Clusters {
            start,
            off,
            partners,
        }
    }

    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cluster c's nodes.
    #[inline]
    pub fn nodes(&self, c: usize) -> std::ops::Range<usize> {
        self.start[c] as usize..self.start[c + 1] as usize
    }

    /// Cluster c's partners, increasing.
    #[inline]
    pub fn partners(&self, c: usize) -> &[u32] {
        &self.partners[self.off[c] as usize..self.off[c + 1] as usize]
    }

    /// The rows of cluster a's nodes: for each node i of a in turn, the nodes j of its
    /// partners with |x_j − x_i|² ≤ `r2`, increasing, written one row after another into
    /// `out` (room for every partner node per node of a), with each row's length pushed to
    /// `lens`. Returns the entries written. Every candidate is written in turn and kept by
    /// the test, with no branch: about a third are within reach, unpredictably.
    #[inline(never)]
    pub fn rows_within(
        &self,
        x: &[Vector3<f64>],
        a: usize,
        r2: f64,
        out: &mut [u32],
        lens: &mut Vec<u32>,
    ) -> usize {
        let (start, partners) = (&self.start[..], self.partners(a));
        let mut k = 0;
        for xi in &x[self.nodes(a)] {
            let from = k;
            for &b in partners {
                let nodes = start[b as usize] as usize..start[b as usize + 1] as usize;
                for (xj, j) in x[nodes.clone()].iter().zip(nodes) {
                    out[k] = j as u32;
                    k += usize::from((xj - xi).norm_squared() <= r2);
                }
            }
            lens.push((k - from) as u32);
        }
        k
    }

    /// Number of partner nodes of cluster a (the room [`Self::rows_within`] needs per node).
    pub fn room(&self, a: usize) -> usize {
        self.partners(a)
            .iter()
            .map(|&b| self.nodes(b as usize).len())
            .sum()
    }

    /// Number of (ordered) cluster pairs.
    pub fn pairs(&self) -> usize {
        self.partners.len()
    }

    /// The clusters in consecutive runs of about `nodes` nodes each (whole clusters), for
    /// parallel tasks whose rows follow one another.
    pub fn runs(&self, nodes: usize) -> Vec<std::ops::Range<usize>> {
        let mut runs = Vec::new();
        let mut first = 0;
        for c in 0..self.len() {
            if (self.start[c + 1] - self.start[first]) as usize >= nodes {
                runs.push(first..c + 1);
                first = c + 1;
            }
        }
        if first < self.len() {
            runs.push(first..self.len());
        }
        runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every pair of nodes of other labels within the radius (brute force) lies in a
    /// cluster and one of its partners, clusters are runs of one label of at most SIZE
    /// nodes, partners are symmetric and increasing, and the runs cover the clusters.
    #[test]
    fn partners_hold_every_pair_within_the_radius() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // Fibres: random walks of unit steps, some with a jump (a broken fibre), and a node
        // far away.
        let (mut x, mut label) = (Vec::new(), Vec::new());
        for f in 0..60u32 {
            let mut p = Vector3::new(
                rng.gen_range(-30.0..30.0),
                rng.gen_range(-30.0..30.0),
                rng.gen_range(0.0..3.0),
            );
            for k in 0..rng.gen_range(1..40) {
                let step = Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 0.0);
                p += if k == 17 {
                    step * 9.0
                } else {
                    step.normalize()
                };
                x.push(p);
                label.push(f);
            }
        }
        x.push(Vector3::new(1e5, 3e4, -2e3));
        label.push(999);
        let r = 4.0;
        let c = Clusters::search(&x, &label, r);
        let mut of = vec![0usize; x.len()];
        for k in 0..c.len() {
            let nodes = c.nodes(k);
            assert!(!nodes.is_empty() && nodes.len() <= SIZE);
            assert!(nodes.clone().all(|i| label[i] == label[nodes.start]));
            nodes.for_each(|i| of[i] = k);
            let row = c.partners(k);
            assert!(row.windows(2).all(|w| w[0] < w[1]), "cluster {k}");
            for &b in row {
                assert!(c.partners(b as usize).binary_search(&(k as u32)).is_ok());
            }
        }
        assert_eq!(c.nodes(c.len() - 1).end, x.len());
        let mut pairs = 0;
        for (i, j) in crate::neighbours::pairs_within_brute(&x, r) {
            let (i, j) = (i as usize, j as usize);
            if label[i] != label[j] {
                pairs += 1;
                assert!(
                    c.partners(of[i]).binary_search(&(of[j] as u32)).is_ok(),
                    "pair {i} {j}"
                );
            }
        }
        assert!(pairs > 200, "{pairs} pairs only");
        let runs = c.runs(50);
        assert_eq!(runs.first().map(|r| r.start), Some(0));
        assert!(runs.windows(2).all(|w| w[0].end == w[1].start));
        assert_eq!(runs.last().map(|r| r.end), Some(c.len()));
    }
}
