//! Linear microelastic peridynamic bonds (`[effects.bonds]`, paper Eqs. 3–5): the force on p
//! from q is `f = c g(|ξ|) s V_p V_q e`, e the current unit vector from p to q, with bond
//! strain `s = (|ξ+η| − |ξ|)/ℓ`, where ℓ = max(|ξ|, floor) (the floor only matters for very
//! short crosslink bonds, see docs/physics.md). As a spring, `f = k (r − r0)` with
//! `k = c g V_p V_q / ℓ`; its energy is `½ k (r − r0)²`.
//!
//! Layout for speed: the bonds along fibres, (i, i + k) for small k, are a stencil over the
//! nodes ([`stencil`]), evaluated by vectorised loops. The others are cut by fixed chunks of
//! [`NODE_CHUNK`] consecutive nodes: a bond whose two nodes lie in one chunk is *local*, and the
//! task that owns the chunk evaluates it once and adds its force to both nodes, with no
//! per-bond force array; the rest (mostly crosslinks between fibres far apart in node order)
//! are *remote*: evaluated once into a per-bond force, then gathered per node in a fixed order.
//! Every bond is evaluated by exactly one task, every node's sum runs in a fixed order, so the
//! result does not depend on the number of threads. Breakage and contact are compile-time
//! switches of the kernel, so a scene without them runs none of their bookkeeping.

mod stencil;

use super::breakage::BreakState;
use super::calibration::{calibrate, CalibrationReport};
use super::contact::ContactLaw;
use super::interchange::{LammpsPart, LammpsSettings};
use super::{Ctx, Effect, EffectSection, EffectState, Motion, Preflight, Sections, Setup, MIN_LEN};
use crate::error::{Checker, Result};
use crate::material::{Material, Micromodulus};
use crate::network::topology::BondKind;
use crate::network::topology::Topology;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stencil::{Stencil, Strains};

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
        // The horizon bounds a fibre's segments only when perinet builds the bonds by it; a
        // network source's own bonds (`bonds = "file"`) join what they join.
        if setup.ctx.topo.spring.is_none() {
            let (net, horizon) = (setup.ctx.net, setup.material.horizon);
            super::calibration::check_segments(net, horizon, setup.path)?;
        }
        Ok(Some(Box::new(Bonds::new(setup))))
    }
}

/// Micromodulus c (pN/nm⁶: the force on p is c s V_p V_q) and the neighbours per side `m`
/// a fibre has within the horizon.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct MicroModulus {
    pub c: f64,
    pub m: usize,
}

/// The micromodulus of a regular straight fibre of spacing Δ with node volume V = A Δ.
/// Calibrated: k bonds of length kΔ cross any interior cut for k = 1..m, each carrying
/// `c g(kΔ) V² ε · kΔ/ℓ_k` (ℓ_k = max(kΔ, floor)), in all `c ε V² Σ k g(kΔ) kΔ/ℓ_k`;
/// setting that equal to E A ε gives c (the floor only enters when Δ < floor).
/// Continuum: `c = 2E/(A h²)`. The bonds of a network are calibrated on the bonds it has
/// ([`super::calibration`]); on a regular fibre that gives exactly this value.
pub fn micromodulus(mat: &Material, spacing: f64) -> MicroModulus {
    let (c, m) = super::calibration::regular(mat, spacing, mat.area() * spacing);
    let c = match mat.micromodulus {
        Micromodulus::Continuum => {
            2.0 * mat.youngs_modulus / (mat.area() * mat.horizon * mat.horizon)
        }
        Micromodulus::Calibrated => c,
    };
    MicroModulus { c, m }
}

/// Nodes per chunk of the local-bond kernel: small enough that a chunk's forces and positions
/// stay in cache, large enough that few fibre bonds straddle two chunks.
pub const NODE_CHUNK: usize = 1024;

/// Per-bond kernel parameters: the two nodes, the bond's index, r0, k, and the stretch
/// dr = r − r0 at which the bond breaks (s_c ℓ) and at which contact sets in (s_k ℓ).
#[derive(Debug, Clone, Copy)]
pub(crate) struct BondParam {
    i: u32,
    j: u32,
    b: u32,
    r0: f64,
    k: f64,
    dr_crit: f64,
    dr_contact: f64,
}

