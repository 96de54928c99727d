//! Linear microelastic peridynamic bonds (paper Eqs. 3–5): the force on p from q is
//! `f = c g(|ξ|) s V_p V_q e`, e the current unit vector from p to q, with bond strain
//! `s = (|ξ+η| − |ξ|)/ℓ`, where ℓ = max(|ξ|, floor) (the floor only matters for very short
//! crosslink bonds, see docs/physics.md). As a spring, `f = k (r − r0)` with
//! `k = c g V_p V_q / ℓ`; its energy is `½ k (r − r0)²`.
//!
//! One pass computes every bond's force once (bonds are stored in CSR order i < j); a second
//! pass gathers them per node in a fixed order. Both are parallel and independent of the
//! thread count. Breakage and contact are compile-time switches of the kernel, so a scene
//! without them runs none of their bookkeeping.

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
/// k bonds of length kΔ crossing any interior cut for k = 1..m, carrying
/// `c ε V² Σ k g(kΔ)`; setting that equal to E A ε gives c. Continuum: `c = 2E/(A h²)`.
pub fn micromodulus(
    rule: Micromodulus,
    infl: Influence,
    youngs: f64,
    area: f64,
    spacing: f64,
    horizon: f64,
) -> MicroModulus {
    let m = (horizon / spacing + 1e-9).floor() as usize;
    let c = match rule {
        Micromodulus::Continuum => 2.0 * youngs / (area * horizon * horizon),
        Micromodulus::Calibrated => {
            let v = area * spacing;
            let sum: f64 = (1..=m)
                .map(|k| k as f64 * influence(infl, k as f64 * spacing, horizon))
                .sum();
            youngs * area / (v * v * sum)
        }
    };
    MicroModulus { c, m }
}

/// Chunk of bonds one rayon task evaluates.
const CHUNK: usize = 4096;

