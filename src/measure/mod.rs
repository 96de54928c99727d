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

/// Largest energy residual a valid run may have, as a fraction of the work the grips put in
/// (SPEC: a run that misses the balance by more than ~1 % is numerically wrong).
pub const ENERGY_TOLERANCE: f64 = 0.01;

/// The checks a run must pass before any number from it is published.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[allow(non_snake_case)]
pub struct RunChecks {
    /// Largest |energy residual| over the run (zJ).
    pub residual_max_zJ: f64,
    /// That over the largest grip work of the run; None when the grips did no work.
    pub residual_over_grip_work: Option<f64>,
    /// That over the largest change of any one form of energy (kinetic, an effect's,
    /// released) from the start; None when nothing changed.
    pub residual_over_energy_change: Option<f64>,
    /// The bound on the residual relative to the grip work (or, without grip work, to the
    /// energy change).
    pub tolerance: f64,
    /// The time step was above a stable bound met during the run.
    pub step_above_bound: bool,
    /// The run went non-finite.
    pub non_finite: bool,
    /// Whether every check passed, and which failed.
    pub valid: bool,
    pub failed: Vec<String>,
}

impl RunChecks {
    /// Records one more failed check.
    pub fn fail(&mut self, why: String) {
        self.failed.push(why);
        self.valid = false;
    }

    /// The checks of a finished (or stopped) run from its history.
    pub fn of(h: &History, step_above_bound: bool, non_finite: bool) -> Self {
        let max_abs = |f: &dyn Fn(&HistoryRow) -> f64| {
            h.rows.iter().map(f).fold(0.0f64, |a, v| a.max(v.abs()))
        };
        let residual = max_abs(&|r| r.energy_residual_zJ);
        let work = max_abs(&|r| r.grip_work_zJ);
        // The largest change of any one form of energy (kinetic, an effect's, released)
        // from the first row: the energy that moved between forms. (The change of the
        // total is the grip work less the residual, which without grips is the residual
        // itself, so it could not judge a run without grips.)
        let change = h.rows.first().map_or(0.0, |r0| {
            h.rows.iter().fold(0.0f64, |a, r| {
                let forms = r.energies_zJ.iter().zip(&r0.energies_zJ);
                forms
                    .map(|(e, e0)| (e - e0).abs())
                    .chain([
                        (r.kinetic_zJ - r0.kinetic_zJ).abs(),
                        (r.released_zJ - r0.released_zJ).abs(),
                    ])
                    .fold(a, f64::max)
            })
        });
        let over_work = (work > 0.0).then(|| residual / work);
        let over_change = (change > 0.0).then(|| residual / change);
        let tolerance = ENERGY_TOLERANCE;
        let mut failed = Vec::new();
        match over_work.or(over_change) {
            Some(r) if r > tolerance => failed.push(format!(
                "energy residual {residual:.4e} zJ is {:.3} % of the {} (allowed {} %)",
                100.0 * r,
                if over_work.is_some() {
                    "grip work"
                } else {
                    "energy change"
                },
                100.0 * tolerance
            )),
            _ => {}
        }
        if step_above_bound {
            failed.push("the time step was above a stable bound met during the run".into());
        }
        if non_finite {
            failed.push("the run went non-finite".into());
        }
        RunChecks {
            residual_max_zJ: residual,
            residual_over_grip_work: over_work,
            residual_over_energy_change: over_change,
            tolerance,
            step_above_bound,
            non_finite,
            valid: failed.is_empty(),
            failed,
        }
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

/// Half-width (ns) of the centred moving average behind "peak force" (the raw samples carry
/// elastic-wave ringing): ±0.5 ns, a 1 ns window.
pub const PEAK_SMOOTHING_NS: f64 = 0.5;

/// Half-width (samples) of that average at the studies' 0.1 ns rows.
pub const SMOOTH_HALF: usize = 5;

/// Peak force: the largest value of a force history after a centred moving average of
/// half-width [`PEAK_SMOOTHING_NS`], with its time. The half-width in samples is
/// `round(0.5 ns / Δt)` with Δt the spacing of the first two samples (history rows are evenly
/// spaced but for the last one): [`SMOOTH_HALF`] at 0.1 ns rows. The summary of every run and
/// every study take the peak this way.
pub fn peak(t: &[f64], f: &[f64]) -> (f64, f64) {
    let half = match t {
        [a, b, ..] if b > a => (PEAK_SMOOTHING_NS / (b - a)).round() as usize,
        _ => 0,
    };
    let s = smooth(f, half);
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
    fn checks_gate_the_energy_residual() {
        let row = |work: f64, residual: f64| HistoryRow {
            grip_work_zJ: work,
            energy_residual_zJ: residual,
            ..Default::default()
        };
        let mut h = History::new(Columns::default());
        h.rows = vec![row(0.0, 0.0), row(100.0, 0.5), row(200.0, -1.9)];
        let c = RunChecks::of(&h, false, false);
        assert!(c.valid, "{c:?}");
        assert_eq!(c.residual_over_grip_work, Some(1.9 / 200.0));
        h.rows.push(row(210.0, 2.2));
        let c = RunChecks::of(&h, false, false);
        assert!(!c.valid && c.failed[0].contains("grip work"), "{c:?}");
        let c = RunChecks::of(&History::new(Columns::default()), true, false);
        assert!(!c.valid && c.failed[0].contains("stable bound"));
    }

    #[test]
    fn without_grips_the_residual_is_judged_against_the_energy_that_moved() {
        // No grip work: two fibres pulled together by vdW turn 100 zJ of vdW energy into
        // 60 zJ of kinetic and 40 zJ of bond energy, missing the balance by `miss`.
        let row = |s: f64, miss: f64| HistoryRow {
            kinetic_zJ: 60.0 * s,
            energies_zJ: vec![40.0 * s, -100.0 * s - miss],
            energy_residual_zJ: miss,
            ..Default::default()
        };
        let mut h = History::new(Columns::default());
        h.rows = vec![row(0.0, 0.0), row(0.5, 0.2), row(1.0, 0.5)];
        let c = RunChecks::of(&h, false, false);
        assert_eq!(c.residual_over_grip_work, None);
        assert_eq!(c.residual_over_energy_change, Some(0.5 / 100.5));
        assert!(c.valid, "{c:?}");
        h.rows.push(row(1.0, 3.0));
        let c = RunChecks::of(&h, false, false);
        assert!(!c.valid && c.failed[0].contains("energy change"), "{c:?}");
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
        // The same signal at 0.05 ns rows (each sample twice): the window is still ±0.5 ns,
        // now ±10 samples, so the peak is the mean of the last 11 samples,
        // (94 + 2 (95 + 96 + 97 + 98 + 99))/11.
        let t2: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect();
        let f2: Vec<f64> = (0..200).map(|k| f[k / 2]).collect();
        let (p2, at2) = peak(&t2, &f2);
        assert!(
            (p2 - 1064.0 / 11.0).abs() < 1e-12 && (at2 - 9.95).abs() < 1e-12,
            "{p2} at {at2}"
        );
    }
}