pub struct Bonds {
    /// The micromodulus and how it was calibrated on these bonds; None when the network
    /// source gives every bond's spring constant (`Topology::spring`, a LAMMPS data file with
    /// `bonds = "file"`), which are then the bonds' exactly.
    micromodulus: Option<MicroModulus>,
    calibration: Option<CalibrationReport>,
    /// What the calibration could not do, and nodes without bonds.
    warnings: Vec<String>,
    /// The floor of the effective length ℓ = max(r0, floor) (nm).
    floor: f64,
    /// Spring constant k (pN/nm).
    k: Vec<f64>,
    /// The fibres' critical strain s_c, None without breakage. A bond's critical stretch
    /// s_c ℓ is found from it (or from its own, a crosslink's) when needed, not kept per bond:
    /// the kernels hold their own copies.
    fibre_strain: Option<f64>,
    contact: Option<ContactLaw>,
    /// Per node, the Silling–Askari share of its bonds ([`Bonds::node_stiffness`]): constant
    /// over a run (broken bonds count too), so found once.
    node_k: Vec<f64>,
    /// The bonds along fibres, as a stencil over the nodes.
    stencil: Stencil,
    /// Local bonds grouped by node chunk: chunk c owns `local[local_off[c]..local_off[c+1]]`.
    local: Vec<BondParam>,
    local_off: Vec<u32>,
    /// Remote bonds, their forces on `i` from `j` at the last evaluation, and the per-node CSR
    /// that gathers them, each entry 2·(remote index) + (1 if the node is the bond's `j`): 4
    /// bytes an entry, where an index and a sign took 16.
    remote: Vec<BondParam>,
    remote_force: Vec<Vector3<f64>>,
    adj_off: Vec<u32>,
    adj: Vec<u32>,
    /// Bonds crossing x = 0 and y = 0 (by reference position), each with its parameters (a
    /// copy, as the kernels keep theirs: read every step) and the sign of its force on the
    /// node on the negative side.
    cross: [Vec<(BondParam, f64)>; 2],
}

/// The energy a bond of stiffness k gives up when it breaks at stretch `dr`, having had
/// stretch `dr_before` one step earlier: velocity Verlet moved the nodes over that step with
/// the force −k dr_before at its start and none at its end, so the kinetic energy gained is
/// the trapezoid −½ k dr_before (dr − dr_before), and the balance closes when the released
/// energy is ½ k dr_before dr. Without a step behind it (a state set by hand), the energy the
/// bond holds, ½ k dr².
#[inline]
fn released_at_break(p: &BondParam, x: &[Vector3<f64>], dr: f64, motion: Option<&Motion>) -> f64 {
    match motion {
        Some(m) => {
            let before = m.before(x, p.j as usize) - m.before(x, p.i as usize);
            0.5 * p.k * (before.norm() - p.r0) * dr
        }
        None => 0.5 * p.k * dr * dr,
    }
}

