//! Irreversible bond breakage (`[effects.breakage]`, paper Eq. 7): a bond whose strain ever
//! exceeds its critical strain carries no elastic force from then on. Crosslink bonds carry
//! their own critical strain (see `crosslinks`).
//!
//! The break state is shared: the model owns one [`BreakState`] and lends it to every effect.
//! The bond kernel writes it (and books the energy each bond held when it broke); vdW reads it
//! to switch a crosslinked pair's LJ on, bending to drop the angle terms through a broken
//! bond, the measurements for damage and broken-bond counts.
//!
//! The flags are relaxed atomics only so that the bond kernel can update bonds of many chunks
//! in parallel without splitting the arrays: every bond is read and written by exactly one
//! task per evaluation, so the result is the same for any number of threads. Bonds broken in
//! the current evaluation are also listed (sorted, so in a fixed order) for effects that must
//! react to a break.

use crate::error::{Checker, Result};
use crate::network::topology::{BondKind, Topology};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
use std::sync::Mutex;

/// `[effects.breakage]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Breakage {
    /// Critical strain s_c of fibre bonds.
    #[serde(default = "d_sc")]
    pub critical_strain: f64,
}

fn d_sc() -> f64 {
    0.30
}

impl Default for Breakage {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl super::EffectSection for Breakage {
    fn validate(&self, c: &Checker, all: &super::Sections) -> Result<()> {
        all.require_bonds(c, "breakage")?;
        c.positive("effects.breakage.critical_strain", self.critical_strain)
    }
}

/// Break state of every bond.
#[derive(Debug)]
pub struct BreakState {
    /// Critical strain of every bond without its own in the bond table (`Topology::crit`,
    /// the crosslinks' draws): the fibres' value, kept once rather than per bond.
    fibre_sc: f64,
    broken: Vec<AtomicBool>,
    /// Elastic energy each bond held at the evaluation it broke (zJ), as f64 bits.
    released: Vec<AtomicU64>,
    /// Bonds broken by the current evaluation.
    fresh: Mutex<Vec<u32>>,
}

impl BreakState {
    /// Every bond intact, with the crosslinks' own critical strains and `fibre_sc` elsewhere.
    pub fn new(topo: &Topology, section: &Breakage) -> Self {
        let n = topo.len();
        BreakState {
            fibre_sc: section.critical_strain,
            broken: (0..n).map(|_| AtomicBool::new(false)).collect(),
            released: (0..n).map(|_| AtomicU64::new(0)).collect(),
            fresh: Mutex::new(Vec::new()),
        }
    }

    /// The critical strain of the fibre bonds (and of every bond without one of its own).
    pub fn fibre_strain(&self) -> f64 {
        self.fibre_sc
    }

    /// Critical strain of bond b of `topo` (the table this state was made for): its own
    /// (a crosslink's), else the fibres'.
    #[inline]
    pub fn critical_strain(&self, topo: &Topology, b: usize) -> f64 {
        topo.crit(b).unwrap_or(self.fibre_sc)
    }

    pub fn len(&self) -> usize {
        self.broken.len()
    }

    pub fn is_empty(&self) -> bool {
        self.broken.is_empty()
    }

    #[inline(always)]
    pub fn is_broken(&self, b: usize) -> bool {
        self.broken[b].load(Relaxed)
    }

    /// Marks bond `b` broken, holding `energy` when it broke.
    #[inline(always)]
    pub fn set_broken(&self, b: usize, energy: f64) {
        self.broken[b].store(true, Relaxed);
        self.released[b].store(energy.to_bits(), Relaxed);
        self.fresh.lock().expect("break list").push(b as u32);
    }

    /// Energy bond `b` held when it broke (zJ); 0 while intact.
    pub fn released(&self, b: usize) -> f64 {
        f64::from_bits(self.released[b].load(Relaxed))
    }

    /// Energy released by all broken bonds so far (zJ).
    pub fn released_total(&self) -> f64 {
        super::det_sum(self.len(), |b| self.released(b))
    }

    /// Starts a force evaluation: forgets the previous evaluation's breaks.
    pub fn begin_evaluation(&self) {
        self.fresh.lock().expect("break list").clear();
    }

    /// Ends the bonds' part of an evaluation: puts its breaks in bond order.
    pub fn sort_fresh(&self) {
        self.fresh.lock().expect("break list").sort_unstable();
    }

