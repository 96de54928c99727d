//! The bond table every effect shares: which node pairs are bonded (every pair of one fibre
//! within the horizon, plus the crosslink bonds the crosslinks effect adds at bonded
//! crossovers), their reference lengths and kinds, and each node's incident bonds.

use super::crossovers::Crossover;
use super::Network;
use crate::neighbours::PointIndex;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum BondKind {
    Fibre,
    Crosslink,
}

/// Relative tolerance of "within the horizon": a pair at |ξ| ≤ h (1 + HORIZON_TOL) is bonded.
/// Node positions carry rounding, so the neighbour at exactly kΔ = h of a straight fibre sits
/// at h(1 ± 1e-16); without a tolerance about half of those bonds would be lost, while the
/// micromodulus calibration counts them all.
pub const HORIZON_TOL: f64 = 1e-9;

/// Marks a fibre bond in [`Topology::crossover`].
pub const NO_CROSSOVER: u32 = u32::MAX;

/// A crosslink bond to add: its nodes (i < j) and the crossover it fuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CrosslinkBond {
    pub i: u32,
    pub j: u32,
    pub crossover: u32,
}

/// A bond a network source states itself (a LAMMPS data file's bond list): its nodes (i < j),
/// spring constant k (pN/nm) and rest length r0 (nm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GivenBond {
    pub i: u32,
    pub j: u32,
    pub k: f64,
    pub r0: f64,
}

/// Bonds in CSR order: sorted by (i, j) with i < j.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Topology {
    pub pairs: Vec<(u32, u32)>,
    /// Reference length |ξ| (nm).
    pub r0: Vec<f64>,
    pub kind: Vec<BondKind>,
    /// Crossover of a crosslink bond, [`NO_CROSSOVER`] for fibre bonds.
    pub crossover: Vec<u32>,
    /// The bonds with a critical strain of their own (crosslinks), increasing in bond, each
    /// with it; every other bond takes the fibre value (see [`Self::crit`]). Kept apart, not
    /// one entry per bond: most bonds are fibre bonds.
    pub crit: Vec<(u32, f64)>,
    /// Spring constant of each bond (pN/nm) when the network source gives it (a data file's
    /// own bonds); None: the bonds effect derives it from the micromodulus.
    pub spring: Option<Vec<f64>>,
    /// All crossovers found (empty when the scene has no crosslinks).
    pub crossovers: Vec<Crossover>,
    /// Indices into `crossovers` of the bonded ones.
    pub bonded: Vec<u32>,
    /// Incident bonds of each node (bond indices in increasing order), CSR.
    inc_off: Vec<u32>,
    inc: Vec<u32>,
}

impl Topology {
    /// Bond b's own critical strain, if it has one (None: the fibre value).
    #[inline]
    pub fn crit(&self, b: usize) -> Option<f64> {
        self.crit
            .binary_search_by_key(&(b as u32), |e| e.0)
            .ok()
            .map(|k| self.crit[k].1)
    }

    /// The bond table of `fibre` bonds and `crosslinks`, sorted by node pair; the crosslink
    /// critical strains are set later by the crosslinks effect.
    pub fn assemble(
        net: &Network,
        fibre: Vec<(u32, u32)>,
        mut crosslinks: Vec<CrosslinkBond>,
        crossovers: Vec<Crossover>,
        bonded: Vec<u32>,
    ) -> Self {
        // Two crossovers of the same fibre pair may fuse the same node pair: keep one.
        crosslinks.sort_unstable_by_key(|b| (b.i, b.j, b.crossover));
        crosslinks.dedup_by_key(|b| (b.i, b.j));
        let mut all: Vec<(u32, u32, BondKind, u32)> = fibre
            .into_iter()
            .map(|(i, j)| (i, j, BondKind::Fibre, NO_CROSSOVER))
            .chain(
                crosslinks
                    .into_iter()
                    .map(|b| (b.i, b.j, BondKind::Crosslink, b.crossover)),
            )
            .collect();
        all.sort_unstable_by_key(|b| (b.0, b.1));
        let pairs: Vec<(u32, u32)> = all.iter().map(|b| (b.0, b.1)).collect();
        let (inc_off, inc) = incidence(net.nodes(), &pairs);
        Topology {
            r0: all
                .iter()
                .map(|b| (net.x0[b.1 as usize] - net.x0[b.0 as usize]).norm())
                .collect(),
            kind: all.iter().map(|b| b.2).collect(),
            crossover: all.iter().map(|b| b.3).collect(),
            crit: Vec::new(),
            spring: None,
            pairs,
            crossovers,
            bonded,
            inc_off,
            inc,
        }
    }

