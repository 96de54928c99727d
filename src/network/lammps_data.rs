//! LAMMPS data files read as networks (`[network.lammps]`); the writer is `io::lammps::data`.
//!
//! Atoms with molecule ids become fibres. Fibres are ordered by molecule id and the
//! nodes of a fibre by atom id, so **the atoms of one fibre must be numbered in order along
//! it** (as the exporter numbers them). The box gives the specimen faces (grips are measured
//! from them). Bonds are checked (both atoms must exist) and give the default node spacing;
//! perinet then builds its own peridynamic bonds by the scene's horizon and crosslink rules.

use super::Network;
use crate::error::{Checker, Error, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LammpsData {
    /// Path of the data file, relative to the scene file.
    pub path: String,
    /// Nominal node spacing for node volumes (nm); defaults to the mean fibre bond length.
    #[serde(default)]
    pub spacing: Option<f64>,
}

impl LammpsData {
    pub fn validate(&self, c: &Checker) -> Result<()> {
        if let Some(sp) = self.spacing {
            c.positive("network.lammps.spacing", sp)?;
        }
        Ok(())
    }
}

/// Reads a LAMMPS data file as a network.
pub fn read_network(path: &Path, spacing: Option<f64>) -> Result<Network> {
    let d = read(path)?;
    to_network(&d, path, spacing)
}

/// One bond type of the table: harmonic `E = K (r − r0)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondType {
    pub k: f64,
    pub r0: f64,
}

/// A data file read back: atoms, molecule ids, bonds and the box.
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedData {
    /// (atom id, molecule id, type, position), in file order.
    pub atoms: Vec<(u64, u64, u64, Vector3<f64>)>,
    /// (bond id, type, atom id 1, atom id 2), in file order.
    pub bonds: Vec<(u64, u64, u64, u64)>,
    /// Harmonic coefficients by bond type, when the file has a `Bond Coeffs` section.
    pub bond_coeffs: HashMap<u64, BondType>,
    pub lo: Vector3<f64>,
    pub hi: Vector3<f64>,
}

/// Sections whose lines this reader skips (known LAMMPS data-file sections).
const SKIPPED: &[&str] = &[
    "Masses",
    "Velocities",
    "Pair Coeffs",
    "PairIJ Coeffs",
    "Angle Coeffs",
    "Dihedral Coeffs",
    "Improper Coeffs",
    "BondBond Coeffs",
    "BondAngle Coeffs",
    "MiddleBondTorsion Coeffs",
    "EndBondTorsion Coeffs",
    "AngleTorsion Coeffs",
    "AngleAngleTorsion Coeffs",
    "BondBond13 Coeffs",
    "AngleAngle Coeffs",
    "Angles",
    "Dihedrals",
    "Impropers",
    "Ellipsoids",
    "Lines",
    "Triangles",
    "Bodies",
];

/// Reads a LAMMPS data file.
pub fn read(path: &Path) -> Result<ParsedData> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Header,
    Atoms,
    Bonds,
    BondCoeffs,
    Skip,
}

