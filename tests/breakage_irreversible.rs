//! Bond breakage (paper Eq. 7): a bond breaks as soon as its strain exceeds s_c and never
//! heals; the contact branch (below s = −0.10) still acts on a broken bond.
//!
//! A straight fibre of 7 nodes, Δ = 1 nm, on the x axis (exact node positions; m = 3): the
//! last node is moved by δ along x, so its bonds of length 1, 2 and 3 nm all stretch by δ, at
//! strains δ, δ/2 and δ/3. The force on it is then −Σ_b k_b δ with k_b = c V²/ℓ_b, the
//! spring constant of the linear microelastic law (c from `perinet check`'s derived values).
//! Forces are compared to 1e-12 relative: the same few products computed in another order.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;

const SC: f64 = 0.30;

fn setup() -> (perinet::model::Model, f64) {
    let m = model(&straight(
        1.0,
        &[([0.0; 3], [6.0, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n[effects.breakage]\ncritical_strain = 0.30\n[effects.contact]\nstrain = -0.10\nstiffness = 10.0\n",
    ));
    let c = m
        .get::<Bonds>()
        .unwrap()
        .micromodulus()
        .expect("horizon bonds are calibrated")
        .c;
    let v = m.volume[0];
    (m, c * v * v)
}

/// Moves the last node to 6 + δ and returns the x-force on it.
fn pull(m: &mut perinet::model::Model, delta: f64) -> f64 {
    let mut x = m.net.x0.clone();
    x[6].x = 6.0 + delta;
    let mut f = vec![Vector3::zeros(); 7];
    m.forces(&x, &mut f);
    let total: Vector3<f64> = f.iter().sum();
    assert!(total.norm() < 1e-12 * f[6].norm().max(1.0));
    f[6].x
}

fn close(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1e-300),
        "{got:e} vs {want:e}"
    );
}

#[test]
fn bond_breaks_just_past_critical_strain_and_never_heals() {
    let (mut m, cv2) = setup();
    let b1 = m.topo.between(5, 6).unwrap();
    let b2 = m.topo.between(4, 6).unwrap();
    let b3 = m.topo.between(3, 6).unwrap();
    let broken = |m: &perinet::model::Model| m.broken_counts().unwrap().0;
    let is = |m: &perinet::model::Model, b| m.breaks.as_ref().unwrap().is_broken(b);

    // Just below s_c: intact, all three bonds pull back.
    let d = SC * (1.0 - 1e-6);
    close(pull(&mut m, d), -cv2 * d * (1.0 + 0.5 + 1.0 / 3.0));
    assert_eq!(broken(&m), 0);

    // Just above: the 1 nm bond breaks (the others are at s_c/2 and s_c/3), at once.
    let d = SC * (1.0 + 1e-6);
    close(pull(&mut m, d), -cv2 * d * (0.5 + 1.0 / 3.0));
    assert!(is(&m, b1) && !is(&m, b2) && !is(&m, b3));
    assert_eq!(broken(&m), 1);
    // Its elastic energy went to `released`, ½ k δ² at the breaking step.
    let released = m.released();
    close(released, 0.5 * cv2 * d * d);

    // Back to a small stretch and to the reference: the broken bond carries nothing.
    close(pull(&mut m, 0.1), -cv2 * 0.1 * (0.5 + 1.0 / 3.0));
    assert_eq!(pull(&mut m, 0.0), 0.0);
    let x0 = m.net.x0.clone();
    assert_eq!(effect_energy(&m, "elastic_zJ", &x0), 0.0);
    // Mild compression (s = −0.05 > −0.10): still nothing from it.
    close(pull(&mut m, -0.05), cv2 * 0.05 * (0.5 + 1.0 / 3.0));
    // Compression past the contact strain: contact acts on the broken bond,
    // k κ (s_k ℓ − δ) = cV² · 10 · (0.15 − 0.10) pushing the node away, plus the intact ones.
    close(
        pull(&mut m, -0.15),
        cv2 * (10.0 * 0.05 + 0.15 * (0.5 + 1.0 / 3.0)),
    );
    assert!(is(&m, b1), "compression must not heal a bond");

    // Stretch again: the 2 nm bond holds up to δ = 2 s_c, then breaks too.
    let d = 2.0 * SC * (1.0 - 1e-6);
    close(pull(&mut m, d), -cv2 * d * (0.5 + 1.0 / 3.0));
    assert_eq!(broken(&m), 1);
    let d = 2.0 * SC * (1.0 + 1e-6);
    close(pull(&mut m, d), -cv2 * d / 3.0);
    assert!(is(&m, b2) && !is(&m, b3));
    assert_eq!(broken(&m), 2);
    // And stays broken whatever comes next.
    close(pull(&mut m, 0.01), -cv2 * 0.01 / 3.0);
    assert_eq!(broken(&m), 2);
    assert!(is(&m, b1) && is(&m, b2));
}
