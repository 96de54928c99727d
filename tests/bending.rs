//! Bending stiffness (`[effects.bending]`): the calibration (a fibre bent to uniform curvature
//! 1/R stores E I L/(2R²); a clamped cantilever's tip deflects F L³/(3 E I) as the spacing
//! shrinks), force = −dE/dr, broken bonds remove the angles through them, and the bending
//! stiffness enters the stable step.
//!
//! d = 1.2 nm, E = 1500 MPa: I = π d⁴/64 = 0.1018 nm⁴, E I = 152.7 pN·nm².

mod common;

use common::*;
use nalgebra::{DMatrix, DVector, Vector3};
use perinet::effects::bending::Angles;
use perinet::model::Model;
use std::f64::consts::PI;

const EI: f64 = 1500.0 * PI * 1.2 * 1.2 * 1.2 * 1.2 / 64.0;

fn fibre_scene(spacing: f64, len: f64, rest: &str) -> String {
    straight(spacing, &[([0.0; 3], [len, 0.0, 0.0], 0.0)], rest)
}

#[test]
fn rigidity_is_e_times_i() {
    let m = model(&fibre_scene(
        1.0,
        10.0,
        "[effects.bonds]\n[effects.bending]\n",
    ));
    let a = m.get::<Angles>().expect("bending built");
    assert!((a.rigidity() / EI - 1.0).abs() < 1e-15);
    assert!((EI - 152.68).abs() < 0.01, "E I = {EI}");
    // One angle per interior node.
    assert_eq!(a.len(), 9);
}

/// Nodes of a straight fibre laid on a circle of radius R at arc spacing Δ turn by exactly
/// Δ/R at each interior node: the n − 2 interior nodes store E I (n − 2) Δ/(2R²), which
/// converges to E I L/(2R²) (L = (n − 1)Δ) as Δ → 0.
#[test]
fn uniform_curvature_stores_ei_l_over_2r2() {
    let (len, r) = (20.0, 15.0);
    let mut errs = Vec::new();
    for spacing in [2.0, 1.0, 0.5, 0.25] {
        let m = model(&fibre_scene(
            spacing,
            len,
            "[effects.bonds]\n[effects.bending]\n",
        ));
        let n = m.net.nodes();
        let x: Vec<Vector3<f64>> = m
            .net
            .x0
            .iter()
            .map(|p| {
                let phi = p.x / r;
                Vector3::new(r * phi.sin(), r * (1.0 - phi.cos()), 0.0)
            })
            .collect();
        let e = effect_energy(&m, "bending_zJ", &x);
        let interior = EI * (n - 2) as f64 * spacing / (2.0 * r * r);
        assert!(
            (e / interior - 1.0).abs() < 1e-12,
            "Δ = {spacing}: {e} vs {interior}"
        );
        let whole = EI * len / (2.0 * r * r);
        errs.push((e / whole - 1.0).abs());
    }
    eprintln!("uniform curvature, relative error vs E I L/(2R²): {errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < 0.6 * w[0], "no convergence: {errs:?}");
    }
    assert!(errs[3] < 0.02);
}

