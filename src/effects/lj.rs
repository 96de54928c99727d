//! The LJ 12-6 law of paper Eq. 6 per unit volume squared, `w(r) = α(a/r)¹² − β(a/r)⁶`,
//! scaled by `strength`, with an optional capped core and energy shift.
//!
//! Capped core: below `r_core` the force is held at its value at `r_core` (the energy continues
//! linearly), so interpenetrating nodes repel with a bounded force instead of the raw 12-power
//! term. Pair energy is `w(r) V_p V_q`.

/// Exact values of the law:
/// ```
/// use perinet::effects::lj::LjLaw;
/// let lj = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 0.0, false);
/// let r0 = 2f64.powf(1.0 / 6.0) * 1.1;
/// assert!(lj.de_dr(r0).abs() < 1e-12);
/// // most attractive at (26/7)^(1/6) a: the force derivative vanishes there
/// let rm = (26.0f64 / 7.0).powf(1.0 / 6.0) * 1.1;
/// let h = 1e-5;
/// assert!((lj.de_dr(rm + h) - lj.de_dr(rm - h)).abs() < 1e-9);
/// assert!((lj.energy(r0) + 0.25).abs() < 1e-12); // −β²/(4α)
/// ```
#[derive(Debug, Clone, Copy)]
pub struct LjLaw {
    /// α a¹² · strength
    c12: f64,
    /// β a⁶ · strength
    c6: f64,
    pub cutoff: f64,
    pub r_core: f64,
    /// Energy subtracted so that w(cutoff) = 0 when shifting.
    shift: f64,
    core_de: f64,
    core_e: f64,
    /// r² beyond which the pair stiffness d²w/dr² is negative (see [`Self::stiff_reach2`]).
    stiff2: f64,
}

impl LjLaw {
    pub fn new(
        alpha: f64,
        beta: f64,
        a: f64,
        strength: f64,
        cutoff: f64,
        r_core: f64,
        shift: bool,
    ) -> Self {
        let mut law = LjLaw {
            c12: alpha * a.powi(12) * strength,
            c6: beta * a.powi(6) * strength,
            cutoff,
            r_core,
            shift: 0.0,
            core_de: 0.0,
            core_e: 0.0,
            stiff2: f64::INFINITY,
        };
        let (c12, c6) = (law.c12, law.c6);
        if c12 > 0.0 && c6 > 0.0 {
            // The inflection r⁶ = 156 c12 / (42 c6), widened by 1e-9 in r²: there the
            // curvature's bracket is −1e-7 of its terms, far beyond their rounding.
            law.stiff2 = (156.0 * c12 / (42.0 * c6)).cbrt() * (1.0 + 1e-9);
        }
        if shift {
            law.shift = law.raw_energy(cutoff);
        }
        if r_core > 0.0 {
            law.core_de = law.raw_de_dr(r_core);
            law.core_e = law.raw_energy(r_core) - law.shift;
        }
        law
    }

    fn raw_energy(&self, r: f64) -> f64 {
        let ir6 = 1.0 / (r * r * r).powi(2);
        (self.c12 * ir6 - self.c6) * ir6
    }

    fn raw_de_dr(&self, r: f64) -> f64 {
        let ir = 1.0 / r;
        let ir6 = ir.powi(6);
        (-12.0 * self.c12 * ir6 + 6.0 * self.c6) * ir6 * ir
    }

    /// dw/dr per unit volume squared (zJ/nm⁷ per nm⁶…: pN per V²); zero beyond the cut-off.
    #[inline(always)]
    pub fn de_dr(&self, r: f64) -> f64 {
        if r > self.cutoff {
            0.0
        } else if r < self.r_core {
            self.core_de
        } else {
            self.raw_de_dr(r)
        }
    }

    /// dw/dr from r² (saves a division in the kernel when the core is inactive).
    #[inline(always)]
    pub fn de_dr_over_r(&self, r2: f64) -> f64 {
        if r2 > self.cutoff * self.cutoff {
            return 0.0;
        }
        if r2 < self.r_core * self.r_core {
            return self.core_de / r2.sqrt();
        }
        self.lj_de_dr_over_r(r2)
    }

