//! van der Waals attraction between nodes of different fibres (`[effects.vdw]`, paper §3.2):
//! pair energy `w(r) V_p V_q` with the LJ law of [`super::lj`], never along one fibre, never
//! damaged.
//!
//! Pairs come from a Verlet list: all pairs of different fibres within cutoff + skin, found
//! with the kd-tree and rebuilt once any two nodes together may have moved more than the skin
//! since the last build, so no pair inside the cut-off is ever missed. The list is a full list
//! (each pair under both nodes) so every node sums its own force in a fixed order: no atomics,
//! the same bits for any thread count. Pairs joined by a crosslink bond are handled by the
//! scene's rule (`bonded_pairs`); with `exclude_while_bonded` and breakage on they stay in the
//! list tagged with their bond and act once it breaks, and the LJ energy the pair takes on
//! at that moment is booked as (negative) released energy.

use super::breakage::BreakState;
use super::interchange::{LammpsPart, LammpsSettings};
use super::lj::LjLaw;
use super::{Ctx, Effect, EffectSection, EffectState, Sections, Setup, MIN_LEN};
use crate::error::{Checker, Result};
use crate::network::topology::{BondKind, Topology};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Name of vdW's cut-force part (`force_x_vdw_pN`).
pub const NAME: &str = "vdw";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BondedPairs {
    /// No LJ between nodes joined by a crosslink bond while the bond holds; LJ acts once it
    /// breaks (what LAMMPS `special_bonds lj 0` with `fix bond/break` does).
    ExcludeWhileBonded,
    /// As `exclude_while_bonded`, but after the bond breaks LJ stays off until the pair has
    /// first separated to the LJ zero-force distance: a pair the generator left overlapping
    /// gets no kick from the repulsive core when its crosslink breaks; from then on LJ acts.
    ExcludeUntilSeparated,
    /// No LJ between nodes that were ever joined by a crosslink bond.
    ExcludeAlways,
    /// LJ between every pair of nodes of different fibres, bonded or not (the paper's words).
    Include,
}

/// `[effects.vdw]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VdwSection {
    /// Repulsive coefficient α (zJ/nm⁶ before `strength`).
    #[serde(default = "d_one")]
    pub alpha: f64,
    /// Attractive coefficient β (zJ/nm⁶ before `strength`).
    #[serde(default = "d_one")]
    pub beta: f64,
    /// Length a (nm).
    #[serde(default = "d_lj_a")]
    pub a: f64,
    /// Multiplier of α and β together (keeps the zero-force distance).
    #[serde(default = "d_one")]
    pub strength: f64,
    /// Cut-off radius (nm).
    #[serde(default = "d_cutoff")]
    pub cutoff: f64,
    /// Verlet skin (nm): the list holds pairs within cutoff+skin, rebuilt when a node has
    /// moved more than skin/2.
    #[serde(default = "d_skin")]
    pub skin: f64,
    /// Below this distance (nm) the LJ force is held at its value there (0 = raw LJ).
    #[serde(default = "d_core")]
    pub core_radius: f64,
    /// Shift the energy to zero at the cut-off (forces are unchanged; without the shift a
    /// pair crossing the cut-off changes the energy by w(cutoff) V², which no force did).
    #[serde(default = "d_true")]
    pub shift: bool,
    #[serde(default = "d_bonded_pairs")]
    pub bonded_pairs: BondedPairs,
    /// LAMMPS's own terms instead of α, β, a: pair energy `4 ε ((σ/r)¹² − (σ/r)⁶)` per node
    /// pair (zJ), whatever the node volumes (`strength` still multiplies it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    /// σ (nm) of the LAMMPS form; given together with `epsilon`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
}

fn d_one() -> f64 {
    1.0
}
fn d_lj_a() -> f64 {
    1.1
}
fn d_cutoff() -> f64 {
    3.0
}
fn d_skin() -> f64 {
    1.0
}
fn d_core() -> f64 {
    1.0
}
fn d_true() -> bool {
    true
}
fn d_bonded_pairs() -> BondedPairs {
    BondedPairs::ExcludeUntilSeparated
}

