//! A cell list for the per-step neighbour search: nodes sorted by the key of their cubic
//! cell, so every node within the search radius of a point lies in the block of cells
//! around the point's cell that the radius spans. Only occupied cells are stored (a sorted
//! array of keys, and a hash map from each row of cells to its run in that array), so the
//! cost is O(N log N) in the nodes whatever the box: after fracture, debris flying apart
//! spreads a few thousand nodes over a box a thousand times the specimen's area, where a
//! dense grid must either coarsen its cells (more candidates per search) or hold mostly
//! empty ones. The kd-tree (`PointIndex`) stays the tool for one-off static queries (bonds
//! within the horizon, crossovers).
//!
//! Candidates come back in the order the cells are visited, a function of the positions
//! alone.

use nalgebra::Vector3;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// Bits of a cell coordinate in a key: a box more than 2^21 cells wide along an axis gets
/// wider cells.
const BITS: u32 = 21;
const MAX_COORD: u64 = (1 << BITS) - 1;

/// Nodes binned into cells.
pub struct CellList {
    lo: Vector3<f64>,
    /// Inverse cell width (1/nm), and how many cells either side of a point's own cell a
    /// search visits (the radius in cells, rounded up).
    inv: f64,
    reach: u64,
    /// The search radius the cells were sized for (nm).
    radius: f64,
    /// Node indices sorted by cell key, increasing within a cell, with their positions and
    /// labels in the same order: a search then reads its candidates' data in runs, not
    /// scattered over the node arrays.
    order: Vec<u32>,
    pos: Vec<Vector3<f64>>,
    label: Vec<u32>,
    /// The occupied cells in increasing key, each with the start of its nodes in `order`,
    /// and one more start (the end).
    keys: Vec<u64>,
    start: Vec<u32>,
    /// Largest cell coordinate of any node, per axis (searches clamp to it).
    top: [u64; 3],
    /// Where the searched cells' nodes lie in `order`.
    runs: Runs,
}

/// How a search finds the nodes of a run of cells along x: a dense table of every cell of the
/// box while that is small against the nodes (a thin network, the common case: two lookups),
/// else the occupied cells' keys searched row by row (debris spread over a box far larger
/// than the specimen).
enum Runs {
    /// `first[c]`: the start in `order` of cell c's nodes, c = (z ny + y) nx + x, with one
    /// more entry (the end).
    Dense { nx: u64, ny: u64, first: Vec<u32> },
    /// Each occupied row of cells (fixed y, z) and its run of cells in `keys`.
    Sparse(RowIndex),
}

/// Cells per node up to which [`Runs::Dense`] is used.
const DENSE_CELLS_PER_NODE: u64 = 16;

/// Where a row of cells (fixed y, z) has its run of cells in `keys`: a table over every
/// (y, z) of the box while that is small against the nodes (a thin network, the common
/// case: the lookup is an index), else a hash map of the occupied rows (debris spread over a
/// box far larger than the specimen).
enum RowIndex {
    Table { ny: u64, runs: Vec<(u32, u32)> },
    Map(FxHashMap<u64, (u32, u32)>),
}

/// Rows per node up to which [`RowIndex::Table`] is used.
const TABLE_ROWS_PER_NODE: u64 = 4;

impl RowIndex {
    #[inline]
    fn get(&self, y: u64, z: u64) -> Option<(u32, u32)> {
        match self {
            RowIndex::Table { ny, runs } => {
                let r = runs[(z * ny + y) as usize];
                (r.0 < r.1).then_some(r)
            }
            RowIndex::Map(m) => m.get(&row_key(y, z)).copied(),
        }
    }
}

#[inline]
fn key(c: [u64; 3]) -> u64 {
    (c[2] << (2 * BITS)) | (c[1] << BITS) | c[0]
}

#[inline]
fn row_key(y: u64, z: u64) -> u64 {
    (z << BITS) | y
}

