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

/// The strains every stencil bond shares: its stretch thresholds are these times its
/// effective length ℓ = max(r0, floor), found in the pass, not stored per bond (two f64 per
/// node and offset less: 48 bytes a node with three offsets).
#[derive(Debug, Clone, Copy)]
pub struct Strains {
    /// Critical strain s_c (∞ without breakage).
    pub crit: f64,
    /// Contact strain s_k (−∞ without contact).
    pub contact: f64,
    /// Floor of the effective length (nm).
    pub floor: f64,
}

impl Default for Strains {
    fn default() -> Self {
        Strains {
            crit: f64::INFINITY,
            contact: f64::NEG_INFINITY,
            floor: 0.0,
        }
    }
}

impl Strains {
    /// The stretches past which a bond of reference length r0 breaks (s_c ℓ) and below
    /// which contact acts (s_k ℓ): the products the bond table's own thresholds are.
    #[inline(always)]
    fn thresholds(&self, r0: f64) -> (f64, f64) {
        let l = super::effective_length(r0, self.floor);
        (self.crit * l, self.contact * l)
    }
}

#[derive(Debug, Clone, Default)]
pub struct Stencil {
    nodes: usize,
    slots: Vec<Slot>,
    strains: Strains,
}

impl Stencil {
    /// Takes the bonds it can hold out of `params` (fibre bonds of offset ≤ K_MAX, by
    /// `is_fibre`, whose thresholds are `strains`' for their length) and returns the stencil
    /// and the rest. The parameters are taken one by one: a table of all of them (48 bytes a
    /// bond) would outweigh the stencil itself.
    pub fn split(
        params: impl IntoIterator<Item = BondParam>,
        nodes: usize,
        strains: Strains,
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
            // A bond whose thresholds are not the shared strains' (a critical strain of its
            // own) stays in the general kernel too.
            let shared = strains.thresholds(p.r0) == (p.dr_crit, p.dr_contact);
            if !is_fibre(p.b as usize) || k == 0 || k > K_MAX || taken || !shared {
                rest.push(p);
                continue;
            }
            while slots.len() < k {
                slots.push(Slot {
                    r0: vec![0.0; nodes],
                    stiff: vec![0.0; nodes],
                    alive: vec![0.0; nodes],
                    bond: vec![u32::MAX; nodes],
                });
            }
            let (s, i) = (&mut slots[k - 1], p.i as usize);
            s.r0[i] = p.r0;
            s.stiff[i] = p.k;
            s.alive[i] = 1.0;
            s.bond[i] = p.b;
        }
        let stencil = Stencil {
            nodes,
            slots,
            strains,
        };
        (stencil, rest)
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
                    alive: &s.alive[b0..b0 + m],
                    strains: self.strains,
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
                    if s.alive[i] > 0.5 && dr > self.strains.thresholds(s.r0[i]).0 {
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
#[derive(Clone, Copy)]
struct Arrays<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    zs: &'a [f64],
    r0: &'a [f64],
    stiff: &'a [f64],
    alive: &'a [f64],
    strains: Strains,
}

/// The forces on node i of bonds (i, i + k) for the i of the arrays, into g; returns whether
/// any bond broke. Every slice is cut to the m bonds first and every test is a select (`&`,
/// not `&&`; the division made for every lane, then chosen), so the loop has no bounds check
/// and no branch, and the compiler vectorises it: a check or a branch keeps it scalar. Each
/// lane does the same IEEE operations as one bond at a time, so the same bits.
#[inline(always)]
fn bond_pass<const BREAK: bool, const CONTACT: bool>(
    a: Arrays,
    k: usize,
    kappa: f64,
    g: (&mut [f64], &mut [f64], &mut [f64]),
) -> bool {
    let m = a.r0.len();
    let (gx, gy, gz) = (&mut g.0[..m], &mut g.1[..m], &mut g.2[..m]);
    let (xi, yi, zi) = (&a.xs[..m], &a.ys[..m], &a.zs[..m]);
    let (xj, yj, zj) = (&a.xs[k..k + m], &a.ys[k..k + m], &a.zs[k..k + m]);
    let (r0, stiff, alive) = (&a.r0[..m], &a.stiff[..m], &a.alive[..m]);
    let mut any = false;
    for t in 0..m {
        let dx = xj[t] - xi[t];
        let dy = yj[t] - yi[t];
        let dz = zj[t] - zi[t];
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        let dr = r - r0[t];
        let (dcrit, dcont) = a.strains.thresholds(r0[t]);
        let mut live = alive[t];
        if BREAK {
            let breaks = (live > 0.5) & (dr > dcrit);
            any |= breaks;
            live = if breaks { 0.0 } else { live };
        }
        let mut mag = dr * live;
        if CONTACT {
            mag += kappa * (dr - dcont).min(0.0);
        }
        let q = stiff[t] * mag / r;
        let s = if r > 0.0 { q } else { 0.0 };
        gx[t] = s * dx;
        gy[t] = s * dy;
        gz[t] = s * dz;
    }
    any
}

#[cfg(test)]
mod tests {
    use super::super::{bond_force, BondParam};
    use super::*;
    use crate::effects::breakage::{BreakState, Breakage};
    use crate::network::topology::Topology;
    use rand::{Rng, SeedableRng};

