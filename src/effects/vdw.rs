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
use crate::neighbours::cells::CellList;
use crate::neighbours::clusters::Clusters;
use crate::neighbours::slack::SlackRows;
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
    /// The list, row by row with room to grow: the pairs that always act (`plain`), and those
    /// tagged with the crosslink bond that decides whether they act (`tagged`: partner, tag).
    /// Kept apart so that the kernel's main loop has no branch.
    plain: SlackRows<u32>,
    tagged: SlackRows<(u32, u32)>,
    /// Positions where the nodes were last binned (at a full build, or again when a node has
    /// moved more than the skin since), and the cells.
    x_build: Vec<Vector3<f64>>,
    cells: Option<CellList>,
    /// Pairs (i on the negative side, j on the positive side, tag) across x = 0 and y = 0.
    cross: [Vec<(u32, u32, u32)>; 2],
    /// The cut force's pair forces, computed in parallel and kept between steps (so the
    /// memory is not asked for again every step), then summed in the list's order.
    cut_pair_forces: std::sync::Mutex<Vec<Vector3<f64>>>,
    /// Per node, the position where its row was last searched (see [`Vdw::upkeep`]).
    x_ref: Vec<Vector3<f64>>,
    /// Nodes beyond the skin of where they were binned that a row search takes one by one
    /// ([`STRAYS`]; a test sets fewer).
    max_strays: usize,
    /// Rows searched again between full builds.
    pub updates: u64,
    /// After a row search: the nodes searched and those whose rows gained or lost them
    /// (increasing); empty after a full build or none.
    changed: Vec<u32>,
    /// Per node, whether it is among the changed nodes being gathered (all false between).
    mark: Vec<bool>,
    /// V_p V_q when every node has the same volume (the kernel then reads no volumes).
    vv: Option<f64>,
    crosslinked: Crosslinked,
    /// With `exclude_until_separated`: per bond, whether its broken pair has separated (LJ
    /// on), and the broken crosslinks still waiting to.
    separated: Vec<bool>,
    pending: Vec<u32>,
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
            plain: SlackRows::default(),
            tagged: SlackRows::default(),
            x_build: Vec::new(),
            cells: None,
            x_ref: Vec::new(),
            max_strays: STRAYS,
            cross: [Vec::new(), Vec::new()],
            cut_pair_forces: Default::default(),
            updates: 0,
            changed: Vec::new(),
            mark: Vec::new(),
            vv: None,
            crosslinked: Crosslinked::default(),
            separated: Vec::new(),
            pending: Vec::new(),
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
        self.plain.entries() + self.tagged.entries()
    }

    /// Node i's listed partners j with their tags (untagged first).
    fn row(&self, i: usize) -> impl Iterator<Item = (usize, u32)> + '_ {
        let plain = self.plain.row(i).iter().map(|&j| (j as usize, UNTAGGED));
        let tagged = self.tagged.row(i).iter().map(|&(j, t)| (j as usize, t));
        plain.chain(tagged)
    }

    /// The neighbour list as unordered pairs i < j, sorted (for tests and export).
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = (0..self.plain.rows())
            .flat_map(|i| {
                self.row(i)
                    .filter(move |&(j, _)| j > i)
                    .map(move |(j, _)| (i as u32, j as u32))
            })
            .collect();
        out.sort_unstable();
        out
    }

    /// What the list needs at `x`. Pairs are exact while every node stays within skin/2 of
    /// its reference (where its row was last searched): a full build at cutoff + skin, and a
    /// node's row searched again at cutoff + 3 skin/2 (its pairs then decided anew), can only
    /// miss a pair that closed in by more than the skin, or 3 skin/2, since. A node that
    /// left that reach (a whipping fibre end, debris) has its row searched again, and itself
    /// put in or taken out of the rows of the nodes it now meets or left. The searches use
    /// the cells the nodes were last binned in, widened by the largest move since of the
    /// nodes still within the skin of where they were binned; the few beyond it (strays) are
    /// tested one by one. When more
    /// than one node in [`MOVERS_PER_BUILD`] needs its row searched, the whole list is built
    /// again (in parallel, for less per node).
    fn upkeep(&self, x: &[Vector3<f64>]) -> Upkeep {
        if self.x_build.is_empty() || self.cells.is_none() {
            return Upkeep::Full;
        }
        let half2 = (0.5 * self.skin).powi(2);
        let skin2 = self.skin * self.skin;
        // The movers first: a step with none, or with enough for a full build, needs nothing
        // else.
        let movers: Vec<u32> = x
            .par_chunks(4096)
            .enumerate()
            .map(|(c, a)| {
                let base = c * 4096;
                let refs = &self.x_ref[base..base + a.len()];
                (a.iter().zip(refs).enumerate())
                    .filter(|(_, (p, r))| (*p - *r).norm_squared() > half2)
                    .map(|(k, _)| (base + k) as u32)
                    .collect::<Vec<u32>>()
            })
            .reduce(Vec::new, |mut ma, mb| {
                ma.extend(mb);
                ma
            });
        if movers.is_empty() {
            return Upkeep::Fresh;
        }
        if movers.len() > x.len() / MOVERS_PER_BUILD + 16 {
            return Upkeep::Full;
        }
        // (largest squared move since binning among the nodes within the skin of where they
        // were binned, the nodes beyond it)
        let (far2, strays): (f64, Vec<u32>) = x
            .par_chunks(4096)
            .enumerate()
            .map(|(c, a)| {
                let base = c * 4096;
                let (mut far2, mut strays) = (0.0f64, Vec::new());
                for (k, (p, b)) in a.iter().zip(&self.x_build[base..]).enumerate() {
                    let moved2 = (p - b).norm_squared();
                    if moved2 > skin2 {
                        strays.push((base + k) as u32);
                    } else {
                        far2 = far2.max(moved2);
                    }
                }
                (far2, strays)
            })
            .reduce(
                || (0.0, Vec::new()),
                |(fa, mut sa), (fb, sb)| {
                    sa.extend(sb);
                    (fa.max(fb), sa)
                },
            );
        Upkeep::Rows {
            movers,
            far: far2.sqrt(),
            strays,
        }
    }

    /// Brings the list up to date at `x` (see [`Self::upkeep`]); true at a full build (the
    /// stable step is then checked again everywhere). After a row search the nodes searched
    /// and their partners are [`Effect::changed_nodes`] (the step is checked again there).
    pub fn maintain(
        &mut self,
        x: &[Vector3<f64>],
        fibre: &[u32],
        topo: &Topology,
        tags: bool,
    ) -> bool {
        self.changed.clear();
        match self.upkeep(x) {
            Upkeep::Fresh => false,
            Upkeep::Full => {
                self.rebuild(x, fibre, topo, tags);
                true
            }
            Upkeep::Rows {
                movers,
                far,
                strays,
            } => {
                self.update_rows(x, fibre, tags, &movers, far, strays);
                false
            }
        }
    }

    /// Bins the nodes at `x` again for the row searches (the rows stay).
    fn rebin(&mut self, x: &[Vector3<f64>], fibre: &[u32]) {
        // The old cells go first: the two never take memory at once.
        self.cells = None;
        self.cells = Some(CellList::for_search(x, fibre, self.law.cutoff + self.skin));
        self.x_build.clear();
        self.x_build.extend_from_slice(x);
    }

    /// Rebuilds the list at `x`: every pair of nodes of different fibres within
    /// cutoff + skin, with the scene's rule for crosslinked pairs.
    pub fn rebuild(&mut self, x: &[Vector3<f64>], fibre: &[u32], topo: &Topology, tags: bool) {
        let reach = self.law.cutoff + self.skin;
        if self.crosslinked.off.len() != x.len() + 1 {
            self.crosslinked = Crosslinked::of(topo, x.len());
        }
        let (xl, rule) = (&self.crosslinked, self.rule);
        let clusters = Clusters::search(x, fibre, reach);
        let r2 = reach * reach;
        // Each node's row from the nodes of its cluster's partners, whole and increasing: in
        // parallel over runs of clusters, the runs' rows then laid out one after another.
        // The pairs across the cut planes are read off each run's rows there too, while they
        // are at hand, in the order [`Self::find_cross`] gives.
        type Rows = ((Vec<u32>, Vec<u32>), (Vec<u32>, Vec<(u32, u32)>));
        type Part = (Rows, [Vec<(u32, u32, u32)>; 2]);
        let side = &self.side;
        let parts: Vec<Part> = clusters
            .runs(ROWS_PER_TASK)
            .into_par_iter()
            .map(|run| {
                let (mut plain, mut tagged): Rows = Default::default();
                let first_node = clusters.nodes(run.start).start;
                // Room for every candidate of the run's nodes at once.
                let most = run
                    .clone()
                    .map(|a| clusters.nodes(a).len() * clusters.room(a));
                plain.1.resize(most.sum(), 0);
                let mut p0 = 0;
                for a in run {
                    let nodes = clusters.nodes(a);
                    let mut k = clusters.rows_within(x, a, r2, &mut plain.1[p0..], &mut plain.0);
                    let first = plain.0.len() - nodes.len();
                    if nodes.clone().any(|i| xl.off[i] != xl.off[i + 1]) {
                        let (lens, entries) = (&mut plain.0[first..], &mut plain.1[p0..p0 + k]);
                        k = apply_rule(xl, rule, tags, nodes, lens, entries, &mut tagged);
                    } else {
                        tagged.0.extend(std::iter::repeat_n(0, nodes.len()));
                    }
                    p0 += k;
                }
                // Only the entries kept while the other runs are searched.
                plain.1.truncate(p0);
                plain.1.shrink_to_fit();
                let cross = cross_of_rows(side, first_node, &plain, &tagged);
                ((plain, tagged), cross)
            })
            .collect();
        drop(clusters);
        let (rows, cross): (Vec<_>, Vec<_>) = parts.into_iter().unzip();
        self.cross = [0, 1].map(|plane| {
            cross
                .iter()
                .flat_map(|c| c[plane].iter().copied())
                .collect()
        });
        drop(cross);
        let (plain, tagged): (Vec<_>, Vec<_>) = rows.into_iter().unzip();
        self.plain.fill_rows(&plain);
        self.tagged.fill_rows(&tagged);
        drop((plain, tagged));
        // The cells for the row searches between builds. The old cells go first: the two
        // never take memory at once.
        self.cells = None;
        self.cells = Some(CellList::for_search(x, fibre, reach));
        self.x_build.clear();
        self.x_build.extend_from_slice(x);
        self.x_ref.clear();
        self.x_ref.extend_from_slice(x);
        self.rebuilds += 1;
    }

    /// Searches the rows of `movers` again at `x` (cutoff + 3 skin/2), and puts each mover in,
    /// or takes it out of, the rows of the nodes that gained or lost it, so the list stays
    /// symmetric and every row increasing. `far`: the largest move since the nodes were
    /// binned among those that stayed within the skin of where they were binned; the others,
    /// `strays` (increasing), are tested one by one while they are at most [`STRAYS`], and
    /// beyond that all nodes are binned again first (a fibre end whipping past the skin
    /// would otherwise have every node binned again for its sake). The movers and their
    /// partners, old and new, become the changed nodes.
    fn update_rows(
        &mut self,
        x: &[Vector3<f64>],
        fibre: &[u32],
        tags: bool,
        movers: &[u32],
        mut far: f64,
        mut strays: Vec<u32>,
    ) {
        if strays.len() > self.max_strays {
            self.rebin(x, fibre);
            far = 0.0;
            strays.clear();
        }
        let reach = self.law.cutoff + 1.5 * self.skin;
        let r2 = reach * reach;
        let cells = self.cells.as_ref().expect("a full build came first");
        let (xl, rule) = (&self.crosslinked, self.rule);
        // Each mover's new row: the binned positions are within `far` of where the nodes are.
        // Searched in chunks of movers, each chunk's rows one after another in one vector.
        const CHUNK: usize = 64;
        // (the chunk's rows, one after another; where each ends)
        type Searched = (Vec<(u32, u32)>, Vec<u32>);
        let chunks: Vec<Searched> = movers
            .par_chunks(CHUNK)
            .map(|ms| {
                let (mut rows, mut ends) = (Vec::new(), Vec::with_capacity(ms.len()));
                for &m in ms {
                    let (xm, fm) = (x[m as usize], fibre[m as usize]);
                    let at = rows.len();
                    // Node j (of fibre f) joins the row when it is a pair in reach, and not
                    // a stray seen at its binned place (which says nothing).
                    let mut take = |j: u32, f: u32, binned: bool| {
                        if f != fm
                            && (x[j as usize] - xm).norm_squared() <= r2
                            && !(binned && strays.binary_search(&j).is_ok())
                        {
                            if let Some(t) = keep(xl, rule, tags, m as usize, j) {
                                rows.push((j, t));
                            }
                        }
                    };
                    cells.near(&xm, reach + far, |j, f| take(j, f, true));
                    for &j in &strays {
                        take(j, fibre[j as usize], false);
                    }
                    rows[at..].sort_unstable_by_key(|e| e.0);
                    ends.push(rows.len() as u32);
                }
                (rows, ends)
            })
            .collect();
        let fresh = chunks.iter().flat_map(|(rows, ends)| {
            let mut at = 0;
            ends.iter().map(move |&end| {
                let row = &rows[at..end as usize];
                at = end as usize;
                row
            })
        });
        // Rows edited: the movers' and those of the partners that gained or lost one.
        let mut keys: Vec<u32> = movers.to_vec();
        let (mut plain, mut tagged, mut old) = (Vec::new(), Vec::new(), Vec::new());
        for (&m, new) in movers.iter().zip(fresh) {
            self.sorted_row(m as usize, &mut old);
            let (mut a, mut b) = (0, 0);
            // Walk both increasing rows: a partner only in one of them gains or loses m.
            while a < old.len() || b < new.len() {
                let (j, t, add) = match (old.get(a), new.get(b)) {
                    (Some(o), Some(n)) if o.0 == n.0 => {
                        a += 1;
                        b += 1;
                        continue;
                    }
                    (Some(o), Some(n)) if o.0 < n.0 => {
                        a += 1;
                        (o.0, o.1, false)
                    }
                    (Some(o), None) => {
                        a += 1;
                        (o.0, o.1, false)
                    }
                    (_, Some(n)) => {
                        b += 1;
                        (n.0, n.1, true)
                    }
                    (None, None) => unreachable!("the loop ends first"),
                };
                if movers.binary_search(&j).is_ok() {
                    continue; // its own new row already says
                }
                keys.push(j);
                self.edit_partner(j as usize, m, t, add);
            }
            plain.clear();
            tagged.clear();
            for &e in new {
                if e.1 == UNTAGGED {
                    plain.push(e.0);
                } else {
                    tagged.push(e);
                }
            }
            self.plain.set_row(m as usize, &plain);
            self.tagged.set_row(m as usize, &tagged);
        }
        keys.sort_unstable();
        keys.dedup();
        self.patch_cross(&keys);
        for &m in movers {
            self.x_ref[m as usize] = x[m as usize];
        }
        self.updates += 1;
        // Marked, then read off in increasing order: no sort of the rows' entries.
        let mut mark = std::mem::take(&mut self.mark);
        mark.resize(x.len(), false);
        for &i in &keys {
            mark[i as usize] = true;
            for (j, _) in self.row(i as usize) {
                mark[j] = true;
            }
        }
        self.changed.clear();
        for (i, m) in mark.iter_mut().enumerate() {
            if std::mem::take(m) {
                self.changed.push(i as u32);
            }
        }
        self.mark = mark;
    }

    /// Puts m (with tag t) into node j's row, or takes it out, keeping the row increasing.
    fn edit_partner(&mut self, j: usize, m: u32, t: u32, add: bool) {
        let plain = self.plain.row(j);
        let at = plain.partition_point(|&e| e < m);
        let present = plain.get(at) == Some(&m);
        if add && t == UNTAGGED {
            self.plain.insert(j, at, m);
        } else if !add && present {
            self.plain.remove(j, at);
        } else {
            let tagged = self.tagged.row(j);
            let at = tagged.partition_point(|e| e.0 < m);
            if add {
                self.tagged.insert(j, at, (m, t));
            } else if tagged.get(at).is_some_and(|e| e.0 == m) {
                self.tagged.remove(j, at);
            }
        }
    }

    /// Node i's share of the stiffness (pN/nm): its listed pairs' curvature where positive.
    /// Pairs beyond the cut-off have none, nor those past the law's inflection (most of a
    /// list): they are passed over before the square root (with margins, so that the law
    /// alone decides near either radius, and the sum has the same bits).
    fn node_stiffness(&self, x: &[Vector3<f64>], ctx: &Ctx, i: usize) -> f64 {
        let far2 = (self.law.cutoff * self.law.cutoff * (1.0 + 1e-12)).min(self.law.stiff_reach2());
        let xi = x[i];
        let mut sum = 0.0;
        for (j, _) in self.row(i) {
            let r2 = (x[j] - xi).norm_squared();
            if r2 <= far2 {
                sum += self.law.curvature(r2.sqrt()).max(0.0) * ctx.volume[i] * ctx.volume[j];
            }
        }
        sum
    }

    /// Node i's row as (j, tag), increasing in j, into `row`.
    fn sorted_row(&self, i: usize, row: &mut Vec<(u32, u32)>) {
        row.clear();
        row.extend(self.row(i).map(|(j, t)| (j as u32, t)));
        row.sort_unstable_by_key(|e| e.0);
    }

    /// The pairs across the cut planes (i on the negative side, j on the positive side, tag)
    /// read off the rows, after a full build or a restore: each node on a plane's negative
    /// side in increasing order, its row's partners on the other side in the row's order
    /// (untagged first, each part increasing), so in an order that is a function of the list
    /// alone, the order a row search keeps ([`Self::patch_cross`]). In parallel over runs of
    /// nodes, joined in order, with no sort.
    fn find_cross(&mut self) {
        const RUN: usize = 2048;
        let n = self.plain.rows();
        let found: Vec<[Vec<(u32, u32, u32)>; 2]> = (0..n.div_ceil(RUN))
            .into_par_iter()
            .map(|r| {
                let mut cross = [Vec::new(), Vec::new()];
                for i in r * RUN..((r + 1) * RUN).min(n) {
                    for (plane, c) in cross.iter_mut().enumerate() {
                        if self.side[i][plane] {
                            c.extend(self.cross_of(i, plane));
                        }
                    }
                }
                cross
            })
            .collect();
        self.cross = [0, 1].map(|plane| {
            found
                .iter()
                .flat_map(|f| f[plane].iter().copied())
                .collect()
        });
    }

    /// Node i's pairs across cut plane `plane` (i on its negative side), in its row's order.
    fn cross_of(&self, i: usize, plane: usize) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        cross_in(&self.side, i, plane, self.row(i))
    }

    /// The pairs across the cut planes after the rows of `changed` (increasing) were
    /// replaced: those rows' pairs anew, in the same order a full pass gives. The list is
    /// kept up to the first row whose pairs changed, and only the rest is written again
    /// (most row searches are far from both planes and change nothing there).
    fn patch_cross(&mut self, changed: &[u32]) {
        for plane in 0..2 {
            let nodes: Vec<u32> = changed
                .iter()
                .copied()
                .filter(|&i| self.side[i as usize][plane])
                .collect();
            let Some((first, at)) = self.first_changed_cross(&nodes, plane) else {
                continue;
            };
            let mut c = std::mem::take(&mut self.cross[plane]);
            let old = c.split_off(at);
            let mut e = 0;
            for &i in &nodes[first..] {
                while e < old.len() && old[e].0 < i {
                    c.push(old[e]);
                    e += 1;
                }
                while e < old.len() && old[e].0 == i {
                    e += 1;
                }
                c.extend(self.cross_of(i as usize, plane));
            }
            c.extend_from_slice(&old[e..]);
            self.cross[plane] = c;
        }
    }

    /// Of `nodes` (increasing, on the negative side of `plane`), the first whose row's pairs
    /// across the plane are not those kept, with where its pairs start in the kept list.
    fn first_changed_cross(&self, nodes: &[u32], plane: usize) -> Option<(usize, usize)> {
        let old = &self.cross[plane];
        let mut e = 0;
        for (k, &i) in nodes.iter().enumerate() {
            e += old[e..].partition_point(|p| p.0 < i);
            let run = old[e..].partition_point(|p| p.0 == i);
            let mut now = self.cross_of(i as usize, plane);
            if !old[e..e + run].iter().all(|p| now.next() == Some(*p)) || now.next().is_some() {
                return Some((k, e));
            }
            e += run;
        }
        None
    }

    /// Whether a listed pair with this tag acts.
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
    /// of threads. The pairs that always act come first; when every node has the same volume
    /// they are taken [`BLOCK`] at a time: the law evaluated for the whole block in one loop
    /// without branches, which the compiler vectorises (padding and pairs beyond the cut-off
    /// given 0 after; a block with a pair in the core, or coincident, redone pair by pair),
    /// then summed in order: the same operations on every pair as one at a time, the same
    /// bits.
    fn add_forces_impl(&self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]) {
        let law = &self.law;
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(i, fi)| {
                let xi = x[i];
                let plain = self.plain.row(i);
                let mut acc = Vector3::zeros();
                match self.vv {
                    Some(vv) => {
                        let mut s = Vector3::zeros();
                        for block in plain.chunks(BLOCK) {
                            let mut d = [Vector3::zeros(); BLOCK];
                            let mut r2 = [f64::INFINITY; BLOCK];
                            for (k, &j) in block.iter().enumerate() {
                                d[k] = x[j as usize] - xi;
                                r2[k] = d[k].norm_squared();
                            }
                            let g = law.de_dr_over_r_block(&r2).unwrap_or_else(|| {
                                // Coincident nodes push nowhere (as in `pair_force`).
                                r2.map(|r| if r > 0.0 { law.de_dr_over_r(r) } else { 0.0 })
                            });
                            for k in 0..block.len() {
                                s += d[k] * g[k];
                            }
                        }
                        acc += s * vv;
                    }
                    None => {
                        for &j in plain {
                            acc += self.pair_force(x, ctx.volume, i, j as usize);
                        }
                    }
                }
                for &(j, t) in self.tagged.row(i) {
                    if self.active(t, ctx.breaks) {
                        acc += self.pair_force(x, ctx.volume, i, j as usize);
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
        self.maintain(x, &ctx.net.fibre, ctx.topo, ctx.breaks.is_some())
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
            .for_each(|(i, ki)| *ki += self.node_stiffness(x, ctx, i));
    }

    fn add_stiffness_at(&self, x: &[Vector3<f64>], ctx: &Ctx, nodes: &[u32], k: &mut [f64]) {
        k.par_iter_mut()
            .zip(nodes.par_iter())
            .with_min_len(super::MIN_LEN_NODES_AT)
            .for_each(|(kp, &p)| *kp += self.node_stiffness(x, ctx, p as usize));
    }

    fn changed_nodes(&self) -> &[u32] {
        &self.changed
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

    /// Pairs beyond the cut-off hold no energy: passed over before the square root (with a
    /// margin, so that the law alone decides at the cut-off, and the sum has the same bits).
    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64 {
        let far2 = self.law.cutoff * self.law.cutoff * (1.0 + 1e-12);
        0.5 * super::det_sum(x.len(), |i| {
            let mut e = 0.0;
            for (j, tag) in self.row(i) {
                if !self.active(tag, ctx.breaks) {
                    continue;
                }
                let r2 = (x[j] - x[i]).norm_squared();
                if r2 > far2 {
                    continue; // (a non-finite distance goes on to the law, and shows)
                }
                e += self.law.energy(r2.sqrt()) * ctx.volume[i] * ctx.volume[j];
            }
            e
        })
    }

    fn released(&self, _ctx: &Ctx) -> f64 {
        self.switched_on
    }

    /// The pairs' forces summed one after another in the list's order, the same bits for any
    /// number of threads; with many pairs the forces themselves are found in parallel first
    /// (a pair that does not act gives +0, which leaves the sum's bits as skipping it would:
    /// the sum starts at +0 and can never be −0). The buffer for them is only tried: a call
    /// made while another holds it (two planes at once, or a task this thread took up while
    /// waiting inside the parallel part) sums serially, to the same bits, and never waits.
    fn cut_force(&self, x: &[Vector3<f64>], ctx: &Ctx, plane: usize) -> Vector3<f64> {
        let pairs = &self.cross[plane];
        let force = |&(i, j, t): &(u32, u32, u32)| {
            if self.active(t, ctx.breaks) {
                self.pair_force(x, ctx.volume, i as usize, j as usize)
            } else {
                Vector3::zeros()
            }
        };
        // BLOCK pairs' forces at a time: the LJ law for all of them in one loop without
        // branches (as in the force kernel), each force then `pair_force`'s expression, so
        // the same bits; a block with a tagged pair, or one in the core or coincident, pair
        // by pair.
        let block = |ps: &[(u32, u32, u32)], out: &mut [Vector3<f64>]| {
            let mut d = [Vector3::zeros(); BLOCK];
            let mut r2 = [f64::INFINITY; BLOCK];
            let mut tagged = false;
            for (k, &(i, j, t)) in ps.iter().enumerate() {
                d[k] = x[j as usize] - x[i as usize];
                r2[k] = d[k].norm_squared();
                tagged |= t != UNTAGGED;
            }
            let Some(g) = (!tagged)
                .then(|| self.law.de_dr_over_r_block(&r2))
                .flatten()
            else {
                for (o, p) in out.iter_mut().zip(ps) {
                    *o = force(p);
                }
                return;
            };
            for (k, (o, &(i, j, _))) in out.iter_mut().zip(ps).enumerate() {
                *o = d[k] * (g[k] * ctx.volume[i as usize] * ctx.volume[j as usize]);
            }
        };
        let serial = || {
            let mut out = [Vector3::zeros(); BLOCK];
            pairs.chunks(BLOCK).fold(Vector3::zeros(), |f, ps| {
                block(ps, &mut out);
                out[..ps.len()].iter().fold(f, |f, p| f + p)
            })
        };
        if pairs.len() < CUT_PAIRS_IN_PARALLEL || rayon::current_num_threads() == 1 {
            return serial();
        }
        let mut buf = match self.cut_pair_forces.try_lock() {
            Ok(buf) => buf,
            Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return serial(),
        };
        buf.resize(pairs.len(), Vector3::zeros());
        buf.par_chunks_mut(BLOCK)
            .zip(pairs.par_chunks(BLOCK))
            .with_min_len(MIN_LEN / BLOCK)
            .for_each(|(out, ps)| block(ps, out));
        buf.iter().fold(Vector3::zeros(), |f, p| f + p)
    }

    fn counter_columns(&self) -> &'static [&'static str] {
        &["vdw_pairs", "neighbour_rebuilds", "neighbour_row_searches"]
    }

    fn counters(&self) -> Vec<u64> {
        vec![(self.list_len() / 2) as u64, self.rebuilds, self.updates]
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
        for i in 0..self.plain.rows() {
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
        let ((off, nbr), (toff, tagged)) = (self.plain.packed(), self.tagged.packed());
        EffectState {
            floats: vec![
                (
                    "x_build".into(),
                    self.x_build.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
                ),
                ("switched_on".into(), vec![self.switched_on]),
                (
                    "x_ref".into(),
                    self.x_ref.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
                ),
            ],
            counts: vec![
                ("rebuilds".into(), vec![self.rebuilds]),
                ("updates".into(), vec![self.updates]),
                ("list_off".into(), wide(&off)),
                ("list_nbr".into(), wide(&nbr)),
                ("list_toff".into(), wide(&toff)),
                (
                    "list_tnbr".into(),
                    tagged.iter().map(|e| e.0 as u64).collect(),
                ),
                (
                    "list_ttag".into(),
                    tagged.iter().map(|e| e.1 as u64).collect(),
                ),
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
        let points = |v: &[f64]| -> Vec<Vector3<f64>> {
            v.chunks_exact(3)
                .map(|c| Vector3::new(c[0], c[1], c[2]))
                .collect()
        };
        let x_build = points(xb);
        self.rebuild(&x_build, &ctx.net.fibre, ctx.topo, ctx.breaks.is_some());
        // Rows searched again since that build (a checkpoint that has them).
        if let Some(xr) = state.float("x_ref") {
            let narrow = |name: &str| -> Result<Vec<u32>> {
                let v = state.count(name).ok_or_else(bad)?;
                v.iter()
                    .map(|&e| u32::try_from(e).map_err(|_| bad()))
                    .collect()
            };
            let (off, nbr) = (narrow("list_off")?, narrow("list_nbr")?);
            let (toff, tnbr, ttag) = (
                narrow("list_toff")?,
                narrow("list_tnbr")?,
                narrow("list_ttag")?,
            );
            let fits = |o: &[u32], len: usize| {
                o.len() == x.len() + 1
                    && o.first() == Some(&0)
                    && o.last() == Some(&(len as u32))
                    && o.windows(2).all(|w| w[0] <= w[1])
            };
            if xr.len() != 3 * x.len()
                || !fits(&off, nbr.len())
                || !fits(&toff, tnbr.len())
                || ttag.len() != tnbr.len()
                || nbr.iter().chain(&tnbr).any(|&j| j as usize >= x.len())
                || ttag.iter().any(|&t| t as usize >= ctx.topo.pairs.len())
            {
                return Err(bad());
            }
            let tagged: Vec<(u32, u32)> = tnbr.into_iter().zip(ttag).collect();
            self.plain = SlackRows::from_packed(&off, &nbr);
            self.tagged = SlackRows::from_packed(&toff, &tagged);
            self.x_ref = points(xr);
            self.find_cross();
        }
        self.updates = state
            .count("updates")
            .and_then(|c| c.first().copied())
            .unwrap_or(0);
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

/// The scene's rule for crosslinked pairs applied to the rows of `nodes` just searched: their
/// lengths `lens` and entries one after another. The kept untagged entries are moved up in
/// place (the lengths rewritten), the tagged ones appended to `tagged` (lengths, entries)
/// with each row's length; returns how many untagged entries remain.
fn apply_rule(
    xl: &Crosslinked,
    rule: BondedPairs,
    tags: bool,
    nodes: std::ops::Range<usize>,
    lens: &mut [u32],
    entries: &mut [u32],
    tagged: &mut (Vec<u32>, Vec<(u32, u32)>),
) -> usize {
    let (mut from, mut w) = (0, 0);
    for (len, i) in lens.iter_mut().zip(nodes) {
        let (w0, t0) = (w, tagged.1.len());
        for r in from..from + *len as usize {
            let j = entries[r];
            match keep(xl, rule, tags, i, j) {
                Some(UNTAGGED) => {
                    entries[w] = j;
                    w += 1;
                }
                Some(t) => tagged.1.push((j, t)),
                None => {}
            }
        }
        from += *len as usize;
        *len = (w - w0) as u32;
        tagged.0.push((tagged.1.len() - t0) as u32);
    }
    w
}

/// Of node i's row (partner, tag), the pairs (i, j, tag) across cut plane `plane` (i on its
/// negative side by `side`), in the row's order.
fn cross_in<'a>(
    side: &'a [[bool; 2]],
    i: usize,
    plane: usize,
    row: impl Iterator<Item = (usize, u32)> + 'a,
) -> impl Iterator<Item = (u32, u32, u32)> + 'a {
    row.filter(move |&(j, _)| !side[j][plane])
        .map(move |(j, tag)| (i as u32, j as u32, tag))
}

/// The pairs across each cut plane of a run of rows from node `first` on (each part's
/// lengths, then its entries one row after another), node by node, as [`Vdw::find_cross`]
/// reads them off the list.
fn cross_of_rows(
    side: &[[bool; 2]],
    first: usize,
    (plain_lens, plain): &(Vec<u32>, Vec<u32>),
    (tagged_lens, tagged): &(Vec<u32>, Vec<(u32, u32)>),
) -> [Vec<(u32, u32, u32)>; 2] {
    let mut cross = [Vec::new(), Vec::new()];
    let (mut p, mut t) = (0, 0);
    for (k, (&lp, &lt)) in plain_lens.iter().zip(tagged_lens).enumerate() {
        let i = first + k;
        let (pe, te) = (p + lp as usize, t + lt as usize);
        let row = plain[p..pe].iter().map(|&j| (j as usize, UNTAGGED));
        let row = row.chain(tagged[t..te].iter().map(|&(j, tag)| (j as usize, tag)));
        for (plane, c) in cross.iter_mut().enumerate() {
            if side[i][plane] {
                c.extend(cross_in(side, i, plane, row.clone()));
            }
        }
        (p, t) = (pe, te);
    }
    cross
}

fn wide(v: &[u32]) -> Vec<u64> {
    v.iter().map(|&e| e as u64).collect()
}

/// What the list needs before forces at a new position (see [`Vdw::upkeep`]).
enum Upkeep {
    Fresh,
    /// Search the rows of `movers` (increasing) again; `far`: the largest move since the
    /// nodes were binned among those within the skin of where they were binned, `strays`
    /// (increasing) the others.
    Rows {
        movers: Vec<u32>,
        far: f64,
        strays: Vec<u32>,
    },
    Full,
}

/// Nodes beyond the skin of where they were binned that a row search tests one by one, each
/// against every mover; with more, every node is binned again first.
const STRAYS: usize = 32;

/// Pairs per block of the vdW kernel (of 4, 8 and 16, the fastest in `perinet bench`).
const BLOCK: usize = 8;

/// A full build instead of searching rows again once more than one node in this many (plus
/// 16) needs it.
const MOVERS_PER_BUILD: usize = 64;

/// Rows per task of a full build (about: a task takes whole clusters).
const ROWS_PER_TASK: usize = 512;

/// Pairs across a cut plane from which their forces are found in parallel.
const CUT_PAIRS_IN_PARALLEL: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::generate::{generate, Generate};
    use crate::network::Network;

    /// The pairs across the cut planes by their definition: every listed pair with its nodes
    /// on either side of a plane, negative side first, sorted by (i, tagged, j).
    fn cross_by_sort(v: &Vdw) -> [Vec<(u32, u32, u32)>; 2] {
        [0, 1].map(|plane| {
            let mut c: Vec<(u32, u32, u32)> = (0..v.plain.rows())
                .flat_map(|i| v.row(i).map(move |(j, t)| (i, j, t)))
                .filter(|&(i, j, _)| i < j && v.side[i][plane] != v.side[j][plane])
                .map(|(i, j, t)| {
                    let (i, j) = (i as u32, j as u32);
                    if v.side[i as usize][plane] {
                        (i, j, t)
                    } else {
                        (j, i, t)
                    }
                })
                .collect();
            c.sort_unstable_by_key(|&(i, j, t)| (i, t != UNTAGGED, j));
            c
        })
    }

    /// A generated network in a box of half-side `half` and thickness `thickness`, with
    /// `count` fibres per default family, cut to `cut` about the centre.
    fn network(half: f64, thickness: f64, count: usize, cut: f64, seed: u64) -> Network {
        let g = Generate {
            box_min: [-half, -half, -0.5 * thickness],
            box_max: [half, half, 0.5 * thickness],
            families: Generate::default()
                .families
                .into_iter()
                .map(|mut f| {
                    f.count = count;
                    f
                })
                .collect(),
            cut_half_width: Some(cut),
            ..Default::default()
        };
        generate(&g, seed)
    }

    /// The grouped, 2-D-indexed rebuild gives exactly the brute-force list of inter-fibre pairs
    /// within cutoff + skin, in a thin generated network and in a thick one.
    #[test]
    fn verlet_list_equals_brute_force() {
        for (thickness, seed) in [(5.0, 11u64), (60.0, 12)] {
            let net = network(40.0, thickness, 6, 30.0, seed);
            let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
            let mut v = Vdw::new(law, 0.7, BondedPairs::Include, &net.x0);
            let topo = Topology::empty(net.nodes(), vec![]);
            assert!(matches!(v.upkeep(&net.x0), Upkeep::Full));
            v.rebuild(&net.x0, &net.fibre, &topo, false);
            let want: Vec<(u32, u32)> = crate::neighbours::pairs_within_brute(&net.x0, 3.7)
                .into_iter()
                .filter(|&(i, j)| net.fibre[i as usize] != net.fibre[j as usize])
                .collect();
            assert!(want.len() > 100, "{} pairs only", want.len());
            assert_eq!(v.pairs(), want, "thickness {thickness}");
            // The pairs across the cut planes, found in parallel over the build's parts: the
            // brute-force pairs that cross, negative side first, in increasing (i, j).
            for plane in 0..2 {
                let neg = |i: u32| net.x0[i as usize][plane] < 0.0;
                let mut cross: Vec<(u32, u32, u32)> = want
                    .iter()
                    .filter(|&&(i, j)| neg(i) != neg(j))
                    .map(|&(i, j)| {
                        if neg(i) {
                            (i, j, UNTAGGED)
                        } else {
                            (j, i, UNTAGGED)
                        }
                    })
                    .collect();
                cross.sort_unstable();
                if thickness < 10.0 {
                    assert!(cross.len() > 40, "{} crossing pairs only", cross.len());
                }
                assert_eq!(
                    v.cross[plane], cross,
                    "plane {plane}, thickness {thickness}"
                );
            }
        }
    }

    /// A full build reads the pairs across the cut planes off its rows as it lays them out,
    /// tagged (crosslinked, under `exclude_while_bonded` with breakage) ones among them: the
    /// pairs of their definition, and those `find_cross` reads off the list after.
    #[test]
    fn build_finds_the_pairs_across_the_planes_with_their_tags() {
        use crate::network::topology::CrosslinkBond;
        let net = network(40.0, 5.0, 6, 30.0, 11);
        let near: Vec<(u32, u32)> = crate::neighbours::pairs_within_brute(&net.x0, 3.0)
            .into_iter()
            .filter(|&(i, j)| net.fibre[i as usize] != net.fibre[j as usize])
            .collect();
        // Every second pair within the cut-off crosslinked (crossover numbers are not read).
        let links: Vec<CrosslinkBond> = near
            .iter()
            .step_by(2)
            .map(|&(i, j)| CrosslinkBond { i, j, crossover: 0 })
            .collect();
        let topo = Topology::assemble(&net, Vec::new(), links, Vec::new(), Vec::new());
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let mut v = Vdw::new(law, 0.7, BondedPairs::ExcludeWhileBonded, &net.x0);
        v.rebuild(&net.x0, &net.fibre, &topo, true);
        let built = v.cross.clone();
        assert_eq!(built, cross_by_sort(&v));
        for (plane, c) in built.iter().enumerate() {
            let tagged = c.iter().filter(|e| e.2 != UNTAGGED).count();
            assert!(
                tagged > 10 && c.len() > tagged,
                "plane {plane}: {tagged} of {}",
                c.len()
            );
        }
        v.find_cross();
        assert_eq!(v.cross, built);
    }

    /// The vdW forces, found [`BLOCK`] pairs at a time, have the bits of each row's pairs
    /// summed one at a time in the row's order, with pairs beyond the cut-off, in the capped
    /// core (of a law with one, and of one without) and coincident among them, on one thread
    /// and on three; and the cut force, found a block at a time, the bits of its pairs'
    /// forces summed one at a time in the list's order.
    #[test]
    fn blocked_kernel_and_cut_force_have_the_bits_of_the_pair_by_pair_sums() {
        use rand::{Rng, SeedableRng};
        let net = network(30.0, 6.0, 8, 25.0, 5);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let x0: Vec<Vector3<f64>> = net
            .x0
            .iter()
            .map(|p| p + Vector3::from_fn(|_, _| rng.gen_range(-0.3..0.3)))
            .collect();
        for r_core in [1.0, 0.0] {
            let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, r_core, false);
            let mut v = Vdw::new(law, 1.0, BondedPairs::Include, &net.x0);
            let topo = Topology::empty(net.nodes(), vec![]);
            let mut x = x0.clone();
            v.rebuild(&x, &net.fibre, &topo, false);
            // A listed pair across the plane x = 0 made coincident, another brought into the
            // core (so the cut force meets them too).
            let cross = &v.cross[0];
            assert!(cross.len() > 2 * BLOCK + 1 && v.cross[1].len() > BLOCK + 1);
            let (i0, j0, _) = cross[0];
            let (i1, j1, _) = cross[cross.len() / 2];
            x[j0 as usize] = x[i0 as usize];
            x[j1 as usize] = x[i1 as usize] + Vector3::new(0.5, 0.0, 0.0);
            let volume = vec![1.3; net.nodes()];
            v.vv = Some(1.3 * 1.3);
            let ctx = Ctx {
                net: &net,
                volume: &volume,
                mass: &volume,
                topo: &topo,
                breaks: None,
                motion: None,
            };
            let (cut2, core2) = v.law.reach2();
            let (mut beyond, mut core, mut long) = (0, 0, 0);
            let want: Vec<Vector3<f64>> = (0..net.nodes())
                .map(|i| {
                    let row = v.plain.row(i);
                    long += usize::from(row.len() > BLOCK && !row.len().is_multiple_of(BLOCK));
                    let mut s = Vector3::zeros();
                    for &j in row {
                        let d = x[j as usize] - x[i];
                        let r2 = d.norm_squared();
                        beyond += usize::from(r2 > cut2);
                        core += usize::from(r2 < core2);
                        let g = if r2 > 0.0 {
                            v.law.de_dr_over_r(r2)
                        } else {
                            0.0
                        };
                        s += d * g;
                    }
                    s * (1.3 * 1.3)
                })
                .collect();
            assert!(beyond > 100 && long > 10, "{beyond} {long}");
            assert!(core >= 4 || r_core == 0.0, "{core} pairs in the core");
            for threads in [1, 3] {
                let mut got = vec![Vector3::zeros(); net.nodes()];
                crate::integrate::with_threads(threads, || v.add_forces_impl(&x, &ctx, &mut got))
                    .expect("a pool");
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(
                        g.map(f64::to_bits),
                        w.map(f64::to_bits),
                        "node {i}, core {r_core}"
                    );
                }
            }
            // The cut force's blocks likewise: each plane's pair forces as `pair_force` gives
            // them, summed in the list's order.
            for plane in 0..2 {
                let want = v.cross[plane]
                    .iter()
                    .fold(Vector3::zeros(), |f, &(i, j, _)| {
                        f + v.pair_force(&x, &volume, i as usize, j as usize)
                    });
                let got = v.cut_force(&x, &ctx, plane);
                assert_eq!(
                    got.map(f64::to_bits),
                    want.map(f64::to_bits),
                    "plane {plane}, core {r_core}"
                );
            }
        }
    }

    /// The cut force over many crossing pairs (their forces found in parallel) has the bits
    /// of the pairs' forces summed one after another in the list's order, for any number of
    /// threads, with its buffer held elsewhere, and for both planes asked at once.
    #[test]
    fn cut_force_is_the_serial_sum_for_any_threads() {
        use rand::{Rng, SeedableRng};
        let net = network(40.0, 20.0, 150, 30.0, 21);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let x: Vec<Vector3<f64>> = net
            .x0
            .iter()
            .map(|p| p + Vector3::from_fn(|_, _| rng.gen_range(-0.2..0.2)))
            .collect();
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let mut v = Vdw::new(law, 0.7, BondedPairs::Include, &net.x0);
        let topo = Topology::empty(net.nodes(), vec![]);
        v.rebuild(&x, &net.fibre, &topo, false);
        let volume: Vec<f64> = (0..net.nodes())
            .map(|i| 1.0 + 0.01 * (i % 7) as f64)
            .collect();
        let ctx = Ctx {
            net: &net,
            volume: &volume,
            mass: &volume,
            topo: &topo,
            breaks: None,
            motion: None,
        };
        let bits = |f: Vector3<f64>| f.map(f64::to_bits);
        // Each plane's serial sum in the list's order, the bits every call must give.
        let want: Vec<Vector3<f64>> = (0..2)
            .map(|plane| {
                let pairs = &v.cross[plane];
                assert!(
                    pairs.len() > CUT_PAIRS_IN_PARALLEL,
                    "{} pairs only",
                    pairs.len()
                );
                let mut sum = Vector3::zeros();
                for &(i, j, _) in pairs {
                    sum += v.pair_force(&x, &volume, i as usize, j as usize);
                }
                assert!(sum.norm() > 0.0);
                sum
            })
            .collect();
        for (plane, &want) in want.iter().enumerate() {
            for threads in [1, 2, 3] {
                let got = crate::integrate::with_threads(threads, || v.cut_force(&x, &ctx, plane))
                    .expect("a pool");
                assert_eq!(bits(got), bits(want), "plane {plane}, {threads} threads");
            }
            // With the buffer held (as by a call this thread is inside of), the serial sum,
            // not a wait that would never end.
            let held = v.cut_pair_forces.lock().expect("not poisoned");
            let got = std::thread::scope(|s| {
                let (tx, rx) = std::sync::mpsc::channel();
                let (v, x, ctx) = (&v, &x, &ctx);
                s.spawn(move || {
                    let f = crate::integrate::with_threads(2, || v.cut_force(x, ctx, plane));
                    tx.send(f.expect("a pool")).ok();
                });
                let got = rx.recv_timeout(std::time::Duration::from_secs(60));
                drop(held); // lets a waiting call end, so that the scope can
                got.expect("cut_force waited for its buffer")
            });
            assert_eq!(bits(got), bits(want), "plane {plane}, buffer held");
        }
        // Both planes at once, from parallel tasks on the same effect.
        let both = crate::integrate::with_threads(2, || {
            let (a, b) = rayon::join(|| v.cut_force(&x, &ctx, 0), || v.cut_force(&x, &ctx, 1));
            [a, b]
        })
        .expect("a pool");
        for (plane, got) in both.into_iter().enumerate() {
            assert_eq!(bits(got), bits(want[plane]), "plane {plane}, both at once");
        }
    }

    /// Under motion with a few fast nodes (whipping ends) and a slow drift of all, the list
    /// kept by row searches and full builds holds every pair within the cut-off at every
    /// step, stays symmetric with increasing rows, and the fast nodes are handled by row
    /// searches, not full builds: with the fast nodes beyond the skin of where they were
    /// binned tested one by one (the default limit of strays), and with all nodes binned
    /// again for them (a limit below their number).
    #[test]
    fn kept_list_holds_every_pair_in_reach() {
        for max_strays in [STRAYS, 4] {
            kept_list_holds_every_pair_in_reach_with(max_strays);
        }
    }

    fn kept_list_holds_every_pair_in_reach_with(max_strays: usize) {
        use rand::{Rng, SeedableRng};
        let net = network(30.0, 5.0, 5, 25.0, 21);
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let mut v = Vdw::new(law, 1.0, BondedPairs::Include, &net.x0);
        v.max_strays = max_strays;
        // Row searches with strays taken one by one, and with every node binned again.
        let (mut one_by_one, mut binned_again) = (0, 0);
        let topo = Topology::empty(net.nodes(), vec![]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let n = net.nodes();
        let fast: Vec<usize> = (0..12).map(|k| k * n / 12).collect();
        let vel: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let s = if fast.contains(&i) { 0.12 } else { 0.004 };
                Vector3::new(
                    rng.gen_range(-s..s),
                    rng.gen_range(-s..s),
                    rng.gen_range(-s..s),
                )
            })
            .collect();
        let mut x = net.x0.clone();
        let cut2 = 3.0f64 * 3.0;
        for step in 0..400 {
            for i in 0..n {
                // Fast nodes turn about (whip); the others drift.
                let turn = if fast.contains(&i) && (step / 15) % 2 == 1 {
                    -1.0
                } else {
                    1.0
                };
                x[i] += vel[i] * turn;
            }
            if let Upkeep::Rows { strays, .. } = v.upkeep(&x) {
                match strays.len() {
                    0 => {}
                    s if s <= max_strays => one_by_one += 1,
                    _ => binned_again += 1,
                }
            }
            v.maintain(&x, &net.fibre, &topo, false);
            // The pairs across the cut planes, kept through builds and row searches, are
            // those of the rows as they stand.
            let kept = v.cross.clone();
            assert_eq!(
                kept,
                cross_by_sort(&v),
                "step {step}: pairs across the cut planes"
            );
            v.find_cross();
            assert_eq!(
                v.cross, kept,
                "step {step}: pairs across the cut planes, found again"
            );
            assert!(kept.iter().all(|c| !c.is_empty()));
            let listed = v.pairs();
            let (mut row, mut back) = (Vec::new(), Vec::new());
            for i in 0..n {
                v.sorted_row(i, &mut row);
                assert!(row.windows(2).all(|w| w[0].0 < w[1].0));
                for &(j, _) in &row {
                    v.sorted_row(j as usize, &mut back);
                    assert!(back.iter().any(|e| e.0 == i as u32));
                }
                for j in i + 1..n {
                    if net.fibre[i] != net.fibre[j] && (x[j] - x[i]).norm_squared() <= cut2 {
                        assert!(
                            listed.binary_search(&(i as u32, j as u32)).is_ok(),
                            "step {step}: pair ({i}, {j}) in reach but not listed"
                        );
                    }
                }
            }
        }
        assert!(v.updates > 20, "{} row searches", v.updates);
        assert!(v.rebuilds < 10, "{} full builds", v.rebuilds);
        if max_strays >= fast.len() {
            assert!(one_by_one > 20, "{one_by_one}, {binned_again}");
        } else {
            assert!(binned_again > 5, "{one_by_one}, {binned_again}");
        }
    }

    /// A node that moved more than skin/2 from where its row was searched has its row
    /// searched again; when more nodes than the full build's threshold have, the list is
    /// built again; otherwise it is fresh.
    #[test]
    fn upkeep_follows_the_moves() {
        let x0: Vec<Vector3<f64>> = (0..40)
            .map(|k| Vector3::new(10.0 * k as f64, 0.0, 0.0))
            .collect();
        let fibre: Vec<u32> = (0..40).collect();
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let mut v = Vdw::new(law, 1.0, BondedPairs::Include, &x0);
        let topo = Topology::empty(40, vec![]);
        v.rebuild(&x0, &fibre, &topo, false);
        let mut x = x0.clone();
        x[3].x += 0.5; // at skin/2: still fresh
        assert!(matches!(v.upkeep(&x), Upkeep::Fresh));
        x[3].x += 0.01;
        match v.upkeep(&x) {
            Upkeep::Rows {
                movers,
                far,
                strays,
            } => {
                assert_eq!(movers, vec![3]);
                assert!((far - 0.51).abs() < 1e-12);
                assert!(strays.is_empty());
            }
            _ => panic!("one node past skin/2 should have its row searched again"),
        }
        v.maintain(&x, &fibre, &topo, false);
        assert!(matches!(v.upkeep(&x), Upkeep::Fresh));
        for p in &mut x {
            p.y += 0.6;
        }
        assert!(matches!(v.upkeep(&x), Upkeep::Full));
    }
}
