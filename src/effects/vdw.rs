//! van der Waals attraction between nodes of different fibres (paper §3.2): pair energy
//! `w(r) V_p V_q` with the LJ law of [`super::lj`], never along one fibre, never damaged.
//!
//! Pairs come from a Verlet list: all pairs of different fibres within cutoff + skin, found
//! with the kd-tree and rebuilt once any node has moved more than skin/2 since the last build,
//! so no pair inside the cut-off is ever missed. The list is a full list (each pair under both
//! nodes) so every node sums its own force in a fixed order: no atomics, the same bits for
//! any thread count. Pairs joined by a crosslink bond are handled by the scene's rule
//! (`bonded_pairs`); with `exclude_while_bonded` and breakage on they stay in the list tagged
//! with their bond and act once it breaks.

use super::bonds::Bonds;
use super::breakage::Breakage;
use super::lj::LjLaw;
use super::MIN_LEN;
use crate::neighbours::PointIndex;
use crate::network::topology::BondKind;
use crate::scene::BondedPairs;
use nalgebra::Vector3;
use rayon::prelude::*;

/// No bond tags this pair.
const UNTAGGED: u32 = u32::MAX;

pub struct Vdw {
    pub law: LjLaw,
    pub skin: f64,
    pub rule: BondedPairs,
    volume: Vec<f64>,
    fibre: Vec<u32>,
    /// Reference x and y of each node, to know its side of the cut planes.
    side: Vec<[bool; 2]>,
    off: Vec<u32>,
    nbr: Vec<u32>,
    tag: Vec<u32>,
    x_build: Vec<Vector3<f64>>,
    /// Tagged pairs are present (the kernel must look at bond state).
    any_tag: bool,
    /// Pairs (i on the negative side, j on the positive side, tag) across x = 0 and y = 0.
    cross: [Vec<(u32, u32, u32)>; 2],
    pub rebuilds: u64,
}

impl Vdw {
    pub fn new(
        law: LjLaw,
        skin: f64,
        rule: BondedPairs,
        volume: Vec<f64>,
        fibre: Vec<u32>,
        x0: &[Vector3<f64>],
    ) -> Self {
        Vdw {
            law,
            skin,
            rule,
            volume,
            fibre,
            side: x0.iter().map(|p| [p.x < 0.0, p.y < 0.0]).collect(),
            off: Vec::new(),
            nbr: Vec::new(),
            tag: Vec::new(),
            x_build: Vec::new(),
            any_tag: false,
            cross: [Vec::new(), Vec::new()],
            rebuilds: 0,
        }
    }

    /// Number of (ordered) pairs in the list.
    pub fn list_len(&self) -> usize {
        self.nbr.len()
    }

