//! What a run records: forces across the cut planes x = 0 and y = 0 (one part per effect),
//! energies, broken bonds, strain, the work of paper Eq. 8 by the trapezoidal rule, and the
//! one definition of "peak force" every report uses.
//!
//! Cut-plane force: the total force that the material on the positive side of the plane
//! (by reference position) exerts on the material on the negative side, summed over every
//! term (bond, vdW pair, angle) with nodes on both sides. Positive x-component across x = 0
//! means tension.
//!
//! The history's columns follow from the model: core columns every run has, then per effect
//! its cut-force part, its energy and its counters, and the broken-bond counts with breakage.

mod history;

pub use history::{Columns, History, HistoryRow};

use nalgebra::Vector3;

/// Cut-plane forces of each effect (in effect order), for planes x = 0 (index 0) and y = 0
/// (index 1).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CutForces {
    pub parts: Vec<[Vector3<f64>; 2]>,
}

impl CutForces {
    pub fn total(&self, plane: usize) -> Vector3<f64> {
        self.parts
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p[plane])
    }
    /// Normal components: F_x across x = 0 and F_y across y = 0.
    pub fn normal(&self) -> [f64; 2] {
        [self.total(0).x, self.total(1).y]
    }
}

/// Trapezoidal integral accumulated step by step.
#[derive(Debug, Clone, Copy, Default)]
pub struct Trapezoid {
    pub value: f64,
    last: Option<f64>,
}

impl Trapezoid {
    /// The integral and the last sample, for checkpoints.
    pub fn parts(&self) -> (f64, Option<f64>) {
        (self.value, self.last)
    }
    pub fn from_parts(p: (f64, Option<f64>)) -> Self {
        Trapezoid {
            value: p.0,
            last: p.1,
        }
    }

    pub fn push(&mut self, dt: f64, y: f64) {
        if let Some(prev) = self.last {
            self.value += 0.5 * dt * (prev + y);
        }
        self.last = Some(y);
    }
}

/// Centred moving average over `half` samples on each side.
pub fn smooth(y: &[f64], half: usize) -> Vec<f64> {
    (0..y.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(y.len());
            y[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Half-width (samples) of the smoothing behind "peak force": ±0.5 ns at 0.1 ns rows.
pub const SMOOTH_HALF: usize = 5;

/// Peak force: the largest value of a force history after a ±[`SMOOTH_HALF`]-sample moving
/// average (the raw samples carry elastic-wave ringing), with its time.
pub fn peak(t: &[f64], f: &[f64]) -> (f64, f64) {
    let s = smooth(f, SMOOTH_HALF);
    s.iter()
        .zip(t)
        .fold((f64::NEG_INFINITY, 0.0), |(b, tb), (&v, &tt)| {
            if v > b {
                (v, tt)
            } else {
                (b, tb)
            }
        })
}

/// v0 ∫ F dt by the trapezoidal rule over history samples (zJ), at every sample.
pub fn work_of(t: &[f64], f: &[f64], v0: f64) -> Vec<f64> {
    let mut w = vec![0.0; t.len()];
    for k in 1..t.len() {
        w[k] = w[k - 1] + 0.5 * (t[k] - t[k - 1]) * (f[k] + f[k - 1]) * v0;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_is_exact_for_linear() {
        let mut t = Trapezoid::default();
        for k in 0..=10 {
            t.push(0.1, 3.0 * (k as f64 * 0.1));
        }
        assert!((t.value - 1.5).abs() < 1e-14);
    }

    #[test]
    fn work_of_constant_force() {
        let t = [0.0, 1.0, 2.0];
        assert_eq!(work_of(&t, &[1.0, 1.0, 1.0], 2.0), vec![0.0, 2.0, 4.0]);
    }

    #[test]
    fn peak_smooths_ringing() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        // A ramp to 99 with a one-sample spike to 150 halfway: the spike is averaged away
        // (to 64), the ramp's top remains the peak (the mean of its last six samples, 96.5).
        let mut f: Vec<f64> = (0..100).map(|k| k as f64).collect();
        f[50] = 150.0;
        assert_eq!(f.iter().copied().fold(0.0, f64::max), 150.0);
        let (p, at) = peak(&t, &f);
        assert!(
            (p - 96.5).abs() < 1e-12 && (at - 9.9).abs() < 1e-12,
            "{p} at {at}"
        );
    }
}
