//! Regression test (fixed): bonds exactly one horizon long were dropped by rounding, and the
//! bond-length floor was left out of the calibration, so off-axis or finely spaced fibres were
//! soft. Now `HORIZON_TOL` is shared by the bond search and the calibration, and the floor is
//! part of it. What the bug looked like:
//!
//! micromodulus (src/effects/bonds.rs, `micromodulus`) counts m = ⌊h/Δ + 1e-9⌋ neighbours per
//! side, with a tolerance, but the bond search (src/network/topology.rs, `fibre_bonds`, and
//! `PointIndex::within`) keeps a pair only if |x_j − x_i|² ≤ h² exactly. When Δ divides h the
//! neighbour at kΔ = h sits at h(1 ± 1e-16) after rounding of the node positions, and about
//! half or more of those bonds are lost. The fibre is then soft.
//!
//! Observed with the test below (a fibre through the origin along (1, 0.06, 4e-5), h = 3,
//! ε = 1 %, axial cut force over E A ε): Δ = 1: 0.667, 0.75: 0.700, 0.6: 0.800, 0.5: 0.762,
//! 0.3: 0.847, 0.25: 0.865, 0.2: 0.892, 0.1: 0.938. Scanning `perinet check` on a fibre from
//! (−50, −3, −0.002) to (50, 3, 0.002) with Δ = 1 counts 210 bonds instead of
//! 100 + 99 + 98 = 297 (11 of the 98 bonds of length 3 kept).
//!
//! Proposed fix: search the horizon with the same tolerance the calibration uses,
//! `h (1 + 1e-9)`, in `fibre_bonds` and in the fused-node pair check of `topology::build`
//! (or drop the tolerance from `micromodulus` and count the bonds actually found).

mod common;

use common::*;
use nalgebra::Vector3;

#[test]
fn calibration_holds_for_a_fibre_off_the_axes() {
    let area = std::f64::consts::PI * 1.2 * 1.2 / 4.0;
    let eps = 0.01;
    let want = 1500.0 * area * eps;
    let mut bad = Vec::new();
    for spacing in [1.0, 0.75, 0.6, 0.5, 0.3, 0.25, 0.2, 0.1] {
        // A generic direction through the origin: uniform strain is x ↦ (1 + ε) x.
        let e = Vector3::new(1.0, 0.06, 0.00004).normalize() * 50.0;
        let text = straight(
            spacing,
            &[((-e).into(), e.into(), 0.0)],
            "[effects.bonds]\n",
        );
        let mut m = model(&text);
        let x: Vec<Vector3<f64>> = m.net.x0.iter().map(|p| p * (1.0 + eps)).collect();
        let mut f = vec![Vector3::zeros(); x.len()];
        m.forces(&x, &mut f);
        let axial = m.cut_forces(&x, 0)[0].dot(&e.normalize());
        if (axial / want - 1.0).abs() > 0.005 {
            bad.push((spacing, axial / want));
        }
    }
    assert!(
        bad.is_empty(),
        "F / (E A ε) off by more than 0.5 %: {bad:?}"
    );
}
