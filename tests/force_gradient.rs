//! Force = −dE/dr for every effect at once: central finite differences of the model's total
//! energy (bonds with their contact branch, vdW with its capped core) against
//! `Model::forces`, for every component of every node of a small wavy network with real
//! crossovers and crosslinks, at a seeded random deformed state.
//!
//! Tolerance. With step h the central difference errs by (h²/6)|E'''| (truncation) plus
//! the round-off of the two energy sums divided by 2h. The round-off of a sum of n terms is
//! at most n ε Σ|term| (Higham, recursive summation); this test computes Σ|term| and n for
//! its state and allows exactly that, plus a truncation allowance of 1e-6 of the largest
//! force: with h = 1e-5 nm and E''' of order (largest bond stiffness, < 6,500 pN/nm incl. the
//! 11× contact branch) / (shortest current bond length, > 0.05 nm), both asserted below,
//! (h²/6)|E'''| ≲ 2e-6 pN, while the largest force is > 10 pN. A wrong sign, a missing factor or a missing term
//! shows at O(1) of the largest force, five orders of magnitude above that.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;
use perinet::effects::vdw::Vdw;
use perinet::model::Model;

const H: f64 = 1e-5;

struct Regimes {
    bond_tension: usize,
    bond_compression: usize,
    bond_contact: usize,
    bond_broken: usize,
    vdw_core: usize,
    vdw_lj: usize,
    vdw_beyond_cutoff: usize,
    vdw_active_after_break: usize,
}

/// Which branch each bond and listed vdW pair is on at x, asserting that none sits within
/// 2 h of a kink (contact onset, core radius, cut-off), where the energy is not C²: moving
/// one coordinate by h changes a distance by at most h, so beyond that every stencil stays
/// on one branch.
fn regimes(m: &Model, x: &[Vector3<f64>]) -> Regimes {
    let b = m.get::<Bonds>().unwrap();
    let t = &m.topo;
    let broken = |k: usize| m.breaks.as_ref().is_some_and(|br| br.is_broken(k));
    let ct = b.contact().expect("contact on");
    let mut r = Regimes {
        bond_tension: 0,
        bond_compression: 0,
        bond_contact: 0,
        bond_broken: 0,
        vdw_core: 0,
        vdw_lj: 0,
        vdw_beyond_cutoff: 0,
        vdw_active_after_break: 0,
    };
    for (k, &(i, j)) in t.pairs.iter().enumerate() {
        let len = (x[j as usize] - x[i as usize]).norm();
        assert!(
            len > 0.05,
            "bond {k} only {len} nm long: E''' bound of the header fails"
        );
        assert!(
            b.stiffness(k) * (1.0 + ct.stiffness) < 6500.0,
            "bond {k} stiffer than assumed"
        );
        let dr = len - t.r0[k];
        let onset = ct.strain * b.effective_length(t, k);
        assert!((dr - onset).abs() > 2.0 * H, "bond {k} at the contact kink");
        if broken(k) {
            r.bond_broken += 1;
        }
        if dr < onset {
            r.bond_contact += 1;
        } else if dr < 0.0 {
            r.bond_compression += 1;
        } else {
            r.bond_tension += 1;
        }
    }
    let v = m.get::<Vdw>().unwrap();
    for (i, j) in v.pairs() {
        let d = (x[j as usize] - x[i as usize]).norm();
        assert!((d - v.law.r_core).abs() > 2.0 * H, "pair at the core kink");
        assert!((d - v.law.cutoff).abs() > 2.0 * H, "pair at the cut-off");
        if let Some(bond) = t.between(i as usize, j as usize) {
            if broken(bond) && d < v.law.cutoff {
                r.vdw_active_after_break += 1;
            }
        }
        if d < v.law.r_core {
            r.vdw_core += 1;
        } else if d <= v.law.cutoff {
            r.vdw_lj += 1;
        } else {
            r.vdw_beyond_cutoff += 1;
        }
    }
    r
}

