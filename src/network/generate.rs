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
use crate::scene::Generate;
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;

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
    let mut rng = stream(seed, Stream::Growth);
    let mut rot_rng = stream(seed, Stream::Rotation);
    let centre = Vector3::from_fn(|k, _| 0.5 * (g.box_min[k] + g.box_max[k]));
    let mut retried = 0usize;
    let mut grown: Vec<Vec<Vector3<f64>>> = Vec::new();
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
    if g.rotate {
        for f in grown.iter_mut() {
            let theta: f64 = rot_rng.gen_range(0.0..std::f64::consts::PI);
            let (sn, cs) = theta.sin_cos();
            for p in f.iter_mut() {
                let x = p.x - centre.x;
                let y = p.y - centre.y;
                p.x = centre.x + cs * x - sn * y;
                p.y = centre.y + sn * x + cs * y;
            }
        }
    }
    let n_grown = grown.len();
    let (pieces, bounds, kept) = match g.cut_half_width {
        Some(l) => {
            let lo = Vector3::new(centre.x - l, centre.y - l, g.box_min[2]);
            let hi = Vector3::new(centre.x + l, centre.y + l, g.box_max[2]);
            let mut pieces = Vec::new();
            let mut kept = 0usize;
            for f in &grown {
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
                pieces.retain(|r: &Vec<_>| r.len() >= g.min_fibre_nodes);
                if pieces.len() > before {
                    kept += 1;
                }
            }
            (pieces, Some([lo, hi]), kept)
        }
        None => {
            let pieces: Vec<_> = grown
                .into_iter()
                .filter(|f| f.len() >= g.min_fibre_nodes)
                .collect();
            let kept = pieces.len();
            let b = [Vector3::from(g.box_min), Vector3::from(g.box_max)];
            (pieces, Some(b), kept)
        }
    };
    let mut net = Network::from_fibres(pieces, g.spacing, bounds);
    net.stats = GenerationStats {
        grown: n_grown,
        kept,
        retried_nodes: retried,
    };
    net
}

/// Straight fibres between end points, nodes `spacing` apart starting `shift` from `start`.
pub fn straight(st: &crate::scene::Straight) -> Network {
    let fibres = st
        .fibres
        .iter()
        .map(|f| {
            let a = Vector3::from(f.start);
            let b = Vector3::from(f.end);
            let len = (b - a).norm();
            let e = (b - a) / len;
            let shift = f.shift.rem_euclid(st.spacing);
            let n = ((len - shift) / st.spacing + 1e-9).floor() as usize + 1;
            (0..n)
                .map(|k| a + e * (shift + k as f64 * st.spacing))
                .collect()
        })
        .collect();
    Network::from_fibres(fibres, st.spacing, None)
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

    #[test]
    fn straight_fibre_with_shift() {
        let st = crate::scene::Straight {
            spacing: 1.0,
            fibres: vec![crate::scene::StraightFibre {
                start: [0.0, 0.0, 0.0],
                end: [10.0, 0.0, 0.0],
                shift: 0.5,
            }],
        };
        let net = straight(&st);
        assert_eq!(net.nodes(), 10);
        assert!((net.x0[0].x - 0.5).abs() < 1e-15 && (net.x0[9].x - 9.5).abs() < 1e-15);
    }
}