/// Per-bond kernel parameters: the two nodes, r0, k, and the stretch dr = r − r0 at which the
/// bond breaks (s_c ℓ) and at which contact sets in (s_k ℓ).
#[derive(Debug, Clone, Copy)]
struct BondParam {
    i: u32,
    j: u32,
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
    /// Force on `pairs[b].0` from `pairs[b].1` at the last evaluation (pN).
    pub force: Vec<Vector3<f64>>,
    /// Per-node CSR of incident bonds: bond index and the sign of its force on this node.
    adj_off: Vec<u32>,
    adj_bond: Vec<u32>,
    adj_sign: Vec<f64>,
    /// What the kernels read per bond, packed so a bond costs one cache stream.
    params: Vec<BondParam>,
    /// Bonds crossing x = 0 and y = 0 (by reference position) with the sign of their force on
    /// the node on the negative side.
    cross: [Vec<(u32, f64)>; 2],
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
        let mut deg = vec![0u32; nodes + 1];
        for &(i, j) in &topo.pairs {
            deg[i as usize + 1] += 1;
            deg[j as usize + 1] += 1;
        }
        for p in 0..nodes {
            deg[p + 1] += deg[p];
        }
        let adj_off = deg;
        let mut fill = adj_off.clone();
        let mut adj_bond = vec![0u32; 2 * n];
        let mut adj_sign = vec![0.0; 2 * n];
        for (b, &(i, j)) in topo.pairs.iter().enumerate() {
            for (node, sign) in [(i, 1.0), (j, -1.0)] {
                let e = fill[node as usize] as usize;
                adj_bond[e] = b as u32;
                adj_sign[e] = sign;
                fill[node as usize] += 1;
            }
        }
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
        let params = (0..n)
            .map(|b| BondParam {
                i: topo.pairs[b].0,
                j: topo.pairs[b].1,
                r0: topo.r0[b],
                k: k[b],
                dr_crit: crit.as_ref().map_or(f64::INFINITY, |c| c[b] * l_eff[b]),
                dr_contact: contact.map_or(f64::NEG_INFINITY, |c| c.strain * l_eff[b]),
            })
            .collect();
        Bonds {
            params,
            cross,
            pairs: topo.pairs.clone(),
            kind: topo.kind.clone(),
            r0: topo.r0.clone(),
            l_eff,
            k,
            breakage: crit.map(Breakage::new),
            contact,
            force: vec![Vector3::zeros(); n],
            adj_off,
            adj_bond,
            adj_sign,
        }
    }

    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Incident bonds of node p: (bond index, sign of its force on p).
    pub fn incident(&self, p: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.adj_off[p] as usize..self.adj_off[p + 1] as usize;
        r.map(move |e| (self.adj_bond[e] as usize, self.adj_sign[e]))
    }

    /// The bond joining p and q, if any.
    pub fn between(&self, p: usize, q: usize) -> Option<usize> {
        self.incident(p).map(|(b, _)| b).find(|&b| {
            let (i, j) = self.pairs[b];
            (i as usize == q) || (j as usize == q)
        })
    }

    pub fn is_broken(&self, b: usize) -> bool {
        self.breakage.as_ref().is_some_and(|br| br.broken[b])
    }

    /// Evaluates every bond at positions `x`, breaking those past their critical strain.
    pub fn evaluate(&mut self, x: &[Vector3<f64>]) {
        match (self.breakage.is_some(), self.contact.is_some()) {
            (false, false) => self.pass_intact::<false>(x),
            (false, true) => self.pass_intact::<true>(x),
            (true, false) => self.pass_breaking::<false>(x),
            (true, true) => self.pass_breaking::<true>(x),
        }
    }

    fn pass_intact<const CONTACT: bool>(&mut self, x: &[Vector3<f64>]) {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        self.force
            .par_chunks_mut(CHUNK)
            .zip(self.params.par_chunks(CHUNK))
            .for_each(|(forces, params)| {
                for (f, p) in forces.iter_mut().zip(params) {
                    let d = x[p.j as usize] - x[p.i as usize];
                    let r = d.norm();
                    let dr = r - p.r0;
                    let mut mag = dr;
                    if CONTACT && dr < p.dr_contact {
                        mag += kappa * (dr - p.dr_contact);
                    }
                    *f = if r > 0.0 {
                        d * (p.k * mag / r)
                    } else {
                        Vector3::zeros()
                    };
                }
            });
    }

    fn pass_breaking<const CONTACT: bool>(&mut self, x: &[Vector3<f64>]) {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let br = self.breakage.as_mut().expect("breakage on");
        self.force
            .par_chunks_mut(CHUNK)
            .zip(self.params.par_chunks(CHUNK))
            .zip(br.broken.par_chunks_mut(CHUNK))
            .zip(br.released.par_chunks_mut(CHUNK))
            .for_each(|(((forces, params), broken), released)| {
                for (((f, p), broken), released) in
                    forces.iter_mut().zip(params).zip(broken).zip(released)
                {
                    let d = x[p.j as usize] - x[p.i as usize];
                    let r = d.norm();
                    let dr = r - p.r0;
                    if dr > p.dr_crit && !*broken {
                        *broken = true;
                        *released = 0.5 * p.k * dr * dr;
                    }
                    let mut mag = if *broken { 0.0 } else { dr };
                    if CONTACT && dr < p.dr_contact {
                        mag += kappa * (dr - p.dr_contact);
                    }
                    *f = if r > 0.0 {
                        d * (p.k * mag / r)
                    } else {
                        Vector3::zeros()
                    };
                }
            });
    }

    /// Force the positive side exerts on the negative side across plane 0 (x = 0) or 1
    /// (y = 0) through bonds, from the last `evaluate` (pN).
    pub fn cut_force(&self, plane: usize) -> Vector3<f64> {
        self.cross[plane]
            .iter()
            .fold(Vector3::zeros(), |acc, &(b, s)| {
                acc + self.force[b as usize] * s
            })
    }

    /// Adds each node's bond forces (from the last `evaluate`) to `forces`.
    pub fn gather(&self, forces: &mut [Vector3<f64>]) {
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, fp)| {
                let mut acc = Vector3::zeros();
                for e in self.adj_off[p] as usize..self.adj_off[p + 1] as usize {
                    acc += self.force[self.adj_bond[e] as usize] * self.adj_sign[e];
                }
                *fp += acc;
            });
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

    /// Energy released by broken bonds so far (zJ).
    pub fn released(&self) -> f64 {
        match &self.breakage {
            Some(br) => super::det_sum(self.len(), |b| br.released[b]),
            None => 0.0,
        }
    }

    /// (broken bonds, broken crosslink bonds).
    pub fn broken_counts(&self) -> (usize, usize) {
        match &self.breakage {
            Some(br) => {
                let all = br.broken_count();
                let xl = br
                    .broken
                    .iter()
                    .zip(&self.kind)
                    .filter(|(b, k)| **b && **k == BondKind::Crosslink)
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
                let n = (self.adj_off[p + 1] - self.adj_off[p]) as usize;
                if n == 0 {
                    return 0.0;
                }
                let broken = self.incident(p).filter(|(b, _)| self.is_broken(*b)).count();
                broken as f64 / n as f64
            })
            .collect()
    }

    /// Sum over node p's bonds of the largest tangent stiffness (pN/nm), for the stable step.
    pub fn node_stiffness(&self, p: usize) -> f64 {
        let extra = self.contact.map_or(0.0, |c| c.stiffness);
        self.incident(p)
            .map(|(b, _)| self.k[b] * (1.0 + extra))
            .sum()
    }
}
