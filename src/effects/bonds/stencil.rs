//! The fibre bonds as a stencil: a fibre is a run of consecutive nodes, so its bonds are
//! (i, i + k) for offsets k = 1..K (K = 3 at three nodes per horizon). Stored per offset as
//! arrays over the nodes (structure of arrays), they are evaluated by loops over i that the
//! compiler vectorises: no indices to chase, no scatter. The bonds it cannot hold (crosslinks,
//! offsets beyond [`K_MAX`]) stay in the general kernel.
//!
//! Parallel and deterministic: the nodes are cut into chunks; a task evaluates the bonds
//! that start in its chunk and in the K nodes before it (recomputing those its neighbour
//! owns), then sums each of its nodes' forces in a fixed order. A bond breaks by a pure
//! function of the positions and the break state before the evaluation, so every task that
//! evaluates it agrees; the owner records the break, applied after the parallel pass.

use super::BondParam;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Largest offset the stencil holds.
pub const K_MAX: usize = 8;

/// Nodes per task.
const CHUNK: usize = 2048;

/// Nodes per block of a task: the block's positions, parameters and bond forces stay in L1.
const BLOCK: usize = 64;

/// The bonds of one offset k: entry i is bond (i, i + k), if there is one.
#[derive(Debug, Clone, Default)]
struct Slot {
    r0: Vec<f64>,
    /// Spring constant; 0 where there is no bond.
    stiff: Vec<f64>,
    /// Stretch past which the bond breaks (∞ without breakage or bond).
    dcrit: Vec<f64>,
    /// Stretch below which contact acts (−∞ without contact or bond).
    dcont: Vec<f64>,
    /// 1 while intact, 0 once broken (or where there is no bond).
    alive: Vec<f64>,
    /// Bond index in the shared table, `u32::MAX` where there is no bond.
    bond: Vec<u32>,
}

/// A bond the stencil broke at this evaluation: its index and stretch.
#[derive(Debug, Clone, Copy)]
pub struct Fresh {
    pub bond: u32,
    pub dr: f64,
    slot: u32,
    node: u32,
}

#[derive(Debug, Clone, Default)]
pub struct Stencil {
    nodes: usize,
    slots: Vec<Slot>,
}

impl Stencil {
    /// Takes the bonds it can hold out of `params` (fibre bonds of offset ≤ K_MAX, by
    /// `is_fibre`) and returns the stencil and the rest.
    pub fn split(
        params: &[BondParam],
        nodes: usize,
        is_fibre: impl Fn(usize) -> bool,
    ) -> (Self, Vec<BondParam>) {
        let mut rest = Vec::new();
        let mut slots: Vec<Slot> = Vec::new();
        for p in params {
            let k = (p.j - p.i) as usize;
            // A second bond between the same two nodes (a data file may list a pair twice,
            // `bonds = "file"`) has no slot of its own: the general kernel takes it.
            let taken = k > 0
                && slots
                    .get(k - 1)
                    .is_some_and(|s| s.bond[p.i as usize] != u32::MAX);
            if !is_fibre(p.b as usize) || k == 0 || k > K_MAX || taken {
                rest.push(*p);
                continue;
            }
            while slots.len() < k {
                slots.push(Slot {
                    r0: vec![0.0; nodes],
                    stiff: vec![0.0; nodes],
                    dcrit: vec![f64::INFINITY; nodes],
                    dcont: vec![f64::NEG_INFINITY; nodes],
                    alive: vec![0.0; nodes],
                    bond: vec![u32::MAX; nodes],
                });
            }
            let (s, i) = (&mut slots[k - 1], p.i as usize);
            s.r0[i] = p.r0;
            s.stiff[i] = p.k;
            s.dcrit[i] = p.dr_crit;
            s.dcont[i] = p.dr_contact;
            s.alive[i] = 1.0;
            s.bond[i] = p.b;
        }
        (Stencil { nodes, slots }, rest)
    }

    /// Marks the bonds broken in the shared break state as broken here too (checkpoint
    /// restore).
    pub fn sync(&mut self, broken: impl Fn(usize) -> bool) {
        for s in &mut self.slots {
            for (a, &b) in s.alive.iter_mut().zip(&s.bond) {
                if b != u32::MAX && broken(b as usize) {
                    *a = 0.0;
                }
            }
        }
    }

    /// Records a break (after the parallel pass).
    pub fn mark(&mut self, f: &Fresh) {
        self.slots[f.slot as usize].alive[f.node as usize] = 0.0;
    }