    /// The table of bonds a network source gives with their own spring constants and rest
    /// lengths; bonds between fibres are crosslinks (of no crossover).
    pub fn given(net: &Network, given: &[GivenBond]) -> Self {
        let mut all = given.to_vec();
        all.sort_by_key(|b| (b.i, b.j));
        let pairs: Vec<(u32, u32)> = all.iter().map(|b| (b.i, b.j)).collect();
        let (inc_off, inc) = incidence(net.nodes(), &pairs);
        let kind = pairs
            .iter()
            .map(|&(i, j)| {
                if net.fibre[i as usize] == net.fibre[j as usize] {
                    BondKind::Fibre
                } else {
                    BondKind::Crosslink
                }
            })
            .collect();
        Topology {
            r0: all.iter().map(|b| b.r0).collect(),
            kind,
            crossover: vec![NO_CROSSOVER; all.len()],
            crit: Vec::new(),
            spring: Some(all.iter().map(|b| b.k).collect()),
            pairs,
            crossovers: Vec::new(),
            bonded: Vec::new(),
            inc_off,
            inc,
        }
    }

    /// A table without bonds for a network of `nodes` nodes.
    pub fn empty(nodes: usize, crossovers: Vec<Crossover>) -> Self {
        Topology {
            inc_off: vec![0; nodes + 1],
            crossovers,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.pairs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
    pub fn crosslink_bonds(&self) -> usize {
        self.kind
            .iter()
            .filter(|k| **k == BondKind::Crosslink)
            .count()
    }

    /// Incident bonds of node p (bond indices, increasing).
    pub fn incident(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        self.inc[self.inc_off[p] as usize..self.inc_off[p + 1] as usize]
            .iter()
            .map(|&b| b as usize)
    }

    /// Number of nodes the table covers.
    pub fn nodes(&self) -> usize {
        self.inc_off.len().saturating_sub(1)
    }

    /// Number of bonds of node p.
    pub fn degree(&self, p: usize) -> usize {
        (self.inc_off[p + 1] - self.inc_off[p]) as usize
    }

    /// The bond joining p and q, if any.
    pub fn between(&self, p: usize, q: usize) -> Option<usize> {
        self.incident(p).find(|&b| {
            let (i, j) = self.pairs[b];
            (i as usize == q) || (j as usize == q)
        })
    }
}

/// Per-node incident bonds as CSR (offsets, bond indices), each node's list in bond order.
fn incidence(nodes: usize, pairs: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
    let mut off = vec![0u32; nodes + 1];
    for &(i, j) in pairs {
        off[i as usize + 1] += 1;
        off[j as usize + 1] += 1;
    }
    for p in 0..nodes {
        off[p + 1] += off[p];
    }
    let mut fill = off.clone();
    let mut inc = vec![0u32; 2 * pairs.len()];
    for (b, &(i, j)) in pairs.iter().enumerate() {
        for n in [i, j] {
            inc[fill[n as usize] as usize] = b as u32;
            fill[n as usize] += 1;
        }
    }
    (off, inc)
}

/// Bonds along fibres only: every pair of one fibre within the horizon.
pub fn fibre_bonds(net: &Network, horizon: f64) -> Vec<(u32, u32)> {
    let horizon = horizon * (1.0 + HORIZON_TOL);
    let index = PointIndex::new_for_radius(&net.x0, horizon);
    let mut out = Vec::new();
    let mut buf = Vec::new();
    for (i, p) in net.x0.iter().enumerate() {
        buf.clear();
        index.within(&net.x0, p, horizon, &mut buf);
        out.extend(
            buf.iter()
                .filter(|&&j| j as usize > i && net.fibre[j as usize] == net.fibre[i])
                .map(|&j| (i as u32, j)),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn straight_fibre_has_m_bonds_per_node_side() {
        let f: Vec<_> = (0..10).map(|k| Vector3::new(k as f64, 0.0, 0.0)).collect();
        let net = Network::from_fibres(vec![f], 1.0, None);
        let t = Topology::assemble(&net, fibre_bonds(&net, 3.0), vec![], vec![], vec![]);
        // 9 + 8 + 7 bonds of lengths 1, 2, 3
        assert_eq!(t.len(), 24);
        assert!(t.pairs.windows(2).all(|w| w[0] < w[1]));
        // An interior node has 3 bonds on each side; its bond to the next node is found.
        assert_eq!(t.degree(5), 6);
        let b = t.between(5, 6).unwrap();
        assert_eq!(t.pairs[b], (5, 6));
        assert_eq!(t.between(0, 9), None);
    }
}