    /// The LJ part of [`Self::de_dr_over_r`] (no cut-off, no core): with no branch, for the
    /// kernel's blocks of pairs that the compiler vectorises.
    #[inline(always)]
    pub fn lj_de_dr_over_r(&self, r2: f64) -> f64 {
        let ir2 = 1.0 / r2;
        let ir6 = ir2 * ir2 * ir2;
        (-12.0 * self.c12 * ir6 + 6.0 * self.c6) * ir6 * ir2
    }

    /// [`Self::de_dr_over_r`] for a block of r² at once: the LJ part for every lane in one
    /// loop without branches (which the compiler vectorises), the lanes beyond the cut-off
    /// 0, each lane the bits `de_dr_over_r` gives it. None when a lane lies in the capped
    /// core or is 0 (coincident nodes): the caller then goes pair by pair.
    #[inline(always)]
    pub fn de_dr_over_r_block<const N: usize>(&self, r2: &[f64; N]) -> Option<[f64; N]> {
        let (cut2, core2) = self.reach2();
        if r2.iter().any(|&r| r < core2 || r == 0.0) {
            return None;
        }
        let mut g = [0.0; N];
        for k in 0..N {
            let v = self.lj_de_dr_over_r(r2[k]);
            g[k] = if r2[k] > cut2 { 0.0 } else { v };
        }
        Some(g)
    }

    /// Squared cut-off and squared core radius (nm²).
    #[inline(always)]
    pub fn reach2(&self) -> (f64, f64) {
        (self.cutoff * self.cutoff, self.r_core * self.r_core)
    }

    /// w(r) per unit volume squared (zJ per nm⁶ of V²); zero beyond the cut-off.
    pub fn energy(&self, r: f64) -> f64 {
        if r > self.cutoff {
            0.0
        } else if r < self.r_core {
            self.core_e + self.core_de * (r - self.r_core)
        } else {
            self.raw_energy(r) - self.shift
        }
    }

    /// d²w/dr², the pair stiffness per V² (zero in the capped core).
    pub fn curvature(&self, r: f64) -> f64 {
        if r > self.cutoff || r < self.r_core {
            0.0
        } else {
            let ir = 1.0 / r;
            let ir6 = ir.powi(6);
            (156.0 * self.c12 * ir6 - 42.0 * self.c6) * ir6 * ir * ir
        }
    }

    /// r² beyond which [`Self::curvature`] is negative (past the law's inflection, with a
    /// margin) at every r: a sum of the curvature's positive part may pass those pairs over
    /// before the square root, to the same bits. Infinite when the law has no inflection.
    #[inline]
    pub fn stiff_reach2(&self) -> f64 {
        self.stiff2
    }

    /// Largest pair stiffness per V² on [r_core, cutoff] (at r_core, or at the LJ minimum of
    /// curvature when the core is off, the raw law has no bound and we report it at 0.8 a).
    pub fn max_curvature(&self) -> f64 {
        let r = if self.r_core > 0.0 {
            self.r_core
        } else {
            0.8 * (self.c12 / self.c6).powf(1.0 / 6.0)
        };
        self.curvature(r).max(0.0)
    }

    /// The coefficients (c12, c6) of `w = c12 r⁻¹² − c6 r⁻⁶` (α a¹² and β a⁶ times strength).
    pub fn coefficients(&self) -> (f64, f64) {
        (self.c12, self.c6)
    }

