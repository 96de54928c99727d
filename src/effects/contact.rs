//! Contact repulsion in compression (`[effects.contact]`): below the contact strain s_k
//! (default −0.10) a bond gains a stiffer branch, `f = k κ (s − s_k) ℓ`, on top of its elastic
//! force. It keeps acting after the bond has broken (contact is not subject to breakage), so
//! broken fibres still do not pass through each other along their former bonds. The bond
//! kernel applies it (a compile-time variant); this module owns the section and the law. In a
//! LAMMPS export the bonds become `bond_style table` (`interchange::bonds`).

use crate::error::{Checker, Result};
use serde::{Deserialize, Serialize};

/// `[effects.contact]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Bond strain below which the contact branch acts (negative).
    #[serde(default = "d_contact_strain")]
    pub strain: f64,
    /// Extra stiffness of the contact branch, as a multiple of the bond stiffness.
    #[serde(default = "d_contact_stiffness")]
    pub stiffness: f64,
}

fn d_contact_strain() -> f64 {
    -0.10
}
fn d_contact_stiffness() -> f64 {
    10.0
}

impl Default for Contact {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl super::EffectSection for Contact {
    fn validate(&self, c: &Checker, all: &super::Sections) -> Result<()> {
        all.require_bonds(c, "contact")?;
        c.within("effects.contact.strain", self.strain, -0.99, 0.0)?;
        c.non_negative("effects.contact.stiffness", self.stiffness)
    }
}

#[derive(Debug, Clone, Copy)]
pub struct ContactLaw {
    /// Contact strain s_k (< 0).
    pub strain: f64,
    /// Extra stiffness κ as a multiple of the bond stiffness.
    pub stiffness: f64,
}

impl From<&Contact> for ContactLaw {
    fn from(c: &Contact) -> Self {
        ContactLaw {
            strain: c.strain,
            stiffness: c.stiffness,
        }
    }
}

impl ContactLaw {
    /// Energy of the contact branch per unit spring constant, at stretch dr = r − r0 of a
    /// bond of effective length ℓ.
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
