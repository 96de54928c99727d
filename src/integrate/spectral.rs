//! The spectral stable step: velocity Verlet is stable while `Δt < 2/ω_max`, ω_max² the
//! largest eigenvalue of M⁻¹K. K here is K⁺, each effect's tangent stiffness at the current
//! positions with every term's negative parts dropped (see
//! [`Effect::add_stiffness_product`](crate::effects::Effect::add_stiffness_product)), so that
//! its largest eigenvalue is at least K's; contact stiffness enters only at bonds in the
//! contact branch. The Silling–Askari bound ([`super::stable`]) is the Gershgorin bound of the
//! same matrix with contact everywhere: safe without any solve, and loose.
//!
//! The eigenvalue comes from Lanczos iteration on the symmetric `W^½ K⁺ W^½` (W the inverse
//! mass per component, zero on prescribed components, which so drop out): the largest Ritz
//! value converges to λ_max from below, and its residual bounds the distance to an
//! eigenvalue; the estimate is the Ritz value plus that residual. Effects without an operator
//! add their Gershgorin share (Weyl's inequality). The start vector is a fixed
//! pseudo-random function of the node index and every reduction runs in fixed chunks, so the
//! estimate has the same bits for any number of threads.

use crate::effects::det_sum;
use crate::model::Model;
use nalgebra::{DMatrix, Vector3};
use rayon::prelude::*;

/// Lanczos iterations at most per estimate.
pub const MAX_ITERATIONS: usize = 120;

/// The estimate stops when the Ritz residual is below this fraction of the Ritz value.
pub const TOLERANCE: f64 = 1e-4;

/// What one estimate found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The bound 2/ω_max (ns); infinite when nothing is stiff.
    pub bound_ns: f64,
    /// ω_max² (1/ns²): Ritz value + residual + the Gershgorin share of effects without an
    /// operator.
    pub lambda: f64,
    /// The largest Ritz value and its residual.
    pub ritz: f64,
    pub residual: f64,
    /// Lanczos iterations taken.
    pub iterations: usize,
    /// Whether the residual fell below [`TOLERANCE`] (else the iteration cap was hit).
    pub converged: bool,
}

/// A fixed pseudo-random number in [−1, 1) from an index (splitmix64).
fn noise(k: u64) -> f64 {
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn dot(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    det_sum(a.len(), |i| a[i].dot(&b[i]))
}

/// The largest eigenvalue of M⁻¹K⁺ at positions `x` (see the module text). `inv_mass` is per
/// component, zero on prescribed components.
pub fn estimate(model: &Model, x: &[Vector3<f64>], inv_mass: &[Vector3<f64>]) -> Estimate {
    let n = x.len();
    let ctx = model.ctx();
    let sqrt_w: Vec<Vector3<f64>> = inv_mass.iter().map(|w| w.map(f64::sqrt)).collect();
    let (operators, rest) = split_effects(model, x, inv_mass);
    let apply = |u: &[Vector3<f64>], out: &mut Vec<Vector3<f64>>| {
        let s: Vec<Vector3<f64>> = u
            .par_iter()
            .zip(&sqrt_w)
            .map(|(u, w)| u.component_mul(w))
            .collect();
        out.par_iter_mut().for_each(|o| *o = Vector3::zeros());
        for e in &operators {
            e.add_stiffness_product(x, &ctx, &s, out);
        }
        out.par_iter_mut()
            .zip(&sqrt_w)
            .for_each(|(o, w)| *o = o.component_mul(w));
    };
    let start = start_vector(&sqrt_w);
    let top = if operators.is_empty() {
        Top::default()
    } else {
        start.map_or_else(Top::default, |q| lanczos(n, q, apply))
    };
    let lambda = top.ritz.max(0.0) + top.residual + rest;
    Estimate {
        bound_ns: if lambda > 0.0 {
            2.0 / lambda.sqrt()
        } else {
            f64::INFINITY
        },
        lambda,
        ritz: top.ritz,
        residual: top.residual,
        iterations: top.iterations,
        converged: top.converged,
    }
}

/// The effects with a stiffness operator, and the Gershgorin share of those without one:
/// max_p 2 k_p / m_p over free components.
fn split_effects<'m>(
    model: &'m Model,
    x: &[Vector3<f64>],
    inv_mass: &[Vector3<f64>],
) -> (Vec<&'m dyn crate::effects::Effect>, f64) {
    let n = x.len();
    let ctx = model.ctx();
    let mut k_rest = vec![0.0; n];
    let mut operators = Vec::new();
    let (zero, mut probe) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
    for e in &model.effects {
        if e.add_stiffness_product(x, &ctx, &zero, &mut probe) {
            operators.push(e.as_ref());
        } else {
            e.add_stiffness(x, &ctx, &mut k_rest);
        }
    }
    let rest = k_rest
        .iter()
        .zip(inv_mass)
        .map(|(&k, w)| 2.0 * k * w.max())
        .fold(0.0, f64::max);
    (operators, rest)
}

