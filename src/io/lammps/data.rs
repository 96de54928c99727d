//! LAMMPS data files (`atom_style molecular`) written by the exporter; the reader is
//! `network::lammps_data`.
//!
//! Numbers are written in Rust's shortest round-trip form (`{:?}`), which LAMMPS parses
//! with `strtod` back to the same doubles: positions, masses, velocities and bond
//! coefficients cross the interchange bit for bit.

use crate::effects::interchange::DataSections;
use nalgebra::Vector3;
use std::fmt::Write as _;

/// What a data file holds, ready to write.
pub struct DataFile<'a> {
    pub title: String,
    pub positions: &'a [Vector3<f64>],
    pub velocities: &'a [Vector3<f64>],
    /// Molecule id of each atom (fibre + 1).
    pub molecule: Vec<u32>,
    /// Atom type of each atom (1-based) and the mass of each type.
    pub atom_type: Vec<u32>,
    pub masses: Vec<f64>,
    /// What each effect adds (bonds, angles: counts, coefficients, topology).
    pub sections: Vec<DataSections>,
    /// Box corners (nm).
    pub lo: Vector3<f64>,
    pub hi: Vector3<f64>,
}

impl DataFile<'_> {
    /// The file's text.
    pub fn to_text(&self) -> String {
        let n = self.positions.len();
        let mut s = String::with_capacity(64 * n);
        // The title line must stay one line.
        let _ = writeln!(s, "{}", self.title.replace('\n', " "));
        s.push('\n');
        let _ = writeln!(s, "{n} atoms");
        let _ = writeln!(s, "{} atom types", self.masses.len().max(1));
        for c in self.sections.iter().flat_map(|d| &d.counts) {
            let _ = writeln!(s, "{c}");
        }
        s.push('\n');
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(s, "{:?} {:?} {name}lo {name}hi", self.lo[k], self.hi[k]);
        }
        s.push_str("\nMasses\n\n");
        for (t, m) in self.masses.iter().enumerate() {
            let _ = writeln!(s, "{} {m:?}", t + 1);
        }
        for (title, body) in self.sections.iter().flat_map(|d| &d.coeffs) {
            let _ = write!(s, "\n{title}\n\n{body}");
        }
        s.push_str("\nAtoms # molecular\n\n");
        for (i, p) in self.positions.iter().enumerate() {
            let _ = writeln!(
                s,
                "{} {} {} {:?} {:?} {:?}",
                i + 1,
                self.molecule[i],
                self.atom_type[i],
                p.x,
                p.y,
                p.z
            );
        }
        s.push_str("\nVelocities\n\n");
        for (i, v) in self.velocities.iter().enumerate() {
            let _ = writeln!(s, "{} {:?} {:?} {:?}", i + 1, v.x, v.y, v.z);
        }
        for (title, body) in self.sections.iter().flat_map(|d| &d.topology) {
            let _ = write!(s, "\n{title}\n\n{body}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::lammps_data::parse;
    use std::path::Path;

    #[test]
    fn writer_round_trips_bits() {
        let x = vec![
            Vector3::new(0.1, -1.0 / 3.0, 2.0f64.sqrt()),
            Vector3::new(1e-17, 123456.789, -0.0),
        ];
        let v = vec![Vector3::new(-1.0, 0.0, 1e-300); 2];
        let f = DataFile {
            title: "t".into(),
            positions: &x,
            velocities: &v,
            molecule: vec![1, 1],
            atom_type: vec![1, 1],
            masses: vec![1.1 * 1.2],
            sections: vec![DataSections {
                counts: vec!["1 bonds".into(), "1 bond types".into()],
                coeffs: vec![(
                    "Bond Coeffs # harmonic".into(),
                    format!("1 {:?} 0.3\n", 1.0 / 7.0),
                )],
                topology: vec![("Bonds".into(), "1 1 1 2\n".into())],
            }],
            lo: Vector3::new(-1.0, -1.0, -1.0),
            hi: Vector3::new(2.0, 2e5, 2.0),
        };
        let d = parse(&f.to_text(), Path::new("t")).unwrap();
        assert_eq!(d.atoms[0].x, x[0]);
        assert_eq!(d.atoms[1].x, x[1]);
        assert_eq!(d.harmonic()[&1].k, 1.0 / 7.0);
    }
}
