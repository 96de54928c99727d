//! Crosslinks at crossovers (`[effects.crosslinks]`): which crossovers are bonded, the bonds
//! that fuse them, and the critical strain of each crosslink bond.
//!
//! Two fibres touch where their centre lines come closer than `contact_distance` in 3-D
//! (`network::crossovers`). A bonded crossover fuses the nodes of both fibres within the
//! horizon of any of its contact points: every pair of fused nodes of the two fibres within
//! the horizon is bonded (paper §4.1). Exactly round(fraction · n) crossovers are bonded,
//! chosen by a seeded shuffle; the critical strains are drawn from N(mean, sd) on their own
//! seeded stream, so the map does not move when the spread changes (S6: B and C share it).
//! Crosslinks add bonds to the shared table; the bonds effect then treats them like any bond.

use crate::error::{Checker, Result};
use crate::network::crossovers::{self, Crossover};
use crate::network::rng::{stream, Stream};
use crate::network::topology::{BondKind, CrosslinkBond, Topology, HORIZON_TOL};
use crate::network::Network;
use rand::seq::SliceRandom;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NegativeDraw {
    /// A draw below zero becomes zero: the crosslink breaks at its first stretch.
    Zero,
    /// Draw again until non-negative.
    Redraw,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrawPer {
    /// One critical strain for all bonds of a crossover.
    Crossover,
    /// One draw per crosslink bond.
    Bond,
}

/// `[effects.crosslinks]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crosslinks {
    /// Fibre centre lines closer than this touch (nm); default: the LJ zero-force distance.
    #[serde(default = "d_contact_distance")]
    pub contact_distance: f64,
    /// Fraction of crossovers that are bonded, chosen at random.
    #[serde(default = "d_one")]
    pub fraction: f64,
    /// Mean critical strain of crosslink bonds; defaults to the fibre s_c.
    #[serde(default)]
    pub critical_strain_mean: Option<f64>,
    /// Standard deviation of the crosslink critical strain.
    #[serde(default)]
    pub critical_strain_sd: f64,
    #[serde(default = "d_negative_draw")]
    pub negative_draw: NegativeDraw,
    #[serde(default = "d_draw_per")]
    pub draw_per: DrawPer,
}

fn d_contact_distance() -> f64 {
    2f64.powf(1.0 / 6.0) * 1.1
}
fn d_one() -> f64 {
    1.0
}
fn d_negative_draw() -> NegativeDraw {
    NegativeDraw::Zero
}
fn d_draw_per() -> DrawPer {
    DrawPer::Crossover
}

impl Default for Crosslinks {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl super::EffectSection for Crosslinks {
    fn validate(&self, c: &Checker, all: &super::Sections) -> Result<()> {
        all.require_bonds(c, "crosslinks")?;
        c.positive("effects.crosslinks.contact_distance", self.contact_distance)?;
        c.within("effects.crosslinks.fraction", self.fraction, 0.0, 1.0)?;
        if let Some(mean) = self.critical_strain_mean {
            c.positive("effects.crosslinks.critical_strain_mean", mean)?;
        }
        c.non_negative(
            "effects.crosslinks.critical_strain_sd",
            self.critical_strain_sd,
        )
    }
}

/// Crossovers of a network at contact distance `distance`: touching segment pairs of the same
/// two fibres within ⌈h/Δ⌉ + 1 segments of each other form one crossover.
pub fn find_crossovers(net: &Network, distance: f64, horizon: f64) -> Vec<Crossover> {
    let join = (horizon / net.spacing).ceil() as usize + 1;
    crossovers::find(net, distance, join)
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

/// The bonds fusing the `bonded` crossovers: every pair of fused nodes of the two fibres
/// within the horizon.
pub fn bonds(
    net: &Network,
    horizon: f64,
    crossovers: &[Crossover],
    bonded: &[u32],
) -> Vec<CrosslinkBond> {
    let h2 = (horizon * (1.0 + HORIZON_TOL)).powi(2);
    let mut out = Vec::new();
    for &c in bonded {
        let xo = &crossovers[c as usize];
        let fa = fused_nodes(net, xo.a, &xo.contacts, horizon);
        let fb = fused_nodes(net, xo.b, &xo.contacts, horizon);
        for &p in &fa {
            for &q in &fb {
                if (net.x0[p as usize] - net.x0[q as usize]).norm_squared() <= h2 {
                    out.push(CrosslinkBond {
                        i: p.min(q),
                        j: p.max(q),
                        crossover: c,
                    });
                }
            }
        }
    }
    out
}

impl Crosslinks {
    /// Sets the critical strain of every crosslink bond of `topo`: one draw per crossover, in
    /// crossover order, whether bonded or not (the same seed gives the same strains at the
    /// same crossovers for any fraction), or one per bond in bond order.
    pub fn assign_critical_strains(&self, topo: &mut Topology, fibre_sc: f64, seed: u64) {
        let mean = self.critical_strain_mean.unwrap_or(fibre_sc);
        let sd = self.critical_strain_sd;
        let mut rng = stream(seed, Stream::CriticalStrain);
        let per_crossover: Vec<f64> = match self.draw_per {
            DrawPer::Crossover => (0..topo.crossovers.len())
                .map(|_| draw(&mut rng, mean, sd, self.negative_draw))
                .collect(),
            DrawPer::Bond => Vec::new(),
        };
        topo.crit.clear();
        for k in 0..topo.len() {
            if topo.kind[k] == BondKind::Crosslink {
                let sc = match self.draw_per {
                    DrawPer::Crossover => per_crossover[topo.crossover[k] as usize],
                    DrawPer::Bond => draw(&mut rng, mean, sd, self.negative_draw),
                };
                topo.crit.push((k as u32, sc));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