/// Parses a LAMMPS data file's text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<ParsedData> {
    let err = |line: usize, message: String| Error::Line {
        path: path.to_path_buf(),
        line,
        message,
    };
    let num = |line: usize, what: &str, tok: &str| -> Result<f64> {
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(err(
                line,
                format!("{what} = `{tok}` is not a finite number"),
            )),
        }
    };
    let int = |line: usize, what: &str, tok: &str| -> Result<u64> {
        tok.parse::<u64>().map_err(|_| {
            err(
                line,
                format!("{what} = `{tok}` is not a non-negative integer"),
            )
        })
    };

    let mut n_atoms: Option<(u64, usize)> = None;
    let mut n_bonds: Option<(u64, usize)> = None;
    let mut lo = [None; 3];
    let mut hi = [None; 3];
    let mut atoms = Vec::new();
    let mut bonds = Vec::new();
    let mut coeffs = HashMap::new();
    let mut section = Section::Header;
    let mut atom_cols: Option<usize> = None;
    let mut atom_style = String::from("molecular");
    let mut seen_atoms = false;

    // Line 1 is the title and always skipped.
    for (n, raw) in text.lines().enumerate().skip(1) {
        let ln = n + 1;
        let (body, comment) = match raw.find('#') {
            Some(k) => (&raw[..k], raw[k + 1..].trim()),
            None => (raw, ""),
        };
        let body = body.trim();
        if body.is_empty() {
            continue;
        }
        let toks: Vec<&str> = body.split_whitespace().collect();
        let first_is_number = toks[0].parse::<f64>().is_ok();
        if !first_is_number {
            // A section keyword.
            section = match body {
                "Atoms" => {
                    if seen_atoms {
                        return Err(err(ln, "a second `Atoms` section".into()));
                    }
                    seen_atoms = true;
                    if !comment.is_empty() {
                        atom_style = comment.split_whitespace().next().unwrap_or("").into();
                    }
                    if !matches!(atom_style.as_str(), "molecular" | "bond" | "full" | "angle") {
                        return Err(err(
                            ln,
                            format!("atom style `{atom_style}` is not supported; expected `molecular`, `bond`, `angle` or `full` (atoms with molecule ids)"),
                        ));
                    }
                    Section::Atoms
                }
                "Bonds" => Section::Bonds,
                "Bond Coeffs" => {
                    if !comment.is_empty() && !comment.starts_with("harmonic") {
                        return Err(err(
                            ln,
                            format!("bond style `{comment}` is not supported; expected `harmonic`"),
                        ));
                    }
                    Section::BondCoeffs
                }
                s if SKIPPED.contains(&s) => Section::Skip,
                _ => {
                    return Err(err(
                        ln,
                        format!("`{body}` is neither a number nor a known section keyword"),
                    ))
                }
            };
            continue;
        }
        match section {
            Section::Header => {
                // `COUNT keyword...` or `LO HI xlo xhi`.
                let kw = if toks.len() == 4 && toks[1].parse::<f64>().is_ok() {
                    toks[2..].join(" ")
                } else {
                    toks[1..].join(" ")
                };
                match kw.as_str() {
                    "atoms" => n_atoms = Some((int(ln, "atoms", toks[0])?, ln)),
                    "bonds" => n_bonds = Some((int(ln, "bonds", toks[0])?, ln)),
                    "xlo xhi" | "ylo yhi" | "zlo zhi" => {
                        if toks.len() != 4 {
                            return Err(err(ln, format!("expected `LO HI {kw}`")));
                        }
                        let k = match kw.as_bytes()[0] {
                            b'x' => 0,
                            b'y' => 1,
                            _ => 2,
                        };
                        let a = num(ln, &kw, toks[0])?;
                        let b = num(ln, &kw, toks[1])?;
                        if b < a {
                            return Err(err(ln, format!("{kw}: hi {b} is below lo {a}")));
                        }
                        lo[k] = Some(a);
                        hi[k] = Some(b);
                    }
                    "xy xz yz" => {
                        return Err(err(
                            ln,
                            "triclinic boxes are not supported (a network needs box faces)".into(),
                        ))
                    }
                    // Counts perinet does not use: atom/bond/angle types, angles, extra...
                    _ => {
                        if toks.len() < 2 {
                            return Err(err(ln, format!("`{body}`: expected `COUNT KEYWORD`")));
                        }
                    }
                }
            }
            Section::Atoms => {
                let cols = toks.len();
                // molecular/bond/angle: id mol type x y z [ix iy iz]; full adds q after type.
                let base = if atom_style == "full" { 7 } else { 6 };
                if cols != base && cols != base + 3 {
                    return Err(err(
                        ln,
                        format!(
                            "{cols} columns; atom style {atom_style} has {base} (id mol type{} x y z) or {} with image flags",
                            if base == 7 { " q" } else { "" },
                            base + 3
                        ),
                    ));
                }
                if *atom_cols.get_or_insert(cols) != cols {
                    return Err(err(
                        ln,
                        format!("{cols} columns where earlier atom lines have {atom_cols:?}"),
                    ));
                }
                if cols == base + 3 && toks[base..].iter().any(|t| *t != "0") {
                    return Err(err(
                        ln,
                        "non-zero image flags: perinet networks are not periodic".into(),
                    ));
                }
                let id = int(ln, "atom id", toks[0])?;
                let mol = int(ln, "molecule id", toks[1])?;
                let ty = int(ln, "atom type", toks[2])?;
                let off = base - 3;
                let p = Vector3::new(
                    num(ln, "x", toks[off])?,
                    num(ln, "y", toks[off + 1])?,
                    num(ln, "z", toks[off + 2])?,
                );
                atoms.push((id, mol, ty, p, ln));
            }
            Section::Bonds => {
                if toks.len() != 4 {
                    return Err(err(
                        ln,
                        format!("{} columns; expected 4 (id type atom1 atom2)", toks.len()),
                    ));
                }
                bonds.push((
                    int(ln, "bond id", toks[0])?,
                    int(ln, "bond type", toks[1])?,
                    int(ln, "atom1", toks[2])?,
                    int(ln, "atom2", toks[3])?,
                    ln,
                ));
            }
            Section::BondCoeffs => {
                if toks.len() != 3 {
                    return Err(err(
                        ln,
                        format!("{} columns; expected 3 (type K r0)", toks.len()),
                    ));
                }
                let t = int(ln, "bond type", toks[0])?;
                let bt = BondType {
                    k: num(ln, "K", toks[1])?,
                    r0: num(ln, "r0", toks[2])?,
                };
                coeffs.insert(t, bt);
            }
            Section::Skip => {}
        }
    }

    let last = text.lines().count().max(1);
    let (lo, hi) = match (lo, hi) {
        ([Some(a), Some(b), Some(c)], [Some(d), Some(e), Some(f)]) => {
            (Vector3::new(a, b, c), Vector3::new(d, e, f))
        }
        _ => {
            return Err(err(
                last,
                "the header lacks one of `xlo xhi`, `ylo yhi`, `zlo zhi`".into(),
            ))
        }
    };
    if !seen_atoms || atoms.is_empty() {
        return Err(err(last, "no `Atoms` section (or it is empty)".into()));
    }
    if let Some((n, ln)) = n_atoms {
        if n != atoms.len() as u64 {
            return Err(err(
                ln,
                format!(
                    "the header says {n} atoms; the Atoms section has {}",
                    atoms.len()
                ),
            ));
        }
    }
    if let Some((n, ln)) = n_bonds {
        if n != bonds.len() as u64 {
            return Err(err(
                ln,
                format!(
                    "the header says {n} bonds; the Bonds section has {}",
                    bonds.len()
                ),
            ));
        }
    }
    let mut ids = HashMap::with_capacity(atoms.len());
    for &(id, _, _, _, ln) in &atoms {
        if let Some(prev) = ids.insert(id, ln) {
            return Err(err(
                ln,
                format!("atom id {id} appears again (first on line {prev})"),
            ));
        }
    }
    for &(id, _, a, b, ln) in &bonds {
        for atom in [a, b] {
            if !ids.contains_key(&atom) {
                return Err(err(
                    ln,
                    format!("bond {id} names atom {atom}, which is not in the Atoms section"),
                ));
            }
        }
        if a == b {
            return Err(err(ln, format!("bond {id} joins atom {a} to itself")));
        }
    }
    Ok(ParsedData {
        atoms: atoms
            .into_iter()
            .map(|(id, m, t, p, _)| (id, m, t, p))
            .collect(),
        bonds: bonds
            .into_iter()
            .map(|(id, t, a, b, _)| (id, t, a, b))
            .collect(),
        bond_coeffs: coeffs,
        lo,
        hi,
    })
}