impl CellList {
    /// Bins `x` (each point with its `label`, a fibre) for [`rows_within`] `radius`.
    pub fn for_search(x: &[Vector3<f64>], fibre: &[u32], radius: f64) -> Self {
        Self::new(x, fibre, radius, SPLIT)
    }

    /// Bins `x` (each point with its `label`) into cells of about `radius / split` width, for
    /// searches within `radius`.
    pub fn new(x: &[Vector3<f64>], label: &[u32], radius: f64, split: usize) -> Self {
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
        let span = (hi - lo).max();
        let split = split.max(1);
        let mut width = (radius / split as f64).max(f64::MIN_POSITIVE);
        while span / width >= MAX_COORD as f64 {
            width *= 2.0;
        }
        let inv = 1.0 / width;
        let mut list = CellList {
            lo,
            inv,
            reach: (radius * inv).ceil().max(1.0) as u64,
            radius,
            order: Vec::new(),
            pos: Vec::new(),
            label: Vec::new(),
            keys: Vec::new(),
            start: Vec::new(),
            top: [0; 3],
            runs: Runs::Sparse(RowIndex::Map(FxHashMap::default())),
        };
        list.sort(x, label);
        list
    }

    /// Cell coordinates of a point (clamped to the key's range).
    #[inline]
    fn coords(&self, p: &Vector3<f64>) -> [u64; 3] {
        [0, 1, 2].map(|k| (((p[k] - self.lo[k]) * self.inv).max(0.0) as u64).min(MAX_COORD))
    }

    /// Sorts the nodes by cell key (increasing node index within a cell) and indexes the
    /// occupied cells and rows. A box of few cells against the nodes (the common case) is
    /// sorted by counting the nodes per cell, in one pass over them, with no comparisons:
    /// the same order a sort by (key, index) gives, and the count is the dense table itself.
    fn sort(&mut self, x: &[Vector3<f64>], label: &[u32]) {
        let node_keys: Vec<u64> = x
            .par_iter()
            .with_min_len(4096)
            .map(|p| key(self.coords(p)))
            .collect();
        let top = node_keys
            .par_iter()
            .with_min_len(4096)
            .fold(
                || [0u64; 3],
                |t, &k| {
                    let c = [k & MAX_COORD, (k >> BITS) & MAX_COORD, k >> (2 * BITS)];
                    [0, 1, 2].map(|a| t[a].max(c[a]))
                },
            )
            .reduce(|| [0u64; 3], |a, b| [0, 1, 2].map(|k| a[k].max(b[k])));
        let (nx, ny, nz) = (top[0] + 1, top[1] + 1, top[2] + 1);
        let dense = nx
            .checked_mul(ny)
            .and_then(|r| r.checked_mul(nz))
            .filter(|&c| c <= DENSE_CELLS_PER_NODE * x.len() as u64 + 4096);
        let cell = |k: u64| {
            (((k >> (2 * BITS)) * ny + ((k >> BITS) & MAX_COORD)) * nx + (k & MAX_COORD)) as usize
        };
        let mut first = Vec::new();
        self.order = match dense {
            Some(cells) => {
                // first[c + 1]: the nodes of cell c; summed, the start of each cell; each
                // node put at its cell's next place in increasing index, which leaves
                // first[c] at the start of cell c + 1 (shifted back after).
                first = vec![0u32; cells as usize + 1];
                for &k in &node_keys {
                    first[cell(k) + 1] += 1;
                }
                for c in 0..cells as usize {
                    first[c + 1] += first[c];
                }
                let mut order = vec![0u32; x.len()];
                for (i, &k) in node_keys.iter().enumerate() {
                    let at = &mut first[cell(k)];
                    order[*at as usize] = i as u32;
                    *at += 1;
                }
                first.copy_within(0..cells as usize, 1);
                first[0] = 0;
                order
            }
            None => {
                let mut keyed: Vec<(u64, u32)> = node_keys
                    .par_iter()
                    .enumerate()
                    .map(|(i, &k)| (k, i as u32))
                    .collect();
                keyed.par_sort_unstable();
                keyed.iter().map(|e| e.1).collect()
            }
        };
        self.pos = self.order.par_iter().map(|&i| x[i as usize]).collect();
        self.label = self.order.par_iter().map(|&i| label[i as usize]).collect();
        let (mut keys, mut start) = (Vec::new(), Vec::new());
        for (a, &i) in self.order.iter().enumerate() {
            let k = node_keys[i as usize];
            if keys.last() != Some(&k) {
                keys.push(k);
                start.push(a as u32);
            }
        }
        start.push(x.len() as u32);
        self.runs = match dense {
            Some(_) => Runs::Dense { nx, ny, first },
            None => Runs::Sparse(row_index(&keys, ny, nz, x.len())),
        };
        self.top = top;
        self.keys = keys;
        self.start = start;
    }

