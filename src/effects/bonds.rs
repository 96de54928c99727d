//! Linear microelastic peridynamic bonds (paper Eqs. 3–5): the force on p from q is
//! `f = c g(|ξ|) s V_p V_q e`, e the current unit vector from p to q, with bond strain
//! `s = (|ξ+η| − |ξ|)/ℓ`, where ℓ = max(|ξ|, floor) (the floor only matters for very short
//! crosslink bonds, see docs/physics.md). As a spring, `f = k (r − r0)` with
//! `k = c g V_p V_q / ℓ`; its energy is `½ k (r − r0)²`.
//!
//! Layout for speed: nodes are cut into fixed chunks of [`NODE_CHUNK`] consecutive nodes. A bond
//! whose two nodes lie in one chunk (nearly every bond along a fibre) is *local*: the task
//! that owns the chunk evaluates it once and adds its force to both nodes, with no per-bond
//! force array. The other bonds (mostly crosslinks between fibres far apart in node order) are
//! *remote*: evaluated once into a per-bond force, then gathered per node in a fixed order.
//! Every bond is evaluated by exactly one task, every node's sum runs in a fixed order, so the
//! result does not depend on the number of threads. Breakage and contact are compile-time
//! switches of the kernel, so a scene without them runs none of their bookkeeping.

use super::breakage::Breakage;
use super::contact::ContactLaw;
use super::MIN_LEN;
use crate::network::topology::{BondKind, Topology};
use crate::scene::{Influence, Micromodulus};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Micromodulus c (pN/nm⁶ per unit strain, i.e. MPa/nm⁴ · …) and the neighbours per side
/// `m` a straight fibre has within the horizon.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct MicroModulus {
    pub c: f64,
    pub m: usize,
}

/// Influence function g(|ξ|).
pub fn influence(kind: Influence, r0: f64, horizon: f64) -> f64 {
    match kind {
        Influence::Constant => 1.0,
        Influence::Conical => (1.0 - r0 / horizon).max(0.0),
    }
}

/// The micromodulus. Calibrated: a straight fibre of spacing Δ under uniform strain ε has
/// k bonds of length kΔ crossing any interior cut for k = 1..m, each carrying
/// `c g(kΔ) V² ε · kΔ/ℓ_k` (ℓ_k = max(kΔ, floor)), in all `c ε V² Σ k g(kΔ) kΔ/ℓ_k`;
/// setting that equal to E A ε gives c (the floor only enters when Δ < floor).
/// Continuum: `c = 2E/(A h²)`.
pub fn micromodulus(
    rule: Micromodulus,
    infl: Influence,
    youngs: f64,
    area: f64,
    spacing: f64,
    horizon: f64,
    floor: f64,
) -> MicroModulus {
    let m = (horizon / spacing * (1.0 + crate::network::topology::HORIZON_TOL)).floor() as usize;
    let c = match rule {
        Micromodulus::Continuum => 2.0 * youngs / (area * horizon * horizon),
        Micromodulus::Calibrated => {
            let v = area * spacing;
            let sum: f64 = (1..=m)
                .map(|k| {
                    let len = k as f64 * spacing;
                    k as f64 * influence(infl, len, horizon) * len / len.max(floor)
                })
                .sum();
            youngs * area / (v * v * sum)
        }
    };
    MicroModulus { c, m }
}

/// Nodes per chunk of the local-bond kernel: small enough that a chunk's forces and positions
/// stay in cache, large enough that few fibre bonds straddle two chunks.
pub const NODE_CHUNK: usize = 1024;

/// Per-bond kernel parameters: the two nodes, the bond's index, r0, k, and the stretch
/// dr = r − r0 at which the bond breaks (s_c ℓ) and at which contact sets in (s_k ℓ).
#[derive(Debug, Clone, Copy)]
struct BondParam {
    i: u32,
    j: u32,
    b: u32,
    r0: f64,
    k: f64,
    dr_crit: f64,
    dr_contact: f64,
}

