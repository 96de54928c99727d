//! Study S1 (paper Fig. 3): two parallel straight fibres of L = 200 nm, a distance d apart,
//! vdW only. The total transverse force of one fibre on the other must converge as the node
//! spacing Δx → 0, and at Δx = 1 nm, d = 3 nm, the aligned and the shifted (by Δx/2)
//! discretisations must agree within 10 %.
//!
//! Node volumes are V = A Δx, so the lattice sum Σ_p Σ_q V_p V_q g(x_p − x_q) is a Riemann sum
//! of the continuum double integral A² ∫∫ g(x − x') dx dx' = A² ∫_{−L}^{L} (L − |s|) g(s) ds,
//! with g(s) = w'(r) d/r the transverse pair force per V², r = √(d² + s²). This test computes
//! that limit F_ref by Simpson's rule with its own LJ formula. Two measures:
//!
//! 1. The force per unit length on the middle half of the lower fibre (nodes more than
//!    L/4 from either end, so each sees a partner lattice far longer than the cut-off), over
//!    the continuum value A² G, G = ∫ g ds. By Poisson summation a node's sum over the other
//!    fibre at offset φ (0 aligned, Δx/2 shifted) is Σ_q Δx g(qΔx + φ) = G + 2 Σ_{k≥1}
//!    ĝ(2πk/Δx) cos(2πkφ/Δx) for the smooth untruncated g (ĝ its Fourier transform), minus the
//!    lattice sum of the smooth g beyond the cut-off s_c = √(r_c² − d²). That part is monotone,
//!    so its sum misses its integral by at most Δx g(s_c) per side. The test predicts the
//!    k = 1..4 terms and allows 2 Δx g(s_c)/G + 1e-5 (Simpson, k > 4) around the prediction.
//!    The same φ holds for every node, so the correction is coherent: aligned and shifted
//!    differ by the odd-k terms. ĝ(ω) decays like e^{−ωd}, which is why d = 1.5 nm needs a
//!    much finer Δx than d = 3 nm (paper Fig. 3b vs 3c).
//! 2. The total force over F_ref = A² ∫_{−L}^{L} (L − |s|) g(s) ds. On top of the above, a
//!    fibre of N nodes stands for a length N Δx, one Δx more than L when nodes sit at both
//!    ends (aligned) and exactly L when shifted: relative error ≤ Δx/L. Asserted where the
//!    predicted aliasing is below 1e-4, with 1e-4 left for it and for O(Δx²/L) end terms.
//!
//! Cut-off 5 nm: it drops the pairs beyond 5 nm, which at d = 3 nm carry about 1 % of the
//! force (the test computes the untruncated integral and checks < 1.5 %), and it does so
//! identically at every Δx, so it cannot bias the convergence; it also keeps the step g(s_c)
//! small (see the second bullet). Core radius stays the default 1 nm: the closest pair is at
//! d ≥ 1.5 nm, outside it.
//!
//! The pair is placed in a rotated frame (a generic rotation of the textbook layout along x):
//! physics is rotation invariant, and a fibre along x makes the kd-tree panic
//! (tests/issue_kdtree_panics_on_collinear_nodes.rs).

mod common;

use common::*;
use nalgebra::{Rotation3, Unit, Vector3};

const L: f64 = 200.0;
const CUTOFF: f64 = 5.0;
const A_LJ: f64 = 1.1;

fn area() -> f64 {
    std::f64::consts::PI * 1.2 * 1.2 / 4.0
}

fn frame() -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.37)
}

/// Transverse vdW force of the fibre at +d/2 on the fibre at −d/2, attraction positive:
/// (total in pN, per unit length on the middle half in pN/nm).
fn discrete_force(d: f64, dx: f64, shifted: bool) -> (f64, f64) {
    let r = frame();
    let p = |x: f64, y: f64| -> [f64; 3] { (r * Vector3::new(x, y, 0.0)).into() };
    let shift = if shifted { 0.5 * dx } else { 0.0 };
    let text = straight(
        dx,
        &[
            (p(0.0, -0.5 * d), p(L, -0.5 * d), 0.0),
            (p(0.0, 0.5 * d), p(L, 0.5 * d), shift),
        ],
        &format!("[effects.vdw]\ncutoff = {CUTOFF:?}\n[run]\ndt = 0.01\nduration = 0.1\n"),
    );
    let mut m = model(&text);
    let x = m.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let normal = r * Vector3::y();
    let lower = m.net.fibre_range(0);
    let upper = m.net.fibre_range(1);
    let on_lower: Vector3<f64> = f[lower.clone()].iter().sum();
    let on_upper: Vector3<f64> = f[upper].iter().sum();
    // Action and reaction between the fibres, up to the round-off of the two sums.
    assert!(
        (on_lower + on_upper).norm() <= 1e-12 * f.iter().map(|v| v.norm()).sum::<f64>(),
        "fibres do not push each other equally: {on_lower:?} vs {on_upper:?}"
    );
    let inv = r.inverse();
    let middle: Vec<usize> = lower
        .filter(|&i| {
            let t = (inv * x[i]).x;
            (0.25 * L..=0.75 * L).contains(&t)
        })
        .collect();
    let mid_force: f64 = middle.iter().map(|&i| f[i].dot(&normal)).sum();
    (
        on_lower.dot(&normal),
        mid_force / (middle.len() as f64 * dx),
    )
}

fn dw_dr(r: f64) -> f64 {
    -12.0 * A_LJ.powi(12) / r.powi(13) + 6.0 * A_LJ.powi(6) / r.powi(7)
}