impl Default for VdwSection {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl VdwSection {
    /// The pair law of this section per unit volume squared, for nodes of volume `volume`
    /// (which only matters when the law is given as ε, σ per pair: α = β = 4ε/V², a = σ).
    pub fn law(&self, volume: f64) -> LjLaw {
        let (alpha, beta, a) = match (self.epsilon, self.sigma) {
            (Some(eps), Some(sigma)) => {
                let per_v2 = 4.0 * eps / (volume * volume);
                (per_v2, per_v2, sigma)
            }
            _ => (self.alpha, self.beta, self.a),
        };
        LjLaw::new(
            alpha,
            beta,
            a,
            self.strength,
            self.cutoff,
            self.core_radius,
            self.shift,
        )
    }

    /// The zero-force distance of the section's law (nm).
    fn zero_force_distance(&self) -> f64 {
        match self.sigma {
            Some(sigma) if self.epsilon.is_some() => sigma * 2f64.powf(1.0 / 6.0),
            _ => self.a * (self.alpha / self.beta).powf(1.0 / 6.0) * 2f64.powf(1.0 / 6.0),
        }
    }

    /// ε, σ given: both, positive, and not together with α, β, a.
    fn validate_lammps_terms(&self, c: &Checker) -> Result<()> {
        match (self.epsilon, self.sigma) {
            (None, None) => return Ok(()),
            (Some(eps), Some(sigma)) => {
                c.positive("effects.vdw.epsilon", eps)?;
                c.positive("effects.vdw.sigma", sigma)?;
            }
            (Some(_), None) => {
                return Err(c.fail("effects.vdw.sigma", "absent", "given together with epsilon"))
            }
            (None, Some(_)) => {
                return Err(c.fail("effects.vdw.epsilon", "absent", "given together with sigma"))
            }
        }
        let d = VdwSection::default();
        if (self.alpha, self.beta, self.a) != (d.alpha, d.beta, d.a) {
            return Err(c.fail(
                "effects.vdw.epsilon",
                "given with alpha, beta or a",
                "either alpha, beta, a (per unit volume squared) or epsilon, sigma (per pair), not both",
            ));
        }
        Ok(())
    }
}

impl EffectSection for VdwSection {
    fn validate(&self, c: &Checker, _all: &Sections) -> Result<()> {
        c.positive("effects.vdw.alpha", self.alpha)?;
        c.positive("effects.vdw.beta", self.beta)?;
        c.positive("effects.vdw.a", self.a)?;
        c.positive("effects.vdw.strength", self.strength)?;
        c.positive("effects.vdw.cutoff", self.cutoff)?;
        c.non_negative("effects.vdw.skin", self.skin)?;
        self.validate_lammps_terms(c)?;
        let r0 = self.zero_force_distance();
        if !(self.core_radius.is_finite() && self.core_radius >= 0.0 && self.core_radius < r0) {
            return Err(c.fail(
                "effects.vdw.core_radius",
                self.core_radius,
                &format!("in [0, {r0:.6}) nm (below the LJ zero-force distance)"),
            ));
        }
        if self.cutoff <= r0 {
            return Err(c.fail(
                "effects.vdw.cutoff",
                self.cutoff,
                &format!("above the LJ zero-force distance {r0:.6} nm"),
            ));
        }
        Ok(())
    }

    /// `fix bond/break` turns LJ on for a crosslinked pair as soon as its bond breaks.
    fn make_lammps_compatible(&mut self) -> Option<String> {
        (self.bonded_pairs == BondedPairs::ExcludeUntilSeparated).then(|| {
            self.bonded_pairs = BondedPairs::ExcludeWhileBonded;
            "effects.vdw.bonded_pairs = \"exclude_until_separated\" became \"exclude_while_bonded\": \
             fix bond/break turns LJ on for a pair as soon as its bond breaks; the export and its \
             scene.toml do that"
                .into()
        })
    }