pub struct Bonds {
    pub pairs: Vec<(u32, u32)>,
    pub kind: Vec<BondKind>,
    pub r0: Vec<f64>,
    /// Effective length ℓ = max(r0, floor).
    pub l_eff: Vec<f64>,
    /// Spring constant k (pN/nm).
    pub k: Vec<f64>,
    pub breakage: Option<Breakage>,
    pub contact: Option<ContactLaw>,
    /// All bond parameters in bond order.
    params: Vec<BondParam>,
    /// Local bonds grouped by node chunk: chunk c owns `local[local_off[c]..local_off[c+1]]`.
    local: Vec<BondParam>,
    local_off: Vec<u32>,
    /// Remote bonds, their forces on `i` from `j` at the last evaluation, and the per-node CSR
    /// of (remote index, sign) that gathers them.
    remote: Vec<BondParam>,
    remote_force: Vec<Vector3<f64>>,
    adj_off: Vec<u32>,
    adj: Vec<(u32, f64)>,
    /// All incident bonds of each node (bond indices), for topology queries.
    inc_off: Vec<u32>,
    inc: Vec<u32>,
    /// Bonds crossing x = 0 and y = 0 (by reference position) with the sign of their force on
    /// the node on the negative side.
    cross: [Vec<(u32, f64)>; 2],
    /// When breaking a bond hands its node pair to the vdW law (`exclude_while_bonded`): the
    /// law and, per bond, V_p V_q (0 for bonds whose pair gets no LJ).
    handover: Option<Handover>,
}

/// Breaking a crosslink under `exclude_while_bonded` replaces its bond potential by the LJ
/// potential of its node pair, so the energy the break releases is ½ k δ² − w(r) V_p V_q.
#[derive(Debug, Clone)]
pub struct Handover {
    pub law: super::lj::LjLaw,
    pub vv: Vec<f64>,
}

/// Force on node i of bond p from node j at positions x.
#[inline(always)]
fn bond_force<const BREAK: bool, const CONTACT: bool, const UPDATE: bool>(
    p: &BondParam,
    x: &[Vector3<f64>],
    kappa: f64,
    br: Option<&Breakage>,
    handover: Option<&Handover>,
) -> Vector3<f64> {
    let d = x[p.j as usize] - x[p.i as usize];
    let r = d.norm();
    let dr = r - p.r0;
    let mut mag = dr;
    if BREAK {
        let br = br.expect("breakage on");
        let b = p.b as usize;
        let mut broken = br.is_broken(b);
        if UPDATE && !broken && dr > p.dr_crit {
            let lj = handover.map_or(0.0, |h| h.law.energy(r) * h.vv[b]);
            br.set_broken(b, 0.5 * p.k * dr * dr - lj);
            broken = true;
        }
        if broken {
            mag = 0.0;
        }
    }
    if CONTACT && dr < p.dr_contact {
        mag += kappa * (dr - p.dr_contact);
    }
    if r > 0.0 {
        d * (p.k * mag / r)
    } else {
        Vector3::zeros()
    }
}