    /// The vectorised pass gives every bond the force the bond-by-bond kernel gives it, and
    /// breaks the same bonds: intact, stretched past the break, in contact, already broken,
    /// and of coincident nodes, over a count that is no multiple of the vector width. (A
    /// broken bond's zero may carry the other sign: it adds nothing either way.)
    #[test]
    fn vectorised_pass_has_the_forces_of_the_bond_by_bond_kernel() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (m, k, kappa) = (37, 2, 9.0);
        let mut x: Vec<Vector3<f64>> = (0..m + k)
            .map(|t| {
                Vector3::new(
                    t as f64 * 0.5 + rng.gen_range(-0.3..0.3),
                    rng.gen_range(-0.4..0.4),
                    rng.gen_range(-0.4..0.4),
                )
            })
            .collect();
        x[7 + k] = x[7]; // coincident: bond 7 has no direction
        let r0: Vec<f64> = (0..m).map(|_| rng.gen_range(0.7..1.3)).collect();
        let stiff: Vec<f64> = (0..m).map(|_| rng.gen_range(1.0..50.0)).collect();
        // Thresholds 0.15 ℓ and −0.15 ℓ, ℓ = max(r0, 0.9): some bonds on the floor.
        let strains = Strains {
            crit: 0.15,
            contact: -0.15,
            floor: 0.9,
        };
        let alive: Vec<f64> = (0..m).map(|t| if t % 5 == 3 { 0.0 } else { 1.0 }).collect();
        let (xs, ys, zs): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            x.iter().map(|p| p.x).collect(),
            x.iter().map(|p| p.y).collect(),
            x.iter().map(|p| p.z).collect(),
        );
        let mut topo = Topology::empty(m + k, Vec::new());
        topo.pairs = (0..m as u32).map(|t| (t, t + k as u32)).collect();
        /// Checks one variant; returns how many bonds broke and how many were in contact.
        fn check<const BREAK: bool, const CONTACT: bool>(
            a: Arrays,
            x: &[Vector3<f64>],
            topo: &Topology,
            k: usize,
            kappa: f64,
        ) -> (usize, usize) {
            let m = a.r0.len();
            let (mut breaking, mut contact) = (0, 0);
            let (mut gx, mut gy, mut gz) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
            let any = bond_pass::<BREAK, CONTACT>(a, k, kappa, (&mut gx, &mut gy, &mut gz));
            let state = BreakState::new(topo, &Breakage::default());
            for t in 0..m {
                if a.alive[t] == 0.0 {
                    state.set_broken(t, 0.0);
                }
            }
            let before = state.broken_count();
            for t in 0..m {
                let p = BondParam {
                    i: t as u32,
                    j: (t + k) as u32,
                    b: t as u32,
                    r0: a.r0[t],
                    k: a.stiff[t],
                    // The bond table's products (`Bonds::new`), written out here.
                    dr_crit: if BREAK {
                        0.15 * a.r0[t].max(0.9)
                    } else {
                        f64::INFINITY
                    },
                    dr_contact: if CONTACT {
                        -0.15 * a.r0[t].max(0.9)
                    } else {
                        f64::NEG_INFINITY
                    },
                };
                let breaks = BREAK.then_some(&state);
                let dr = (x[t + k] - x[t]).norm() - p.r0;
                if BREAK && a.alive[t] > 0.5 && dr > p.dr_crit {
                    breaking += 1;
                }
                if CONTACT && dr < p.dr_contact {
                    contact += 1;
                }
                // Without breakage, alive 0 is a slot without a bond: no force.
                let f = if BREAK || a.alive[t] > 0.5 {
                    bond_force::<BREAK, CONTACT, true>(&p, x, kappa, breaks, None)
                } else {
                    Vector3::zeros()
                };
                for (g, want) in [(gx[t], f.x), (gy[t], f.y), (gz[t], f.z)] {
                    assert!(
                        g.to_bits() == want.to_bits() || (g == 0.0 && want == 0.0),
                        "bond {t} (break {BREAK}, contact {CONTACT}): {g} against {want}"
                    );
                }
            }
            if BREAK {
                assert_eq!(any, state.broken_count() > before, "break {BREAK}");
            } else {
                assert!(!any);
            }
            (breaking, contact)
        }
        let a = Arrays {
            xs: &xs,
            ys: &ys,
            zs: &zs,
            r0: &r0,
            stiff: &stiff,
            alive: &alive,
            strains,
        };
        let (breaking, contact) = check::<true, true>(a, &x, &topo, k, kappa);
        check::<true, false>(a, &x, &topo, k, kappa);
        check::<false, true>(a, &x, &topo, k, kappa);
        check::<false, false>(a, &x, &topo, k, kappa);
        // The cases the test is for did occur, on and off the floor.
        assert!(
            breaking > 0 && contact > 0,
            "{breaking} breaking, {contact} in contact"
        );
        assert!(r0.iter().any(|&r| r < 0.9) && r0.iter().any(|&r| r > 0.9));
    }

    /// A fibre bond whose thresholds are not the shared strains' for its length (a critical
    /// strain of its own) is left to the general kernel; the others join the stencil.
    #[test]
    fn a_bond_with_thresholds_of_its_own_stays_out_of_the_stencil() {
        let strains = Strains {
            crit: 0.1,
            contact: f64::NEG_INFINITY,
            floor: 0.0,
        };
        let bond = |b: u32, i: u32, j: u32, sc: f64| BondParam {
            i,
            j,
            b,
            r0: 1.0,
            k: 1.0,
            dr_crit: sc * 1.0,
            dr_contact: f64::NEG_INFINITY,
        };
        let params = [bond(0, 0, 1, 0.1), bond(1, 1, 2, 0.2), bond(2, 1, 3, 0.1)];
        let (stencil, rest) = Stencil::split(params, 4, strains, |_| true);
        assert_eq!(rest.len(), 1);
        assert_eq!(rest[0].b, 1);
        assert_eq!(stencil.slots.len(), 2);
        assert_eq!(stencil.slots[0].bond[0], 0);
        assert_eq!(stencil.slots[0].bond[1], u32::MAX);
        assert_eq!(stencil.slots[1].bond[1], 2);
    }
}
