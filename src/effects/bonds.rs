//! Linear microelastic peridynamic bonds (`[effects.bonds]`, paper Eqs. 3–5): the force on p
//! from q is `f = c g(|ξ|) s V_p V_q e`, e the current unit vector from p to q, with bond
//! strain `s = (|ξ+η| − |ξ|)/ℓ`, where ℓ = max(|ξ|, floor) (the floor only matters for very
//! short crosslink bonds, see docs/physics.md). As a spring, `f = k (r − r0)` with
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

use super::breakage::BreakState;
use super::contact::ContactLaw;
use super::interchange::{LammpsPart, LammpsSettings};
use super::{Ctx, Effect, EffectSection, Sections, Setup, MIN_LEN};
use crate::error::{Checker, Result};
use crate::material::{Material, Micromodulus};
use crate::network::topology::{Topology, HORIZON_TOL};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Name of the bonds' cut-force part (`force_x_bond_pN`).
pub const NAME: &str = "bond";

/// `[effects.bonds]`: no parameters; the material defines the bond law.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondsSection {}

impl EffectSection for BondsSection {
    fn validate(&self, _c: &Checker, _all: &Sections) -> Result<()> {
        Ok(())
    }

    fn build(&self, setup: &Setup) -> Result<Option<Box<dyn Effect>>> {
        Ok(Some(Box::new(Bonds::new(setup))))
    }
}

/// Micromodulus c (pN/nm⁶ per unit strain, i.e. MPa/nm⁴ · …) and the neighbours per side
/// `m` a straight fibre has within the horizon.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct MicroModulus {
    pub c: f64,
    pub m: usize,
}

