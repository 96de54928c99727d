//! The spectral stable step (`run.step_bound = "spectral"`, src/integrate/spectral.rs): its
//! operator is each effect's Hessian with the negative parts dropped (so at least the
//! Hessian), Lanczos finds the largest eigenvalue of M⁻¹K⁺ that a dense solve finds, and the
//! bound is tight: velocity Verlet at a little above it goes unstable, a little below it not.

mod common;

use common::*;
use nalgebra::{DMatrix, Vector3};
use perinet::integrate::spectral;
use perinet::model::Model;

/// K⁺ as a dense matrix over all 3n components, column by column from the operator.
fn dense_operator(m: &Model, x: &[Vector3<f64>]) -> DMatrix<f64> {
    let n = x.len();
    let ctx = m.ctx();
    let mut k = DMatrix::zeros(3 * n, 3 * n);
    let mut v = vec![Vector3::zeros(); n];
    for col in 0..3 * n {
        v[col / 3][col % 3] = 1.0;
        let mut out = vec![Vector3::zeros(); n];
        for e in &m.effects {
            assert!(
                e.add_stiffness_product(x, &ctx, &v, &mut out),
                "{}",
                e.name()
            );
        }
        for (row, o) in out.iter().flat_map(|o| o.iter()).enumerate() {
            k[(row, col)] = *o;
        }
        v[col / 3][col % 3] = 0.0;
    }
    k
}

/// K = −∂f/∂x by central differences of the model's forces.
fn hessian(m: &mut Model, x: &[Vector3<f64>]) -> DMatrix<f64> {
    let n = x.len();
    let h = 1e-6;
    let mut k = DMatrix::zeros(3 * n, 3 * n);
    let (mut fp, mut fm) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
    for col in 0..3 * n {
        let mut y = x.to_vec();
        y[col / 3][col % 3] += h;
        m.forces(&y, &mut fp);
        y[col / 3][col % 3] -= 2.0 * h;
        m.forces(&y, &mut fm);
        for row in 0..3 * n {
            k[(row, col)] = -(fp[row / 3][row % 3] - fm[row / 3][row % 3]) / (2.0 * h);
        }
    }
    k
}

fn largest(k: &DMatrix<f64>) -> f64 {
    k.clone().symmetric_eigen().eigenvalues.max()
}

fn smallest(k: &DMatrix<f64>) -> f64 {
    k.clone().symmetric_eigen().eigenvalues.min()
}

const EFFECTS: &str = "[effects.bonds]\n[effects.contact]\n[effects.crosslinks]\n[effects.vdw]\n";

/// Without breakage and at the reference state, bonds and contact have no negative parts:
/// K⁺ is the Hessian. Displaced (stretched, compressed, some bonds in the contact branch,
/// vdW pairs on both sides of the LJ minimum), K⁺ − K is positive semi-definite and K⁺
/// symmetric.
#[test]
fn operator_bounds_the_hessian() {
    let mut m = model(&small_network(3, "[effects.bonds]\n[effects.contact]\n"));
    let x0 = m.net.x0.clone();
    let (kp, k) = (dense_operator(&m, &x0), hessian(&mut m, &x0));
    let scale = kp.amax();
    assert!(
        (&kp - &k).amax() < 1e-6 * scale,
        "{}",
        (&kp - &k).amax() / scale
    );

    let mut m = model(&small_network(3, EFFECTS));
    let x = displaced(&m.net.x0, 0.15, 7);
    let (kp, k) = (dense_operator(&m, &x), hessian(&mut m, &x));
    let scale = kp.amax();
    assert!((&kp - kp.transpose()).amax() < 1e-12 * scale);
    let gap = smallest(&(&kp - &k));
    eprintln!("displaced: min eig(K+ - K) = {gap:.3e} of max |K+| {scale:.3e}");
    assert!(gap > -1e-6 * scale, "K+ - K has eigenvalue {gap}");
    // The dropped parts are there (else the test would not test the clamping).
    assert!((&kp - &k).amax() > 1e-3 * scale);
}

