//! A straight fibre under uniform strain ε carries E·A·ε across an interior cut (SPEC, paper
//! §3.1): the calibrated micromodulus makes it so; the continuum value c = 2E/(A h²) is
//! m(m+1)/m² too stiff, 4/3 at m = h/Δ = 3.
//!
//! The fibre runs along x from −15Δ to +15Δ, so that the cut plane x = 0 is mid-fibre with 15
//! nodes on each side, more than the m ≤ 6 a bond reaches: every bond that crosses the cut
//! is present, and the free ends do not matter. For a straight fibre under uniform strain
//! every bond of length kΔ is stretched by exactly ε kΔ, so the linear bond law gives the cut
//! force exactly; the only error is round-off, ~1e-14 relative. The SPEC asks for 0.5 %; the
//! tests assert that and, separately, agreement to 1e-9.
//!
//! Why 31 nodes and not the 101 of a fibre from −50 to 50: two engine bugs, each pinned by an
//! ignored regression test. The kd-tree panics when more than 32 nodes share a coordinate
//! (tests/issue_kdtree_panics_on_collinear_nodes.rs), and a fibre off the grid axes loses most
//! of its bonds of length exactly h to rounding
//! (tests/issue_bonds_at_exactly_the_horizon_dropped.rs). On the x axis with Δ = 1 or 0.5 the
//! node positions are exact binary numbers, so neither bites.

mod common;

use common::*;
use nalgebra::Vector3;

const E: f64 = 1500.0; // MPa = pN/nm²
const D: f64 = 1.2; // nm

fn area() -> f64 {
    std::f64::consts::PI * D * D / 4.0
}

fn fibre_scene(spacing: f64, extra_material: &str) -> String {
    let half = 15.0 * spacing;
    straight(
        spacing,
        &[([-half, 0.0, 0.0], [half, 0.0, 0.0], 0.0)],
        &format!(
            "[material]\nyoungs_modulus = {E:?}\ndiameter = {D:?}\nhorizon = 3.0\n{extra_material}\n[effects.bonds]\n"
        ),
    )
}

/// Cut force across x = 0 (x-component, pN) of the fibre at uniform strain ε, via the library.
fn cut_force(text: &str, eps: f64) -> f64 {
    let mut m = model(text);
    let x: Vec<Vector3<f64>> = m
        .net
        .x0
        .iter()
        .map(|p| Vector3::new(p.x * (1.0 + eps), p.y, p.z))
        .collect();
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let c = m.cut_forces(&x, 0)[0];
    assert!(
        c.y.abs() < 1e-12 && c.z.abs() < 1e-12,
        "off-axis cut force {c:?}"
    );
    // Interior nodes are in equilibrium under uniform strain: a real check that the cut
    // sees the whole stress and not an edge effect.
    let mid = x.iter().position(|p| p.x == 0.0).expect("node at x = 0");
    assert!(
        f[mid].norm() < 1e-9 * c.x.abs(),
        "mid node not in equilibrium"
    );
    c.x
}

#[test]
fn calibrated_fibre_carries_e_a_eps() {
    let eps = 0.01;
    let want = E * area() * eps;
    let got = cut_force(&fibre_scene(1.0, ""), eps);
    eprintln!("F = {got} pN, E A eps = {want} pN, ratio {}", got / want);
    assert!((got / want - 1.0).abs() < 0.005, "SPEC: within 0.5 %");
    assert!(
        (got / want - 1.0).abs() < 1e-9,
        "exact for the linear bond law"
    );
    // Linear in ε, and compression carries −E A ε (no contact branch in this scene).
    let got2 = cut_force(&fibre_scene(1.0, ""), -0.02);
    assert!((got2 / (-2.0 * want) - 1.0).abs() < 1e-9, "{got2}");
}

#[test]
fn continuum_micromodulus_is_four_thirds_stiff_at_m_3() {
    let eps = 0.01;
    let want = E * area() * eps;
    let got = cut_force(&fibre_scene(1.0, "micromodulus = \"continuum\""), eps);
    let ratio = got / want;
    eprintln!("continuum: F / (E A eps) = {ratio}");
    assert!((ratio / (4.0 / 3.0) - 1.0).abs() < 0.005);
    assert!((ratio / (4.0 / 3.0) - 1.0).abs() < 1e-9);
    // m = 6 (Δ = 0.5 nm): m(m+1)/m² = 7/6.
    let got6 = cut_force(&fibre_scene(0.5, "micromodulus = \"continuum\""), eps);
    assert!(
        (got6 / want / (7.0 / 6.0) - 1.0).abs() < 1e-9,
        "{}",
        got6 / want
    );
}

#[test]
fn calibration_holds_with_the_conical_influence_function() {
    let eps = 0.01;
    let want = E * area() * eps;
    let got = cut_force(&fibre_scene(1.0, "influence = \"conical\""), eps);
    assert!((got / want - 1.0).abs() < 1e-9, "ratio {}", got / want);
}

/// Through the command line: `perinet forces --strain 0.01,0` prints the cut force.
#[test]
fn cli_forces_reports_e_a_eps() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("fibre.toml"), fibre_scene(1.0, "")).unwrap();
    let out = perinet_ok(
        dir.path(),
        &[
            "forces",
            "fibre.toml",
            "--out",
            "f.csv",
            "--strain",
            "0.01,0",
        ],
    );
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fx = json["cut_force_x0_pN"][0].as_f64().unwrap();
    let want = E * area() * 0.01;
    assert!(
        (fx / want - 1.0).abs() < 1e-9,
        "CLI cut force {fx} vs {want}"
    );
    assert_eq!(json["nodes"], 31);
    assert_eq!(json["broken_bonds"], 0);
    // Elastic energy: a bond of length kΔ stores ½ (c V²/kΔ)(ε kΔ)², and there are N − k of
    // them in N nodes, so E = ½ c V² ε² Δ Σ_k (N − k) k = ½ E A ε² Δ (N − Σk²/Σk) with the
    // calibrated c = E A/(V² Σk): N = 31, Σk = 6, Σk² = 14 at m = 3.
    let energy = json["elastic_zJ"].as_f64().unwrap();
    let exact = 0.5 * E * area() * 0.01 * 0.01 * 1.0 * (31.0 - 14.0 / 6.0);
    assert!((energy / exact - 1.0).abs() < 1e-9, "{energy} vs {exact}");
}
