//! A cell list for the per-step neighbour search: nodes binned by a counting sort into cubic
//! cells, so every node within the search radius of a point lies in the block of cells
//! around the point's cell that the radius spans. Building it is O(N) and allocation-light,
//! which is what a Verlet list rebuilt every few steps needs; the kd-tree (`PointIndex`) stays
//! the tool for one-off static queries (bonds within the horizon, crossovers).
//!
//! Candidates come back in the order the cells are visited, a function of the positions
//! alone.

use nalgebra::Vector3;
use rayon::prelude::*;

/// Most cells a list may use, per node: a network whose debris has flown far apart gets
/// coarser cells rather than a grid that does not fit in memory.
const CELLS_PER_NODE: usize = 8;

/// Nodes binned into cells.
pub struct CellList {
    lo: Vector3<f64>,
    /// Inverse cell width (1/nm), the grid's extent in cells, and how many cells either side
    /// of a point's own cell a search visits (the radius in cells, rounded up).
    inv: f64,
    dims: [usize; 3],
    reach: usize,
    /// Node indices sorted by cell (stable: increasing within a cell), and each cell's range.
    order: Vec<u32>,
    start: Vec<u32>,
}

impl CellList {
    /// Bins `x` into cells of about `radius / split` width, for searches within `radius`.
    pub fn new(x: &[Vector3<f64>], radius: f64, split: usize) -> Self {
        let (lo, hi) = x
            .par_iter()
            .fold(
                || {
                    (
                        Vector3::repeat(f64::INFINITY),
                        Vector3::repeat(f64::NEG_INFINITY),
                    )
                },
                |(lo, hi), p| (lo.inf(p), hi.sup(p)),
            )
            .reduce(
                || {
                    (
                        Vector3::repeat(f64::INFINITY),
                        Vector3::repeat(f64::NEG_INFINITY),
                    )
                },
                |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)),
            );
        let (lo, hi) = if x.is_empty() {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (lo, hi)
        };
        let span = hi - lo;
        let split = split.max(1);
        let mut width = (radius / split as f64).max(f64::MIN_POSITIVE);
        let limit = (CELLS_PER_NODE * x.len()).max(27) as f64;
        let cells = |w: f64| (0..3).map(|k| (span[k] / w).floor() + 1.0).product::<f64>();
        while cells(width) > limit {
            width *= 1.25;
        }
        let dims = [0, 1, 2].map(|k| (span[k] / width).floor() as usize + 1);
        let inv = 1.0 / width;
        let mut list = CellList {
            lo,
            inv,
            dims,
            reach: (radius * inv).ceil().max(1.0) as usize,
            order: Vec::new(),
            start: Vec::new(),
        };
        list.sort(x);
        list
    }

    /// Cell coordinates of a point (clamped to the grid).
    #[inline]
    fn coords(&self, p: &Vector3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|k| (((p[k] - self.lo[k]) * self.inv) as usize).min(self.dims[k] - 1))
    }

    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Counting sort of the nodes by cell, stable.
    fn sort(&mut self, x: &[Vector3<f64>]) {
        let n_cells = self.dims.iter().product::<usize>();
        let cell: Vec<u32> = x
            .par_iter()
            .with_min_len(4096)
            .map(|p| self.index(self.coords(p)) as u32)
            .collect();
        let mut start = vec![0u32; n_cells + 1];
        for &c in &cell {
            start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; x.len()];
        for (i, &c) in cell.iter().enumerate() {
            order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        self.order = order;
        self.start = start;
    }

    /// Calls `visit(j)` for every node j in the cells within the search radius of `p`'s cell
    /// (a superset of the nodes within the radius of p), row of cells by row.
    #[inline]
    pub fn around(&self, p: &Vector3<f64>, mut visit: impl FnMut(u32)) {
        let c = self.coords(p);
        let n = self.reach;
        let range = |k: usize| c[k].saturating_sub(n)..(c[k] + n + 1).min(self.dims[k]);
        for z in range(2) {
            for y in range(1) {
                let row = self.index([0, y, z]);
                let (a, b) = (
                    row + c[0].saturating_sub(n),
                    row + (c[0] + n + 1).min(self.dims[0]),
                );
                // Cells a..b of one row are consecutive: one contiguous run of nodes.
                for &j in &self.order[self.start[a] as usize..self.start[b] as usize] {
                    visit(j);
                }
            }
        }
    }
}