/// Σ|term| and the number of terms of the energy sums at x, for the round-off allowance.
fn energy_terms(m: &Model, x: &[Vector3<f64>]) -> (f64, usize) {
    let v = m.get::<Vdw>().unwrap();
    // Bond terms are all ≥ 0, so their sum is their absolute sum.
    let bonds = effect_energy(m, "elastic_zJ", x);
    let pairs = v.pairs();
    let vdw_abs: f64 = pairs
        .iter()
        .map(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            (v.law.energy((x[j] - x[i]).norm()) * m.volume[i] * m.volume[j]).abs()
        })
        .sum();
    (bonds + vdw_abs, m.topo.len() + 2 * pairs.len())
}

fn check_gradient(text: &str, amp: f64, seed: u64) -> Regimes {
    let mut m = model(text);
    let x = displaced(&m.net.x0, amp, seed);
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    // A second evaluation at the same state: bonds that broke in the first, and (under
    // `exclude_until_separated`) broken crosslink pairs that have separated, act as they
    // will from then on; the energy below sees the same state.
    m.forces(&x, &mut f);
    let reg = regimes(&m, &x);
    let fmax = f.iter().map(|v| v.amax()).fold(0.0, f64::max);
    assert!(
        fmax > 10.0,
        "largest force {fmax} pN: state not deformed enough"
    );
    let (abs_sum, n_terms) = energy_terms(&m, &x);
    let roundoff = 2.0 * n_terms as f64 * f64::EPSILON * abs_sum / (2.0 * H);
    let tol = 1e-6 * fmax + roundoff;
    assert!(
        tol < 1e-4 * fmax,
        "tolerance {tol:e} pN would be too loose to mean anything (fmax {fmax:e})"
    );
    let mut xp = x.clone();
    let mut worst = 0.0f64;
    for p in 0..x.len() {
        for k in 0..3 {
            xp[p][k] = x[p][k] + H;
            let ep = potential_energy(&m, &xp);
            xp[p][k] = x[p][k] - H;
            let em = potential_energy(&m, &xp);
            xp[p][k] = x[p][k];
            let fd = -(ep - em) / (2.0 * H);
            let err = (fd - f[p][k]).abs();
            worst = worst.max(err);
            assert!(
                err <= tol,
                "node {p} component {k}: F = {:e} pN, −dE/dx = {fd:e} pN (tol {tol:e})",
                f[p][k]
            );
        }
    }
    eprintln!(
        "{} nodes: max |F| {fmax:.3} pN, worst |F + dE/dx| {worst:.3e} pN ({:.2e} of max), allowance {tol:.2e}",
        x.len(),
        worst / fmax,
    );
    reg
}

/// LJ between every pair of different fibres (the paper's rule), so nodes fused at
/// crossovers also interact through the capped core.
#[test]
fn every_effect_is_minus_the_energy_gradient_lj_everywhere() {
    let text = small_network(
        3,
        r#"[effects.bonds]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
bonded_pairs = "include"
[run]
duration = 0.1
"#,
    );
    let r = check_gradient(&text, 0.15, 11);
    assert!(r.bond_tension > 0 && r.bond_compression > 0);
    assert!(r.bond_contact > 0, "no bond in the contact branch");
    assert!(r.vdw_core > 0, "no vdW pair in the capped core");
    assert!(r.vdw_lj > 0 && r.vdw_beyond_cutoff > 0);
}

/// With breakage and `exclude_while_bonded`, the deformation breaks some short crosslinks;
/// their pairs, sitting in the core, then act through LJ while their bonds still act through
/// contact only. Under the default `exclude_until_separated` the pairs released by a break
/// that are already past the zero-force distance act, the others wait.
#[test]
fn every_effect_is_minus_the_energy_gradient_after_crosslinks_break() {
    for rule in ["exclude_while_bonded", "exclude_until_separated"] {
        let text = small_network(
            5,
            &format!(
                "[effects.bonds]\n[effects.breakage]\n[effects.contact]\n[effects.crosslinks]\n[effects.vdw]\nbonded_pairs = \"{rule}\"\n[run]\nduration = 0.1\n"
            ),
        );
        let r = check_gradient(&text, 0.2, 12);
        assert!(r.bond_broken > 0, "{rule}: nothing broke");
        assert!(
            r.vdw_active_after_break > 0,
            "{rule}: no pair released by a break"
        );
        assert!(r.bond_contact > 0 && r.vdw_core > 0 && r.vdw_beyond_cutoff > 0);
    }
}