/// The network of a data file: one fibre per molecule id (in increasing order), its nodes in
/// increasing atom id. `spacing` overrides the node spacing; by default it is the mean length
/// of the bonds that join consecutive nodes of one fibre, else the mean segment length.
pub fn to_network(d: &ParsedData, path: &Path, spacing: Option<f64>) -> Result<Network> {
    let mut order: Vec<usize> = (0..d.atoms.len()).collect();
    order.sort_by_key(|&k| (d.atoms[k].1, d.atoms[k].0));
    let mut fibres: Vec<Vec<Vector3<f64>>> = Vec::new();
    let mut index_of = HashMap::with_capacity(order.len());
    let mut fibre_of = Vec::with_capacity(order.len());
    let mut last_mol = None;
    for (node, &k) in order.iter().enumerate() {
        let (id, mol, _, p) = d.atoms[k];
        if last_mol != Some(mol) {
            fibres.push(Vec::new());
            last_mol = Some(mol);
        }
        fibres.last_mut().expect("pushed").push(p);
        index_of.insert(id, node);
        fibre_of.push(fibres.len() - 1);
    }
    let mut net = Network::from_fibres(fibres, 1.0, Some([d.lo, d.hi]));
    let spacing = match spacing {
        Some(s) => s,
        None => {
            let (mut sum, mut count) = (0.0, 0usize);
            for &(_, _, a, b) in &d.bonds {
                let (i, j) = (index_of[&a], index_of[&b]);
                if fibre_of[i] == fibre_of[j] && i.abs_diff(j) == 1 {
                    sum += (net.x0[i] - net.x0[j]).norm();
                    count += 1;
                }
            }
            if count > 0 {
                sum / count as f64
            } else {
                net.mean_segment_length().ok_or_else(|| Error::Invalid {
                    path: path.to_path_buf(),
                    field: "network.lammps.spacing".into(),
                    value: "absent".into(),
                    allowed: "given when no molecule has two atoms".into(),
                })?
            }
        }
    };
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            field: "network.lammps.spacing".into(),
            value: spacing.to_string(),
            allowed: "a finite number > 0 (are there coincident consecutive atoms?)".into(),
        });
    }
    net.spacing = spacing;
    Ok(net)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "title\n\n4 atoms\n1 atom types\n2 bonds\n1 bond types\n\n\
        -1 3 xlo xhi\n-1 1 ylo yhi\n-1 1 zlo zhi\n\nMasses\n\n1 1.5\n\n\
        Bond Coeffs # harmonic\n\n1 10.0 1.0\n\nAtoms # molecular\n\n\
        3 2 1 0.0 0.5 0.0\n1 1 1 0.0 0.0 0.0\n2 1 1 1.0 0.0 0.0\n4 2 1 0.0 1.0 0.0 # tail\n\n\
        Velocities\n\n1 0 0 0\n2 0 0 0\n3 0 0 0\n4 0 0 0\n\nBonds\n\n1 1 1 2\n2 1 3 4\n";

    #[test]
    fn reads_fibres_by_molecule_and_id() {
        let d = parse(GOOD, Path::new("t.data")).unwrap();
        let net = to_network(&d, Path::new("t.data"), None).unwrap();
        assert_eq!(net.fibres(), 2);
        assert_eq!(net.offsets, vec![0, 2, 4]);
        assert_eq!(net.x0[1], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(net.x0[2], Vector3::new(0.0, 0.5, 0.0));
        // Mean of the two consecutive-node bonds: 1.0 and 0.5.
        assert!((net.spacing - 0.75).abs() < 1e-15);
        assert_eq!(net.bounds[1], Vector3::new(3.0, 1.0, 1.0));
        assert_eq!(d.bond_coeffs[&1], BondType { k: 10.0, r0: 1.0 });
    }

    /// 1-based number of the first line of `text` containing `needle`.
    fn line_of(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.contains(needle)).unwrap() + 1
    }

    #[test]
    fn bad_files_name_the_line() {
        let cases: Vec<(String, &str, String)> = vec![
            (
                GOOD.replace("1 1 1 0.0 0.0 0.0", "1 1 1 0.0 zz 0.0"),
                "zz",
                "y = `zz` is not a finite number".into(),
            ),
            (
                GOOD.replace("4 atoms", "5 atoms"),
                "5 atoms",
                "the header says 5 atoms; the Atoms section has 4".into(),
            ),
            (
                GOOD.replace("2 1 3 4", "2 1 3 9"),
                "2 1 3 9",
                "bond 2 names atom 9".into(),
            ),
            (
                GOOD.replace("3 2 1 0.0 0.5 0.0", "2 2 1 0.0 0.5 0.0"),
                "2 1 1 1.0 0.0 0.0",
                "atom id 2 appears again (first on line 22)".into(),
            ),
            (
                GOOD.replace("Atoms # molecular", "Atoms # atomic"),
                "Atoms #",
                "atom style `atomic` is not supported".into(),
            ),
            (
                GOOD.replace("Bond Coeffs # harmonic", "Bond Coeffs # fene"),
                "Bond Coeffs",
                "bond style `fene` is not supported".into(),
            ),
            (
                GOOD.replace("Masses", "Massses"),
                "Massses",
                "`Massses` is neither a number nor a known section keyword".into(),
            ),
            (
                GOOD.replace("1 1 1 0.0 0.0 0.0", "1 1 1 0.0 0.0"),
                "1 1 1 0.0 0.0",
                "5 columns".into(),
            ),
            (
                GOOD.replace("-1 3 xlo xhi", "3 -1 xlo xhi"),
                "xlo xhi",
                "xlo xhi: hi -1 is below lo 3".into(),
            ),
        ];
        for (text, needle, want) in cases {
            let want = format!("t.data: line {}: {want}", line_of(&text, needle));
            let e = parse(&text, Path::new("t.data")).unwrap_err().to_string();
            assert!(e.starts_with(&want), "got `{e}`, want `{want}`");
        }
        let e = parse(&GOOD.replace("-1 1 zlo zhi", ""), Path::new("t.data")).unwrap_err();
        assert!(e.to_string().contains("lacks one of"), "{e}");
    }
}
