//! The LJ 12-6 law of paper Eq. 6 seen from outside the engine: two one-node fibres, the
//! force on one from the other through the whole model (library) and through
//! `perinet forces` (CLI). Paper values α = β = 1 zJ/nm⁶, a = 1.1 nm: the force vanishes at
//! r₀ = 2^{1/6} a and attraction is largest at r_m = (26/7)^{1/6} a.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::model::Model;

const A_LJ: f64 = 1.1;
/// Default fibre diameter 1.2 nm and spacing 1 nm: V = π 1.2²/4 · 1 nm³.
fn node_volume() -> f64 {
    std::f64::consts::PI * 1.2 * 1.2 / 4.0
}

/// dw/dr of α(a/r)¹² − β(a/r)⁶ with α = β = 1, written out independently of the engine.
fn dw_dr(r: f64) -> f64 {
    -12.0 * A_LJ.powi(12) / r.powi(13) + 6.0 * A_LJ.powi(6) / r.powi(7)
}

/// Magnitude of the larger of the two terms of dw/dr: the scale of its round-off.
fn term_scale(r: f64) -> f64 {
    (12.0 * A_LJ.powi(12) / r.powi(13)).max(6.0 * A_LJ.powi(6) / r.powi(7))
}

const VDW: &str = "[effects.vdw]\nalpha = 1.0\nbeta = 1.0\na = 1.1\ncutoff = 3.0\n[run]\ndt = 0.001\nduration = 0.01\n";

/// x-force on node 0 (at the origin) from node 1 at (r, 0, 0), through `Model::forces`.
fn force_on_first(r: f64) -> (f64, Vector3<f64>, Vector3<f64>) {
    let ls = scene(&straight(1.0, &[([0.0; 3], [1.0, 0.0, 0.0], 0.0)], VDW));
    let pts = [Vector3::zeros(), Vector3::new(r, 0.0, 0.0)];
    let mut m = Model::from_network(&ls, point_fibres(&pts, 1.0)).unwrap();
    let mut f = vec![Vector3::zeros(); 2];
    m.forces(&pts, &mut f);
    (f[0].x, f[0], f[1])
}

#[test]
fn zero_force_at_two_to_the_sixth_a() {
    let r0 = 2f64.powf(1.0 / 6.0) * A_LJ;
    assert!((r0 - 1.2347).abs() < 5e-5, "r0 = {r0}");
    let v2 = node_volume().powi(2);
    let (fx, f0, f1) = force_on_first(r0);
    // The two terms cancel at r0; each carries a few ulps of round-off, so |F| may be up to
    // ~10 ε times one term's size, not more.
    assert!(
        fx.abs() <= 10.0 * f64::EPSILON * term_scale(r0) * v2,
        "F(r0) = {fx:e} pN"
    );
    assert_eq!(f0.y, 0.0);
    assert_eq!(f0.z, 0.0);
    assert_eq!(f1, -f0, "action = reaction");
    // Repulsive just inside, attractive just outside (node 0 is pushed to −x, pulled to +x).
    assert!(force_on_first(r0 * (1.0 - 1e-3)).0 < 0.0);
    assert!(force_on_first(r0 * (1.0 + 1e-3)).0 > 0.0);
}

#[test]
fn most_attractive_at_26_over_7_to_the_sixth_a() {
    let rm = (26.0f64 / 7.0).powf(1.0 / 6.0) * A_LJ;
    assert!((rm - 1.3689).abs() < 5e-5, "rm = {rm}");
    let v2 = node_volume().powi(2);
    // Value: the model's pair force is dw/dr V² along the line of centres. The engine and
    // this file evaluate the same two terms in a different order: ≤ 1e-13 relative.
    for r in [1.0, 1.1, 1.2, rm, 1.5, 2.0, 2.9] {
        let fx = force_on_first(r).0;
        let want = dw_dr(r) * v2;
        assert!(
            (fx - want).abs() <= 1e-13 * term_scale(r) * v2,
            "r = {r}: F = {fx:e}, dw/dr V² = {want:e}"
        );
    }
    // The attraction peaks at rm: a scan with step 1e-4 nm finds its largest value within
    // one step of rm (F is flat to second order there: F(rm ± δ) − F(rm) ≈ −½|F''|δ², which
    // at δ = 1e-4 is ~1e-8 relative, far above round-off at 1e-15).
    let (mut best_r, mut best_f) = (0.0, f64::NEG_INFINITY);
    let mut r = 1.30;
    while r < 1.45 {
        let fx = force_on_first(r).0;
        if fx > best_f {
            best_f = fx;
            best_r = r;
        }
        r += 1e-4;
    }
    assert!((best_r - rm).abs() <= 1e-4, "peak at {best_r}, rm = {rm}");
    assert!(force_on_first(rm).0 >= force_on_first(rm * (1.0 - 1e-3)).0);
    assert!(force_on_first(rm).0 >= force_on_first(rm * (1.0 + 1e-3)).0);
}

/// Same two checks through `perinet forces` on a two-node `[network.table]` scene.
#[test]
fn cli_forces_on_a_two_node_table_scene() {
    let dir = tempfile::tempdir().unwrap();
    let v2 = node_volume().powi(2);
    let r0 = 2f64.powf(1.0 / 6.0) * A_LJ;
    let rm = (26.0f64 / 7.0).powf(1.0 / 6.0) * A_LJ;
    for (name, r) in [("r0", r0), ("rm", rm)] {
        let csv = format!("fibre,x,y,z\n0,0.0,0.0,0.0\n1,{r:?},0.0,0.0\n");
        std::fs::write(dir.path().join(format!("{name}.csv")), csv).unwrap();
        let scene =
            format!("version = 1\n[network.table]\npath = \"{name}.csv\"\nspacing = 1.0\n{VDW}");
        std::fs::write(dir.path().join(format!("{name}.toml")), scene).unwrap();
        let stdout = perinet_ok(
            dir.path(),
            &["forces", &format!("{name}.toml"), "--out", "f.csv"],
        );
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(json["nodes"], 2);
        let table = std::fs::read_to_string(dir.path().join("f.csv")).unwrap();
        let mut lines = table.lines();
        assert_eq!(lines.next(), Some("node,fibre,fx_pN,fy_pN,fz_pN"));
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let fx = row[2];
        let want = dw_dr(r) * v2;
        assert!(
            (fx - want).abs() <= 1e-13 * term_scale(r) * v2,
            "{name}: F = {fx:e}, dw/dr V² = {want:e}"
        );
        if name == "r0" {
            assert!(fx.abs() <= 10.0 * f64::EPSILON * term_scale(r) * v2);
        } else {
            // At rm, (a/r)⁶ = 7/26 exactly, so dw/dr = (6·7/26 − 12·(7/26)²)/rm in closed
            // form: a pull towards the other node.
            let q = 7.0 / 26.0;
            let closed = (6.0 * q - 12.0 * q * q) / rm * v2;
            assert!(fx > 0.0);
            assert!(
                (fx - closed).abs() <= 1e-13 * closed,
                "{fx:e} vs {closed:e}"
            );
        }
    }
}
