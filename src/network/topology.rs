//! Which node pairs are bonded: every pair of one fibre within the horizon, and at each
//! bonded crossover every pair of its two fibres' fused nodes within the horizon. Also which
//! crossovers are bonded and the critical strain of each crosslink bond.

use super::crossovers::Crossover;
use super::rng::{stream, Stream};
use super::Network;
use crate::neighbours::PointIndex;
use crate::scene::{Crosslinks, DrawPer, NegativeDraw};
use rand::seq::SliceRandom;
use rand::Rng;
use rand_distr::StandardNormal;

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

/// Bonds in CSR order: sorted by (i, j) with i < j.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    pub pairs: Vec<(u32, u32)>,
    /// Reference length |ξ| (nm).
    pub r0: Vec<f64>,
    pub kind: Vec<BondKind>,
    /// Crossover of a crosslink bond, [`NO_CROSSOVER`] for fibre bonds.
    pub crossover: Vec<u32>,
    /// Critical strain of crosslink bonds (None: the fibre value).
    pub crit: Vec<Option<f64>>,
    /// All crossovers found (empty when the scene has no crosslinks).
    pub crossovers: Vec<Crossover>,
    /// Indices into `crossovers` of the bonded ones.
    pub bonded: Vec<u32>,
}

impl Topology {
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
}

/// Bonds along fibres only.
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

/// Nodes of fibre `f` within `h` of any of the contact points.
fn fused_nodes(net: &Network, f: u32, contacts: &[nalgebra::Vector3<f64>], h: f64) -> Vec<u32> {
    let h2 = (h * (1.0 + HORIZON_TOL)).powi(2);
    net.fibre_range(f as usize)
        .filter(|&i| {
            contacts
                .iter()
                .any(|c| (net.x0[i] - c).norm_squared() <= h2)
        })
        .map(|i| i as u32)
        .collect()
}

/// Chooses the bonded crossovers: exactly round(fraction · n) of them, at random.
pub fn select_bonded(n: usize, fraction: f64, seed: u64) -> Vec<u32> {
    let k = (fraction * n as f64).round() as usize;
    if k >= n {
        return (0..n as u32).collect();
    }
    let mut idx: Vec<u32> = (0..n as u32).collect();
    let mut rng = stream(seed, Stream::CrosslinkMap);
    idx.shuffle(&mut rng);
    let mut chosen = idx[..k].to_vec();
    chosen.sort_unstable();
    chosen
}

/// One draw of N(mean, sd) with the scene's rule for negative values.
fn draw(rng: &mut impl Rng, mean: f64, sd: f64, rule: NegativeDraw) -> f64 {
    loop {
        let z: f64 = rng.sample(StandardNormal);
        let s = mean + sd * z;
        if s >= 0.0 {
            return s;
        }
        match rule {
            NegativeDraw::Zero => return 0.0,
            NegativeDraw::Redraw => continue,
        }
    }
}

