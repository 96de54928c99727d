//! Bending stiffness (`[effects.bending]`).

use super::{EffectSection, Sections};
use crate::error::{Checker, Result};
use serde::{Deserialize, Serialize};

/// `[effects.bending]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bending {}

impl EffectSection for Bending {
    fn validate(&self, c: &Checker, all: &Sections) -> Result<()> {
        all.require_bonds(c, "bending")
    }
}