    fn build(&self, setup: &Setup) -> Result<Option<Box<dyn Effect>>> {
        let ctx = &setup.ctx;
        let volume = ctx
            .volume
            .first()
            .copied()
            .unwrap_or(setup.material.area() * ctx.net.spacing);
        let mut v = Vdw::new(self.law(volume), self.skin, self.bonded_pairs, &ctx.net.x0);
        v.section = self.clone();
        if self.bonded_pairs == BondedPairs::ExcludeUntilSeparated {
            v.separated = vec![false; ctx.topo.len()];
        }
        let v0 = ctx.volume.first().copied().unwrap_or(0.0);
        if ctx.volume.iter().all(|&v| v == v0) {
            v.vv = Some(v0 * v0);
        }
        // The dimensionless strength: adhesion energy per length of two straight touching
        // fibres over the fracture energy per length ½ E A s_c².
        let mat = setup.material;
        let sc = setup
            .sections
            .breakage
            .as_ref()
            .map_or(super::breakage::Breakage::default().critical_strain, |b| {
                b.critical_strain
            });
        let area = mat.area();
        let adhesion = adhesion_per_length(&v.law, area * ctx.net.spacing, ctx.net.spacing);
        let fracture = 0.5 * mat.youngs_modulus * area * sc * sc;
        v.numbers = Some((adhesion, fracture));
        Ok(Some(Box::new(v)))
    }
}

/// No bond tags this pair.
const UNTAGGED: u32 = u32::MAX;

/// Each node's crosslink bonds (partner, bond), CSR: the pairs the bonded-pair rule applies
/// to, found without scanning every bond of a node.
#[derive(Debug, Clone, Default)]
struct Crosslinked {
    off: Vec<u32>,
    list: Vec<(u32, u32)>,
}

impl Crosslinked {
    fn of(topo: &Topology, nodes: usize) -> Self {
        let mut off = vec![0u32; nodes + 1];
        let mut list = Vec::new();
        for p in 0..nodes.min(topo.nodes()) {
            for b in topo.incident(p) {
                if topo.kind[b] == BondKind::Crosslink {
                    let (i, j) = topo.pairs[b];
                    let q = if i as usize == p { j } else { i };
                    list.push((q, b as u32));
                }
            }
            off[p + 1] = list.len() as u32;
        }
        for p in topo.nodes()..nodes {
            off[p + 1] = list.len() as u32;
        }
        Crosslinked { off, list }
    }

    /// The crosslink bond joining i and j, if any.
    #[inline]
    fn bond(&self, i: usize, j: u32) -> Option<u32> {
        self.list[self.off[i] as usize..self.off[i + 1] as usize]
            .iter()
            .find(|e| e.0 == j)
            .map(|e| e.1)
    }
}

pub struct Vdw {
    pub law: LjLaw,
    pub skin: f64,
    pub rule: BondedPairs,
    /// The scene section (for the LAMMPS coefficients, written from the scene's numbers).
    section: VdwSection,
    /// Side of each node of the cut planes x = 0 and y = 0 (by reference position).
    side: Vec<[bool; 2]>,
    /// The list, CSR: the pairs that always act (`off`, `nbr`), and those tagged with the
    /// crosslink bond that decides whether they act (`toff`, `tnbr`, `ttag`). Kept apart so
    /// that the kernel's main loop has no branch.
    off: Vec<u32>,
    nbr: Vec<u32>,
    toff: Vec<u32>,
    tnbr: Vec<u32>,
    ttag: Vec<u32>,
    x_build: Vec<Vector3<f64>>,
    /// V_p V_q when every node has the same volume (the kernel then reads no volumes).
    vv: Option<f64>,
    crosslinked: Crosslinked,
    /// With `exclude_until_separated`: per bond, whether its broken pair has separated (LJ
    /// on), and the broken crosslinks still waiting to.
    separated: Vec<bool>,
    pending: Vec<u32>,
    /// Pairs (i on the negative side, j on the positive side, tag) across x = 0 and y = 0.
    cross: [Vec<(u32, u32, u32)>; 2],
    pub rebuilds: u64,
    /// LJ energy crosslinked pairs took on when their bonds broke, negated (zJ).
    switched_on: f64,
    /// Adhesion and fracture energy per length (zJ/nm) for the report.
    numbers: Option<(f64, f64)>,
}

impl Vdw {
    /// A vdW effect with an empty list over nodes at reference positions `x0`.
    pub fn new(law: LjLaw, skin: f64, rule: BondedPairs, x0: &[Vector3<f64>]) -> Self {
        Vdw {
            law,
            skin,
            rule,
            section: VdwSection::default(),
            side: x0.iter().map(|p| [p.x < 0.0, p.y < 0.0]).collect(),
            off: Vec::new(),
            nbr: Vec::new(),
            toff: Vec::new(),
            tnbr: Vec::new(),
            ttag: Vec::new(),
            x_build: Vec::new(),
            vv: None,
            crosslinked: Crosslinked::default(),
            separated: Vec::new(),
            pending: Vec::new(),
            cross: [Vec::new(), Vec::new()],
            rebuilds: 0,
            switched_on: 0.0,
            numbers: None,
        }
    }

