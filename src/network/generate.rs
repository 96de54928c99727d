//! Algorithm 1 of the paper: directional wavy fibres grown in a box, then rotated about z
//! and cut to [-l, l]².
//!
//! Growth from node p with fixed family direction d: `d_new = d/|d| + γ r`, r ~ N(0, I₃),
//! `p_new = p + Δ d_new/|d_new|`. A node that would leave the box is drawn again with
//! γ ← γ − b (γ restarts from its family value at every node). When γ has dropped to zero
//! and even the straight step along d leaves the box, the fibre has reached the far face and
//! ends; otherwise it ends at `n_max` nodes.

use super::rng::{stream, Stream};
use super::{GenerationStats, Network};
use crate::error::{Checker, Result};
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Axis index and sign of a direction label such as "+x" or "-y".
pub fn axis_of(label: &str) -> Option<(usize, f64)> {
    let (sign, axis) = match label.as_bytes() {
        [b'+', a] => (1.0, *a),
        [b'-', a] => (-1.0, *a),
        [a] => (1.0, *a),
        _ => return None,
    };
    let k = match axis {
        b'x' => 0,
        b'y' => 1,
        b'z' => 2,
        _ => return None,
    };
    Some((k, sign))
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generate {
    /// Growth box lower corner (nm).
    #[serde(default = "d_box_min")]
    pub box_min: [f64; 3],
    /// Growth box upper corner (nm).
    #[serde(default = "d_box_max")]
    pub box_max: [f64; 3],
    /// Node spacing Δ along a fibre (nm).
    #[serde(default = "d_spacing")]
    pub spacing: f64,
    /// Waviness γ (standard deviation of the random direction perturbation).
    #[serde(default = "d_gamma")]
    pub gamma: f64,
    /// Reduction b of γ per retry when a new node falls outside the box.
    #[serde(default = "d_gamma_step")]
    pub gamma_step: f64,
    /// Largest number of nodes in one fibre.
    #[serde(default = "d_n_max")]
    pub n_max: usize,
    /// Depth of the band at the start face in which seeds are drawn (nm).
    #[serde(default = "d_seed_band")]
    pub seed_band: f64,
    /// Fibre families: growth direction and number of fibres.
    #[serde(default = "d_families")]
    pub families: Vec<Family>,
    /// Rotate each fibre about the z axis through the box centre by θ ~ U[0, π].
    #[serde(default = "d_true")]
    pub rotate: bool,
    /// Half-width l of the cut [-l,l]² (nm); none keeps the whole box.
    #[serde(default)]
    pub cut_half_width: Option<f64>,
    /// Pieces of fibre with fewer nodes than this after the cut are dropped.
    #[serde(default = "d_min_fibre_nodes")]
    pub min_fibre_nodes: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Family {
    /// Growth direction: "+x", "-x", "+y", "-y", "+z", "-z".
    pub direction: String,
    pub count: usize,
    /// Waviness of this family; defaults to the generator's γ.
    #[serde(default)]
    pub gamma: Option<f64>,
}

impl Generate {
    /// Range checks of `[network.generate]`.
    pub fn validate(&self, c: &Checker) -> Result<()> {
        let g = self;
        let f = "network.generate";
        c.finite3(&format!("{f}.box_min"), g.box_min)?;
        c.finite3(&format!("{f}.box_max"), g.box_max)?;
        for k in 0..3 {
            if g.box_max[k] <= g.box_min[k] {
                return Err(c.fail(
                    &format!("{f}.box_max"),
                    format!("{:?}", g.box_max),
                    "greater than box_min in every component",
                ));
            }
        }
        c.positive(&format!("{f}.spacing"), g.spacing)?;
        c.non_negative(&format!("{f}.gamma"), g.gamma)?;
        c.positive(&format!("{f}.gamma_step"), g.gamma_step)?;
        // A node at the far face retries with γ ← γ − b until γ reaches 0 (Algorithm 1), up to
        // γ/b times; with b = 1e-300, γ − b rounds to γ and the generator never ends. Allow at
        // most 10⁶ retries per node.
        let gamma_max = g
            .families
            .iter()
            .filter_map(|fam| fam.gamma)
            .fold(g.gamma, f64::max);
        if g.gamma_step < gamma_max * 1e-6 {
            return Err(c.fail(
                &format!("{f}.gamma_step"),
                g.gamma_step,
                &format!(
                    "at least γ/10⁶ = {:e} (γ = {gamma_max}: at most 10⁶ box retries per node)",
                    gamma_max * 1e-6
                ),
            ));
        }
        if g.n_max < 1 {
            return Err(c.fail(&format!("{f}.n_max"), g.n_max, "at least 1"));
        }
        c.positive(&format!("{f}.seed_band"), g.seed_band)?;
        if g.families.is_empty() {
            return Err(c.fail(&format!("{f}.families"), "[]", "at least one family"));
        }
        for (i, fam) in g.families.iter().enumerate() {
            if axis_of(&fam.direction).is_none() {
                return Err(c.fail(
                    &format!("{f}.families[{i}].direction"),
                    format!("{:?}", fam.direction),
                    "one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\"",
                ));
            }
            if let Some(gm) = fam.gamma {
                c.non_negative(&format!("{f}.families[{i}].gamma"), gm)?;
            }
        }
        if let Some(l) = g.cut_half_width {
            c.positive(&format!("{f}.cut_half_width"), l)?;
        }
        if g.min_fibre_nodes < 1 {
            return Err(c.fail(
                &format!("{f}.min_fibre_nodes"),
                g.min_fibre_nodes,
                "at least 1",
            ));
        }
        Ok(())
    }
}

fn inside(p: &Vector3<f64>, lo: &[f64; 3], hi: &[f64; 3]) -> bool {
    (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k])
}

fn normal3(rng: &mut impl Rng) -> Vector3<f64> {
    Vector3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

/// Grows one fibre from `seed` along unit direction `d`.
fn grow_fibre(
    g: &Generate,
    seed: Vector3<f64>,
    d: Vector3<f64>,
    gamma: f64,
    rng: &mut impl Rng,
    retried: &mut usize,
) -> Vec<Vector3<f64>> {
    let mut nodes = vec![seed];
    let mut p = seed;
    while nodes.len() < g.n_max {
        let mut gm = gamma;
        let mut next = None;
        let mut tries = 0usize;
        loop {
            let dir = d + normal3(rng) * gm;
            let norm = dir.norm();
            if norm > 0.0 {
                let cand = p + dir * (g.spacing / norm);
                if inside(&cand, &g.box_min, &g.box_max) {
                    next = Some(cand);
                    break;
                }
            }
            tries += 1;
            if gm <= 0.0 {
                break;
            }
            gm = (gm - g.gamma_step).max(0.0);
        }
        if tries > 0 {
            *retried += 1;
        }
        match next {
            Some(q) => {
                nodes.push(q);
                p = q;
            }
            None => break,
        }
    }
    nodes
}

/// Runs Algorithm 1 with the rotation and cut of paper §4.1.
pub fn generate(g: &Generate, seed: u64) -> Network {
    let centre = Vector3::from_fn(|k, _| 0.5 * (g.box_min[k] + g.box_max[k]));
    let (mut grown, retried) = grow_families(g, seed);
    if g.rotate {
        rotate_about_z(&mut grown, centre, seed);
    }
    let n_grown = grown.len();
    let (pieces, bounds, kept) = match g.cut_half_width {
        Some(l) => {
            let lo = Vector3::new(centre.x - l, centre.y - l, g.box_min[2]);
            let hi = Vector3::new(centre.x + l, centre.y + l, g.box_max[2]);
            let (pieces, kept) = cut(&grown, lo, hi, g.min_fibre_nodes);
            (pieces, [lo, hi], kept)
        }
        None => {
            let pieces: Vec<_> = grown
                .into_iter()
                .filter(|f| f.len() >= g.min_fibre_nodes)
                .collect();
            let kept = pieces.len();
            (
                pieces,
                [Vector3::from(g.box_min), Vector3::from(g.box_max)],
                kept,
            )
        }
    };
    let mut net = Network::from_fibres(pieces, g.spacing, Some(bounds));
    net.stats = GenerationStats {
        grown: n_grown,
        kept,
        retried_nodes: retried,
    };
    net
}

/// Every family's fibres, grown from seeds in the band at their start face; and the number of
/// nodes that needed a box retry.
fn grow_families(g: &Generate, seed: u64) -> (Vec<Vec<Vector3<f64>>>, usize) {
    let mut rng = stream(seed, Stream::Growth);
    let mut retried = 0usize;
    let mut grown = Vec::new();
    for fam in &g.families {
        let (axis, sign) = axis_of(&fam.direction).expect("validated direction");
        let mut d = Vector3::zeros();
        d[axis] = sign;
        let gamma = fam.gamma.unwrap_or(g.gamma);
        for _ in 0..fam.count {
            let mut s = Vector3::zeros();
            for k in 0..3 {
                s[k] = if k == axis {
                    let band = g.seed_band.min(g.box_max[k] - g.box_min[k]);
                    let u: f64 = rng.gen();
                    if sign > 0.0 {
                        g.box_min[k] + band * u
                    } else {
                        g.box_max[k] - band * u
                    }
                } else {
                    rng.gen_range(g.box_min[k]..=g.box_max[k])
                };
            }
            grown.push(grow_fibre(g, s, d, gamma, &mut rng, &mut retried));
        }
    }
    (grown, retried)
}

/// Rotates each fibre about the z axis through `centre` by θ ~ U[0, π).
fn rotate_about_z(fibres: &mut [Vec<Vector3<f64>>], centre: Vector3<f64>, seed: u64) {
    let mut rng = stream(seed, Stream::Rotation);
    for f in fibres.iter_mut() {
        let theta: f64 = rng.gen_range(0.0..std::f64::consts::PI);
        let (sn, cs) = theta.sin_cos();
        for p in f.iter_mut() {
            let x = p.x - centre.x;
            let y = p.y - centre.y;
            p.x = centre.x + cs * x - sn * y;
            p.y = centre.y + sn * x + cs * y;
        }
    }
}

/// Cuts fibres to the box [lo, hi]: every contiguous run inside becomes its own fibre, runs of
/// fewer than `min_nodes` are dropped. Returns the pieces and how many fibres kept one.
fn cut(
    fibres: &[Vec<Vector3<f64>>],
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    min_nodes: usize,
) -> (Vec<Vec<Vector3<f64>>>, usize) {
    let mut pieces = Vec::new();
    let mut kept = 0usize;
    for f in fibres {
        let before = pieces.len();
        let mut run: Vec<Vector3<f64>> = Vec::new();
        for p in f {
            if (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]) {
                run.push(*p);
            } else if !run.is_empty() {
                pieces.push(std::mem::take(&mut run));
            }
        }
        if !run.is_empty() {
            pieces.push(run);
        }
        pieces.retain(|r: &Vec<_>| r.len() >= min_nodes);
        if pieces.len() > before {
            kept += 1;
        }
    }
    (pieces, kept)
}

fn d_box_min() -> [f64; 3] {
    [-300.0, -300.0, -2.5]
}
fn d_box_max() -> [f64; 3] {
    [300.0, 300.0, 2.5]
}
fn d_spacing() -> f64 {
    1.0
}
fn d_gamma() -> f64 {
    0.15
}
fn d_gamma_step() -> f64 {
    0.01
}
fn d_n_max() -> usize {
    2000
}
fn d_seed_band() -> f64 {
    1.0
}
fn d_families() -> Vec<Family> {
    ["+x", "+y", "-x", "-y"]
        .iter()
        .map(|d| Family {
            direction: d.to_string(),
            count: 25,
            gamma: None,
        })
        .collect()
}
fn d_true() -> bool {
    true
}
fn d_min_fibre_nodes() -> usize {
    2
}

impl Default for Generate {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Generate {
        let mut g = Generate {
            box_min: [-50.0, -50.0, -2.5],
            box_max: [50.0, 50.0, 2.5],
            ..Default::default()
        };
        for f in g.families.iter_mut() {
            f.count = 4;
        }
        g.cut_half_width = Some(30.0);
        g
    }

    #[test]
    fn same_seed_same_network_bitwise() {
        let g = small();
        let a = generate(&g, 7);
        let b = generate(&g, 7);
        assert_eq!(a, b);
        let c = generate(&g, 8);
        assert_ne!(a.x0, c.x0);
    }

    #[test]
    fn nodes_are_spacing_apart_and_inside_the_cut() {
        let mut g = small();
        g.rotate = false;
        g.cut_half_width = None;
        let net = generate(&g, 3);
        assert_eq!(net.stats.grown, 16);
        for k in 0..net.fibres() {
            let r = net.fibre_range(k);
            for i in r.start + 1..r.end {
                let d = (net.x0[i] - net.x0[i - 1]).norm();
                assert!((d - 1.0).abs() < 1e-12, "segment {d}");
            }
            // Fibres reach the far face: the last node is within one spacing of it.
            let first = net.x0[r.start];
            let last = net.x0[r.end - 1];
            let span = (last - first).abs().max();
            assert!(span > 95.0, "fibre {k} spans only {span} nm");
        }
        for p in &net.x0 {
            assert!(p.iter().zip(&g.box_min).all(|(x, lo)| x >= lo));
            assert!(p.iter().zip(&g.box_max).all(|(x, hi)| x <= hi));
        }
        let cut = generate(&small(), 3);
        for p in &cut.x0 {
            assert!(p.x.abs() <= 30.0 && p.y.abs() <= 30.0);
        }
    }
}
