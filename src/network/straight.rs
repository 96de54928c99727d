//! Straight fibres between given end points (`[network.straight]`): the S1 pairs and tests.

use super::Network;
use crate::error::{Checker, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Straight {
    /// Node spacing Δ (nm).
    pub spacing: f64,
    pub fibres: Vec<StraightFibre>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StraightFibre {
    pub start: [f64; 3],
    pub end: [f64; 3],
    /// Shift of all nodes along the fibre axis (nm), e.g. Δ/2 for the S1 "shifted" case.
    #[serde(default)]
    pub shift: f64,
}

/// Straight fibres between end points, nodes `spacing` apart starting `shift` from `start`.
pub fn build(st: &Straight) -> Network {
    let fibres = st
        .fibres
        .iter()
        .map(|f| {
            let a = Vector3::from(f.start);
            let b = Vector3::from(f.end);
            let len = (b - a).norm();
            let e = (b - a) / len;
            let shift = f.shift.rem_euclid(st.spacing);
            let n = ((len - shift) / st.spacing + 1e-9).floor() as usize + 1;
            (0..n)
                .map(|k| a + e * (shift + k as f64 * st.spacing))
                .collect()
        })
        .collect();
    Network::from_fibres(fibres, st.spacing, None)
}

impl Straight {
    /// Range checks of `[network.straight]`.
    pub fn validate(&self, c: &Checker) -> Result<()> {
        c.positive("network.straight.spacing", self.spacing)?;
        if self.fibres.is_empty() {
            return Err(c.fail("network.straight.fibres", "[]", "at least one fibre"));
        }
        for (i, f) in self.fibres.iter().enumerate() {
            let field = format!("network.straight.fibres[{i}]");
            c.finite3(&format!("{field}.start"), f.start)?;
            c.finite3(&format!("{field}.end"), f.end)?;
            if !f.shift.is_finite() {
                return Err(c.fail(&format!("{field}.shift"), f.shift, "a finite number"));
            }
            let len: f64 = (0..3).map(|k| (f.end[k] - f.start[k]).powi(2)).sum::<f64>();
            if len.sqrt() < self.spacing {
                return Err(c.fail(
                    &format!("{field}.end"),
                    format!("{:?}", f.end),
                    "at least one spacing away from `start`",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_fibre_with_shift() {
        let st = Straight {
            spacing: 1.0,
            fibres: vec![StraightFibre {
                start: [0.0, 0.0, 0.0],
                end: [10.0, 0.0, 0.0],
                shift: 0.5,
            }],
        };
        let net = build(&st);
        assert_eq!(net.nodes(), 10);
        assert!((net.x0[0].x - 0.5).abs() < 1e-15 && (net.x0[9].x - 9.5).abs() < 1e-15);
    }
}