    /// The neighbour list as unordered pairs i < j (for tests and export).
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..self.off.len().saturating_sub(1) {
            for e in self.off[i] as usize..self.off[i + 1] as usize {
                if self.nbr[e] as usize > i {
                    out.push((i as u32, self.nbr[e]));
                }
            }
        }
        out
    }

    /// Rebuilds the list at positions `x` if it may have become stale (or was never built).
    /// A pair can only have closed in from beyond cutoff + skin to within the cut-off if its
    /// two nodes together moved more than `skin`, so the list is exact as long as the two
    /// largest displacements since the build sum to at most `skin`. Returns whether it rebuilt.
    pub fn update(&mut self, x: &[Vector3<f64>], bonds: Option<&Bonds>) -> bool {
        if !self.x_build.is_empty() {
            let (d1, d2) = x
                .par_iter()
                .with_min_len(MIN_LEN)
                .zip(self.x_build.par_iter())
                .fold(
                    || (0.0, 0.0),
                    |t, (a, b)| top_two(t, ((a - b).norm_squared(), 0.0)),
                )
                .reduce(|| (0.0, 0.0), top_two);
            if d1.sqrt() + d2.sqrt() <= self.skin {
                return false;
            }
        }
        self.rebuild(x, bonds);
        true
    }

    /// Positions of the last build (checkpoints).
    pub fn build_positions(&self) -> &[Vector3<f64>] {
        &self.x_build
    }

    /// Restores a list built at `x_build` after `rebuilds` builds: the list is a pure
    /// function of the build positions, so rebuilding there gives the same list.
    pub fn restore(&mut self, x_build: &[Vector3<f64>], rebuilds: u64, bonds: Option<&Bonds>) {
        self.rebuild(x_build, bonds);
        self.rebuilds = rebuilds;
    }

    /// Rebuilds the list now, moved or not (benchmarks).
    pub fn update_forced(&mut self, x: &[Vector3<f64>], bonds: Option<&Bonds>) {
        self.rebuild(x, bonds);
    }

    fn rebuild(&mut self, x: &[Vector3<f64>], bonds: Option<&Bonds>) {
        let reach = self.law.cutoff + self.skin;
        let index = PointIndex::new_for_radius(x, reach);
        let breakage_on = bonds.is_some_and(|b| b.breakage.is_some());
        let (fibre, rule) = (&self.fibre, self.rule);
        // One kd-tree query per run of GROUP consecutive nodes (a fibre is a chain, so they sit
        // close together): a ball around the run's centre that covers every node's ball, then
        // the exact test per node. Far fewer tree walks for the same exact list.
        const GROUP: usize = 8;
        let mut groups = Vec::with_capacity(x.len() / GROUP + 1);
        let mut start = 0;
        for i in 1..=x.len() {
            if i == x.len() || i - start == GROUP || fibre[i] != fibre[start] {
                groups.push(start..i);
                start = i;
            }
        }
        let r2 = reach * reach;
        let lists: Vec<Vec<(u32, u32)>> = groups
            .into_par_iter()
            .with_min_len(32)
            .flat_map_iter(|nodes| {
                let centre =
                    nodes.clone().fold(Vector3::zeros(), |c, i| c + x[i]) / nodes.len() as f64;
                let spread = nodes
                    .clone()
                    .map(|i| (x[i] - centre).norm())
                    .fold(0.0, f64::max);
                let mut candidates = Vec::new();
                index.within(x, &centre, reach + spread, &mut candidates);
                nodes
                    .map(move |i| {
                        candidates
                            .iter()
                            .copied()
                            .filter(|&j| {
                                fibre[j as usize] != fibre[i]
                                    && (x[j as usize] - x[i]).norm_squared() <= r2
                            })
                            .filter_map(|j| {
                                let bond = bonds.and_then(|bs| {
                                    bs.between(i, j as usize)
                                        .filter(|&b| bs.kind[b] == BondKind::Crosslink)
                                });
                                match (bond, rule) {
                                    (None, _) | (Some(_), BondedPairs::Include) => {
                                        Some((j, UNTAGGED))
                                    }
                                    (Some(_), BondedPairs::ExcludeAlways) => None,
                                    (Some(b), BondedPairs::ExcludeWhileBonded) => {
                                        breakage_on.then_some((j, b as u32))
                                    }
                                }
                            })
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        self.off.clear();
        self.nbr.clear();
        self.tag.clear();
        self.off.push(0);
        for l in &lists {
            for &(j, t) in l {
                self.nbr.push(j);
                self.tag.push(t);
            }
            self.off.push(self.nbr.len() as u32);
        }
        self.any_tag = self.tag.iter().any(|&t| t != UNTAGGED);
        for (plane, cross) in self.cross.iter_mut().enumerate() {
            cross.clear();
            for i in 0..x.len() {
                if !self.side[i][plane] {
                    continue;
                }
                for e in self.off[i] as usize..self.off[i + 1] as usize {
                    let j = self.nbr[e];
                    if !self.side[j as usize][plane] {
                        cross.push((i as u32, j, self.tag[e]));
                    }
                }
            }
        }
        self.x_build.clear();
        self.x_build.extend_from_slice(x);
        self.rebuilds += 1;
    }

    #[inline(always)]
    fn active(tag: u32, broken: Option<&Breakage>) -> bool {
        tag == UNTAGGED || broken.is_some_and(|br| br.is_broken(tag as usize))
    }

    /// Force on i from j (pN).
    #[inline(always)]
    fn pair_force(&self, x: &[Vector3<f64>], i: usize, j: usize) -> Vector3<f64> {
        let d = x[j] - x[i];
        let r2 = d.norm_squared();
        if r2 == 0.0 {
            // Coincident nodes: no direction to push along.
            return Vector3::zeros();
        }
        d * (self.law.de_dr_over_r(r2) * self.volume[i] * self.volume[j])
    }

    /// Adds the vdW force on every node to `forces`.
    pub fn add_forces(
        &self,
        x: &[Vector3<f64>],
        bonds: Option<&Bonds>,
        forces: &mut [Vector3<f64>],
    ) {
        let broken = bonds.and_then(|b| b.breakage.as_ref());
        if self.any_tag {
            self.add_forces_impl::<true>(x, broken, forces)
        } else {
            self.add_forces_impl::<false>(x, broken, forces)
        }
    }

    fn add_forces_impl<const TAGGED: bool>(
        &self,
        x: &[Vector3<f64>],
        broken: Option<&Breakage>,
        forces: &mut [Vector3<f64>],
    ) {
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(i, fi)| {
                let mut acc = Vector3::zeros();
                for e in self.off[i] as usize..self.off[i + 1] as usize {
                    if TAGGED && !Self::active(self.tag[e], broken) {
                        continue;
                    }
                    acc += self.pair_force(x, i, self.nbr[e] as usize);
                }
                *fi += acc;
            });
    }

    /// vdW energy (zJ).
    pub fn energy(&self, x: &[Vector3<f64>], bonds: Option<&Bonds>) -> f64 {
        let broken = bonds.and_then(|b| b.breakage.as_ref());
        0.5 * super::det_sum(x.len(), |i| {
            let mut e = 0.0;
            for k in self.off[i] as usize..self.off[i + 1] as usize {
                if !Self::active(self.tag[k], broken) {
                    continue;
                }
                let j = self.nbr[k] as usize;
                e += self.law.energy((x[j] - x[i]).norm()) * self.volume[i] * self.volume[j];
            }
            e
        })
    }

    /// Force that the positive side exerts on the negative side across plane 0 (x = 0) or
    /// 1 (y = 0) through vdW pairs (pN).
    pub fn cut_force(
        &self,
        x: &[Vector3<f64>],
        bonds: Option<&Bonds>,
        plane: usize,
    ) -> Vector3<f64> {
        let broken = bonds.and_then(|b| b.breakage.as_ref());
        let mut f = Vector3::zeros();
        for &(i, j, t) in &self.cross[plane] {
            if Self::active(t, broken) {
                f += self.pair_force(x, i as usize, j as usize);
            }
        }
        f
    }

    /// Per-node sum of positive pair curvatures at positions x (pN/nm), for the stable step.
    pub fn node_stiffness(&self, x: &[Vector3<f64>], i: usize) -> f64 {
        (self.off[i] as usize..self.off[i + 1] as usize)
            .map(|e| {
                let j = self.nbr[e] as usize;
                self.law.curvature((x[j] - x[i]).norm()).max(0.0) * self.volume[i] * self.volume[j]
            })
            .sum()
    }
}

/// Merges two (largest, second largest) pairs of squared displacements.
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
    use crate::network::generate::generate;
    use crate::scene::Generate;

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
            let mut v = Vdw::new(
                law,
                0.7,
                BondedPairs::Include,
                vec![1.0; net.nodes()],
                net.fibre.clone(),
                &net.x0,
            );
            assert!(v.update(&net.x0, None));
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
        let mut v = Vdw::new(
            law,
            1.0,
            BondedPairs::Include,
            vec![1.0; 3],
            vec![0, 1, 2],
            &x0,
        );
        assert!(v.update(&x0, None));
        let mut x = x0.clone();
        x[0].x += 0.9; // one node moving 0.9 < skin: no pair can have closed in by more
        assert!(!v.update(&x, None));
        x[1].x -= 0.2; // 0.9 + 0.2 > skin
        assert!(v.update(&x, None));
    }
}
