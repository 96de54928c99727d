//! Rows of a Verlet list with room to grow, so that a row searched again between full builds
//! is edited where it lies instead of the whole list being copied around it.
//!
//! Row i is `data[start[i]..start[i] + len[i]]`, with `cap[i]` slots reserved from `start[i]`.
//! An edit that fits writes in place; a row that outgrows its room moves to the end of `data`
//! with new room, leaving its old slots dead. Once the dead slots outnumber the live ones the
//! rows are packed again. Only a row's entries and their order are ever seen (never where it
//! lies), so the forces summed over them do not depend on the edits' history.

/// Slots a row of `len` entries gets: its entries, a quarter more, and two more.
#[inline]
fn room(len: usize) -> usize {
    len + len / 4 + 2
}

#[derive(Debug, Clone, Default)]
pub struct SlackRows<T> {
    start: Vec<u32>,
    len: Vec<u32>,
    cap: Vec<u32>,
    data: Vec<T>,
    /// Entries in all rows.
    live: usize,
}

impl<T: Copy + Default> SlackRows<T> {
    /// The rows of a plain CSR (offsets, rows + 1 of them, and entries): the inverse of
    /// [`Self::packed`].
    pub fn from_packed(off: &[u32], data: &[T]) -> Self {
        let mut rows = Self::default();
        let n = off.len().saturating_sub(1);
        rows.clear(n, data.len());
        for w in off.windows(2) {
            rows.push_row(data[w[0] as usize..w[1] as usize].iter().copied());
        }
        rows
    }

    /// The store (its memory kept) becomes empty rows, row i with room for `lens[i]` entries
    /// (and its slack), to be filled by [`Self::fill_pairs`].
    pub fn lay_out(&mut self, lens: &[u32]) {
        let total = lens.iter().map(|&l| l as usize).sum::<usize>();
        self.clear(lens.len(), total);
        let mut at = 0u32;
        for &len in lens {
            let cap = room(len as usize) as u32;
            self.start.push(at);
            self.len.push(0);
            self.cap.push(cap);
            at += cap;
        }
        self.data.resize(at as usize, T::default());
    }

    /// The rows just laid out ([`Self::lay_out`]) filled from pairs: `ends(p)` gives pair p's
    /// two entries (row, item), or None for a pair left out; each row then sorted by `key`
    /// (with keys unique within a row, the rows do not depend on the pairs' order). In
    /// parallel: each task takes a range of rows, reads every pair and keeps the entries of
    /// its rows.
    pub fn fill_pairs<P: Sync, K: Ord>(
        &mut self,
        parts: &[Vec<P>],
        ends: impl Fn(&P) -> Option<[(u32, T); 2]> + Sync,
        key: impl Fn(&T) -> K + Sync,
    ) where
        T: Send + Sync,
    {
        let n = self.rows();
        assert!(
            self.live == 0 && self.start.windows(2).all(|w| w[0] <= w[1]),
            "fill_pairs follows lay_out"
        );
        let tasks = rayon::current_num_threads().clamp(1, n.max(1));
        // Row ranges of about equal room, each with its data and lengths.
        let total = self.data.len();
        let mut bounds = vec![0usize];
        for k in 1..tasks {
            let want = (k * total / tasks) as u32;
            bounds.push(self.start.partition_point(|&s| s < want).max(bounds[k - 1]));
        }
        bounds.push(n);
        let mut pieces = Vec::with_capacity(tasks);
        let (mut data, mut len) = (&mut self.data[..], &mut self.len[..]);
        let mut taken = 0usize;
        for w in bounds.windows(2) {
            let end = if w[1] == n {
                total
            } else {
                self.start[w[1]] as usize
            };
            let (d, rest) = std::mem::take(&mut data).split_at_mut(end - taken);
            let (l, lrest) = std::mem::take(&mut len).split_at_mut(w[1] - w[0]);
            pieces.push((w[0]..w[1], taken, d, l));
            (data, len, taken) = (rest, lrest, end);
        }
        let (start, cap) = (&self.start, &self.cap);
        use rayon::prelude::*;
        let filled: usize = pieces
            .into_par_iter()
            .map(|(rows, base, data, len)| {
                // Each row's next free slot and the end of its room, in this piece's data:
                // one array to read per entry.
                let mut slots: Vec<(u32, u32)> = rows
                    .clone()
                    .map(|i| {
                        let s = start[i] - base as u32;
                        (s, s + cap[i])
                    })
                    .collect();
                for p in parts.iter().flatten() {
                    for (i, item) in ends(p).into_iter().flatten() {
                        let i = i as usize;
                        if rows.contains(&i) {
                            let slot = &mut slots[i - rows.start];
                            assert!(slot.0 < slot.1, "row {i} is full");
                            data[slot.0 as usize] = item;
                            slot.0 += 1;
                        }
                    }
                }
                let mut count = 0usize;
                for (k, i) in rows.clone().enumerate() {
                    let s = start[i] as usize - base;
                    len[k] = slots[k].0 - s as u32;
                    count += len[k] as usize;
                    data[s..s + len[k] as usize].sort_unstable_by_key(&key);
                }
                count
            })
            .sum();
        self.live = filled;
    }