    /// Zero-force distance 2^{1/6} (α/β)^{1/6} a.
    pub fn zero_force_distance(&self) -> f64 {
        (2.0 * self.c12 / self.c6).powf(1.0 / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(law: &LjLaw, r: f64) {
        let h = 1e-6 * r;
        let fd = (law.energy(r + h) - law.energy(r - h)) / (2.0 * h);
        let an = law.de_dr(r);
        assert!(
            (fd - an).abs() <= 1e-6 * an.abs().max(1e-3),
            "r={r}: fd {fd} vs {an}"
        );
        let r2 = r * r;
        assert!((law.de_dr_over_r(r2) * r - an).abs() <= 1e-12 * (an.abs() + 1.0));
    }

    #[test]
    fn force_is_minus_energy_gradient() {
        for core in [0.0, 1.0] {
            let law = LjLaw::new(1.0, 1.0, 1.1, 3.0, 3.0, core, true);
            for r in [0.5, 0.9, 1.05, 1.2, 1.2347, 1.3689, 1.6, 2.2, 2.9] {
                fd_check(&law, r);
            }
        }
    }

    #[test]
    fn zero_and_most_attractive_distances() {
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 0.0, false);
        let r0 = 2f64.powf(1.0 / 6.0) * 1.1;
        assert!((r0 - 1.2347).abs() < 1e-4);
        assert!(law.de_dr(r0).abs() < 1e-13);
        assert!(law.de_dr(r0 * 0.99) < 0.0 && law.de_dr(r0 * 1.01) > 0.0);
        let rm = (26.0f64 / 7.0).powf(1.0 / 6.0) * 1.1;
        assert!((rm - 1.3689).abs() < 1e-4);
        // attraction is largest at rm: de_dr peaks there
        for r in [rm * 0.98, rm * 1.02] {
            assert!(law.de_dr(r) < law.de_dr(rm));
        }
        assert!(law.curvature(rm).abs() < 1e-12);
        assert!((law.zero_force_distance() - r0).abs() < 1e-14);
    }

    #[test]
    fn capped_core_is_bounded_and_continuous() {
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false);
        let f_core = law.de_dr(1.0);
        assert_eq!(law.de_dr(0.07), f_core);
        assert!(f_core < 0.0);
        let e_in = law.energy(1.0 - 1e-12);
        let e_out = law.energy(1.0 + 1e-12);
        assert!((e_in - e_out).abs() < 1e-9);
        assert!(law.energy(0.0).is_finite());
    }

    #[test]
    fn shift_makes_energy_zero_at_cutoff() {
        let law = LjLaw::new(1.0, 1.0, 1.1, 1.0, 2.5, 0.0, true);
        assert!(law.energy(2.5).abs() < 1e-15);
        assert_eq!(law.energy(2.5 + 1e-9), 0.0);
    }

    /// Every r whose curvature is positive lies inside stiff_reach2, for strong and weak laws
    /// with and without a core; just past the inflection the curvature is negative, and a law
    /// without attraction has no inflection.
    #[test]
    fn curvature_is_negative_past_the_stiff_reach() {
        for (alpha, beta, a, strength, core) in [
            (1.0, 1.0, 1.1, 1.0, 0.0),
            (1.0, 1.0, 1.1, 1.0, 1.0),
            (3.7, 0.2, 0.9, 1e3, 0.5),
            (0.01, 5.0, 1.4, 1e-4, 0.0),
        ] {
            let law = LjLaw::new(alpha, beta, a, strength, 50.0, core, false);
            let reach2 = law.stiff_reach2();
            assert!(reach2.is_finite());
            let mut kept = 0;
            for k in 1..200_000 {
                let r = 0.05 * a + k as f64 * 1e-4 * a;
                if law.curvature(r) > 0.0 {
                    assert!(r * r <= reach2, "r = {r}: positive curvature past {reach2}");
                    kept += 1;
                }
            }
            assert!(kept > 0);
            let r_infl = reach2.sqrt();
            assert!(law.curvature(r_infl * (1.0 + 1e-8)) < 0.0);
            assert!(law.curvature(r_infl * (1.0 - 1e-6)) > 0.0 || r_infl * (1.0 - 1e-6) < core);
        }
        let repulsive = LjLaw::new(1.0, 0.0, 1.1, 1.0, 3.0, 0.0, false);
        assert_eq!(repulsive.stiff_reach2(), f64::INFINITY);
    }
}