/// The micromodulus. Calibrated: a straight fibre of spacing Δ under uniform strain ε has
/// k bonds of length kΔ crossing any interior cut for k = 1..m, each carrying
/// `c g(kΔ) V² ε · kΔ/ℓ_k` (ℓ_k = max(kΔ, floor)), in all `c ε V² Σ k g(kΔ) kΔ/ℓ_k`;
/// setting that equal to E A ε gives c (the floor only enters when Δ < floor).
/// Continuum: `c = 2E/(A h²)`.
pub fn micromodulus(mat: &Material, spacing: f64) -> MicroModulus {
    let (area, horizon) = (mat.area(), mat.horizon);
    let m = (horizon / spacing * (1.0 + HORIZON_TOL)).floor() as usize;
    let c = match mat.micromodulus {
        Micromodulus::Continuum => 2.0 * mat.youngs_modulus / (area * horizon * horizon),
        Micromodulus::Calibrated => {
            let v = area * spacing;
            let sum: f64 = (1..=m)
                .map(|k| {
                    let len = k as f64 * spacing;
                    k as f64 * mat.influence.at(len, horizon) * len / len.max(mat.bond_length_floor)
                })
                .sum();
            mat.youngs_modulus * area / (v * v * sum)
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
    micromodulus: MicroModulus,
    /// Effective length ℓ = max(r0, floor).
    l_eff: Vec<f64>,
    /// Spring constant k (pN/nm).
    k: Vec<f64>,
    contact: Option<ContactLaw>,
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
    /// Bonds crossing x = 0 and y = 0 (by reference position) with the sign of their force on
    /// the node on the negative side.
    cross: [Vec<(u32, f64)>; 2],
}

/// Force on node i of bond p from node j at positions x; with `UPDATE`, a bond past its
/// critical stretch breaks first, booking the energy it held.
#[inline(always)]
fn bond_force<const BREAK: bool, const CONTACT: bool, const UPDATE: bool>(
    p: &BondParam,
    x: &[Vector3<f64>],
    kappa: f64,
    breaks: Option<&BreakState>,
) -> Vector3<f64> {
    let d = x[p.j as usize] - x[p.i as usize];
    let r = d.norm();
    let dr = r - p.r0;
    let mut mag = dr;
    if BREAK {
        let breaks = breaks.expect("breakage on");
        let b = p.b as usize;
        let mut broken = breaks.is_broken(b);
        if UPDATE && !broken && dr > p.dr_crit {
            breaks.set_broken(b, 0.5 * p.k * dr * dr);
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

/// CSR of `(node, value)` entries over `nodes` nodes, each node's values in entry order.
fn csr(nodes: usize, entries: impl Iterator<Item = (u32, u32)>) -> (Vec<u32>, Vec<u32>) {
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
}

impl Bonds {
    /// Builds the bond effect on the shared bond table, with the scene's breakage and contact.
    pub fn new(setup: &Setup) -> Self {
        let ctx = &setup.ctx;
        let (topo, mat) = (ctx.topo, setup.material);
        let mm = micromodulus(mat, ctx.net.spacing);
        let floor = mat.bond_length_floor;
        let contact = setup.sections.contact.as_ref().map(ContactLaw::from);
        let l_eff: Vec<f64> = topo.r0.iter().map(|&r| r.max(floor)).collect();
        // A network source may give each bond's spring constant (a data file's own bonds).
        let k: Vec<f64> = match &topo.spring {
            Some(k) => k.clone(),
            None => (0..topo.len())
                .map(|b| {
                    let (i, j) = topo.pairs[b];
                    mm.c * mat.influence.at(topo.r0[b], mat.horizon)
                        * ctx.volume[i as usize]
                        * ctx.volume[j as usize]
                        / l_eff[b]
                })
                .collect(),
        };
        let params: Vec<BondParam> = (0..topo.len())
            .map(|b| BondParam {
                i: topo.pairs[b].0,
                j: topo.pairs[b].1,
                b: b as u32,
                r0: topo.r0[b],
                k: k[b],
                dr_crit: ctx
                    .breaks
                    .map_or(f64::INFINITY, |state| state.critical_strain[b] * l_eff[b]),
                dr_contact: contact.map_or(f64::NEG_INFINITY, |c| c.strain * l_eff[b]),
            })
            .collect();
        let mut bonds = Bonds {
            micromodulus: mm,
            l_eff,
            k,
            contact,
            params,
            local: Vec::new(),
            local_off: Vec::new(),
            remote: Vec::new(),
            remote_force: Vec::new(),
            adj_off: Vec::new(),
            adj: Vec::new(),
            cross: [Vec::new(), Vec::new()],
        };
        bonds.lay_out(ctx);
        bonds
    }

    /// Splits the bonds into chunk-local and remote ones and builds the gather and cut lists.
    fn lay_out(&mut self, ctx: &Ctx) {
        let nodes = ctx.net.nodes();
        let chunk_of = |i: u32| i as usize / NODE_CHUNK;
        let (mut local, remote): (Vec<BondParam>, Vec<BondParam>) = self
            .params
            .iter()
            .partition(|p| chunk_of(p.i) == chunk_of(p.j));
        local.sort_by_key(|p| (chunk_of(p.i), p.b));
        let chunks = nodes.div_ceil(NODE_CHUNK);
        let mut local_off = vec![0u32; chunks + 1];
        for p in &local {
            local_off[chunk_of(p.i) + 1] += 1;
        }
        for c in 0..chunks {
            local_off[c + 1] += local_off[c];
        }
        // Remote gather lists: entry value = 2·(remote index) + (1 if the node is j).
        let (adj_off, adj_raw) = csr(
            nodes,
            remote
                .iter()
                .enumerate()
                .flat_map(|(r, p)| [(p.i, 2 * r as u32), (p.j, 2 * r as u32 + 1)]),
        );
        self.adj = adj_raw
            .into_iter()
            .map(|e| (e / 2, if e % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        self.adj_off = adj_off;
        self.cross = [0, 1].map(|k| crossing(ctx.topo, &ctx.net.x0, k));
        self.remote_force = vec![Vector3::zeros(); remote.len()];
        self.local = local;
        self.local_off = local_off;
        self.remote = remote;
    }

    pub fn len(&self) -> usize {
        self.params.len()
    }

    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// The contact branch, when the scene has one.
    pub fn contact(&self) -> Option<ContactLaw> {
        self.contact
    }

    /// The micromodulus of these bonds.
    pub fn micromodulus(&self) -> MicroModulus {
        self.micromodulus
    }

    /// Bonds whose nodes lie in one node chunk (evaluated without a force array).
    pub fn local_count(&self) -> usize {
        self.local.len()
    }

    /// Spring constant of bond b (pN/nm).
    pub fn stiffness(&self, b: usize) -> f64 {
        self.k[b]
    }

    /// Effective length ℓ = max(|ξ|, floor) of bond b (nm).
    pub fn effective_length(&self, b: usize) -> f64 {
        self.l_eff[b]
    }

    /// Stretch r − r0 past which bond b breaks (s_c ℓ); infinite without breakage.
    pub fn critical_stretch(&self, b: usize) -> f64 {
        self.params[b].dr_crit
    }

    /// Force on `pairs[b].0` from `pairs[b].1` at positions x, without breaking anything
    /// (the break state of the last evaluation applies).
    pub fn force(&self, b: usize, x: &[Vector3<f64>], breaks: Option<&BreakState>) -> Vector3<f64> {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let p = &self.params[b];
        match (breaks.is_some(), self.contact.is_some()) {
            (false, false) => bond_force::<false, false, false>(p, x, kappa, breaks),
            (false, true) => bond_force::<false, true, false>(p, x, kappa, breaks),
            (true, false) => bond_force::<true, false, false>(p, x, kappa, breaks),
            (true, true) => bond_force::<true, true, false>(p, x, kappa, breaks),
        }
    }

    fn kernel<const BREAK: bool, const CONTACT: bool>(
        &mut self,
        x: &[Vector3<f64>],
        breaks: Option<&BreakState>,
        forces: &mut [Vector3<f64>],
    ) {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let (local, local_off) = (&self.local, &self.local_off);
        forces
            .par_chunks_mut(NODE_CHUNK)
            .enumerate()
            .for_each(|(c, fc)| {
                let base = c * NODE_CHUNK;
                for p in &local[local_off[c] as usize..local_off[c + 1] as usize] {
                    let f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, breaks);
                    fc[p.i as usize - base] += f;
                    fc[p.j as usize - base] -= f;
                }
            });
        let remote = &self.remote;
        self.remote_force
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(remote.par_iter())
            .for_each(|(f, p)| *f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, breaks));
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
}

/// Bonds crossing plane `k` (x = 0 or y = 0 by reference position) with the sign of their
/// force on the node on the negative side.
fn crossing(topo: &Topology, x0: &[Vector3<f64>], k: usize) -> Vec<(u32, f64)> {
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
}

impl Effect for Bonds {
    fn name(&self) -> &'static str {
        NAME
    }

    fn energy_column(&self) -> &'static str {
        "elastic_zJ"
    }

    fn add_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]) {
        let breaks = ctx.breaks;
        match (breaks.is_some(), self.contact.is_some()) {
            (false, false) => self.kernel::<false, false>(x, breaks, forces),
            (false, true) => self.kernel::<false, true>(x, breaks, forces),
            (true, false) => self.kernel::<true, false>(x, breaks, forces),
            (true, true) => self.kernel::<true, true>(x, breaks, forces),
        }
        if let Some(state) = breaks {
            state.sort_fresh();
        }
    }

    /// Sum over node p's bonds of the largest tangent stiffness, k (1 + κ) with contact.
    fn add_stiffness(&self, _x: &[Vector3<f64>], ctx: &Ctx, k: &mut [f64]) {
        let extra = self.contact.map_or(0.0, |c| c.stiffness);
        k.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, kp)| {
                *kp += ctx
                    .topo
                    .incident(p)
                    .map(|b| self.k[b] * (1.0 + extra))
                    .sum::<f64>()
            });
    }

    /// Elastic (and contact) energy of all bonds (zJ).
    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64 {
        super::det_sum(self.len(), |b| {
            let (i, j) = ctx.topo.pairs[b];
            let dr = (x[j as usize] - x[i as usize]).norm() - ctx.topo.r0[b];
            let broken = ctx.breaks.is_some_and(|state| state.is_broken(b));
            let mut e = if broken { 0.0 } else { 0.5 * dr * dr };
            if let Some(c) = &self.contact {
                e += c.energy(dr, self.l_eff[b]);
            }
            self.k[b] * e
        })
    }

    /// Energy held by bonds when they broke (zJ).
    fn released(&self, ctx: &Ctx) -> f64 {
        ctx.breaks.map_or(0.0, |state| state.released_total())
    }

    fn cut_force(&self, x: &[Vector3<f64>], ctx: &Ctx, plane: usize) -> Vector3<f64> {
        self.cross[plane]
            .iter()
            .fold(Vector3::zeros(), |acc, &(b, s)| {
                acc + self.force(b as usize, x, ctx.breaks) * s
            })
    }

    fn report(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert(
            "micromodulus".into(),
            serde_json::to_value(self.micromodulus).expect("serialises"),
        );
        m
    }

    fn stiffness_hint(&self) -> &'static str {
        "(nearly) infinitely stiff through a bond of (nearly) zero length: raise `material.bond_length_floor`"
    }

    fn blames(&self, x: &[Vector3<f64>], ctx: &Ctx, p: usize) -> bool {
        ctx.topo
            .incident(p)
            .any(|b| !self.force(b, x, ctx.breaks).iter().all(|c| c.is_finite()))
    }

    fn lammps(&self, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart> {
        super::interchange::bonds::lammps_part(self, ctx, settings)
    }
}