    /// Empties the store, keeping its memory, for `rows` rows to be pushed.
    pub fn clear(&mut self, rows: usize, entries: usize) {
        for v in [&mut self.start, &mut self.len, &mut self.cap] {
            v.clear();
            v.reserve(rows);
        }
        self.data.clear();
        self.data.reserve(entries + entries / 4 + 2 * rows);
        self.live = 0;
    }

    /// Appends the next row.
    pub fn push_row(&mut self, items: impl IntoIterator<Item = T>) {
        let at = self.data.len();
        self.data.extend(items);
        let len = self.data.len() - at;
        let cap = room(len);
        self.data.resize(at + cap, T::default());
        self.start.push(at as u32);
        self.len.push(len as u32);
        self.cap.push(cap as u32);
        self.live += len;
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.start.len()
    }

    /// Entries in all rows.
    pub fn entries(&self) -> usize {
        self.live
    }

    /// Row i.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &[T] {
        let s = self.start[i] as usize;
        &self.data[s..s + self.len[i] as usize]
    }

    /// Row i replaced by `items`.
    pub fn set_row(&mut self, i: usize, items: &[T]) {
        let s = self.make_room(i, items.len());
        self.data[s..s + items.len()].copy_from_slice(items);
        self.live = self.live + items.len() - self.len[i] as usize;
        self.len[i] = items.len() as u32;
    }

    /// `item` put into row i at position `at` (the entries from there shift up one).
    pub fn insert(&mut self, i: usize, at: usize, item: T) {
        let len = self.len[i] as usize;
        let s = self.make_room(i, len + 1);
        self.data.copy_within(s + at..s + len, s + at + 1);
        self.data[s + at] = item;
        self.len[i] += 1;
        self.live += 1;
    }

    /// The entry at position `at` of row i taken out (those after it shift down one).
    pub fn remove(&mut self, i: usize, at: usize) {
        let (s, len) = (self.start[i] as usize, self.len[i] as usize);
        self.data.copy_within(s + at + 1..s + len, s + at);
        self.len[i] -= 1;
        self.live -= 1;
    }

    /// The rows packed one after another: offsets (rows + 1) and entries, as in a plain CSR.
    pub fn packed(&self) -> (Vec<u32>, Vec<T>) {
        let mut off = Vec::with_capacity(self.rows() + 1);
        let mut data = Vec::with_capacity(self.live);
        off.push(0);
        for i in 0..self.rows() {
            data.extend_from_slice(self.row(i));
            off.push(data.len() as u32);
        }
        (off, data)
    }

    /// The start of row i's room for `len` entries, its entries kept: where it lies when they
    /// fit, else at the end of `data` (packing every row first once the dead slots outnumber
    /// the live entries).
    fn make_room(&mut self, i: usize, len: usize) -> usize {
        if len <= self.cap[i] as usize {
            return self.start[i] as usize;
        }
        if self.data.len() > 2 * (self.live + 2 * self.rows()) {
            self.pack();
        }
        let (s, old) = (self.start[i] as usize, self.len[i] as usize);
        let at = self.data.len();
        let cap = room(len);
        self.data.extend_from_within(s..s + old);
        self.data.resize(at + cap, T::default());
        self.start[i] = at as u32;
        self.cap[i] = cap as u32;
        at
    }

    /// Every row laid out again one after another, each with fresh room.
    fn pack(&mut self) {
        let mut data = Vec::with_capacity(2 * self.live + 2 * self.rows());
        for i in 0..self.rows() {
            let at = data.len();
            data.extend_from_slice(self.row(i));
            let cap = room(self.len[i] as usize);
            data.resize(at + cap, T::default());
            self.start[i] = at as u32;
            self.cap[i] = cap as u32;
        }
        self.data = data;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random edits (replacements, inserts, removals, enough to move rows and pack) leave
    /// every row equal to the same edits made on plain vectors.
    #[test]
    fn edits_match_plain_rows() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut plain: Vec<Vec<u32>> = (0..50)
            .map(|_| (0..rng.gen_range(0..6)).map(|_| rng.gen()).collect())
            .collect();
        let mut rows = SlackRows::default();
        rows.clear(plain.len(), 0);
        for r in &plain {
            rows.push_row(r.iter().copied());
        }
        let mut moved = false;
        for _ in 0..20_000 {
            let i = rng.gen_range(0..plain.len());
            let before = rows.start[i];
            match rng.gen_range(0..10) {
                0 => {
                    let r: Vec<u32> = (0..rng.gen_range(0..20)).map(|_| rng.gen()).collect();
                    rows.set_row(i, &r);
                    plain[i] = r;
                }
                1..=5 => {
                    let at = rng.gen_range(0..=plain[i].len());
                    let v = rng.gen();
                    rows.insert(i, at, v);
                    plain[i].insert(at, v);
                }
                _ => {
                    if !plain[i].is_empty() {
                        let at = rng.gen_range(0..plain[i].len());
                        rows.remove(i, at);
                        plain[i].remove(at);
                    }
                }
            }
            moved |= rows.start[i] != before;
            assert_eq!(rows.row(i), &plain[i][..]);
        }
        assert!(
            moved,
            "no edit moved a row: the test did not reach relocation"
        );
        for (i, r) in plain.iter().enumerate() {
            assert_eq!(rows.row(i), &r[..]);
        }
        assert_eq!(rows.entries(), plain.iter().map(Vec::len).sum::<usize>());
        let (off, data) = rows.packed();
        assert_eq!(data, plain.concat());
        assert_eq!(off.len(), plain.len() + 1);
        let back = SlackRows::from_packed(&off, &data);
        for (i, r) in plain.iter().enumerate() {
            assert_eq!(back.row(i), &r[..]);
        }
        rows.pack();
        assert_eq!(rows.packed().1, plain.concat());
        assert_eq!(
            rows.data.len(),
            plain.iter().map(|r| room(r.len())).sum::<usize>()
        );
    }

    /// Rows filled from pairs (each pair in both its rows, some pairs left out) are the
    /// symmetric rows, each increasing, on one thread or several.
    #[test]
    fn fill_pairs_makes_sorted_symmetric_rows() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let n = 300;
        let mut pairs: Vec<(u32, u32, bool)> = (0..2000)
            .map(|_| {
                let i = rng.gen_range(0..n);
                (i, (i + rng.gen_range(1..n)) % n, rng.gen_bool(0.8))
            })
            .collect();
        pairs.sort_unstable_by_key(|&(i, j, _)| (i.min(j), i.max(j)));
        pairs.dedup_by_key(|&mut (i, j, _)| (i.min(j), i.max(j)));
        let mut want = vec![Vec::new(); n as usize];
        for &(i, j, keep) in &pairs {
            if keep {
                want[i as usize].push(j);
                want[j as usize].push(i);
            }
        }
        want.iter_mut().for_each(|r| r.sort_unstable());
        let lens: Vec<u32> = want.iter().map(|r| r.len() as u32).collect();
        pairs.reverse();
        let parts: Vec<Vec<(u32, u32, bool)>> = pairs.chunks(97).map(|c| c.to_vec()).collect();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            let mut rows = SlackRows::default();
            rows.push_row([5u32, 6]);
            pool.install(|| {
                rows.lay_out(&lens);
                rows.fill_pairs(
                    &parts,
                    |&(i, j, keep)| keep.then_some([(i, j), (j, i)]),
                    |&v| v,
                )
            });
            for (i, r) in want.iter().enumerate() {
                assert_eq!(rows.row(i), &r[..], "row {i}, {threads} threads");
            }
            assert_eq!(rows.entries(), lens.iter().sum::<u32>() as usize);
        }
    }
}
