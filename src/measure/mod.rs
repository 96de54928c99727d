//! What a run records: forces across the cut planes x = 0 and y = 0 (bond and vdW parts),
//! energies, broken bonds, strain, and the work of paper Eq. 8 by the trapezoidal rule.
//!
//! Cut-plane force: the total force that the material on the positive side of the plane
//! (by reference position) exerts on the material on the negative side, summed over every
//! bond and vdW pair crossing it. Positive x-component across x = 0 means tension.

use nalgebra::Vector3;

/// Cut-plane forces split by effect, for planes x = 0 (index 0) and y = 0 (index 1).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CutForces {
    pub bond: [Vector3<f64>; 2],
    pub vdw: [Vector3<f64>; 2],
}

impl CutForces {
    pub fn total(&self, plane: usize) -> Vector3<f64> {
        self.bond[plane] + self.vdw[plane]
    }
    /// Normal components: F_x across x = 0 and F_y across y = 0.
    pub fn normal(&self) -> [f64; 2] {
        [self.total(0).x, self.total(1).y]
    }
}

/// One row of `history.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[allow(non_snake_case)] // unit suffixes name the columns: force_x_pN, work_zJ
pub struct HistoryRow {
    pub step: u64,
    pub time_ns: f64,
    pub strain: f64,
    pub force_x_pN: f64,
    pub force_y_pN: f64,
    pub force_x_bond_pN: f64,
    pub force_x_vdw_pN: f64,
    pub force_y_bond_pN: f64,
    pub force_y_vdw_pN: f64,
    pub work_zJ: f64,
    pub grip_work_zJ: f64,
    pub kinetic_zJ: f64,
    pub elastic_zJ: f64,
    pub vdw_zJ: f64,
    pub released_zJ: f64,
    pub energy_residual_zJ: f64,
    pub broken_bonds: usize,
    pub broken_crosslinks: usize,
    pub vdw_pairs: usize,
    pub neighbour_rebuilds: u64,
}

impl HistoryRow {
    pub const HEADER: &'static str = "step,time_ns,strain,force_x_pN,force_y_pN,force_x_bond_pN,force_x_vdw_pN,force_y_bond_pN,force_y_vdw_pN,work_zJ,grip_work_zJ,kinetic_zJ,elastic_zJ,vdw_zJ,released_zJ,energy_residual_zJ,broken_bonds,broken_crosslinks,vdw_pairs,neighbour_rebuilds";

    /// The row as CSV; floats in shortest round-trip form so the file is exact.
    pub fn csv(&self) -> String {
        format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{},{},{}",
            self.step,
            self.time_ns,
            self.strain,
            self.force_x_pN,
            self.force_y_pN,
            self.force_x_bond_pN,
            self.force_x_vdw_pN,
            self.force_y_bond_pN,
            self.force_y_vdw_pN,
            self.work_zJ,
            self.grip_work_zJ,
            self.kinetic_zJ,
            self.elastic_zJ,
            self.vdw_zJ,
            self.released_zJ,
            self.energy_residual_zJ,
            self.broken_bonds,
            self.broken_crosslinks,
            self.vdw_pairs,
            self.neighbour_rebuilds
        )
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
    fn header_matches_row() {
        let n = HistoryRow::HEADER.split(',').count();
        assert_eq!(HistoryRow::default().csv().split(',').count(), n);
    }
}