/// Force on node i of bond p from node j at positions x; with `UPDATE`, a bond past its
/// critical stretch breaks first, booking the energy it releases.
#[inline(always)]
fn bond_force<const BREAK: bool, const CONTACT: bool, const UPDATE: bool>(
    p: &BondParam,
    x: &[Vector3<f64>],
    kappa: f64,
    breaks: Option<&BreakState>,
    motion: Option<&Motion>,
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
            breaks.set_broken(b, released_at_break(p, x, dr, motion));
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
    /// Sum over node p's bonds of the largest tangent stiffness, k (1 + κ) with contact
    /// (the Silling–Askari share; broken bonds are counted too, which only lowers the bound).
    fn node_stiffness(&self, ctx: &Ctx, p: usize) -> f64 {
        let extra = self.contact.map_or(0.0, |c| c.stiffness);
        ctx.topo
            .incident(p)
            .map(|b| self.k[b] * (1.0 + extra))
            .sum::<f64>()
    }

    /// Builds the bond effect on the shared bond table, with the scene's breakage and contact.
    pub fn new(setup: &Setup) -> Self {
        let ctx = &setup.ctx;
        let (topo, mat) = (ctx.topo, setup.material);
        let floor = mat.bond_length_floor;
        let contact = setup.sections.contact.as_ref().map(ContactLaw::from);
        let (k, mm, calibration, warnings) = match &topo.spring {
            // The source's own spring constants (a data file's bonds): kept exactly, nothing
            // calibrated.
            Some(k) => (
                k.clone(),
                None,
                None,
                super::calibration::unbonded_nodes(ctx.net, topo),
            ),
            None => {
                let cal = calibrate(ctx.net, topo, ctx.volume, mat);
                let mm = MicroModulus {
                    c: cal.report.c_pN_per_nm6,
                    m: cal.report.m,
                };
                let k: Vec<f64> = (0..topo.len())
                    .map(|b| {
                        let (i, j) = topo.pairs[b];
                        cal.c[b]
                            * mat.influence.at(topo.r0[b], mat.horizon)
                            * ctx.volume[i as usize]
                            * ctx.volume[j as usize]
                            / effective_length(topo.r0[b], floor)
                    })
                    .collect();
                (k, Some(mm), Some(cal.report), cal.warnings)
            }
        };
        let mut bonds = Bonds {
            micromodulus: mm,
            calibration,
            warnings,
            floor,
            k,
            fibre_strain: ctx.breaks.map(|state| state.fibre_strain()),
            contact,
            node_k: Vec::new(),
            stencil: Stencil::default(),
            local: Vec::new(),
            local_off: Vec::new(),
            remote: Vec::new(),
            remote_force: Vec::new(),
            adj_off: Vec::new(),
            adj: Vec::new(),
            cross: [Vec::new(), Vec::new()],
        };
        bonds.lay_out(ctx);
        bonds.node_k = (0..ctx.net.nodes())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .map(|p| bonds.node_stiffness(ctx, p))
            .collect();
        bonds
    }

    /// Bond b's kernel parameters, from the bond table and this effect's per-bond numbers
    /// (built when needed, not kept: the kernels hold their own copies).
    #[inline]
    fn param(&self, topo: &Topology, b: usize) -> BondParam {
        BondParam {
            i: topo.pairs[b].0,
            j: topo.pairs[b].1,
            b: b as u32,
            r0: topo.r0[b],
            k: self.k[b],
            dr_crit: self.critical_stretch(topo, b),
            dr_contact: self.contact_onset(topo, b),
        }
    }

    /// Splits the bonds into chunk-local and remote ones and builds the gather and cut lists.
    fn lay_out(&mut self, ctx: &Ctx) {
        let nodes = ctx.net.nodes();
        let topo = ctx.topo;
        let params = (0..self.len()).map(|b| self.param(topo, b));
        let strains = Strains {
            crit: self.fibre_strain.unwrap_or(f64::INFINITY),
            contact: self.contact.map_or(f64::NEG_INFINITY, |c| c.strain),
            floor: self.floor,
        };
        let is_fibre = |b| topo.kind[b] == BondKind::Fibre;
        let (stencil, rest) = Stencil::split(params, nodes, strains, is_fibre);
        self.stencil = stencil;
        let chunk_of = |i: u32| i as usize / NODE_CHUNK;
        let (mut local, remote): (Vec<BondParam>, Vec<BondParam>) =
            rest.iter().partition(|p| chunk_of(p.i) == chunk_of(p.j));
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
        let (adj_off, adj) = csr(
            nodes,
            remote
                .iter()
                .enumerate()
                .flat_map(|(r, p)| [(p.i, 2 * r as u32), (p.j, 2 * r as u32 + 1)]),
        );
        self.adj = adj;
        self.adj_off = adj_off;
        self.cross = [0, 1].map(|k| {
            crossing(topo, &ctx.net.x0, k)
                .into_iter()
                .map(|(b, s)| (self.param(topo, b as usize), s))
                .collect()
        });
        self.remote_force = vec![Vector3::zeros(); remote.len()];
        self.local = local;
        self.local_off = local_off;
        self.remote = remote;
    }

    pub fn len(&self) -> usize {
        self.k.len()
    }

    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }

    /// The contact branch, when the scene has one.
    pub fn contact(&self) -> Option<ContactLaw> {
        self.contact
    }

    /// The micromodulus of these bonds (before per-cut factors); None when their spring
    /// constants are the network source's (`bonds = "file"`).
    pub fn micromodulus(&self) -> Option<MicroModulus> {
        self.micromodulus
    }

    /// How the micromodulus was calibrated on these bonds; None when their spring constants
    /// are the network source's (`bonds = "file"`).
    pub fn calibration(&self) -> Option<&CalibrationReport> {
        self.calibration.as_ref()
    }

    /// Bonds whose nodes lie in one node chunk (evaluated without a force array).
    pub fn local_count(&self) -> usize {
        self.local.len()
    }

    /// Spring constant of bond b (pN/nm).
    pub fn stiffness(&self, b: usize) -> f64 {
        self.k[b]
    }

    /// Effective length ℓ = max(|ξ|, floor) of bond b of `topo` (nm).
    pub fn effective_length(&self, topo: &Topology, b: usize) -> f64 {
        effective_length(topo.r0[b], self.floor)
    }

    /// Stretch r − r0 past which bond b of `topo` breaks (s_c ℓ, with a crosslink's own
    /// s_c); infinite without breakage.
    pub fn critical_stretch(&self, topo: &Topology, b: usize) -> f64 {
        self.fibre_strain.map_or(f64::INFINITY, |sc| {
            topo.crit(b).unwrap_or(sc) * self.effective_length(topo, b)
        })
    }

    /// Stretch r − r0 of bond b of `topo` below which contact acts (s_k ℓ); −∞ without
    /// contact.
    fn contact_onset(&self, topo: &Topology, b: usize) -> f64 {
        self.contact.map_or(f64::NEG_INFINITY, |c| {
            c.strain * self.effective_length(topo, b)
        })
    }

    /// Force on `pairs[b].0` from `pairs[b].1` of `topo` at positions x, without breaking
    /// anything (the break state of the last evaluation applies).
    pub fn force(
        &self,
        b: usize,
        x: &[Vector3<f64>],
        topo: &Topology,
        breaks: Option<&BreakState>,
    ) -> Vector3<f64> {
        self.param_force(&self.param(topo, b), x, breaks)
    }

    /// Force on `p.i` from `p.j` at positions x for the bond with parameters `p`, without
    /// breaking anything.
    fn param_force(
        &self,
        p: &BondParam,
        x: &[Vector3<f64>],
        breaks: Option<&BreakState>,
    ) -> Vector3<f64> {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        match (breaks.is_some(), self.contact.is_some()) {
            (false, false) => bond_force::<false, false, false>(p, x, kappa, breaks, None),
            (false, true) => bond_force::<false, true, false>(p, x, kappa, breaks, None),
            (true, false) => bond_force::<true, false, false>(p, x, kappa, breaks, None),
            (true, true) => bond_force::<true, true, false>(p, x, kappa, breaks, None),
        }
    }

    fn kernel<const BREAK: bool, const CONTACT: bool>(
        &mut self,
        x: &[Vector3<f64>],
        topo: &Topology,
        breaks: Option<&BreakState>,
        motion: Option<&Motion>,
        forces: &mut [Vector3<f64>],
    ) {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        let fresh = self.stencil.add_forces::<BREAK, CONTACT>(x, kappa, forces);
        if let Some(state) = breaks {
            for f in &fresh {
                let p = &self.param(topo, f.bond as usize);
                state.set_broken(f.bond as usize, released_at_break(p, x, f.dr, motion));
                self.stencil.mark(f);
            }
        }
        let (local, local_off) = (&self.local, &self.local_off);
        forces
            .par_chunks_mut(NODE_CHUNK)
            .enumerate()
            .for_each(|(c, fc)| {
                let base = c * NODE_CHUNK;
                for p in &local[local_off[c] as usize..local_off[c + 1] as usize] {
                    let f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, breaks, motion);
                    fc[p.i as usize - base] += f;
                    fc[p.j as usize - base] -= f;
                }
            });
        let remote = &self.remote;
        self.remote_force
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(remote.par_iter())
            .for_each(|(f, p)| {
                *f = bond_force::<BREAK, CONTACT, true>(p, x, kappa, breaks, motion)
            });
        let (adj_off, adj, rf) = (&self.adj_off, &self.adj, &self.remote_force);
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(n, fp)| {
                for &e in &adj[adj_off[n] as usize..adj_off[n + 1] as usize] {
                    // Plus on i's side, minus on j's (exactly the negation).
                    let sign = if e & 1 == 0 { 1.0 } else { -1.0 };
                    *fp += rf[(e >> 1) as usize] * sign;
                }
            });
    }
}