/// The normalised start vector: fixed noise on the free components; None when none is free.
fn start_vector(sqrt_w: &[Vector3<f64>]) -> Option<Vec<Vector3<f64>>> {
    let mut q: Vec<Vector3<f64>> =
        (0..sqrt_w.len())
            .map(|i| {
                let k = 3 * i as u64;
                Vector3::new(noise(k), noise(k + 1), noise(k + 2))
                    .component_mul(&sqrt_w[i].map(|w| if w > 0.0 { 1.0 } else { 0.0 }))
            })
            .collect();
    let norm = dot(&q, &q).sqrt();
    (norm > 0.0).then(|| {
        q.iter_mut().for_each(|v| *v /= norm);
        q
    })
}

/// What the Lanczos iteration found.
#[derive(Default)]
struct Top {
    ritz: f64,
    residual: f64,
    iterations: usize,
    converged: bool,
}

/// Lanczos iteration of the symmetric operator `apply` from the unit vector `q`, until the
/// largest Ritz value's residual is below [`TOLERANCE`] of it or [`MAX_ITERATIONS`].
fn lanczos(
    n: usize,
    mut q: Vec<Vector3<f64>>,
    apply: impl Fn(&[Vector3<f64>], &mut Vec<Vector3<f64>>),
) -> Top {
    let mut top = Top::default();
    let mut q_prev = vec![Vector3::zeros(); n];
    let mut w = vec![Vector3::zeros(); n];
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for j in 0..MAX_ITERATIONS {
        apply(&q, &mut w);
        let b_prev = if j > 0 { beta[j - 1] } else { 0.0 };
        let a = dot(&w, &q);
        w.par_iter_mut()
            .zip(&q)
            .zip(&q_prev)
            .for_each(|((w, q), p)| *w -= q * a + p * b_prev);
        let b = dot(&w, &w).sqrt();
        alpha.push(a);
        beta.push(b);
        top.iterations = j + 1;
        // The small eigenproblem every few iterations (it costs O(j³)).
        if j % 4 == 3 || j + 1 == MAX_ITERATIONS || b == 0.0 {
            let (theta, last) = top_ritz(&alpha, &beta);
            top.ritz = theta;
            top.residual = (b * last).abs();
            if top.residual <= TOLERANCE * theta.abs() || b == 0.0 {
                top.converged = true;
                break;
            }
        }
        std::mem::swap(&mut q_prev, &mut q);
        // q_prev now holds q_j; the new q is w / b.
        q.par_iter_mut().zip(&w).for_each(|(q, w)| *q = w / b);
    }
    top
}

/// The largest eigenvalue of the Lanczos tridiagonal matrix (diagonal α, off-diagonal β) and
/// the last component of its eigenvector.
fn top_ritz(alpha: &[f64], beta: &[f64]) -> (f64, f64) {
    let m = alpha.len();
    let t = DMatrix::from_fn(m, m, |i, j| {
        if i == j {
            alpha[i]
        } else if i + 1 == j {
            beta[i]
        } else if j + 1 == i {
            beta[j]
        } else {
            0.0
        }
    });
    let eig = t.symmetric_eigen();
    let (k, &theta) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .expect("m >= 1");
    (theta, eig.eigenvectors[(m - 1, k)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_in_range_and_varied() {
        let v: Vec<f64> = (0..1000).map(noise).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<f64>() / 1000.0;
        assert!(mean.abs() < 0.1, "{mean}");
    }

    /// The tridiagonal eigenvalue of a 2×2 [[a, b], [b, c]] is the closed form.
    #[test]
    fn top_ritz_of_two_by_two() {
        let (a, b, c) = (2.0, 1.5, -1.0);
        let (theta, _) = top_ritz(&[a, c], &[b, 0.0]);
        let exact = 0.5 * (a + c) + (0.25 * (a - c) * (a - c) + b * b).sqrt();
        assert!((theta - exact).abs() < 1e-12);
    }
}
