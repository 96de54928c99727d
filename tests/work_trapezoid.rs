//! The work of paper Eq. 8, W(t) = v0 ∫ F_x dt + v0 ∫ F_y dt by the trapezoidal rule, as
//! `perinet run` reports it in `work_zJ`, equals the same integral recomputed from a history
//! written at every step (history_every = dt). Uniaxial loading counts F_x only.
//!
//! Tolerance: engine and test form the same trapezoid sums, in the same order, of terms that
//! differ only by where v0 is multiplied in (≤ 3 roundings each, ≤ 3ε relative). For n
//! recursive additions the round-off is at most n ε Σ|term|, so the two agree within
//! (2n + 3) ε Σ|term|; anything else, a missed or doubled step, a wrong dt, F_y counted in
//! uniaxial loading, would be off by a whole term or more, far above that.

mod common;

use common::*;

fn scene_text(mode: &str) -> String {
    small_network(
        8,
        &format!(
            r#"[effects.bonds]
[effects.breakage]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "{mode}"
grip_width = 5.0
velocity = 2.0
[run]
duration = 1.0
dt = 0.004
[output]
history_every = 0.004
vtk = false
"#
        ),
    )
}

fn check(mode: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), scene_text(mode)).unwrap();
    perinet_ok(dir.path(), &["run", "s.toml", "--out", "out", "--quiet"]);
    let (h, rows) = read_history(&dir.path().join("out/history.csv"));
    let (t, fx, fy, w) = (
        column(&h, "time_ns"),
        column(&h, "force_x_pN"),
        column(&h, "force_y_pN"),
        column(&h, "work_zJ"),
    );
    let step = column(&h, "step");
    let dt = 0.004;
    let v0 = 2.0;
    assert_eq!(
        rows.len(),
        251,
        "a row at every one of the 250 steps and at t = 0"
    );
    let power = |r: &Vec<f64>| match mode {
        "biaxial" => r[fx] + r[fy],
        _ => r[fx],
    };
    let (mut work, mut abs) = (0.0, 0.0);
    for (k, pair) in rows.windows(2).enumerate() {
        assert_eq!(pair[1][step], (k + 1) as f64, "every step");
        assert!((pair[1][t] - (k + 1) as f64 * dt).abs() < 1e-15);
        let term = 0.5 * dt * (power(&pair[0]) + power(&pair[1]));
        work += term;
        abs += term.abs();
        let n = k + 1;
        let tol = (2 * n + 3) as f64 * f64::EPSILON * v0 * abs;
        let got = pair[1][w];
        assert!(
            (got - v0 * work).abs() <= tol,
            "{mode}, step {n}: work_zJ {got:e} vs v0 ∫(F) dt {:e} (tol {tol:e})",
            v0 * work
        );
    }
    assert_eq!(rows[0][w], 0.0);
    let end = rows.last().unwrap()[w];
    eprintln!("{mode}: work after 1 ns = {end:.6} zJ");
    assert!(end > 1.0, "{mode}: the grips did no work ({end})");
    if mode == "uniaxial" {
        // A uniaxial run does record a y-cut force; it must not enter the work.
        assert!(rows
            .iter()
            .any(|r| r[fy].abs() > 1e-3 * r[fx].abs().max(1.0)));
    }
}

#[test]
fn work_is_the_trapezoid_of_v0_times_cut_forces_biaxial() {
    check("biaxial");
}

#[test]
fn work_is_the_trapezoid_of_v0_times_the_x_cut_force_uniaxial() {
    check("uniaxial");
}
