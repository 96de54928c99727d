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
