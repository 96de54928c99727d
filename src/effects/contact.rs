//! Contact repulsion in compression: below the contact strain s_k (default −0.10) a bond gains
//! a stiffer branch, `f = k κ (s − s_k) ℓ`, on top of its elastic force. It keeps acting after
//! the bond has broken (contact is not subject to breakage), so broken fibres still do not
//! pass through each other along their former bonds.

#[derive(Debug, Clone, Copy)]
pub struct ContactLaw {
    /// Contact strain s_k (< 0).
    pub strain: f64,
    /// Extra stiffness κ as a multiple of the bond stiffness.
    pub stiffness: f64,
}

impl ContactLaw {
    /// Extra stretch-direction force factor: force = k · extra(dr, ℓ), with dr = r − r0 and
    /// ℓ the effective bond length; zero above the contact strain.
    #[inline(always)]
    pub fn extra(&self, dr: f64, l_eff: f64) -> f64 {
        let onset = self.strain * l_eff;
        if dr < onset {
            self.stiffness * (dr - onset)
        } else {
            0.0
        }
    }

    /// Energy of the contact branch per unit spring constant.
    #[inline(always)]
    pub fn energy(&self, dr: f64, l_eff: f64) -> f64 {
        let onset = self.strain * l_eff;
        if dr < onset {
            0.5 * self.stiffness * (dr - onset) * (dr - onset)
        } else {
            0.0
        }
    }
}