impl Bonds {
    /// Builds the bond effect from the topology; `crit` gives each bond its critical strain
    /// when breakage is on.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        topo: &Topology,
        x0: &[Vector3<f64>],
        volume: &[f64],
        c: f64,
        infl: Influence,
        horizon: f64,
        floor: f64,
        crit: Option<Vec<f64>>,
        contact: Option<ContactLaw>,
    ) -> Self {
        let n = topo.len();
        let nodes = x0.len();
        let l_eff: Vec<f64> = topo.r0.iter().map(|&r| r.max(floor)).collect();
        let k: Vec<f64> = (0..n)
            .map(|b| {
                let (i, j) = topo.pairs[b];
                c * influence(infl, topo.r0[b], horizon) * volume[i as usize] * volume[j as usize]
                    / l_eff[b]
            })
            .collect();
        let params: Vec<BondParam> = (0..n)
            .map(|b| BondParam {
                i: topo.pairs[b].0,
                j: topo.pairs[b].1,
                b: b as u32,
                r0: topo.r0[b],
                k: k[b],
                dr_crit: crit.as_ref().map_or(f64::INFINITY, |c| c[b] * l_eff[b]),
                dr_contact: contact.map_or(f64::NEG_INFINITY, |c| c.strain * l_eff[b]),
            })
            .collect();
        let chunk_of = |i: u32| i as usize / NODE_CHUNK;
        let (mut local, remote): (Vec<BondParam>, Vec<BondParam>) =
            params.iter().partition(|p| chunk_of(p.i) == chunk_of(p.j));
        local.sort_by_key(|p| (chunk_of(p.i), p.b));
        let chunks = nodes.div_ceil(NODE_CHUNK);
        let mut local_off = vec![0u32; chunks + 1];
        for p in &local {
            local_off[chunk_of(p.i) + 1] += 1;
        }
        for c in 0..chunks {
            local_off[c + 1] += local_off[c];
        }
        let csr = |entries: &mut dyn Iterator<Item = (u32, u32)>| -> (Vec<u32>, Vec<u32>) {
            let list: Vec<(u32, u32)> = entries.collect();
            let mut off = vec![0u32; nodes + 1];
            for &(node, _) in &list {
                off[node as usize + 1] += 1;
            }
            for p in 0..nodes {
                off[p + 1] += off[p];
            }
            let mut fill = off.clone();
            let mut val = vec![0u32; list.len()];
            for &(node, v) in &list {
                val[fill[node as usize] as usize] = v;
                fill[node as usize] += 1;
            }
            (off, val)
        };
        // Remote gather lists: entry value = 2·(remote index) + (1 if the node is j).
        let (adj_off, adj_raw) = csr(&mut remote
            .iter()
            .enumerate()
            .flat_map(|(r, p)| [(p.i, 2 * r as u32), (p.j, 2 * r as u32 + 1)]));
        let adj = adj_raw
            .into_iter()
            .map(|e| (e / 2, if e % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let (inc_off, inc) = csr(&mut topo
            .pairs
            .iter()
            .enumerate()
            .flat_map(|(b, &(i, j))| [(i, b as u32), (j, b as u32)]));
        let cross = [0, 1].map(|k| {
            topo.pairs
                .iter()
                .enumerate()
                .filter_map(|(b, &(i, j))| {
                    let (ni, nj) = (x0[i as usize][k] < 0.0, x0[j as usize][k] < 0.0);
                    match (ni, nj) {
                        (true, false) => Some((b as u32, 1.0)),
                        (false, true) => Some((b as u32, -1.0)),
                        _ => None,
                    }
                })
                .collect()
        });
        Bonds {
            remote_force: vec![Vector3::zeros(); remote.len()],
            params,
            local,
            local_off,
            remote,
            adj_off,
            adj,
            inc_off,
            inc,
            cross,
            pairs: topo.pairs.clone(),
            kind: topo.kind.clone(),
            r0: topo.r0.clone(),
            l_eff,
            k,
            breakage: crit.map(|c| Breakage::new(c.len())),
            contact,
            handover: None,
        }
    }

    /// Books the LJ energy a crosslink pair takes on when its bond breaks (see [`Handover`]).
    pub fn set_handover(&mut self, h: Handover) {
        self.handover = Some(h);
    }

    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Bonds whose nodes lie in one node chunk (evaluated without a force array).
    pub fn local_count(&self) -> usize {
        self.local.len()
    }

    /// Incident bonds of node p (bond indices).
    pub fn incident(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        self.inc[self.inc_off[p] as usize..self.inc_off[p + 1] as usize]
            .iter()
            .map(|&b| b as usize)
    }

    /// The bond joining p and q, if any.
    pub fn between(&self, p: usize, q: usize) -> Option<usize> {
        self.incident(p).find(|&b| {
            let (i, j) = self.pairs[b];
            (i as usize == q) || (j as usize == q)
        })
    }

    /// Stretch r − r0 past which bond b breaks (s_c ℓ), when breakage is on.
    pub fn critical_stretch(&self, b: usize) -> Option<f64> {
        self.breakage.as_ref().map(|_| self.params[b].dr_crit)
    }

    pub fn is_broken(&self, b: usize) -> bool {
        self.breakage.as_ref().is_some_and(|br| br.is_broken(b))
    }

    /// Force on `pairs[b].0` from `pairs[b].1` at positions x, without breaking anything
    /// (the break state of the last `evaluate_into` applies).
    pub fn force(&self, b: usize, x: &[Vector3<f64>]) -> Vector3<f64> {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let br = self.breakage.as_ref();
        let p = &self.params[b];
        match (br.is_some(), self.contact.is_some()) {
            (false, false) => bond_force::<false, false, false>(p, x, kappa, br, None),
            (false, true) => bond_force::<false, true, false>(p, x, kappa, br, None),
            (true, false) => bond_force::<true, false, false>(p, x, kappa, br, None),
            (true, true) => bond_force::<true, true, false>(p, x, kappa, br, None),
        }
    }

    /// Evaluates every bond at positions `x`, breaking those past their critical strain, and
    /// adds the bond forces to `forces`.
    pub fn evaluate_into(&mut self, x: &[Vector3<f64>], forces: &mut [Vector3<f64>]) {
        match (self.breakage.is_some(), self.contact.is_some()) {
            (false, false) => self.kernel::<false, false>(x, forces),
            (false, true) => self.kernel::<false, true>(x, forces),
            (true, false) => self.kernel::<true, false>(x, forces),
            (true, true) => self.kernel::<true, true>(x, forces),
        }
    }

    fn kernel<const BREAK: bool, const CONTACT: bool>(
        &mut self,
        x: &[Vector3<f64>],
        forces: &mut [Vector3<f64>],
    ) {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let br = self.breakage.as_ref();
        let ho = self.handover.as_ref();
        let (local, local_off) = (&self.local, &self.local_off);
        forces
            .par_chunks_mut(NODE_CHUNK)
            .enumerate()
            .for_each(|(c, fc)| {
                let base = c * NODE_CHUNK;
                for p in &local[local_off[c] as usize..local_off[c + 1] as usize] {
                    let f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, br, ho);
                    fc[p.i as usize - base] += f;
                    fc[p.j as usize - base] -= f;
                }
            });
        let remote = &self.remote;
        self.remote_force
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(remote.par_iter())
            .for_each(|(f, p)| *f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, br, ho));
        let (adj_off, adj, rf) = (&self.adj_off, &self.adj, &self.remote_force);
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(n, fp)| {
                for &(r, sign) in &adj[adj_off[n] as usize..adj_off[n + 1] as usize] {
                    *fp += rf[r as usize] * sign;
                }
            });
    }

    /// Force the positive side exerts on the negative side across plane 0 (x = 0) or 1
    /// (y = 0) through bonds, at positions x after `evaluate_into` (pN).
    pub fn cut_force(&self, x: &[Vector3<f64>], plane: usize) -> Vector3<f64> {
        self.cross[plane]
            .iter()
            .fold(Vector3::zeros(), |acc, &(b, s)| {
                acc + self.force(b as usize, x) * s
            })
    }

    /// Elastic (and contact) energy of all bonds at positions `x` (zJ).
    pub fn energy(&self, x: &[Vector3<f64>]) -> f64 {
        super::det_sum(self.len(), |b| {
            let (i, j) = self.pairs[b];
            let dr = (x[j as usize] - x[i as usize]).norm() - self.r0[b];
            let mut e = if self.is_broken(b) {
                0.0
            } else {
                0.5 * dr * dr
            };
            if let Some(c) = &self.contact {
                e += c.energy(dr, self.l_eff[b]);
            }
            self.k[b] * e
        })
    }

    /// Energy released by broken bonds so far (zJ): what each held when it broke, less the
    /// LJ energy its node pair took on then (under `exclude_while_bonded`).
    pub fn released(&self) -> f64 {
        match &self.breakage {
            Some(br) => super::det_sum(self.len(), |b| br.released(b)),
            None => 0.0,
        }
    }

    /// (broken bonds, broken crosslink bonds).
    pub fn broken_counts(&self) -> (usize, usize) {
        match &self.breakage {
            Some(br) => {
                let all = br.broken_count();
                let xl = (0..self.len())
                    .filter(|&b| br.is_broken(b) && self.kind[b] == BondKind::Crosslink)
                    .count();
                (all, xl)
            }
            None => (0, 0),
        }
    }

    /// Fraction of each node's bonds that are broken.
    pub fn damage(&self, nodes: usize) -> Vec<f64> {
        (0..nodes)
            .map(|p| {
                let n = (self.inc_off[p + 1] - self.inc_off[p]) as usize;
                if n == 0 {
                    return 0.0;
                }
                let broken = self.incident(p).filter(|&b| self.is_broken(b)).count();
                broken as f64 / n as f64
            })
            .collect()
    }

    /// Sum over node p's bonds of the largest tangent stiffness (pN/nm), for the stable step.
    pub fn node_stiffness(&self, p: usize) -> f64 {
        let extra = self.contact.map_or(0.0, |c| c.stiffness);
        self.incident(p).map(|b| self.k[b] * (1.0 + extra)).sum()
    }
}