    /// Calls `visit(j, label_j)` for every node j with |x_j − p| ≤ `radius`, as binned (in
    /// the order the cells are visited).
    pub fn near(&self, p: &Vector3<f64>, radius: f64, mut visit: impl FnMut(u32, u32)) {
        let r2 = radius * radius;
        let n = (radius * self.inv).ceil().max(1.0) as u64;
        self.around_cell(self.coords(p), n, |run| {
            for a in run {
                if (self.pos[a] - p).norm_squared() <= r2 {
                    visit(self.order[a], self.label[a]);
                }
            }
        });
    }

    /// Calls `visit(range)` with runs of positions in the sorted order (`order`, `pos`,
    /// `label`) that together hold every node in the cells within `n` cells of the cell with
    /// coordinates `c` (with n the search radius in cells, a superset of the nodes within the
    /// radius of any point of that cell), row of cells by row.
    #[inline]
    fn around_cell(&self, c: [u64; 3], n: u64, visit: impl FnMut(std::ops::Range<usize>)) {
        self.cells_from(c, n, false, visit)
    }

    /// As [`Self::around_cell`], or with `forward` only the cells from cell `c` on in key
    /// order (the rows of cells after c's row, and c's own row from c on): the half of the
    /// block in which each pair of cells is seen from one of its two cells only.
    #[inline]
    fn cells_from(
        &self,
        c: [u64; 3],
        n: u64,
        forward: bool,
        mut visit: impl FnMut(std::ops::Range<usize>),
    ) {
        let lo = |k: usize| c[k].saturating_sub(n);
        let hi = |k: usize| (c[k] + n).min(self.top[k]);
        let z_lo = if forward { c[2] } else { lo(2) };
        for z in z_lo..=hi(2) {
            let y_lo = if forward && z == c[2] { c[1] } else { lo(1) };
            for y in y_lo..=hi(1) {
                let own_row = forward && z == c[2] && y == c[1];
                let x_lo = if own_row { c[0] } else { lo(0) };
                if let Some(run) = self.row_run(y, z, x_lo, c[0] + n) {
                    visit(run);
                }
            }
        }
    }

    /// The nodes (positions in the sorted order) of the cells x_lo..=x_hi of the row of cells
    /// (y, z): one contiguous run, as the row's cells are in increasing x.
    #[inline]
    fn row_run(&self, y: u64, z: u64, x_lo: u64, x_hi: u64) -> Option<std::ops::Range<usize>> {
        let (s, e) = match &self.runs {
            Runs::Dense { nx, ny, first } => {
                let x_hi = x_hi.min(self.top[0]);
                if x_lo > x_hi {
                    return None;
                }
                let base = (z * ny + y) * nx;
                (
                    first[(base + x_lo) as usize],
                    first[(base + x_hi + 1) as usize],
                )
            }
            Runs::Sparse(rows) => {
                let (a, b) = rows.get(y, z)?;
                let cells = &self.keys[a as usize..b as usize];
                let first = a as usize + cells.partition_point(|&k| k & MAX_COORD < x_lo);
                let last = a as usize + cells.partition_point(|&k| k & MAX_COORD <= x_hi);
                (self.start[first], self.start[last])
            }
        };
        (s < e).then_some(s as usize..e as usize)
    }
}