/// Builds the bond topology. `crosslinks` carries the scene section, the crossovers found,
/// the fibre critical strain and the seed.
pub fn build(
    net: &Network,
    horizon: f64,
    crosslinks: Option<(&Crosslinks, Vec<Crossover>, f64, u64)>,
) -> Topology {
    let mut pairs: Vec<(u32, u32, BondKind, u32)> = fibre_bonds(net, horizon)
        .into_iter()
        .map(|(i, j)| (i, j, BondKind::Fibre, NO_CROSSOVER))
        .collect();
    let mut crossovers = Vec::new();
    let mut bonded = Vec::new();
    let mut crit_of_crossover = Vec::new();
    let mut draw_rule = None;
    if let Some((x, found, fibre_sc, seed)) = crosslinks {
        crossovers = found;
        bonded = select_bonded(crossovers.len(), x.fraction, seed);
        let mean = x.critical_strain_mean.unwrap_or(fibre_sc);
        // One draw per crossover, in crossover order, whether bonded or not: the same seed
        // gives the same strains at the same crossovers for any fraction.
        let mut rng = stream(seed, Stream::CriticalStrain);
        if x.draw_per == DrawPer::Crossover {
            crit_of_crossover = (0..crossovers.len())
                .map(|_| draw(&mut rng, mean, x.critical_strain_sd, x.negative_draw))
                .collect();
        }
        draw_rule = Some((rng, mean, x.critical_strain_sd, x.negative_draw, x.draw_per));
        let h2 = (horizon * (1.0 + HORIZON_TOL)).powi(2);
        let mut cross: Vec<(u32, u32, BondKind, u32)> = Vec::new();
        for &c in &bonded {
            let xo = &crossovers[c as usize];
            let fa = fused_nodes(net, xo.a, &xo.contacts, horizon);
            let fb = fused_nodes(net, xo.b, &xo.contacts, horizon);
            for &p in &fa {
                for &q in &fb {
                    if (net.x0[p as usize] - net.x0[q as usize]).norm_squared() <= h2 {
                        cross.push((p.min(q), p.max(q), BondKind::Crosslink, c));
                    }
                }
            }
        }
        // Two crossovers of the same fibre pair may fuse the same node pair: keep one.
        cross.sort_unstable_by_key(|b| (b.0, b.1, b.3));
        cross.dedup_by_key(|b| (b.0, b.1));
        pairs.extend(cross);
    }
    pairs.sort_unstable_by_key(|b| (b.0, b.1));
    let mut t = Topology {
        r0: pairs
            .iter()
            .map(|b| (net.x0[b.1 as usize] - net.x0[b.0 as usize]).norm())
            .collect(),
        kind: pairs.iter().map(|b| b.2).collect(),
        crossover: pairs.iter().map(|b| b.3).collect(),
        crit: Vec::with_capacity(pairs.len()),
        pairs: pairs.iter().map(|b| (b.0, b.1)).collect(),
        crossovers,
        bonded,
    };
    for k in 0..t.pairs.len() {
        let c = match (t.kind[k], draw_rule.as_mut()) {
            (BondKind::Crosslink, Some((rng, mean, sd, rule, per))) => Some(match per {
                DrawPer::Crossover => crit_of_crossover[t.crossover[k] as usize],
                DrawPer::Bond => draw(rng, *mean, *sd, *rule),
            }),
            _ => None,
        };
        t.crit.push(c);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn straight_fibre_has_m_bonds_per_node_side() {
        let f: Vec<_> = (0..10).map(|k| Vector3::new(k as f64, 0.0, 0.0)).collect();
        let net = Network::from_fibres(vec![f], 1.0, None);
        let t = build(&net, 3.0, None);
        // 9 + 8 + 7 bonds of lengths 1, 2, 3
        assert_eq!(t.len(), 24);
        assert!(t.pairs.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn selection_is_exact_fraction_and_seeded() {
        let a = select_bonded(100, 0.3, 5);
        assert_eq!(a.len(), 30);
        assert_eq!(a, select_bonded(100, 0.3, 5));
        assert_ne!(a, select_bonded(100, 0.3, 6));
        assert_eq!(select_bonded(7, 1.0, 1).len(), 7);
    }

    #[test]
    fn negative_draws_follow_the_rule() {
        let mut rng = stream(1, Stream::CriticalStrain);
        let zero: Vec<f64> = (0..2000)
            .map(|_| draw(&mut rng, 0.3, 0.27, NegativeDraw::Zero))
            .collect();
        let zeros = zero.iter().filter(|s| **s == 0.0).count();
        // P(N(0.3, 0.27) < 0) = Φ(−1.111) ≈ 0.133
        assert!((200..340).contains(&zeros), "{zeros} zeros");
        let redraw: Vec<f64> = (0..2000)
            .map(|_| draw(&mut rng, 0.3, 0.27, NegativeDraw::Redraw))
            .collect();
        assert!(redraw.iter().all(|s| *s > 0.0));
    }
}