    /// The scene section this effect was built from.
    pub fn section(&self) -> &VdwSection {
        &self.section
    }

    /// With `exclude_until_separated`: whether crosslink bond `b` has broken and its pair has
    /// separated since, so that LJ acts between its nodes (false under any other rule).
    pub fn separated(&self, b: usize) -> bool {
        self.separated.get(b).copied().unwrap_or(false)
    }

    /// Number of (ordered) pairs in the list.
    pub fn list_len(&self) -> usize {
        self.nbr.len() + self.tnbr.len()
    }

    /// Node i's listed partners j with their tags (untagged first).
    fn row(&self, i: usize) -> impl Iterator<Item = (usize, u32)> + '_ {
        let plain = self.nbr[self.off[i] as usize..self.off[i + 1] as usize]
            .iter()
            .map(|&j| (j as usize, UNTAGGED));
        let tagged = (self.toff[i] as usize..self.toff[i + 1] as usize)
            .map(|e| (self.tnbr[e] as usize, self.ttag[e]));
        plain.chain(tagged)
    }

    /// The neighbour list as unordered pairs i < j, sorted (for tests and export).
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = (0..self.off.len().saturating_sub(1))
            .flat_map(|i| {
                self.row(i)
                    .filter(move |&(j, _)| j > i)
                    .map(move |(j, _)| (i as u32, j as u32))
            })
            .collect();
        out.sort_unstable();
        out
    }

    /// Whether the list may have become stale since it was built at `x_build`: a pair can
    /// only have closed in from beyond cutoff + skin to within the cut-off if its two nodes
    /// together moved more than `skin`, so the list is exact as long as the two largest
    /// displacements since the build sum to at most `skin`.
    fn stale(&self, x: &[Vector3<f64>]) -> bool {
        if self.x_build.is_empty() {
            return true;
        }
        let (d1, d2) = x
            .par_chunks(4096)
            .zip(self.x_build.par_chunks(4096))
            .map(|(a, b)| {
                let (mut d1, mut d2) = (0.0f64, 0.0f64);
                for (p, q) in a.iter().zip(b) {
                    let d = (p - q).norm_squared();
                    if d > d2 {
                        if d > d1 {
                            d2 = d1;
                            d1 = d;
                        } else {
                            d2 = d;
                        }
                    }
                }
                (d1, d2)
            })
            .reduce(|| (0.0, 0.0), top_two);
        d1.sqrt() + d2.sqrt() > self.skin
    }

    /// Rebuilds the list at `x`: every pair of nodes of different fibres within
    /// cutoff + skin, with the scene's rule for crosslinked pairs.
    pub fn rebuild(&mut self, x: &[Vector3<f64>], fibre: &[u32], topo: &Topology, tags: bool) {
        let reach = self.law.cutoff + self.skin;
        if self.crosslinked.off.len() != x.len() + 1 {
            self.crosslinked = Crosslinked::of(topo, x.len());
        }
        let (xl, rule) = (&self.crosslinked, self.rule);
        let rows = crate::neighbours::cells::pairs_within(x, fibre, reach, |i, j| {
            keep(xl, rule, tags, i, j)
        });
        self.split(rows);
        self.x_build.clear();
        self.x_build.extend_from_slice(x);
        self.finish_build();
    }

    /// The pairs across the cut planes, and the count, after a build.
    fn finish_build(&mut self) {
        let cross = [0, 1].map(|plane| {
            let mut c = Vec::new();
            for i in (0..self.side.len()).filter(|&i| self.side[i][plane]) {
                for (j, tag) in self.row(i) {
                    if !self.side[j][plane] {
                        c.push((i as u32, j as u32, tag));
                    }
                }
            }
            c
        });
        self.cross = cross;
        self.rebuilds += 1;
    }

    /// Whether a listed pair with this tag acts.
    /// Stores a freshly built list, the tagged entries apart.
    fn split(&mut self, rows: crate::neighbours::cells::Rows) {
        let n = rows.off.len().saturating_sub(1);
        for v in [
            &mut self.off,
            &mut self.nbr,
            &mut self.toff,
            &mut self.tnbr,
            &mut self.ttag,
        ] {
            v.clear();
        }
        self.off.push(0);
        self.toff.push(0);
        for i in 0..n {
            for e in rows.off[i] as usize..rows.off[i + 1] as usize {
                if rows.tag[e] == UNTAGGED {
                    self.nbr.push(rows.nbr[e]);
                } else {
                    self.tnbr.push(rows.nbr[e]);
                    self.ttag.push(rows.tag[e]);
                }
            }
            self.off.push(self.nbr.len() as u32);
            self.toff.push(self.tnbr.len() as u32);
        }
    }

    #[inline(always)]
    fn active(&self, tag: u32, broken: Option<&BreakState>) -> bool {
        tag == UNTAGGED
            || match self.rule {
                BondedPairs::ExcludeUntilSeparated => self.separated[tag as usize],
                _ => broken.is_some_and(|state| state.is_broken(tag as usize)),
            }
    }

    /// LJ energy of the pair of bond b over the step in which its force switched on: at the
    /// step's midpoint (see `Motion::midway`), else where it is.
    fn pair_energy_over_step(&self, x: &[Vector3<f64>], ctx: &Ctx, b: u32) -> f64 {
        let (i, j) = ctx.topo.pairs[b as usize];
        let (i, j) = (i as usize, j as usize);
        let r = match &ctx.motion {
            Some(m) => (m.midway(x, j) - m.midway(x, i)).norm(),
            None => (x[j] - x[i]).norm(),
        };
        self.law.energy(r) * ctx.volume[i] * ctx.volume[j]
    }

    /// Switches LJ on for the broken crosslinks whose pairs have reached the zero-force
    /// distance (where the force is zero: no kick), booking the energy they bring.
    fn switch_separated(&mut self, x: &[Vector3<f64>], ctx: &Ctx) {
        let r0 = self.law.zero_force_distance();
        let mut k = 0;
        while k < self.pending.len() {
            let b = self.pending[k];
            let (i, j) = ctx.topo.pairs[b as usize];
            let (i, j) = (i as usize, j as usize);
            let r = (x[j] - x[i]).norm();
            if r >= r0 {
                self.separated[b as usize] = true;
                self.switched_on -= self.law.energy(r) * ctx.volume[i] * ctx.volume[j];
                self.pending.swap_remove(k);
            } else {
                k += 1;
            }
        }
    }

    /// Force on i from j (pN).
    #[inline(always)]
    fn pair_force(&self, x: &[Vector3<f64>], volume: &[f64], i: usize, j: usize) -> Vector3<f64> {
        let d = x[j] - x[i];
        let r2 = d.norm_squared();
        if r2 == 0.0 {
            // Coincident nodes: no direction to push along.
            return Vector3::zeros();
        }
        d * (self.law.de_dr_over_r(r2) * volume[i] * volume[j])
    }

    /// Every node sums its own pairs (a full list): no scatter, the same bits for any number
    /// of threads. The pairs that always act come first, in a loop without branches when
    /// every node has the same volume.
    fn add_forces_impl(&self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]) {
        let law = &self.law;
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(i, fi)| {
                let xi = x[i];
                let plain = &self.nbr[self.off[i] as usize..self.off[i + 1] as usize];
                let mut acc = Vector3::zeros();
                match self.vv {
                    Some(vv) => {
                        let mut s = Vector3::zeros();
                        for &j in plain {
                            let d = x[j as usize] - xi;
                            let r2 = d.norm_squared();
                            // Coincident nodes push nowhere (as in `pair_force`).
                            let g = if r2 > 0.0 { law.de_dr_over_r(r2) } else { 0.0 };
                            s += d * g;
                        }
                        acc += s * vv;
                    }
                    None => {
                        for &j in plain {
                            acc += self.pair_force(x, ctx.volume, i, j as usize);
                        }
                    }
                }
                for e in self.toff[i] as usize..self.toff[i + 1] as usize {
                    if self.active(self.ttag[e], ctx.breaks) {
                        acc += self.pair_force(x, ctx.volume, i, self.tnbr[e] as usize);
                    }
                }
                *fi += acc;
            });
    }
}

