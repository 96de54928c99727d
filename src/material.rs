//! The fibre material (`[material]`): Young's modulus, diameter, density, horizon, and how the
//! peridynamic micromodulus is calibrated. Every effect that needs a material property reads
//! it from here.

use crate::error::{Checker, Result};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Micromodulus {
    /// c chosen so a straight fibre under uniform strain carries exactly E·A·ε.
    Calibrated,
    /// The 1-D continuum value c = 2E/(A h²).
    Continuum,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Influence {
    /// g = 1.
    Constant,
    /// g = 1 − |ξ|/h.
    Conical,
}

impl Influence {
    /// g(|ξ|) for a bond of reference length `r0` under horizon `h`.
    pub fn at(self, r0: f64, horizon: f64) -> f64 {
        match self {
            Influence::Constant => 1.0,
            Influence::Conical => (1.0 - r0 / horizon).max(0.0),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E (MPa).
    #[serde(default = "d_youngs")]
    pub youngs_modulus: f64,
    /// Fibre diameter d (nm); cross-section A = π d²/4.
    #[serde(default = "d_diameter")]
    pub diameter: f64,
    /// Density ρ (ag/nm³).
    #[serde(default = "d_density")]
    pub density: f64,
    /// Peridynamic horizon h (nm).
    #[serde(default = "d_horizon")]
    pub horizon: f64,
    #[serde(default = "d_micromodulus")]
    pub micromodulus: Micromodulus,
    #[serde(default = "d_influence")]
    pub influence: Influence,
    /// Bonds shorter than this (nm) act as if this long, for stiffness and critical stretch.
    #[serde(default = "d_bond_floor")]
    pub bond_length_floor: f64,
}

impl Default for Material {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl Material {
    /// Fibre cross-section A = π d²/4 (nm²).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.diameter * self.diameter / 4.0
    }

    /// Second moment of area I = π d⁴/64 (nm⁴).
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * self.diameter.powi(4) / 64.0
    }

    pub fn validate(&self, c: &Checker) -> Result<()> {
        c.positive("material.youngs_modulus", self.youngs_modulus)?;
        c.positive("material.diameter", self.diameter)?;
        c.positive("material.density", self.density)?;
        c.positive("material.horizon", self.horizon)?;
        c.non_negative("material.bond_length_floor", self.bond_length_floor)
    }

    /// The plausibility guard of E, the diameter and the horizon (see [`Plausible`]).
    pub fn check_plausible(&self, c: &Checker) -> Result<()> {
        MODULUS.check(c, "material.youngs_modulus", self.youngs_modulus)?;
        DIAMETER.check(c, "material.diameter", self.diameter)?;
        LENGTH.check(c, "material.horizon", self.horizon)
    }
}

/// The range a quantity has for any nanofibre, and the unit slips that would take a value
/// outside it: a guard against numbers written in the wrong unit (`youngs_modulus = 1.5e9`,
/// Pa for MPa, gave 5.5 million steps; `diameter = 1.2e-9`, metres for nm). A scene that
/// means such a value sets `allow_implausible = true`. The density has no guard: its default
/// (1.1 ag/nm³, SPEC) is itself 1000× a polymer's 1.1 g/cm³ = 1.1e-3 ag/nm³.
#[derive(Debug, Clone, Copy)]
pub struct Plausible {
    pub unit: &'static str,
    pub lo: f64,
    pub hi: f64,
    /// The value the slips are judged against (the default).
    pub typical: f64,
    /// (unit a user may have meant, factor from it to `unit`).
    pub slips: &'static [(&'static str, f64)],
}

/// E: a gel fibre's 1 kPa to 10 TPa (carbon nanotubes: 1 TPa).
pub const MODULUS: Plausible = Plausible {
    unit: "MPa",
    lo: 1e-3,
    hi: 1e7,
    typical: 1500.0,
    slips: &[("Pa", 1e-6), ("GPa", 1e3)],
};

/// A fibre diameter: 0.1 nm (one atom) to 100 µm.
pub const DIAMETER: Plausible = Plausible {
    unit: "nm",
    lo: 0.1,
    hi: 1e5,
    typical: 1.2,
    slips: &[("m", 1e9), ("mm", 1e6), ("µm", 1e3), ("Å", 0.1)],
};

/// A node spacing or a horizon: 0.01 nm to 100 µm.
pub const LENGTH: Plausible = Plausible {
    unit: "nm",
    lo: 1e-2,
    hi: 1e5,
    typical: 1.0,
    slips: &[("m", 1e9), ("mm", 1e6), ("µm", 1e3), ("Å", 0.1)],
};

impl Plausible {
    /// Refuses `v` outside the range, naming the likely slip: the one whose value in the
    /// scene's unit is nearest the typical one (on a log scale) and inside the range.
    pub fn check(&self, c: &Checker, field: &str, v: f64) -> Result<()> {
        if !v.is_finite() || (self.lo..=self.hi).contains(&v) {
            return Ok(());
        }
        let slip = self
            .slips
            .iter()
            .map(|&(name, f)| (name, v * f))
            .filter(|(_, w)| (self.lo..=self.hi).contains(w))
            .min_by(|a, b| {
                let d = |w: f64| (w / self.typical).ln().abs();
                d(a.1).total_cmp(&d(b.1))
            });
        let unit = self.unit;
        let why = match slip {
            Some((name, w)) => format!(
                "; {} looks like {name} ({} {name} = {} {unit}): the unit is {unit}",
                num(v),
                num(v),
                num(w)
            ),
            None => String::new(),
        };
        Err(c.fail(
            field,
            num(v),
            &format!(
                "in [{}, {}] {unit}, the range of any fibre{why}; to use it on purpose, set \
                 `allow_implausible = true` at the top of the scene",
                num(self.lo),
                num(self.hi)
            ),
        ))
    }
}

/// A number as a person writes it: 1500, 0.25, 1.5e9, 1.2e-9.
fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn d_youngs() -> f64 {
    1500.0
}
fn d_diameter() -> f64 {
    1.2
}
fn d_density() -> f64 {
    1.1
}
fn d_horizon() -> f64 {
    3.0
}
fn d_micromodulus() -> Micromodulus {
    Micromodulus::Calibrated
}
fn d_influence() -> Influence {
    Influence::Constant
}
fn d_bond_floor() -> f64 {
    0.5
}