/// The row index of the occupied cells `keys` (sorted) in a box of ny × nz rows.
fn row_index(keys: &[u64], ny: u64, nz: u64, nodes: usize) -> RowIndex {
    let table = ny
        .checked_mul(nz)
        .filter(|&r| r <= TABLE_ROWS_PER_NODE * nodes as u64 + 1024);
    let mut runs = Vec::new();
    let mut a = 0;
    while a < keys.len() {
        let row = keys[a] >> BITS;
        let mut b = a + 1;
        while b < keys.len() && keys[b] >> BITS == row {
            b += 1;
        }
        runs.push((row, (a as u32, b as u32)));
        a = b;
    }
    match table {
        Some(rows) => {
            let mut t = vec![(0u32, 0u32); rows as usize];
            for (row, run) in runs {
                let (y, z) = (row & MAX_COORD, row >> BITS);
                t[(z * ny + y) as usize] = run;
            }
            RowIndex::Table { ny, runs: t }
        }
        None => RowIndex::Map(runs.into_iter().collect()),
    }
}

/// Nodes per task of the parallel search (about: a task takes whole cells): each task fills
/// its own buffer of pairs.
const CHUNK: usize = 512;

/// Cells per search radius: cells as wide as the radius. Half as wide, a search would visit
/// 5 × 5 cells per layer, an area 1.3 times the radius's circle, against 3 × 3 and 2.9 times:
/// about half the candidates to test. But a fibre network is sparse at the scale of the vdW
/// reach (a few nodes along a fibre per cell, most cells empty), so the cost is in finding
/// the cells' runs (`row_run`, per cell and row of cells), not in the candidates: with
/// radius-wide cells `scripts/bench-ab.sh` measured the default run's vdW upkeep lower
/// against the bond forces, with the same lists (the figures: the commit that chose them).
const SPLIT: usize = 1;

/// The pairs (i, j, tag) of nodes of different fibres within the radius (`r2` its square)
/// with a node i in cells `cells` (indices into `keys`) and j after i in the sorted order, so
/// each pair is tested once: j lies in i's cell after it or in the cells after i's cell of
/// its block ([`CellList::cells_from`]). The nodes of one cell share those cells, found
/// once. `keep(i, j)` gives the tag (None drops the pair).
fn half_pairs(
    list: &CellList,
    cells: std::ops::Range<usize>,
    r2: f64,
    keep: &impl Fn(usize, u32) -> Option<u32>,
) -> Vec<(u32, u32, u32)> {
    let mut pairs = Vec::new();
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for c in cells {
        let k = list.keys[c];
        runs.clear();
        list.cells_from(
            [k & MAX_COORD, (k >> BITS) & MAX_COORD, k >> (2 * BITS)],
            list.reach,
            true,
            |r| runs.push(r),
        );
        for a in list.start[c] as usize..list.start[c + 1] as usize {
            let (i, xi, fi) = (list.order[a], list.pos[a], list.label[a]);
            for run in &runs {
                // The own cell's run starts at or before a: only the nodes after it.
                let run = run.start.max(a + 1)..run.end;
                if run.is_empty() {
                    continue;
                }
                let (pos, label) = (&list.pos[run.clone()], &list.label[run.clone()]);
                for ((p, &f), &j) in pos.iter().zip(label).zip(&list.order[run]) {
                    if f != fi && (p - xi).norm_squared() <= r2 {
                        if let Some(t) = keep(i as usize, j) {
                            pairs.push((i, j, t));
                        }
                    }
                }
            }
        }
    }
    pairs
}