impl Effect for Vdw {
    fn name(&self) -> &'static str {
        NAME
    }

    fn energy_column(&self) -> &'static str {
        "vdw_zJ"
    }

    fn update(&mut self, x: &[Vector3<f64>], ctx: &Ctx) -> bool {
        if !self.stale(x) {
            return false;
        }
        self.rebuild(x, &ctx.net.fibre, ctx.topo, ctx.breaks.is_some());
        true
    }

    fn rebuild_now(&mut self, x: &[Vector3<f64>], ctx: &Ctx) -> bool {
        self.rebuild(x, &ctx.net.fibre, ctx.topo, ctx.breaks.is_some());
        true
    }

    fn add_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]) {
        self.add_forces_impl(x, ctx, forces)
    }

    /// A crosslink that broke hands its node pair to the LJ law: at once under
    /// `exclude_while_bonded` (the pair's LJ energy appears at that moment, large and positive
    /// if the nodes sit in the capped core), or once the pair has separated to the zero-force
    /// distance under `exclude_until_separated`. Either way the energy the pair brings is
    /// booked against the energy the break released.
    fn after_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx) {
        let Some(state) = ctx.breaks else { return };
        match self.rule {
            BondedPairs::ExcludeWhileBonded => {
                for b in state.fresh() {
                    if ctx.topo.kind[b as usize] == BondKind::Crosslink {
                        self.switched_on -= self.pair_energy_over_step(x, ctx, b);
                    }
                }
            }
            BondedPairs::ExcludeUntilSeparated => {
                let fresh = state.fresh();
                self.pending.extend(
                    fresh
                        .iter()
                        .filter(|&&b| ctx.topo.kind[b as usize] == BondKind::Crosslink),
                );
                self.switch_separated(x, ctx);
            }
            _ => {}
        }
    }

    /// Per-node sum of positive pair curvatures at positions x (pN/nm).
    fn add_stiffness(&self, x: &[Vector3<f64>], ctx: &Ctx, k: &mut [f64]) {
        k.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(i, ki)| {
                *ki += self
                    .row(i)
                    .map(|(j, _)| {
                        self.law.curvature((x[j] - x[i]).norm()).max(0.0)
                            * ctx.volume[i]
                            * ctx.volume[j]
                    })
                    .sum::<f64>()
            });
    }

    /// Per pair: axial w''(r), transverse w'(r)/r, each times V_i V_j.
    fn add_stiffness_product(
        &self,
        x: &[Vector3<f64>],
        ctx: &Ctx,
        v: &[Vector3<f64>],
        out: &mut [Vector3<f64>],
    ) -> bool {
        out.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(i, o)| {
                for (j, tag) in self.row(i) {
                    if !self.active(tag, ctx.breaks) {
                        continue;
                    }
                    let d = x[j] - x[i];
                    let r2 = d.norm_squared();
                    let (axial, transverse) = if r2 > 0.0 {
                        (self.law.curvature(r2.sqrt()), self.law.de_dr_over_r(r2))
                    } else {
                        (0.0, 0.0)
                    };
                    *o += super::pair_stiffness_product(d, axial, transverse, v[i] - v[j])
                        * (ctx.volume[i] * ctx.volume[j]);
                }
            });
        true
    }

    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64 {
        0.5 * super::det_sum(x.len(), |i| {
            let mut e = 0.0;
            for (j, tag) in self.row(i) {
                if !self.active(tag, ctx.breaks) {
                    continue;
                }
                e += self.law.energy((x[j] - x[i]).norm()) * ctx.volume[i] * ctx.volume[j];
            }
            e
        })
    }

    fn released(&self, _ctx: &Ctx) -> f64 {
        self.switched_on
    }

    fn cut_force(&self, x: &[Vector3<f64>], ctx: &Ctx, plane: usize) -> Vector3<f64> {
        let mut f = Vector3::zeros();
        for &(i, j, t) in &self.cross[plane] {
            if self.active(t, ctx.breaks) {
                f += self.pair_force(x, ctx.volume, i as usize, j as usize);
            }
        }
        f
    }

    fn counter_columns(&self) -> &'static [&'static str] {
        &["vdw_pairs", "neighbour_rebuilds"]
    }

    fn counters(&self) -> Vec<u64> {
        vec![(self.list_len() / 2) as u64, self.rebuilds]
    }

    fn report(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        if let Some((adh, frac)) = self.numbers {
            m.insert("vdw_adhesion_per_length_zJ_per_nm".into(), adh.into());
            m.insert("fracture_energy_per_length_zJ_per_nm".into(), frac.into());
            m.insert("vdw_strength_number".into(), (adh / frac).into());
        }
        m.insert("vdw_pairs".into(), (self.list_len() / 2).into());
        m
    }

    /// Pairs of nodes of different fibres inside the repulsive range (closer than the
    /// zero-force distance) and inside the capped core, those LJ acts on now and those a
    /// crosslink bond keeps out until it breaks, the closest pair, and a warning when the
    /// vdW energy at the start is positive (repulsion outweighs all adhesion).
    fn preflight(&self, x: &[Vector3<f64>], _f: &[Vector3<f64>], ctx: &Ctx) -> super::Preflight {
        let (r0, core) = (self.law.zero_force_distance(), self.law.r_core);
        let (mut repulsive, mut in_core, mut held_core) = (0u64, 0u64, 0u64);
        let mut closest = f64::INFINITY;
        for i in 0..self.off.len().saturating_sub(1) {
            for (j, tag) in self.row(i) {
                if j < i {
                    continue;
                }
                let r = (x[j] - x[i]).norm();
                if self.active(tag, ctx.breaks) {
                    repulsive += u64::from(r < r0);
                    in_core += u64::from(r < core);
                    closest = closest.min(r);
                } else {
                    held_core += u64::from(r < core);
                }
            }
        }
        let mut out = super::Preflight::default();
        let v = &mut out.values;
        v.insert("vdw_pairs_repulsive".into(), repulsive.into());
        v.insert("vdw_pairs_inside_core".into(), in_core.into());
        v.insert(
            "vdw_pairs_inside_core_held_by_bonds".into(),
            held_core.into(),
        );
        if closest.is_finite() {
            v.insert("vdw_closest_pair_nm".into(), closest.into());
        }
        let energy = self.energy(x, ctx);
        if energy > 0.0 {
            out.warnings.push(format!(
                "the vdW energy at the start is +{energy:.1} zJ: {repulsive} pairs of nodes of \
                 different fibres are closer than the zero-force distance {r0:.4} nm ({in_core} \
                 inside the capped core at {core} nm) and their repulsion outweighs all \
                 adhesion; they push fibres apart from t = 0, the start is far from equilibrium"
            ));
        }
        out
    }

    fn save(&self) -> EffectState {
        EffectState {
            floats: vec![
                (
                    "x_build".into(),
                    self.x_build.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
                ),
                ("switched_on".into(), vec![self.switched_on]),
            ],
            counts: vec![
                ("rebuilds".into(), vec![self.rebuilds]),
                (
                    "separated".into(),
                    self.separated.iter().map(|&s| s as u64).collect(),
                ),
                (
                    "pending".into(),
                    self.pending.iter().map(|&b| b as u64).collect(),
                ),
            ],
        }
    }

    /// The list is a pure function of the build positions, so rebuilding there gives the
    /// same list.
    fn restore(&mut self, state: &EffectState, x: &[Vector3<f64>], ctx: &Ctx) -> Result<()> {
        let bad = || {
            crate::error::Error::Other(
                "the checkpoint's vdW state does not match this scene".into(),
            )
        };
        let xb = state.float("x_build").ok_or_else(bad)?;
        if xb.len() != 3 * x.len() {
            return Err(bad());
        }
        let x_build: Vec<Vector3<f64>> = xb
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        self.rebuild(&x_build, &ctx.net.fibre, ctx.topo, ctx.breaks.is_some());
        self.rebuilds = state
            .count("rebuilds")
            .and_then(|c| c.first().copied())
            .ok_or_else(bad)?;
        self.switched_on = state
            .float("switched_on")
            .and_then(|c| c.first().copied())
            .ok_or_else(bad)?;
        self.separated = state
            .count("separated")
            .ok_or_else(bad)?
            .iter()
            .map(|&s| s != 0)
            .collect();
        self.pending = state
            .count("pending")
            .ok_or_else(bad)?
            .iter()
            .map(|&b| b as u32)
            .collect();
        Ok(())
    }

    fn stiffness_hint(&self) -> &'static str {
        "(nearly) on a node of another fibre under raw LJ: set `effects.vdw.core_radius` > 0 or move the nodes apart"
    }

    fn blames(&self, x: &[Vector3<f64>], ctx: &Ctx, p: usize) -> bool {
        self.row(p).any(|(j, _)| {
            !self
                .pair_force(x, ctx.volume, p, j)
                .iter()
                .all(|c| c.is_finite())
        })
    }

    fn lammps(&self, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart> {
        super::interchange::vdw::lammps_part(self, ctx, settings)
    }
}