/// Tip deflection of a cantilever clamped at x ≤ 0 (two nodes, which fix position and slope)
/// under a small transverse tip force, from the linear stiffness K = −∂f/∂x of the model at
/// the reference (central differences of the model's forces): K u = F.
fn cantilever_tip(spacing: f64, len: f64, force: f64) -> f64 {
    let text = straight(
        spacing,
        &[([-spacing, 0.0, 0.0], [len, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n[effects.bending]\n",
    );
    let mut m: Model = model(&text);
    let x0 = m.net.x0.clone();
    let n = x0.len();
    let free: Vec<usize> = (0..n).filter(|&i| x0[i].x > 1e-9).collect();
    let dofs: Vec<(usize, usize)> = free
        .iter()
        .flat_map(|&i| (0..3).map(move |k| (i, k)))
        .collect();
    let h = 1e-6;
    let mut f = vec![Vector3::zeros(); n];
    let mut k = DMatrix::<f64>::zeros(dofs.len(), dofs.len());
    for (col, &(i, c)) in dofs.iter().enumerate() {
        let mut x = x0.clone();
        x[i][c] += h;
        m.forces(&x, &mut f);
        let fp: Vec<f64> = dofs.iter().map(|&(j, d)| f[j][d]).collect();
        x[i][c] -= 2.0 * h;
        m.forces(&x, &mut f);
        for (row, &(j, d)) in dofs.iter().enumerate() {
            k[(row, col)] = -(fp[row] - f[j][d]) / (2.0 * h);
        }
    }
    let tip = *free.last().unwrap();
    let mut load = DVector::<f64>::zeros(dofs.len());
    let row = dofs.iter().position(|&d| d == (tip, 1)).unwrap();
    load[row] = force;
    let u = k.lu().solve(&load).expect("clamped cantilever is stable");
    u[row]
}

#[test]
fn cantilever_tip_deflection_converges_to_f_l3_over_3ei() {
    let (len, force): (f64, f64) = (20.0, 0.01);
    let want = force * len.powi(3) / (3.0 * EI);
    let mut errs = Vec::new();
    let mut tips = Vec::new();
    for spacing in [2.0, 1.0, 0.5, 0.25] {
        let got = cantilever_tip(spacing, len, force);
        errs.push((got / want - 1.0).abs());
        tips.push(got);
        eprintln!("cantilever Δ = {spacing}: tip {got:.6e} nm, F L³/(3EI) = {want:.6e} nm");
    }
    // First order in Δ: each halving halves the error...
    for w in errs.windows(2) {
        assert!(
            (0.4..0.6).contains(&(w[1] / w[0])),
            "no convergence: {errs:?}"
        );
    }
    // ...so the Richardson extrapolation of the two finest is the limit.
    let limit = 2.0 * tips[3] - tips[2];
    eprintln!(
        "cantilever Richardson limit {limit:.6e} nm ({:.2e} off)",
        limit / want - 1.0
    );
    assert!((limit / want - 1.0).abs() < 1e-3, "{limit} vs {want}");
}

/// Force = −dE/dr for the bending energy alone on a wavy network, at a deformed state.
#[test]
fn bending_force_is_minus_the_energy_gradient() {
    let text = small_network(
        6,
        "[effects.bonds]\n[effects.bending]\n[run]\nduration = 0.1\n",
    );
    let mut m = model(&text);
    let x = displaced(&m.net.x0, 0.15, 21);
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let mut fb = vec![Vector3::zeros(); x.len()];
    let (ctx, effects) = m.parts();
    let bending = effects.iter_mut().find(|e| e.name() == "bending").unwrap();
    bending.add_forces(&x, &ctx, &mut fb);
    let fmax = fb.iter().map(|v| v.amax()).fold(0.0, f64::max);
    assert!(fmax > 1.0, "bending forces too small to test: {fmax}");
    let h = 1e-6;
    let mut xp = x.clone();
    let mut worst = 0.0f64;
    for p in 0..x.len() {
        for k in 0..3 {
            xp[p][k] = x[p][k] + h;
            let ep = effect_energy(&m, "bending_zJ", &xp);
            xp[p][k] = x[p][k] - h;
            let em = effect_energy(&m, "bending_zJ", &xp);
            xp[p][k] = x[p][k];
            worst = worst.max((-(ep - em) / (2.0 * h) - fb[p][k]).abs());
        }
    }
    eprintln!("bending: max |F| {fmax:.3} pN, worst |F + dE/dx| {worst:.3e} pN");
    assert!(worst < 1e-6 * fmax, "{worst:e} vs {fmax:e}");
}

/// A broken bond removes the angle terms through it: a straight fibre, its middle bond
/// broken by a pull, then bent at the broken node costs nothing there.
#[test]
fn a_broken_bond_removes_the_angles_through_it() {
    let text = fibre_scene(
        1.0,
        6.0,
        "[material]\nhorizon = 1.0\n[effects.bonds]\n[effects.breakage]\n[effects.bending]\n",
    );
    let mut m = model(&text);
    let e = |m: &Model, x: &[Vector3<f64>]| effect_energy(m, "bending_zJ", x);
    // Bend at node 3 (lift it): angles at 2, 3 and 4 all change.
    let mut bent = m.net.x0.clone();
    bent[3].y = 0.2;
    let mut f = vec![Vector3::zeros(); bent.len()];
    m.forces(&bent, &mut f);
    assert!(e(&m, &bent) > 0.0 && f[3].y < 0.0);
    // Break the bond 3–4 by pulling nodes 4.. far along x (every other bond stays intact).
    let mut pulled = m.net.x0.clone();
    for p in pulled.iter_mut().skip(4) {
        p.x += 1.0;
    }
    m.forces(&pulled, &mut f);
    assert_eq!(m.broken_counts().unwrap().0, 1);
    // Now the angles at 3 (bonds 2–3, 3–4) and 4 (bonds 3–4, 4–5) are gone; the one at 2
    // (bonds 1–2, 2–3) remains: lifting node 3 only bends that one.
    let mut lifted = pulled.clone();
    lifted[3].y = 0.2;
    m.forces(&lifted, &mut f);
    let a = Vector3::new(-1.0, 0.0, 0.0);
    let b = lifted[3] - lifted[2];
    let theta = a.cross(&b).norm().atan2(a.dot(&b));
    let k = m.get::<Angles>().unwrap().rigidity() / 2.0;
    let want = k * (theta - PI).powi(2);
    assert!(
        (e(&m, &lifted) / want - 1.0).abs() < 1e-12,
        "{} vs {want}",
        e(&m, &lifted)
    );
    // Node 5 (its angle needs bonds 4–5 and 5–6, both intact) still resists bending.
    let mut tip = pulled.clone();
    tip[5].y = 0.2;
    m.forces(&tip, &mut f);
    assert!(f[5].y < 0.0);
}

/// The bending stiffness enters the stable step: the bound is lower with bending; near the
/// reference (the state the bound is computed at) a run at 0.95 of it keeps its energy within
/// velocity Verlet's bounded excursion f²/(1 − f²) E_osc, while the same run at 0.95 of the
/// bound without bending (1.4× the true one) blows up.
#[test]
fn bending_enters_the_stable_step() {
    let base =
        "[effects.bonds]\n[loading]\nmode = \"none\"\n[run]\nduration = 3.0\ndt_fraction = 0.95\n";
    let without = simulation(&small_network(4, base));
    let with_text = small_network(
        4,
        &base.replace("[loading]", "[effects.bending]\n[loading]"),
    );
    let (b0, b1) = (
        without.time_step.bound.unwrap(),
        simulation(&with_text).time_step.bound.unwrap(),
    );
    eprintln!("stable bound: {b0:.4e} ns without bending, {b1:.4e} ns with");
    assert!(b1 < 0.8 * b0, "bending did not lower the bound");
    let run = |dt: f64| -> (f64, f64) {
        let mut s = simulation(&with_text);
        s.dt = dt;
        s.time_step.lower = None; // a fixed step
        s.state.x = displaced(&s.model.net.x0, 0.02, 5);
        s.model.forces(&s.state.x, &mut s.state.f);
        let e0 = total_energy(&s.sample());
        let (mut worst, mut ke) = (0.0f64, 0.0f64);
        for _ in 0..3000 {
            if s.step().is_err() {
                return (f64::INFINITY, f64::INFINITY);
            }
            let r = s.sample();
            worst = worst.max((total_energy(&r) - e0).abs());
            ke += r.kinetic_zJ / 3000.0;
        }
        (worst, ke)
    };
    let (worst, ke) = run(0.95 * b1);
    let e_osc = 2.0 * ke;
    eprintln!("0.95 of the bound: max |E − E0| {worst:.3e} zJ, E_osc {e_osc:.3e} zJ");
    assert!(e_osc > 1.0, "nothing moved");
    assert!(worst <= 0.95f64.powi(2) / (1.0 - 0.95f64.powi(2)) * e_osc);
    let (worst, _) = run(0.95 * b0);
    eprintln!("0.95 of the bound without bending: max |E − E0| {worst:.3e} zJ");
    assert!(
        worst > 1e3 * e_osc,
        "a step above the bending-aware bound stayed stable"
    );
}

/// The energy balance holds with bending and breakage: angles removed by a broken bond book
/// the energy they held (case (g) of the validation: bonds break and take their angles).
#[test]
fn energy_balance_with_bending_and_breakage() {
    let residual = |fraction: f64| -> (f64, u64) {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("validation/cases/g_bending_breakage.toml"),
        )
        .unwrap()
        .replace("[run]", &format!("[run]\ndt_fraction = {fraction}"));
        let mut sim = simulation(&text);
        sim.sample();
        for _ in 0..sim.time_step.steps {
            sim.step().unwrap();
        }
        let r = sim.sample();
        (
            r.energy_residual_zJ.abs() / r.grip_work_zJ,
            r.broken.unwrap().0,
        )
    };
    // Each time step breaks a different set of bonds (58 to 70 here), so the residuals of
    // different steps are not one convergent sequence; what matters is that every one stays
    // far below the 1 % an unbooked removal leaves (observed 1.0 %).
    for fraction in [0.7, 0.35, 0.175] {
        let (r, broken) = residual(fraction);
        eprintln!("bending + breakage: residual / grip work {r:.3e} at dt_fraction {fraction}; {broken} bonds broken");
        assert!(broken > 20);
        assert!(r < 2e-3, "dt_fraction {fraction}: {r:e}");
    }
}