/// Lanczos's estimate of λ_max(M⁻¹K⁺) is the dense solve's, from above, to its tolerance.
#[test]
fn lanczos_matches_the_dense_eigenvalue() {
    for (seed, amp) in [(3, 0.0), (4, 0.1), (5, 0.2)] {
        let m = model(&small_network(seed, EFFECTS));
        let x = displaced(&m.net.x0, amp, seed);
        let n = x.len();
        let inv: Vec<Vector3<f64>> = (0..n).map(|p| m.load.free[p] / m.mass[p]).collect();
        let kp = dense_operator(&m, &x);
        let s = DMatrix::from_fn(3 * n, 3 * n, |i, j| {
            kp[(i, j)] * (inv[i / 3][i % 3] * inv[j / 3][j % 3]).sqrt()
        });
        let exact = largest(&s);
        let est = spectral::estimate(&m, &x, &inv);
        eprintln!("seed {seed} amp {amp}: dense {exact:.9e}, Lanczos {est:?}");
        assert!(est.converged);
        assert!(
            est.lambda >= exact * (1.0 - 1e-9),
            "{} < {exact}",
            est.lambda
        );
        assert!(
            est.lambda <= exact * (1.0 + 1e-3),
            "{} > {exact}",
            est.lambda
        );
    }
}

/// How far a perturbation of 1e-9 nm grows over `bounds` × the spectral bound of simulated
/// time, in velocity-Verlet steps of `factor` × the bound, from the scene's start: the growth
/// of the difference of two runs, so that a start away from equilibrium does not count (a
/// network pulled together by its adhesion has physical modes that grow at any step).
fn growth(text: &str, factor: f64, bounds: f64) -> f64 {
    let steps = (bounds / factor).round() as u64;
    use perinet::integrate::{stable, Simulation};
    let ls = scene(text);
    let run = |kick: f64| {
        let m = Model::build(&ls).unwrap();
        let mut step = stable::choose(&ls, &m).unwrap();
        let bound = step.bound.unwrap();
        step.dt = factor * bound;
        step.follow = None;
        step.lower = None;
        let mut sim = Simulation::new(m, step);
        let n = sim.state.x.len();
        let nudge = displaced(&vec![Vector3::zeros(); n], kick, 11);
        let free: Vec<Vector3<f64>> = sim
            .inv_mass()
            .iter()
            .map(|w| w.map(|w| if w > 0.0 { 1.0 } else { 0.0 }))
            .collect();
        for ((x, d), f) in sim.state.x.iter_mut().zip(&nudge).zip(&free) {
            *x += d.component_mul(f);
        }
        for _ in 0..steps {
            if sim.step().is_err() {
                break;
            }
        }
        sim.state.x
    };
    let (a, b) = (run(0.0), run(1e-9));
    let d = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    if d.is_finite() {
        d / 1e-9
    } else {
        f64::INFINITY
    }
}

const STILL: &str =
    "[loading]\nmode = \"none\"\n[run]\nstep_bound = \"spectral\"\nduration = 10.0\n";

/// Tight on two scenes: at 1.05 × the estimate a perturbation grows without bound, at 0.9 ×
/// it grows as at 0.3 × (as the physics makes it grow). The bonds-and-contact network (where K⁺ is the Hessian) and the network
/// with crosslinks and vdW (where K⁺ drops the negative LJ curvatures).
#[test]
fn the_bound_is_tight_on_two_scenes() {
    for effects in ["[effects.bonds]\n[effects.contact]\n", EFFECTS] {
        let text = small_network(3, &format!("{effects}{STILL}"));
        let (above, below, fine) = (
            growth(&text, 1.05, 400.0),
            growth(&text, 0.9, 400.0),
            growth(&text, 0.3, 400.0),
        );
        eprintln!(
            "{effects:?}: growth at 1.05 x {above:.3e}, at 0.9 x {below:.3e}, at 0.3 x {fine:.3e}"
        );
        // Unstable: the step's own mode grows by orders of magnitude beyond the physics's.
        assert!(
            above > 1e6 * fine,
            "1.05 x: {above:e} against {fine:e} at 0.3 x"
        );
        // Stable: the growth is the physics's, whatever the step.
        assert!(
            below < 10.0 * fine,
            "0.9 x: {below:e} against {fine:e} at 0.3 x"
        );
    }
}