    /// Adds every stencil bond's force to `forces` and returns the bonds that broke.
    pub fn add_forces<const BREAK: bool, const CONTACT: bool>(
        &self,
        x: &[Vector3<f64>],
        kappa: f64,
        forces: &mut [Vector3<f64>],
    ) -> Vec<Fresh> {
        let k_max = self.slots.len();
        if k_max == 0 {
            return Vec::new();
        }
        forces
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, fc)| self.chunk::<BREAK, CONTACT>(x, kappa, c * CHUNK, fc))
            .reduce(Vec::new, |mut a, b| {
                a.extend(b);
                a
            })
    }

    /// One task: the forces of nodes c0..c1, block by block. A block of B nodes evaluates the
    /// bonds that start in it into a buffer per offset whose first K entries are the previous
    /// block's last K (the bonds that end in this block but start before it); the task starts
    /// with a short block of the K nodes before c0 to fill them.
    fn chunk<const BREAK: bool, const CONTACT: bool>(
        &self,
        x: &[Vector3<f64>],
        kappa: f64,
        c0: usize,
        fc: &mut [Vector3<f64>],
    ) -> Vec<Fresh> {
        let k_max = self.slots.len();
        let c1 = c0 + fc.len();
        let mut buf = [[[0.0f64; BLOCK + K_MAX]; 3]; K_MAX];
        let mut fresh = Vec::new();
        let mut b0 = c0.saturating_sub(k_max);
        while b0 < c1 {
            let b1 = if b0 < c0 { c0 } else { (b0 + BLOCK).min(c1) };
            self.block::<BREAK, CONTACT>(x, kappa, b0, b1, c0, &mut buf, &mut fresh);
            if b0 >= c0 {
                let len = b1 - b0;
                for (u, f) in fc[b0 - c0..b1 - c0].iter_mut().enumerate() {
                    let mut acc = [0.0f64; 3];
                    for (k0, bk) in buf.iter().enumerate().take(k_max) {
                        let k = k0 + 1;
                        for c in 0..3 {
                            acc[c] += bk[c][K_MAX + u] - bk[c][K_MAX + u - k];
                        }
                    }
                    f.x += acc[0];
                    f.y += acc[1];
                    f.z += acc[2];
                }
                debug_assert!(len <= BLOCK);
            }
            // The last K entries of this block are the next block's first.
            let len = b1 - b0;
            for bk in buf.iter_mut().take(k_max) {
                for comp in bk.iter_mut() {
                    comp.copy_within(len..len + K_MAX, 0);
                }
            }
            b0 = b1;
        }
        fresh
    }

    /// The bonds starting at nodes b0..b1 into `buf[k][·][K_MAX..]`; breaks of bonds starting at
    /// or after `own` are recorded.
    #[allow(clippy::too_many_arguments)]
    fn block<const BREAK: bool, const CONTACT: bool>(
        &self,
        x: &[Vector3<f64>],
        kappa: f64,
        b0: usize,
        b1: usize,
        own: usize,
        buf: &mut [[[f64; BLOCK + K_MAX]; 3]; K_MAX],
        fresh: &mut Vec<Fresh>,
    ) {
        let k_max = self.slots.len();
        let hi = (b1 + k_max).min(self.nodes);
        let span = hi - b0;
        let (mut xs, mut ys, mut zs) = (
            [0.0; BLOCK + K_MAX],
            [0.0; BLOCK + K_MAX],
            [0.0; BLOCK + K_MAX],
        );
        for (t, p) in x[b0..hi].iter().enumerate() {
            xs[t] = p.x;
            ys[t] = p.y;
            zs[t] = p.z;
        }
        let len = b1 - b0;
        for (k0, s) in self.slots.iter().enumerate() {
            let k = k0 + 1;
            // Bonds (i, i + k) of the block whose end node exists.
            let m = len.min(span.saturating_sub(k));
            let [gx, gy, gz] = &mut buf[k0];
            // Beyond m (the last nodes of the network) there are no bonds.
            for c in [&mut *gx, &mut *gy, &mut *gz] {
                c[K_MAX + m..K_MAX + len].fill(0.0);
            }
            let any = bond_pass::<BREAK, CONTACT>(
                Arrays {
                    xs: &xs[..m + k],
                    ys: &ys[..m + k],
                    zs: &zs[..m + k],
                    r0: &s.r0[b0..b0 + m],
                    stiff: &s.stiff[b0..b0 + m],
                    dcrit: &s.dcrit[b0..b0 + m],
                    dcont: &s.dcont[b0..b0 + m],
                    alive: &s.alive[b0..b0 + m],
                },
                k,
                kappa,
                (
                    &mut gx[K_MAX..K_MAX + m],
                    &mut gy[K_MAX..K_MAX + m],
                    &mut gz[K_MAX..K_MAX + m],
                ),
            );
            if BREAK && any {
                for t in own.saturating_sub(b0)..m {
                    let i = b0 + t;
                    let d = Vector3::new(xs[t + k] - xs[t], ys[t + k] - ys[t], zs[t + k] - zs[t]);
                    let dr = d.norm() - s.r0[i];
                    if s.alive[i] > 0.5 && dr > s.dcrit[i] {
                        fresh.push(Fresh {
                            bond: s.bond[i],
                            dr,
                            slot: k0 as u32,
                            node: i as u32,
                        });
                    }
                }
            }
        }
    }
}

/// The per-offset inputs of one pass.
struct Arrays<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    zs: &'a [f64],
    r0: &'a [f64],
    stiff: &'a [f64],
    dcrit: &'a [f64],
    dcont: &'a [f64],
    alive: &'a [f64],
}

/// The forces on node i of bonds (i, i + k) for the i of the arrays, into g; returns whether
/// any bond broke. Branch-free, so that it vectorises.
#[inline(always)]
fn bond_pass<const BREAK: bool, const CONTACT: bool>(
    a: Arrays,
    k: usize,
    kappa: f64,
    g: (&mut [f64], &mut [f64], &mut [f64]),
) -> bool {
    let m = a.r0.len();
    let (gx, gy, gz) = g;
    let (xs, ys, zs) = (&a.xs[..m + k], &a.ys[..m + k], &a.zs[..m + k]);
    let mut any = false;
    for t in 0..m {
        let dx = xs[t + k] - xs[t];
        let dy = ys[t + k] - ys[t];
        let dz = zs[t + k] - zs[t];
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        let dr = r - a.r0[t];
        let mut alive = a.alive[t];
        if BREAK {
            let breaks = alive > 0.5 && dr > a.dcrit[t];
            any |= breaks;
            alive = if breaks { 0.0 } else { alive };
        }
        let mut mag = dr * alive;
        if CONTACT {
            mag += kappa * (dr - a.dcont[t]).min(0.0);
        }
        let s = if r > 0.0 { a.stiff[t] * mag / r } else { 0.0 };
        gx[t] = s * dx;
        gy[t] = s * dy;
        gz[t] = s * dz;
    }
    any
}