    /// Bonds broken by the current evaluation, in bond order.
    pub fn fresh(&self) -> Vec<u32> {
        self.fresh.lock().expect("break list").clone()
    }

    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| b.load(Relaxed)).count()
    }

    /// (broken bonds, broken crosslink bonds).
    pub fn broken_counts(&self, topo: &Topology) -> (usize, usize) {
        let crosslinks = (0..self.len())
            .filter(|&b| self.is_broken(b) && topo.kind[b] == BondKind::Crosslink)
            .count();
        (self.broken_count(), crosslinks)
    }

    /// Fraction of each node's bonds that are broken.
    pub fn damage(&self, topo: &Topology) -> Vec<f64> {
        (0..topo.nodes())
            .map(|p| {
                let n = topo.degree(p);
                if n == 0 {
                    return 0.0;
                }
                let broken = topo.incident(p).filter(|&b| self.is_broken(b)).count();
                broken as f64 / n as f64
            })
            .collect()
    }

    /// The flags and released energies (checkpoints).
    pub fn save(&self) -> (Vec<bool>, Vec<f64>) {
        (
            (0..self.len()).map(|b| self.is_broken(b)).collect(),
            (0..self.len()).map(|b| self.released(b)).collect(),
        )
    }

    /// Sets the state of every bond (checkpoint restore).
    pub fn restore(&self, broken: &[bool], released: &[f64]) {
        for (b, (&k, &e)) in broken.iter().zip(released).enumerate() {
            self.broken[b].store(k, Relaxed);
            self.released[b].store(e.to_bits(), Relaxed);
        }
    }
}

/// The LAMMPS side of breakage: one `fix bond/break` per breakable bond type (the types are
/// (K, r0, critical length)), and room in the special lists for what the fix rebuilds.
///
/// `fix bond/break` rebuilds the 1-3 and 1-4 lists of the atoms a break touches, without a
/// bound check: the export reserves `extra/special/per/atom` for the whole three-hop
/// neighbourhood of the busiest atom.
pub fn lammps_fixes(
    part: &mut super::interchange::LammpsPart,
    types: &[super::interchange::bonds::BondType],
    topo: &Topology,
) {
    let max12 = (0..topo.nodes()).map(|p| topo.degree(p)).max().unwrap_or(0);
    let three = max_three_hop(topo);
    part.read_data.push(format!(
        "extra/special/per/atom {}",
        three.saturating_sub(max12) + 4
    ));
    let breakable: Vec<(usize, f64)> = types
        .iter()
        .enumerate()
        .filter_map(|(t, ty)| ty.rmax.map(|r| (t + 1, r)))
        .collect();
    part.run_fixes.push(format!(
        "# breakage: one fix bond/break per bond type, critical length r0 + s_c*max(r0, floor) ({} fixes)",
        breakable.len()
    ));
    for (t, r) in &breakable {
        part.run_fixes
            .push(format!("fix             brk{t} all bond/break 1 {t} {r:?}"));
    }
}

/// Largest number of distinct atoms within three bond hops of one atom: the size the special
/// list of an atom reaches once fix bond/break rebuilds its 1-3 and 1-4 neighbours.
fn max_three_hop(topo: &Topology) -> usize {
    let other = |b: usize, p: usize| {
        let (i, j) = topo.pairs[b];
        if i as usize == p {
            j as usize
        } else {
            i as usize
        }
    };
    let mut best = 0;
    let mut seen = std::collections::HashSet::new();
    for p in 0..topo.nodes() {
        seen.clear();
        let mut frontier = vec![p];
        seen.insert(p);
        for _ in 0..3 {
            let mut next = Vec::new();
            for &q in &frontier {
                for b in topo.incident(q) {
                    let r = other(b, q);
                    if seen.insert(r) {
                        next.push(r);
                    }
                }
            }
            frontier = next;
        }
        best = best.max(seen.len() - 1);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;
    use nalgebra::Vector3;

    #[test]
    fn three_hops_of_a_chain() {
        let f: Vec<_> = (0..10).map(|k| Vector3::new(k as f64, 0.0, 0.0)).collect();
        let net = Network::from_fibres(vec![f], 1.0, None);
        let pairs = (0..9).map(|i| (i, i + 1)).collect();
        let topo = Topology::assemble(&net, pairs, vec![], vec![], vec![]);
        assert_eq!(max_three_hop(&topo), 6);
    }
}
