//! perinet's capped LJ law as a LAMMPS `pair_style table linear N`.
//!
//! `lj/cut` is the raw 12-6 law; below `core_radius` perinet holds the force at its value there
//! (`effects::lj`). The table carries the capped law itself. LAMMPS's linear pair table is
//! uniform in r² from an inner radius to the cut-off and interpolates f/r and the energy
//! linearly in r². When the file's table has the same N, `RSQ` spacing and outer radius as the
//! internal one, LAMMPS uses the file's values as they are (no spline resampling), so the
//! table holds the law exactly at its points. The grid is chosen with r_core² on a point, so no
//! bin straddles the kink where the core begins; between points the error is that of linear
//! interpolation, bounded by `h² max|g''| / 8` for g = f/r or E as a function of s = r² over
//! the bin (h the step in r²) — [`PairTable::force_bound`] and [`PairTable::energy_bound`].

use crate::effects::lj::LjLaw;
use std::fmt::Write as _;

/// File (in the export folder) holding the pair tables.
pub const TABLE_FILE: &str = "vdw.table";

/// The r² grid of a pair table as LAMMPS builds it: `innersq = inner²`,
/// `delta = (cut² − innersq)/(n − 1)`, point i at `innersq + i·delta`.
#[derive(Debug, Clone, Copy)]
pub struct PairTable {
    pub inner: f64,
    pub cut: f64,
    pub n: usize,
    innersq: f64,
    delta: f64,
    law: LjLaw,
}

impl PairTable {
    /// A table of `n` points for `law` from below `closest` (the closest pair it must hold) to
    /// the cut-off, with the core radius on a point.
    pub fn new(law: LjLaw, closest: f64, n: usize) -> Self {
        let (rc2, core2) = (law.cutoff * law.cutoff, law.r_core * law.r_core);
        let t = 0.02f64.min(0.5 * closest);
        let t2 = t * t;
        let m1 = (n - 1) as f64;
        let inner = if law.r_core > t {
            // m points below the core, n − 1 − m above it, the same step both sides.
            let m = (m1 * (core2 - t2) / (rc2 - t2)).floor().min(m1 - 1.0);
            let delta = (rc2 - core2) / (m1 - m);
            (core2 - m * delta).max(0.0).sqrt()
        } else {
            t
        };
        let innersq = inner * inner;
        PairTable {
            inner,
            cut: law.cutoff,
            n,
            innersq,
            delta: (law.cutoff * law.cutoff - innersq) / m1,
            law,
        }
    }

    /// r² of point i.
    pub fn rsq(&self, i: usize) -> f64 {
        self.innersq + i as f64 * self.delta
    }

    /// Step in r².
    pub fn step(&self) -> f64 {
        self.delta
    }

    /// The table text for one atom-type pair whose volumes multiply to `vv` (per-pair energy
    /// and force are the law's per V² values times `vv`).
    pub fn text(&self, key: &str, vv: f64) -> String {
        let mut s = format!(
            "# perinet export-lammps: capped LJ law, core {:?} nm, cut-off {:?} nm, V_i V_j = {vv:?}\n\n\
             {key}\nN {} RSQ {:?} {:?}\n\n",
            self.law.r_core, self.cut, self.n, self.inner, self.cut
        );
        for i in 0..self.n {
            let r = self.rsq(i).sqrt();
            let _ = writeln!(
                s,
                "{} {r:?} {:?} {:?}",
                i + 1,
                self.law.energy(r) * vv,
                -self.law.de_dr(r) * vv
            );
        }
        s
    }

    /// Left end (r²) of the bin holding a pair at r².
    fn bin_start(&self, rsq: f64) -> f64 {
        let i = ((rsq - self.innersq) / self.delta).floor().max(0.0);
        self.innersq + i * self.delta
    }

    /// Bound on |f_table − f| (pN per V²) for a pair at r², from the interpolation of f/r
    /// linear in r²: h²/8 · max |d²(f/r)/ds²| over the bin, times r. The terms of the second
    /// derivative fall off with s, so their magnitudes at the bin's left end bound them.
    pub fn force_bound(&self, rsq: f64) -> f64 {
        let s = self.bin_start(rsq).max(self.innersq);
        let g2 = if s < self.law.r_core * self.law.r_core {
            // f/r = F_c s^(−1/2)
            0.75 * self.law.de_dr(self.law.r_core).abs() * s.powf(-2.5)
        } else {
            let (c12, c6) = self.law.coefficients();
            672.0 * c12 * s.powi(-9) + 120.0 * c6 * s.powi(-6)
        };
        self.delta * self.delta / 8.0 * g2 * rsq.sqrt()
    }

    /// Bound on |E_table − E| (zJ per V²) for a pair at r² (as [`PairTable::force_bound`]).
    pub fn energy_bound(&self, rsq: f64) -> f64 {
        let s = self.bin_start(rsq).max(self.innersq);
        let e2 = if s < self.law.r_core * self.law.r_core {
            // E = E_c + F'(√s − r_core)
            0.25 * self.law.de_dr(self.law.r_core).abs() * s.powf(-1.5)
        } else {
            let (c12, c6) = self.law.coefficients();
            42.0 * c12 * s.powi(-8) + 12.0 * c6 * s.powi(-5)
        };
        self.delta * self.delta / 8.0 * e2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_is_a_point_and_inner_below_the_closest_pair() {
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let t = PairTable::new(law, 0.07, 10_001);
        assert!(t.inner < 0.035 && t.inner > 0.0);
        let m = ((1.0 - t.innersq) / t.delta).round() as usize;
        assert!((t.rsq(m) - 1.0).abs() < 1e-12, "{}", t.rsq(m));
        assert!((t.rsq(t.n - 1) - 9.0).abs() < 1e-12);
    }

    /// Linear interpolation between the table's points stays within the bounds.
    #[test]
    fn interpolation_stays_within_the_bounds() {
        let law = LjLaw::new(1.0, 1.0, 1.1, 10.0, 3.0, 1.0, true);
        let t = PairTable::new(law, 0.05, 2_001);
        let at = |i: usize| {
            let r = t.rsq(i).sqrt();
            (-law.de_dr(r) / r, law.energy(r))
        };
        let mut worst = 0.0f64;
        for k in 0..20_000 {
            let rsq = t.innersq + (t.rsq(t.n - 1) - t.innersq) * (k as f64 + 0.37) / 20_000.0;
            let i = ((rsq - t.innersq) / t.delta) as usize;
            let frac = (rsq - t.rsq(i)) / t.delta;
            let (f0, e0) = at(i);
            let (f1, e1) = at(i + 1);
            let r = rsq.sqrt();
            let df = ((f0 + frac * (f1 - f0)) - (-law.de_dr(r) / r)).abs() * r;
            let de = ((e0 + frac * (e1 - e0)) - law.energy(r)).abs();
            assert!(
                df <= t.force_bound(rsq) * (1.0 + 1e-9) + 1e-12,
                "force at r = {r}"
            );
            assert!(
                de <= t.energy_bound(rsq) * (1.0 + 1e-9) + 1e-12,
                "energy at r = {r}"
            );
            worst = worst.max(df / t.force_bound(rsq).max(1e-300));
        }
        // The bound is not loose by orders of magnitude.
        assert!(worst > 0.05, "{worst}");
    }
}