/// Adhesion energy per unit length (zJ/nm, positive) of two parallel straight fibres of node
/// spacing Δ at their most favourable distance: the minimum over d of −Σ_k w(√(d² + (kΔ)²)) V²/Δ.
pub fn adhesion_per_length(law: &LjLaw, v: f64, spacing: f64) -> f64 {
    let per_node = |d: f64| -> f64 {
        let kmax = (law.cutoff / spacing).ceil() as i64 + 1;
        (-kmax..=kmax)
            .map(|k| law.energy((d * d + (k as f64 * spacing).powi(2)).sqrt()))
            .sum::<f64>()
            * v
            * v
    };
    let r0 = law.zero_force_distance();
    let mut best = 0.0f64;
    let mut d = 0.8 * r0;
    while d < law.cutoff {
        best = best.min(per_node(d));
        d += 1e-3;
    }
    -best / spacing
}

/// Merges two (largest, second largest) pairs of squared displacements.
/// The tag a pair of different fibres gets in the list (None: never listed), by the scene's
/// rule for crosslinked pairs.
#[inline]
fn keep(xl: &Crosslinked, rule: BondedPairs, tags: bool, i: usize, j: u32) -> Option<u32> {
    match (xl.bond(i, j), rule) {
        (None, _) | (Some(_), BondedPairs::Include) => Some(UNTAGGED),
        (Some(_), BondedPairs::ExcludeAlways) => None,
        (Some(b), BondedPairs::ExcludeWhileBonded | BondedPairs::ExcludeUntilSeparated) => {
            tags.then_some(b)
        }
    }
}