/// A Verlet list in CSR form: node i's entries are `nbr[off[i]..off[i+1]]` (increasing), each
/// with its `tag`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    pub off: Vec<u32>,
    pub nbr: Vec<u32>,
    pub tag: Vec<u32>,
}

/// Nodes per task of the parallel search: each task fills its own buffers, concatenated in
/// node order afterwards.
const CHUNK: usize = 512;

/// Cells per search radius. With cells half the radius wide a search visits 5 × 5 cells per
/// layer, an area 1.3 times the radius's circle, against 2.9 times for radius-wide cells
/// (3 × 3): about half the candidates to test.
const SPLIT: usize = 2;

/// For every node i, the nodes j of other fibres with |x_j − x_i| ≤ `reach`, each with the
/// tag `keep(i, j)` gives it (None drops the pair): the rows of a Verlet list, each in
/// increasing j (the same for any number of threads and any cell grid).
pub fn pairs_within(
    x: &[Vector3<f64>],
    fibre: &[u32],
    reach: f64,
    keep: impl Fn(usize, u32) -> Option<u32> + Sync,
) -> Rows {
    let cells = CellList::new(x, reach, SPLIT);
    let r2 = reach * reach;
    let n = x.len();
    let parts: Vec<(Vec<u32>, Vec<u32>, Vec<u32>)> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let nodes = c * CHUNK..((c + 1) * CHUNK).min(n);
            let mut counts = Vec::with_capacity(nodes.len());
            let mut row: Vec<(u32, u32)> = Vec::new();
            let (mut nbr, mut tag) = (Vec::new(), Vec::new());
            for i in nodes {
                let (xi, fi) = (x[i], fibre[i]);
                row.clear();
                cells.around(&xi, |j| {
                    if fibre[j as usize] != fi && (x[j as usize] - xi).norm_squared() <= r2 {
                        if let Some(t) = keep(i, j) {
                            row.push((j, t));
                        }
                    }
                });
                // Increasing j: the summation order, and so every bit of the forces, is then
                // independent of the cell grid (and so of the skin that sizes it).
                row.sort_unstable_by_key(|e| e.0);
                counts.push(row.len() as u32);
                nbr.extend(row.iter().map(|e| e.0));
                tag.extend(row.iter().map(|e| e.1));
            }
            (counts, nbr, tag)
        })
        .collect();
    let total: usize = parts.iter().map(|p| p.1.len()).sum();
    let mut rows = Rows {
        off: Vec::with_capacity(n + 1),
        nbr: Vec::with_capacity(total),
        tag: Vec::with_capacity(total),
    };
    rows.off.push(0);
    for (counts, nbr, tag) in parts {
        for c in counts {
            let last = *rows.off.last().expect("starts at 0");
            rows.off.push(last + c);
        }
        rows.nbr.extend(nbr);
        rows.tag.extend(tag);
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The cell list finds exactly the brute-force pairs, also for points at r(1 ± 1e-9)
    /// and when the grid must coarsen (a point far away).
    #[test]
    fn cell_list_equals_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (thick, far) in [(3.0, false), (40.0, false), (3.0, true)] {
            let mut pts: Vec<Vector3<f64>> = (0..1200)
                .map(|_| {
                    Vector3::new(
                        rng.gen_range(-30.0..30.0),
                        rng.gen_range(-30.0..30.0),
                        rng.gen_range(0.0..thick),
                    )
                })
                .collect();
            let r = 3.5;
            for k in 0..40 {
                let c = pts[k];
                let d = Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 0.3)
                    .normalize();
                pts.push(c + d * r * (1.0 - 1e-9));
                pts.push(c + d * r * (1.0 + 1e-9));
            }
            if far {
                pts.push(Vector3::new(1e6, -3e5, 7e4));
            }
            let fibre: Vec<u32> = (0..pts.len() as u32).collect();
            let rows = pairs_within(&pts, &fibre, r, |_, _| Some(0));
            let mut got: Vec<(u32, u32)> = (0..pts.len())
                .flat_map(|i| {
                    rows.nbr[rows.off[i] as usize..rows.off[i + 1] as usize]
                        .iter()
                        .filter(move |&&j| j as usize > i)
                        .map(move |&j| (i as u32, j))
                })
                .collect();
            got.sort_unstable();
            assert_eq!(
                got,
                super::super::pairs_within_brute(&pts, r),
                "thick {thick}, far {far}"
            );
        }
    }
}