/// Every pair of nodes i, j of other fibres within the radius the cells were binned for
/// ([`CellList::for_search`]), once, as (i, j, tag) with the tag `keep(i, j)` gives it (None
/// drops the pair; `keep` must be symmetric in i and j), in parts in the cells' order: which
/// of the two nodes comes first in a pair, and where the pair lies, depend on the cell grid,
/// but not on the number of threads. Searched in parallel, each pair found once
/// ([`half_pairs`]).
pub fn pairs_of(
    list: &CellList,
    keep: impl Fn(usize, u32) -> Option<u32> + Sync,
) -> Vec<Vec<(u32, u32, u32)>> {
    let r2 = list.radius * list.radius;
    // Tasks of whole cells, about CHUNK nodes each.
    let mut bounds = vec![0usize];
    for c in 0..list.keys.len() {
        if (list.start[c + 1] - list.start[*bounds.last().expect("starts at 0")]) as usize >= CHUNK
        {
            bounds.push(c + 1);
        }
    }
    if *bounds.last().expect("starts at 0") != list.keys.len() {
        bounds.push(list.keys.len());
    }
    bounds
        .par_windows(2)
        .map(|w| half_pairs(list, w[0]..w[1], r2, &keep))
        .collect()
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
            // The search's own cells, and cells a third of the radius wide.
            for split in [SPLIT, 3] {
                let list = CellList::new(&pts, &fibre, r, split);
                let parts = pairs_of(&list, |_, _| Some(0));
                let mut got: Vec<(u32, u32)> = parts
                    .iter()
                    .flatten()
                    .map(|&(i, j, _)| (i.min(j), i.max(j)))
                    .collect();
                got.sort_unstable();
                assert_eq!(
                    got,
                    super::super::pairs_within_brute(&pts, r),
                    "thick {thick}, far {far}, split {split}"
                );
            }
        }
    }

    /// The nodes come out sorted by (cell key, index), counted into the dense table or, in a
    /// box made sparse by a point far away, sorted; the cells' starts and the dense table
    /// agree with that order.
    #[test]
    fn nodes_sorted_by_cell_then_index() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for far in [false, true] {
            let mut pts: Vec<Vector3<f64>> = (0..1500)
                .map(|_| {
                    Vector3::new(
                        rng.gen_range(-20.0..20.0),
                        rng.gen_range(-20.0..20.0),
                        rng.gen_range(0.0..3.0),
                    )
                })
                .collect();
            if far {
                pts.push(Vector3::new(1e6, -3e5, 7e4));
            }
            let label = vec![0u32; pts.len()];
            let list = CellList::new(&pts, &label, 3.5, SPLIT);
            let mut want: Vec<(u64, u32)> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (key(list.coords(p)), i as u32))
                .collect();
            want.sort_unstable();
            let order: Vec<u32> = want.iter().map(|e| e.1).collect();
            assert_eq!(list.order, order, "far {far}");
            let pos: Vec<Vector3<f64>> = order.iter().map(|&i| pts[i as usize]).collect();
            assert_eq!(list.pos, pos);
            let mut keys: Vec<u64> = want.iter().map(|e| e.0).collect();
            keys.dedup();
            assert_eq!(list.keys, keys);
            for (c, &k) in list.keys.iter().enumerate() {
                let s = list.start[c] as usize;
                assert!(want[s].0 == k && (s == 0 || want[s - 1].0 != k));
            }
            assert_eq!(*list.start.last().unwrap() as usize, pts.len());
            match &list.runs {
                Runs::Dense { nx, ny, first } => {
                    assert!(!far, "a point far away makes the box sparse");
                    for (c, &k) in list.keys.iter().enumerate() {
                        let d = (((k >> (2 * BITS)) * ny + ((k >> BITS) & MAX_COORD)) * nx
                            + (k & MAX_COORD)) as usize;
                        assert_eq!(first[d], list.start[c]);
                        assert_eq!(first[d + 1], list.start[c + 1]);
                    }
                    assert_eq!(*first.last().unwrap() as usize, pts.len());
                }
                Runs::Sparse(_) => assert!(far, "few cells against the nodes: dense"),
            }
        }
    }
}
