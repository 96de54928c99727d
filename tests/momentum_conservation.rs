//! Without grips the internal forces sum to zero: every bond and vdW pair acts equally and
//! oppositely on its two nodes. Checked on a wavy network with bonds, crosslinks, contact,
//! breakage and vdW (LJ also between crosslinked nodes, so the capped core acts), at a seeded
//! deformed state where some short crosslinks have broken and many bonds are in contact.
//!
//! Round-off bound: each node's force is a recursive sum of its n_p pair terms (plus the two
//! effect totals), and this test sums the N node forces in order; the error of a recursive
//! sum of n terms is at most n ε Σ|term| (Higham, Accuracy and Stability, §4.2). So
//! |Σ_i F_i| ≤ (n_max + 2 + N) ε S per component, S = Σ over nodes of Σ|pair term|
//! = 2 Σ_bonds |f_b| + 2 Σ_pairs |f_pair|, computed here from the bond forces the engine
//! stored and from the LJ law on the listed pairs.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;
use perinet::effects::vdw::Vdw;

#[test]
fn internal_forces_sum_to_zero() {
    let text = small_network(
        7,
        r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
bonded_pairs = "include"
[run]
duration = 0.1
"#,
    );
    let mut m = model(&text);
    let x = displaced(&m.net.x0, 0.2, 99);
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let b = m.get::<Bonds>().unwrap();
    let v = m.get::<Vdw>().unwrap();
    assert!(
        m.broken_counts().unwrap().0 > 0,
        "the state should break some bonds"
    );

    let n = x.len();
    let mut terms = vec![0usize; n];
    let mut s = 0.0;
    for (k, &(i, j)) in m.topo.pairs.iter().enumerate() {
        terms[i as usize] += 1;
        terms[j as usize] += 1;
        s += 2.0 * b.force(k, &x, &m.topo, m.breaks.as_ref()).norm();
    }
    for (i, j) in v.pairs() {
        let (i, j) = (i as usize, j as usize);
        terms[i] += 1;
        terms[j] += 1;
        let r = (x[j] - x[i]).norm();
        s += 2.0 * (v.law.de_dr(r) * m.volume[i] * m.volume[j]).abs();
    }
    let n_max = *terms.iter().max().unwrap();
    let bound = (n_max + 2 + n) as f64 * f64::EPSILON * s;

    let total: Vector3<f64> = f.iter().fold(Vector3::zeros(), |a, fi| a + fi);
    let typical = f.iter().map(|fi| fi.norm()).sum::<f64>() / n as f64;
    eprintln!(
        "{n} nodes, mean |F| {typical:.3} pN: |ΣF| = {:.3e} pN, bound {bound:.3e} pN",
        total.norm()
    );
    assert!(typical > 1.0, "state not deformed enough to mean anything");
    for k in 0..3 {
        assert!(total[k].abs() <= bound, "ΣF = {total:?}, bound {bound:e}");
    }
    // The bound itself is tiny next to the forces: a missing reaction anywhere would show.
    assert!(bound < 1e-9 * typical * n as f64);

    // Net torque too: central forces along the line of centres exert none. Its round-off is
    // the force round-off times the lever arm, plus that of the cross products and their sum
    // (of the same order): 2 × lever × bound.
    let torque: Vector3<f64> = x
        .iter()
        .zip(&f)
        .fold(Vector3::zeros(), |a, (xi, fi)| a + xi.cross(fi));
    let lever = x.iter().map(|p| p.norm()).fold(0.0, f64::max);
    assert!(
        torque.norm() <= 2.0 * lever * bound,
        "net torque {torque:?} (lever {lever} nm, bound {bound:e})"
    );
}