/// Effective length ℓ = max(|ξ|, floor) of a bond of reference length `r0` (nm).
#[inline]
fn effective_length(r0: f64, floor: f64) -> f64 {
    r0.max(floor)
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
        let (breaks, motion) = (ctx.breaks, ctx.motion.as_ref());
        match (breaks.is_some(), self.contact.is_some()) {
            (false, false) => self.kernel::<false, false>(x, ctx.topo, breaks, motion, forces),
            (false, true) => self.kernel::<false, true>(x, ctx.topo, breaks, motion, forces),
            (true, false) => self.kernel::<true, false>(x, ctx.topo, breaks, motion, forces),
            (true, true) => self.kernel::<true, true>(x, ctx.topo, breaks, motion, forces),
        }
        if let Some(state) = breaks {
            state.sort_fresh();
        }
    }

    /// Sum over node p's bonds of the largest tangent stiffness, k (1 + κ) with contact.
    fn add_stiffness(&self, _x: &[Vector3<f64>], _ctx: &Ctx, k: &mut [f64]) {
        k.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, kp)| *kp += self.node_k[p]);
    }

    fn add_stiffness_at(&self, _x: &[Vector3<f64>], _ctx: &Ctx, nodes: &[u32], k: &mut [f64]) {
        k.par_iter_mut()
            .zip(nodes.par_iter())
            .with_min_len(super::MIN_LEN_NODES_AT)
            .for_each(|(kp, &p)| *kp += self.node_k[p as usize]);
    }

    /// Per bond at p: axial stiffness k (intact) plus κk in the contact branch; transverse
    /// stiffness k·mag/r, the force over the length (positive when stretched).
    fn add_stiffness_product(
        &self,
        x: &[Vector3<f64>],
        ctx: &Ctx,
        v: &[Vector3<f64>],
        out: &mut [Vector3<f64>],
    ) -> bool {
        let kappa = self.contact.map_or(0.0, |c| c.stiffness);
        out.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, o)| {
                for b in ctx.topo.incident(p) {
                    let (i, j) = ctx.topo.pairs[b];
                    let q = if i as usize == p { j } else { i } as usize;
                    let d = x[q] - x[p];
                    let r = d.norm();
                    let dr = r - ctx.topo.r0[b];
                    let alive = if ctx.breaks.is_some_and(|s| s.is_broken(b)) {
                        0.0
                    } else {
                        1.0
                    };
                    let (mut axial, mut mag) = (alive, alive * dr);
                    // Without contact the onset is −∞: never below it.
                    let onset = self.contact_onset(ctx.topo, b);
                    if dr < onset {
                        axial += kappa;
                        mag += kappa * (dr - onset);
                    }
                    let transverse = if r > 0.0 { mag / r } else { 0.0 };
                    *o += super::pair_stiffness_product(d, axial, transverse, v[p] - v[q])
                        * self.k[b];
                }
            });
        true
    }

    /// Elastic (and contact) energy of all bonds (zJ).
    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64 {
        super::det_sum(self.len(), |b| {
            let (i, j) = ctx.topo.pairs[b];
            let dr = (x[j as usize] - x[i as usize]).norm() - ctx.topo.r0[b];
            let broken = ctx.breaks.is_some_and(|state| state.is_broken(b));
            let mut e = if broken { 0.0 } else { 0.5 * dr * dr };
            if let Some(c) = &self.contact {
                e += c.energy(dr, self.effective_length(ctx.topo, b));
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
            .fold(Vector3::zeros(), |acc, (p, s)| {
                acc + self.param_force(p, x, ctx.breaks) * *s
            })
    }

    /// The calibration (`micromodulus`), or, for the source's own spring constants, where
    /// they came from and their range (`bond_springs`).
    fn report(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        match &self.calibration {
            Some(cal) => {
                m.insert(
                    "micromodulus".into(),
                    serde_json::to_value(cal).expect("serialises"),
                );
            }
            None => {
                let mut springs = serde_json::Map::new();
                springs.insert("source".into(), "file".into());
                if !self.k.is_empty() {
                    let lo = self.k.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = self.k.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    springs.insert("k_min_pN_per_nm".into(), lo.into());
                    springs.insert("k_max_pN_per_nm".into(), hi.into());
                }
                m.insert("bond_springs".into(), springs.into());
            }
        }
        m
    }

    /// The calibration's warnings (nodes without bonds), and, with breakage, nodes whose net force at the start
    /// exceeds what breaks their weakest intact bond (`k s_c ℓ`): those bonds break before any
    /// load reaches them.
    fn preflight(&self, _x: &[Vector3<f64>], f: &[Vector3<f64>], ctx: &Ctx) -> Preflight {
        let mut out = Preflight {
            warnings: self.warnings.clone(),
            ..Default::default()
        };
        let Some(state) = ctx.breaks else {
            return out;
        };
        let mut over = 0usize;
        let mut worst: Option<(f64, usize, f64)> = None;
        for (p, fp) in f.iter().enumerate() {
            let weakest = ctx
                .topo
                .incident(p)
                .filter(|&b| !state.is_broken(b))
                .map(|b| self.k[b] * self.critical_stretch(ctx.topo, b))
                .fold(f64::INFINITY, f64::min);
            let ratio = fp.norm() / weakest;
            if ratio > 1.0 {
                over += 1;
            }
            if weakest.is_finite() && worst.is_none_or(|(r, _, _)| ratio > r) {
                worst = Some((ratio, p, weakest));
            }
        }
        if let Some((ratio, p, weakest)) = worst {
            out.values
                .insert("largest_force_over_break_force".into(), ratio.into());
            if over > 0 {
                out.warnings.push(format!(
                    "{over} node{} start{} with a net force above the force that breaks {} weakest \
                     bond (node {p}, fibre {}: {:.4} pN against {weakest:.4} pN): bonds break before \
                     any load reaches them, the start is far from equilibrium",
                    if over == 1 { "" } else { "s" },
                    if over == 1 { "s" } else { "" },
                    if over == 1 { "its" } else { "their" },
                    ctx.net.fibre[p],
                    f[p].norm()
                ));
            }
        }
        out
    }

    fn stiffness_hint(&self) -> &'static str {
        "(nearly) infinitely stiff through a bond of (nearly) zero length: raise `material.bond_length_floor`"
    }

    /// The break state is the model's (restored before the effects); the stencil's copy of
    /// it follows.
    fn restore(&mut self, _state: &EffectState, _x: &[Vector3<f64>], ctx: &Ctx) -> Result<()> {
        if let Some(state) = ctx.breaks {
            self.stencil.sync(|b| state.is_broken(b));
        }
        Ok(())
    }

    fn blames(&self, x: &[Vector3<f64>], ctx: &Ctx, p: usize) -> bool {
        ctx.topo.incident(p).any(|b| {
            !self
                .force(b, x, ctx.topo, ctx.breaks)
                .iter()
                .all(|c| c.is_finite())
        })
    }

    fn lammps(&self, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart> {
        super::interchange::bonds::lammps_part(self, ctx, settings)
    }
}