fn top_two(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    // Each pair is (largest, second largest); the result's largest is the larger of the two
    // largest, its second the larger of the other largest and the winner's second.
    if a.0 >= b.0 {
        (a.0, a.1.max(b.0))
    } else {
        (b.0, b.1.max(a.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::generate::{generate, Generate};

    /// The grouped, 2-D-indexed rebuild gives exactly the brute-force list of inter-fibre pairs
    /// within cutoff + skin, in a thin generated network and in a thick one.
    #[test]
    fn verlet_list_equals_brute_force() {
        for (thickness, seed) in [(5.0, 11u64), (60.0, 12)] {
            let g = Generate {
                box_min: [-40.0, -40.0, -0.5 * thickness],
                box_max: [40.0, 40.0, 0.5 * thickness],
                families: Generate::default()
                    .families
                    .into_iter()
                    .map(|mut f| {
                        f.count = 6;
                        f
                    })
                    .collect(),
                cut_half_width: Some(30.0),
                ..Default::default()
            };
            let net = generate(&g, seed);
            let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
            let mut v = Vdw::new(law, 0.7, BondedPairs::Include, &net.x0);
            let topo = Topology::empty(net.nodes(), vec![]);
            assert!(v.stale(&net.x0));
            v.rebuild(&net.x0, &net.fibre, &topo, false);
            let want: Vec<(u32, u32)> = crate::neighbours::pairs_within_brute(&net.x0, 3.7)
                .into_iter()
                .filter(|&(i, j)| net.fibre[i as usize] != net.fibre[j as usize])
                .collect();
            assert!(want.len() > 100, "{} pairs only", want.len());
            assert_eq!(v.pairs(), want, "thickness {thickness}");
        }
    }

    /// The list is rebuilt exactly when two nodes could together have moved more than the skin.
    #[test]
    fn rebuilds_when_two_largest_moves_exceed_skin() {
        let x0 = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(20.0, 0.0, 0.0),
        ];
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let mut v = Vdw::new(law, 1.0, BondedPairs::Include, &x0);
        let topo = Topology::empty(3, vec![]);
        v.rebuild(&x0, &[0, 1, 2], &topo, false);
        let mut x = x0.clone();
        x[0].x += 0.9; // one node moving 0.9 < skin: no pair can have closed in by more
        assert!(!v.stale(&x));
        x[1].x -= 0.2; // 0.9 + 0.2 > skin
        assert!(v.stale(&x));
    }
}
