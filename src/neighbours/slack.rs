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

    /// The store (its memory kept) becomes the rows of `parts`, one after another: each part
    /// the lengths of its rows and their entries, one row after another. Each row gets its
    /// room (and slack); the parts are copied in parallel.
    pub fn fill_rows(&mut self, parts: &[(Vec<u32>, Vec<T>)])
    where
        T: Send + Sync,
    {
        let lens = parts.iter().map(|p| p.0.len()).sum::<usize>();
        let total = parts.iter().map(|p| p.1.len()).sum::<usize>();
        self.clear(lens, total);
        let mut at = 0u32;
        for &len in parts.iter().flat_map(|p| &p.0) {
            let cap = room(len as usize) as u32;
            self.start.push(at);
            self.len.push(len);
            self.cap.push(cap);
            at += cap;
        }
        self.data.resize(at as usize, T::default());
        self.live = total;
        // Each part's rows, with the slots from its first row's start to the next part's.
        let mut pieces = Vec::with_capacity(parts.len());
        let (mut data, mut row) = (&mut self.data[..], 0usize);
        for p in parts {
            let first = row;
            row += p.0.len();
            let end =
                self.start.get(row).map_or(at, |&s| s) - self.start.get(first).map_or(at, |&s| s);
            let (d, rest) = std::mem::take(&mut data).split_at_mut(end as usize);
            pieces.push((first, d, p));
            data = rest;
        }
        let start = &self.start;
        use rayon::prelude::*;
        pieces
            .into_par_iter()
            .for_each(|(first, d, (lens, items))| {
                let base = start.get(first).map_or(0, |&s| s as usize);
                let mut from = 0;
                for (k, &len) in lens.iter().enumerate() {
                    let (s, len) = (start[first + k] as usize - base, len as usize);
                    d[s..s + len].copy_from_slice(&items[from..from + len]);
                    from += len;
                }
            });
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

    /// Rows filled from parts (of any sizes, some empty, rows of any lengths) are the rows,
    /// with room to edit, on one thread or several.
    #[test]
    fn fill_rows_lays_the_parts_rows_out() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let want: Vec<Vec<u32>> = (0..300)
            .map(|_| (0..rng.gen_range(0..9)).map(|_| rng.gen()).collect())
            .collect();
        let mut parts = Vec::new();
        let mut at = 0;
        while at < want.len() {
            let take = rng.gen_range(0..40).min(want.len() - at);
            let rows = &want[at..at + take];
            parts.push((rows.iter().map(|r| r.len() as u32).collect(), rows.concat()));
            at += take;
        }
        parts.push((Vec::new(), Vec::new()));
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            let mut rows = SlackRows::default();
            rows.push_row([5u32, 6]);
            pool.install(|| rows.fill_rows(&parts));
            assert_eq!(rows.rows(), want.len());
            for (i, r) in want.iter().enumerate() {
                assert_eq!(rows.row(i), &r[..], "row {i}, {threads} threads");
            }
            assert_eq!(rows.entries(), want.iter().map(Vec::len).sum::<usize>());
            rows.insert(7, 0, 3);
            assert_eq!(rows.row(7)[0], 3);
            assert_eq!(rows.row(8), &want[8][..]);
        }
    }
}