fn g(d: f64, s: f64) -> f64 {
    let r = (d * d + s * s).sqrt();
    dw_dr(r) * d / r
}

/// Simpson's rule of f on [a, b] with n (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for k in 1..n {
        s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

struct Reference {
    force: f64,
    /// Relative error bound per nm of Δx from the cut-off step, 2 g(s_c)/G.
    step: f64,
    tail: f64,
    /// G = ∫ g ds over |s| < s_c.
    big_g: f64,
    d: f64,
}

impl Reference {
    /// ĝ(ω) = ∫ g(s) cos(ωs) ds of the untruncated g (g is even; |s| > 40 nm carries less
    /// than 1e-8 of it).
    fn transform(&self, omega: f64) -> f64 {
        let d = self.d;
        2.0 * simpson(|s| g(d, s) * (omega * s).cos(), 0.0, 40.0, 200_000)
    }

    /// Predicted relative aliasing correction at spacing Δx, offset φ.
    fn aliasing(&self, dx: f64, phi: f64) -> f64 {
        (1..=4)
            .map(|k| {
                let w = 2.0 * std::f64::consts::PI * k as f64 / dx;
                2.0 * self.transform(w) * (w * phi).cos()
            })
            .sum::<f64>()
            / self.big_g
    }
}

fn reference(d: f64) -> Reference {
    let sc = (CUTOFF * CUTOFF - d * d).sqrt();
    let a2 = area() * area();
    let force = a2 * 2.0 * simpson(|s| (L - s) * g(d, s), 0.0, sc, 20_000);
    let untruncated = a2 * 2.0 * simpson(|s| (L - s) * g(d, s), 0.0, L, 200_000);
    let big_g = 2.0 * simpson(|s| g(d, s), 0.0, sc, 20_000);
    Reference {
        force,
        step: 2.0 * g(d, sc).abs() / big_g,
        tail: 1.0 - force / untruncated,
        big_g,
        d,
    }
}

const SPACINGS: [f64; 6] = [2.0, 1.5, 1.0, 0.5, 0.25, 0.2];

/// Per spacing: (Δx, aligned total / F_ref, shifted total / F_ref).
fn study(d: f64) -> Vec<(f64, f64, f64)> {
    let re = reference(d);
    let q_ref = area() * area() * re.big_g;
    eprintln!(
        "d = {d} nm: F_ref = {:.6} pN, A²G = {q_ref:.6} pN/nm, cut-off tail {:.3} %",
        re.force,
        100.0 * re.tail,
    );
    assert!(re.tail.abs() < 0.015, "cut-off tail {}", re.tail);
    let mut rows = Vec::new();
    for dx in SPACINGS {
        let (fa, qa) = discrete_force(d, dx, false);
        let (fs, qs) = discrete_force(d, dx, true);
        let alias_a = re.aliasing(dx, 0.0);
        let alias_s = re.aliasing(dx, 0.5 * dx);
        let bound_q = re.step * dx + 1e-5;
        eprintln!(
            "  Δx = {dx:4}: per length a {:.6} (pred {:.6}), s {:.6} (pred {:.6}) ± {bound_q:.1e}; total a {:.6}, s {:.6}, |a − s| {:.2e}",
            qa / q_ref,
            1.0 + alias_a,
            qs / q_ref,
            1.0 + alias_s,
            fa / re.force,
            fs / re.force,
            (fa - fs).abs() / re.force,
        );
        assert!(fa > 0.0 && fs > 0.0, "fibres {d} nm apart must attract");
        for (name, q, alias) in [("aligned", qa, alias_a), ("shifted", qs, alias_s)] {
            assert!(
                (q / q_ref - 1.0 - alias).abs() <= bound_q,
                "d = {d}, Δx = {dx}, {name}: q/q_ref = {} outside {} ± {bound_q}",
                q / q_ref,
                1.0 + alias
            );
        }
        for (name, f, alias) in [("aligned", fa, alias_a), ("shifted", fs, alias_s)] {
            if alias.abs() < 1e-4 {
                let bound = dx / L + re.step * dx + 2e-4;
                assert!(
                    (f / re.force - 1.0).abs() <= bound,
                    "d = {d}, Δx = {dx}, {name}: F/F_ref = {} outside 1 ± {bound}",
                    f / re.force
                );
            }
        }
        rows.push((dx, fa / re.force, fs / re.force));
    }
    rows
}

#[test]
fn transverse_vdw_force_converges_with_spacing_d3() {
    let rows = study(3.0);
    // Paper Fig. 3c: at Δx = 1 nm aligned and shifted differ by less than 10 %.
    let (_, a1, s1) = rows.iter().find(|r| r.0 == 1.0).copied().unwrap();
    assert!((a1 - s1).abs() / a1 < 0.10, "aligned {a1} vs shifted {s1}");
    // The configurations draw together and towards the limit as Δx shrinks: at the finest
    // spacing both are closer to each other and to F_ref than at the coarsest.
    let (first, last) = (rows[0], rows[rows.len() - 1]);
    assert!((last.1 - last.2).abs() < (first.1 - first.2).abs());
    assert!((last.1 - 1.0).abs() < (first.1 - 1.0).abs());
    assert!((last.2 - 1.0).abs() < (first.2 - 1.0).abs());
}

#[test]
fn transverse_vdw_force_converges_with_spacing_d1_5() {
    let rows = study(1.5);
    let (first, last) = (rows[0], rows[rows.len() - 1]);
    assert!((last.1 - last.2).abs() < (first.1 - first.2).abs());
}
