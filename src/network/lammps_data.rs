//! LAMMPS data files read as networks (`[network.lammps]`); the writer is `io::lammps::data`.
//!
//! Atoms with molecule ids become fibres, in increasing molecule id. Within a molecule the
//! nodes are in atom-id order when consecutive atoms are bonded (or the file has no bonds),
//! else in the order of the chain the molecule's bonds form; a molecule whose atoms are out of
//! order and whose bonds do not form one chain is refused. The box gives the specimen faces.
//! `Masses` give the node masses (unless `masses = "density"`). With `bonds = "horizon"`
//! perinet builds its own peridynamic bonds by the scene's horizon and crosslink rules, and two
//! consecutive nodes farther apart than the horizon are an error naming the atoms; with
//! `bonds = "file"` the file's bonds and harmonic coefficients are the bonds, exactly. Anything
//! in the file that the network does not use is said in [`Network::notes`] (printed by
//! `perinet check`); what cannot be honoured is refused with the file, line and what is allowed.

use super::topology::GivenBond;
use super::Network;
use crate::error::{Checker, Error, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LammpsData {
    /// Path of the data file, relative to the scene file.
    pub path: String,
    /// Nominal node spacing for node volumes (nm); defaults to the mean length of the bonds
    /// between consecutive nodes of a fibre.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// Where the bonds come from: perinet's horizon rule, or the file's bonds and harmonic
    /// coefficients.
    #[serde(default)]
    pub bonds: BondSource,
    /// Where node masses come from: the file's `Masses`, or the scene's density (ρ A Δ).
    #[serde(default)]
    pub masses: MassSource,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BondSource {
    /// Every pair of one fibre within the horizon, plus the crosslinks of
    /// `[effects.crosslinks]` (the file's bonds only order the atoms and give the spacing).
    #[default]
    Horizon,
    /// Exactly the file's bonds, spring constant 2K and rest length r0 from `Bond Coeffs`;
    /// bonds between molecules are crosslinks.
    File,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassSource {
    /// The file's `Masses` per atom type (the density when the file has none, with a note).
    #[default]
    File,
    /// `material.density` times the node volume, overriding the file.
    Density,
}

impl LammpsData {
    pub fn validate(&self, c: &Checker) -> Result<()> {
        if let Some(sp) = self.spacing {
            c.positive("network.lammps.spacing", sp)?;
        }
        Ok(())
    }
}

/// Reads a LAMMPS data file as a network; `horizon` (nm) bounds consecutive nodes when perinet
/// builds the bonds.
pub fn read_network(path: &Path, opts: &LammpsData, horizon: f64) -> Result<Network> {
    let d = read(path)?;
    to_network(&d, path, opts, horizon)
}

/// One bond type of the table: harmonic `E = K (r − r0)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondType {
    pub k: f64,
    pub r0: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atom {
    pub id: u64,
    pub mol: u64,
    pub ty: u64,
    pub x: Vector3<f64>,
    /// Charge (atom style `full`).
    pub q: Option<f64>,
    pub line: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    pub id: u64,
    pub ty: u64,
    pub a: u64,
    pub b: u64,
    pub line: usize,
}

/// A coefficient section: its style (from the title's comment) and numbers by type.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Coeffs {
    pub style: Option<String>,
    /// Line of the section title.
    pub line: usize,
    /// (type or type pair, numbers, line), in file order.
    pub rows: Vec<(Vec<u64>, Vec<f64>, usize)>,
}

/// A data file read back: everything the network can use, and what else the file holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParsedData {
    pub atoms: Vec<Atom>,
    pub bonds: Vec<Bond>,
    /// Mass by atom type, when the file has `Masses`.
    pub masses: Option<Coeffs>,
    pub bond_coeffs: Option<Coeffs>,
    pub pair_coeffs: Option<Coeffs>,
    pub pair_ij_coeffs: Option<Coeffs>,
    /// Sections read but not used, with their number of lines (e.g. `Velocities`).
    pub other: Vec<(String, usize)>,
    pub lo: Vector3<f64>,
    pub hi: Vector3<f64>,
}

impl ParsedData {
    /// Harmonic coefficients by bond type (types whose lines have two numbers).
    pub fn harmonic(&self) -> HashMap<u64, BondType> {
        self.bond_coeffs
            .iter()
            .flat_map(|c| &c.rows)
            .filter(|(_, v, _)| v.len() == 2)
            .map(|(t, v, _)| (t[0], BondType { k: v[0], r0: v[1] }))
            .collect()
    }
}

/// Sections this reader recognises but the network does not use.
const UNUSED: &[&str] = &[
    "Velocities",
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
    Masses,
    BondCoeffs,
    PairCoeffs,
    PairIJCoeffs,
    Unused(usize),
}

/// The parse in progress: the section being read and what has been read.
struct Parser<'a> {
    path: &'a Path,
    section: Section,
    atom_style: String,
    atom_cols: Option<usize>,
    seen_atoms: bool,
    n_atoms: Option<(u64, usize)>,
    n_bonds: Option<(u64, usize)>,
    lo: [Option<f64>; 3],
    hi: [Option<f64>; 3],
    d: ParsedData,
}

impl Parser<'_> {
    fn err(&self, line: usize, message: String) -> Error {
        Error::Line {
            path: self.path.to_path_buf(),
            line,
            message,
        }
    }

    fn num(&self, line: usize, what: &str, tok: &str) -> Result<f64> {
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.err(line, format!("{what} = `{tok}` is not a finite number"))),
        }
    }

    fn int(&self, line: usize, what: &str, tok: &str) -> Result<u64> {
        tok.parse::<u64>().map_err(|_| {
            self.err(
                line,
                format!("{what} = `{tok}` is not a non-negative integer"),
            )
        })
    }

    /// A line that starts with a word: a section keyword, possibly with a style comment.
    fn keyword(&mut self, ln: usize, body: &str, comment: &str) -> Result<()> {
        let style = (!comment.is_empty())
            .then(|| comment.split_whitespace().next().unwrap_or("").to_string());
        let coeffs = || {
            Some(Coeffs {
                style: style.clone(),
                line: ln,
                rows: Vec::new(),
            })
        };
        self.section = match body {
            "Atoms" => {
                if self.seen_atoms {
                    return Err(self.err(ln, "a second `Atoms` section".into()));
                }
                self.seen_atoms = true;
                if let Some(s) = &style {
                    self.atom_style = s.clone();
                }
                if !matches!(
                    self.atom_style.as_str(),
                    "molecular" | "bond" | "full" | "angle"
                ) {
                    return Err(self.err(ln, format!(
                        "atom style `{}` is not supported; expected `molecular`, `bond`, `angle` or `full` (atoms with molecule ids)",
                        self.atom_style
                    )));
                }
                Section::Atoms
            }
            "Bonds" => Section::Bonds,
            "Masses" => {
                self.d.masses = coeffs();
                Section::Masses
            }
            "Bond Coeffs" => {
                self.d.bond_coeffs = coeffs();
                Section::BondCoeffs
            }
            "Pair Coeffs" => {
                self.d.pair_coeffs = coeffs();
                Section::PairCoeffs
            }
            "PairIJ Coeffs" => {
                self.d.pair_ij_coeffs = coeffs();
                Section::PairIJCoeffs
            }
            s if UNUSED.contains(&s) => {
                self.d.other.push((s.to_string(), 0));
                Section::Unused(self.d.other.len() - 1)
            }
            _ => {
                return Err(self.err(
                    ln,
                    format!("`{body}` is neither a number nor a known section keyword"),
                ))
            }
        };
        Ok(())
    }

    /// A header line: `COUNT keyword...` or `LO HI xlo xhi`.
    fn header(&mut self, ln: usize, body: &str, toks: &[&str]) -> Result<()> {
        let kw = if toks.len() == 4 && toks[1].parse::<f64>().is_ok() {
            toks[2..].join(" ")
        } else {
            toks[1..].join(" ")
        };
        match kw.as_str() {
            "atoms" => self.n_atoms = Some((self.int(ln, "atoms", toks[0])?, ln)),
            "bonds" => self.n_bonds = Some((self.int(ln, "bonds", toks[0])?, ln)),
            "xlo xhi" | "ylo yhi" | "zlo zhi" => {
                if toks.len() != 4 {
                    return Err(self.err(ln, format!("expected `LO HI {kw}`")));
                }
                let k = match kw.as_bytes()[0] {
                    b'x' => 0,
                    b'y' => 1,
                    _ => 2,
                };
                let a = self.num(ln, &kw, toks[0])?;
                let b = self.num(ln, &kw, toks[1])?;
                if b < a {
                    return Err(self.err(ln, format!("{kw}: hi {b} is below lo {a}")));
                }
                self.lo[k] = Some(a);
                self.hi[k] = Some(b);
            }
            "xy xz yz" => {
                return Err(self.err(
                    ln,
                    "triclinic boxes are not supported (a network needs box faces)".into(),
                ))
            }
            // Counts the network does not need: types, angles, extra...
            _ => {
                if toks.len() < 2 {
                    return Err(self.err(ln, format!("`{body}`: expected `COUNT KEYWORD`")));
                }
            }
        }
        Ok(())
    }

    /// A line of the `Atoms` section.
    fn atom(&mut self, ln: usize, toks: &[&str]) -> Result<()> {
        let cols = toks.len();
        // molecular/bond/angle: id mol type x y z [ix iy iz]; full adds q after type.
        let full = self.atom_style == "full";
        let base = if full { 7 } else { 6 };
        if cols != base && cols != base + 3 {
            return Err(self.err(ln, format!(
                "{cols} columns; atom style {} has {base} (id mol type{} x y z) or {} with image flags",
                self.atom_style,
                if full { " q" } else { "" },
                base + 3
            )));
        }
        if *self.atom_cols.get_or_insert(cols) != cols {
            return Err(self.err(
                ln,
                format!(
                    "{cols} columns where earlier atom lines have {:?}",
                    self.atom_cols
                ),
            ));
        }
        if cols == base + 3 && toks[base..].iter().any(|t| *t != "0") {
            return Err(self.err(
                ln,
                "non-zero image flags: perinet networks are not periodic".into(),
            ));
        }
        let off = base - 3;
        let atom = Atom {
            id: self.int(ln, "atom id", toks[0])?,
            mol: self.int(ln, "molecule id", toks[1])?,
            ty: self.int(ln, "atom type", toks[2])?,
            q: if full {
                Some(self.num(ln, "q", toks[3])?)
            } else {
                None
            },
            x: Vector3::new(
                self.num(ln, "x", toks[off])?,
                self.num(ln, "y", toks[off + 1])?,
                self.num(ln, "z", toks[off + 2])?,
            ),
            line: ln,
        };
        self.d.atoms.push(atom);
        Ok(())
    }

    /// A line of a section of one per-type or per-type-pair coefficient row.
    fn coeff_row(&mut self, ln: usize, toks: &[&str], types: usize, what: &str) -> Result<()> {
        let mut ids = Vec::with_capacity(types);
        for t in toks.iter().take(types) {
            ids.push(self.int(ln, what, t)?);
        }
        if toks.len() <= types {
            return Err(self.err(ln, format!("{what} {ids:?} has no coefficients")));
        }
        let mut values = Vec::new();
        for t in &toks[types..] {
            values.push(self.num(ln, "coefficient", t)?);
        }
        let section = match self.section {
            Section::Masses => &mut self.d.masses,
            Section::BondCoeffs => &mut self.d.bond_coeffs,
            Section::PairCoeffs => &mut self.d.pair_coeffs,
            _ => &mut self.d.pair_ij_coeffs,
        };
        section
            .as_mut()
            .expect("section opened")
            .rows
            .push((ids, values, ln));
        Ok(())
    }

    fn line(&mut self, ln: usize, body: &str, toks: &[&str]) -> Result<()> {
        match self.section {
            Section::Header => self.header(ln, body, toks)?,
            Section::Atoms => self.atom(ln, toks)?,
            Section::Bonds => {
                if toks.len() != 4 {
                    return Err(self.err(
                        ln,
                        format!("{} columns; expected 4 (id type atom1 atom2)", toks.len()),
                    ));
                }
                let bond = Bond {
                    id: self.int(ln, "bond id", toks[0])?,
                    ty: self.int(ln, "bond type", toks[1])?,
                    a: self.int(ln, "atom1", toks[2])?,
                    b: self.int(ln, "atom2", toks[3])?,
                    line: ln,
                };
                self.d.bonds.push(bond);
            }
            Section::Masses | Section::BondCoeffs | Section::PairCoeffs => {
                self.coeff_row(ln, toks, 1, "type")?
            }
            Section::PairIJCoeffs => self.coeff_row(ln, toks, 2, "type")?,
            Section::Unused(k) => self.d.other[k].1 += 1,
        }
        Ok(())
    }

    /// Checks of the whole file once it is read; `last` is its last line.
    fn finish(mut self, last: usize) -> Result<ParsedData> {
        match (self.lo, self.hi) {
            ([Some(a), Some(b), Some(c)], [Some(d), Some(e), Some(f)]) => {
                self.d.lo = Vector3::new(a, b, c);
                self.d.hi = Vector3::new(d, e, f);
            }
            _ => {
                return Err(self.err(
                    last,
                    "the header lacks one of `xlo xhi`, `ylo yhi`, `zlo zhi`".into(),
                ))
            }
        }
        if !self.seen_atoms || self.d.atoms.is_empty() {
            return Err(self.err(last, "no `Atoms` section (or it is empty)".into()));
        }
        for (what, count, have) in [
            ("atoms", self.n_atoms, self.d.atoms.len()),
            ("bonds", self.n_bonds, self.d.bonds.len()),
        ] {
            if let Some((n, ln)) = count {
                if n != have as u64 {
                    let section = if what == "atoms" { "Atoms" } else { "Bonds" };
                    return Err(self.err(
                        ln,
                        format!("the header says {n} {what}; the {section} section has {have}"),
                    ));
                }
            }
        }
        self.check_ids()?;
        Ok(self.d)
    }

    /// Atom ids are unique; bonds name existing, distinct atoms.
    fn check_ids(&self) -> Result<()> {
        let mut ids = HashMap::with_capacity(self.d.atoms.len());
        for a in &self.d.atoms {
            if let Some(prev) = ids.insert(a.id, a.line) {
                return Err(self.err(
                    a.line,
                    format!("atom id {} appears again (first on line {prev})", a.id),
                ));
            }
        }
        for b in &self.d.bonds {
            for atom in [b.a, b.b] {
                if !ids.contains_key(&atom) {
                    return Err(self.err(
                        b.line,
                        format!(
                            "bond {} names atom {atom}, which is not in the Atoms section",
                            b.id
                        ),
                    ));
                }
            }
            if b.a == b.b {
                return Err(self.err(
                    b.line,
                    format!("bond {} joins atom {} to itself", b.id, b.a),
                ));
            }
        }
        Ok(())
    }
}

/// Parses a LAMMPS data file's text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<ParsedData> {
    let mut p = Parser {
        path,
        section: Section::Header,
        atom_style: "molecular".into(),
        atom_cols: None,
        seen_atoms: false,
        n_atoms: None,
        n_bonds: None,
        lo: [None; 3],
        hi: [None; 3],
        d: ParsedData::default(),
    };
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
        if toks[0].parse::<f64>().is_err() {
            p.keyword(ln, body, comment)?;
        } else {
            p.line(ln, body, &toks)?;
        }
    }
    p.finish(text.lines().count().max(1))
}

/// An error at a line of the file.
fn line_err(path: &Path, line: usize, message: String) -> Error {
    Error::Line {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// The order of one molecule's atoms (indices into `d.atoms`, sorted by id) along the fibre:
/// by id when id-consecutive atoms are bonded (or the molecule has no bonds), else along the
/// chain its bonds form (from the end with the lower id). Returns the order and whether it
/// differs from id order.
fn chain_order(
    d: &ParsedData,
    path: &Path,
    mol: u64,
    atoms: &[usize],
    index: &HashMap<u64, usize>,
) -> Result<(Vec<usize>, bool)> {
    let pos: HashMap<usize, usize> = atoms.iter().enumerate().map(|(k, &a)| (a, k)).collect();
    let mut nbr: Vec<Vec<usize>> = vec![Vec::new(); atoms.len()];
    for b in &d.bonds {
        if let (Some(&i), Some(&j)) = (pos.get(&index[&b.a]), pos.get(&index[&b.b])) {
            if !nbr[i].contains(&j) {
                nbr[i].push(j);
                nbr[j].push(i);
            }
        }
    }
    let bonded_in_order = (1..atoms.len()).all(|k| nbr[k].contains(&(k - 1)));
    if nbr.iter().all(Vec::is_empty) || bonded_in_order {
        return Ok((atoms.to_vec(), false));
    }
    let id = |k: usize| d.atoms[atoms[k]].id;
    let first_gap = (1..atoms.len())
        .find(|&k| !nbr[k].contains(&(k - 1)))
        .unwrap_or(1);
    let refuse = |why: String| {
        line_err(
            path,
            d.atoms[atoms[first_gap]].line,
            format!(
                "molecule {mol}: atoms {} and {} are consecutive by id but not bonded, and the \
                 molecule's bonds cannot order it along a fibre: {why}. Number each fibre's atoms \
                 in order along it, or give the bonds of one chain",
                id(first_gap - 1),
                id(first_gap)
            ),
        )
    };
    if let Some(k) = (0..atoms.len()).find(|&k| nbr[k].len() > 2) {
        return Err(refuse(format!(
            "atom {} has {} bonds within the molecule",
            id(k),
            nbr[k].len()
        )));
    }
    let ends: Vec<usize> = (0..atoms.len()).filter(|&k| nbr[k].len() < 2).collect();
    let Some(&start) = ends.iter().min_by_key(|&&k| id(k)) else {
        return Err(refuse("its bonds form a ring".into()));
    };
    let mut order = vec![start];
    let mut prev = usize::MAX;
    while let Some(&next) = nbr[*order.last().expect("non-empty")]
        .iter()
        .find(|&&q| q != prev)
    {
        prev = *order.last().expect("non-empty");
        order.push(next);
        if order.len() > atoms.len() {
            break;
        }
    }
    if order.len() != atoms.len() {
        let missing = (0..atoms.len())
            .find(|k| !order.contains(k))
            .expect("an atom off the chain");
        return Err(refuse(format!(
            "atom {} is not on the chain from atom {}",
            id(missing),
            id(start)
        )));
    }
    Ok((order.into_iter().map(|k| atoms[k]).collect(), true))
}

/// The network of a data file (see the module documentation).
pub fn to_network(d: &ParsedData, path: &Path, opts: &LammpsData, horizon: f64) -> Result<Network> {
    let index: HashMap<u64, usize> = d.atoms.iter().enumerate().map(|(k, a)| (a.id, k)).collect();
    let mut by_mol: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (k, a) in d.atoms.iter().enumerate() {
        by_mol.entry(a.mol).or_default().push(k);
    }
    let mut notes = Vec::new();
    let mut order: Vec<usize> = Vec::with_capacity(d.atoms.len());
    let mut fibres: Vec<Vec<Vector3<f64>>> = Vec::new();
    let mut reordered = Vec::new();
    for (&mol, atoms) in by_mol.iter_mut() {
        atoms.sort_by_key(|&k| d.atoms[k].id);
        let (o, moved) = chain_order(d, path, mol, atoms, &index)?;
        if moved {
            reordered.push(mol);
        }
        fibres.push(o.iter().map(|&k| d.atoms[k].x).collect());
        order.extend(o);
    }
    if !reordered.is_empty() {
        notes.push(format!(
            "{}: the atoms of {} molecule(s) ({}) are not numbered along the fibre; they are \
             ordered along the chain of their bonds",
            path.display(),
            reordered.len(),
            list(&reordered)
        ));
    }
    let node_of: HashMap<u64, usize> = order
        .iter()
        .enumerate()
        .map(|(node, &k)| (d.atoms[k].id, node))
        .collect();
    let mut net = Network::from_fibres(fibres, 1.0, Some([d.lo, d.hi]));
    net.spacing = spacing(d, path, opts, &net, &node_of)?;
    if opts.bonds == BondSource::Horizon {
        check_segments(d, path, &net, &order, horizon)?;
    }
    net.mass = masses(d, path, opts, &order, &mut notes)?;
    net.given_bonds = bonds(d, path, opts, &node_of, &net, &mut notes)?;
    unused(d, path, opts, &mut notes)?;
    net.notes = notes;
    Ok(net)
}

/// The bond table of a network whose data file gives the bonds (`bonds = "file"`): exactly those
/// bonds with their spring constants and rest lengths. Crosslinks are the bonds between
/// molecules; with `[effects.crosslinks]` their critical strains are drawn per bond from its
/// mean and spread (there are no crossovers to draw per), else they break as fibre bonds.
pub fn given_topology(
    scene: &crate::scene::LoadedScene,
    net: &Network,
    given: &[GivenBond],
) -> Result<super::topology::Topology> {
    use super::topology::Topology;
    let s = &scene.scene;
    let invalid = |field: &str, value: &str, allowed: &str| Error::Invalid {
        path: scene.path.clone(),
        field: field.into(),
        value: value.into(),
        allowed: allowed.into(),
    };
    if s.effects.bonds.is_none() {
        return Err(invalid(
            "effects.bonds",
            "absent",
            "present when network.lammps.bonds = \"file\" (the file's bonds are the bonds effect's)",
        ));
    }
    let mut topo = Topology::given(net, given);
    if let Some(x) = &s.effects.crosslinks {
        if x.fraction != 1.0 {
            return Err(invalid(
                "effects.crosslinks.fraction",
                &x.fraction.to_string(),
                "1 with network.lammps.bonds = \"file\": the file's bonds between molecules are the crosslinks",
            ));
        }
        let mut per_bond = x.clone();
        per_bond.draw_per = crate::effects::crosslinks::DrawPer::Bond;
        let fibre_sc = s
            .effects
            .breakage
            .as_ref()
            .map_or(f64::INFINITY, |b| b.critical_strain);
        per_bond.assign_critical_strains(&mut topo, fibre_sc, s.seed);
    }
    Ok(topo)
}

/// "1, 2, 3" (at most 8, then "…").
fn list<T: std::fmt::Display>(v: &[T]) -> String {
    let mut s: Vec<String> = v.iter().take(8).map(|x| x.to_string()).collect();
    if v.len() > 8 {
        s.push("…".into());
    }
    s.join(", ")
}

/// The node spacing: given, else the mean length of bonds between consecutive nodes of a
/// fibre, else the mean segment length.
fn spacing(
    d: &ParsedData,
    path: &Path,
    opts: &LammpsData,
    net: &Network,
    node_of: &HashMap<u64, usize>,
) -> Result<f64> {
    let invalid = |value: String, allowed: &str| Error::Invalid {
        path: path.to_path_buf(),
        field: "network.lammps.spacing".into(),
        value,
        allowed: allowed.into(),
    };
    let spacing = match opts.spacing {
        Some(s) => s,
        None => {
            let (mut sum, mut count) = (0.0, 0usize);
            for b in &d.bonds {
                let (i, j) = (node_of[&b.a], node_of[&b.b]);
                if net.fibre[i] == net.fibre[j] && i.abs_diff(j) == 1 {
                    sum += (net.x0[i] - net.x0[j]).norm();
                    count += 1;
                }
            }
            if count > 0 {
                sum / count as f64
            } else {
                net.mean_segment_length().ok_or_else(|| {
                    invalid("absent".into(), "given when no molecule has two atoms")
                })?
            }
        }
    };
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(invalid(
            spacing.to_string(),
            "a finite number > 0 (are there coincident consecutive atoms?)",
        ));
    }
    Ok(spacing)
}

/// Consecutive nodes of a fibre farther apart than the horizon have no bond between them under
/// the horizon rule: refused, naming the atoms.
fn check_segments(
    d: &ParsedData,
    path: &Path,
    net: &Network,
    order: &[usize],
    horizon: f64,
) -> Result<()> {
    let h = horizon * (1.0 + super::topology::HORIZON_TOL);
    for f in 0..net.fibres() {
        let r = net.fibre_range(f);
        for i in r.start + 1..r.end {
            let len = (net.x0[i] - net.x0[i - 1]).norm();
            if len > h {
                let (a, b) = (&d.atoms[order[i - 1]], &d.atoms[order[i]]);
                return Err(line_err(
                    path,
                    b.line,
                    format!(
                        "atoms {} and {} (molecule {}) are consecutive along the fibre but {len:.4} nm \
                         apart, farther than the horizon {horizon} nm: perinet would build no bond \
                         between them. Number the atoms along the fibre, raise `material.horizon`, \
                         or keep the file's bonds (`bonds = \"file\"`)",
                        a.id, b.id, a.mol
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Node masses from `Masses` (None: the scene's density), with a note on what was used.
fn masses(
    d: &ParsedData,
    path: &Path,
    opts: &LammpsData,
    order: &[usize],
    notes: &mut Vec<String>,
) -> Result<Option<Vec<f64>>> {
    let file = path.display();
    let Some(m) = &d.masses else {
        notes.push(format!(
            "{file}: no `Masses` section: node masses are material.density × node volume"
        ));
        return Ok(None);
    };
    if opts.masses == MassSource::Density {
        notes.push(format!(
            "{file}: the `Masses` of {} atom type(s) are not used: masses = \"density\" gives every \
             node material.density × node volume",
            m.rows.len()
        ));
        return Ok(None);
    }
    let mut by_type = HashMap::new();
    for (t, v, ln) in &m.rows {
        if v.len() != 1 || v[0].is_nan() || v[0] <= 0.0 {
            return Err(line_err(
                path,
                *ln,
                format!("Masses: type {} needs one mass > 0 (ag)", t[0]),
            ));
        }
        by_type.insert(t[0], v[0]);
    }
    let mut mass = Vec::with_capacity(order.len());
    for &k in order {
        let a = &d.atoms[k];
        match by_type.get(&a.ty) {
            Some(&v) => mass.push(v),
            None => {
                return Err(line_err(path, a.line, format!(
                    "atom {} has type {}, which has no mass in the Masses section (line {}); give it one, or set masses = \"density\"",
                    a.id, a.ty, m.line
                )))
            }
        }
    }
    notes.push(format!(
        "{file}: node masses from `Masses` ({} atom type(s)); masses = \"density\" uses material.density instead",
        by_type.len()
    ));
    Ok(Some(mass))
}

/// The file's bonds as perinet bonds (`bonds = "file"`), or a note that they only order the
/// atoms.
fn bonds(
    d: &ParsedData,
    path: &Path,
    opts: &LammpsData,
    node_of: &HashMap<u64, usize>,
    net: &Network,
    notes: &mut Vec<String>,
) -> Result<Option<Vec<GivenBond>>> {
    let file = path.display();
    let between = d
        .bonds
        .iter()
        .filter(|b| net.fibre[node_of[&b.a]] != net.fibre[node_of[&b.b]])
        .count();
    if opts.bonds == BondSource::Horizon {
        if !d.bonds.is_empty() {
            notes.push(format!(
                "{file}: the file's {} bonds ({between} between molecules) and their coefficients \
                 are not perinet's bonds (bonds = \"horizon\": perinet bonds every pair of a fibre \
                 within the horizon, crosslinks by [effects.crosslinks]); bonds = \"file\" keeps them",
                d.bonds.len()
            ));
        }
        return Ok(None);
    }
    if d.bonds.is_empty() {
        notes.push(format!(
            "{file}: bonds = \"file\" and the file has no bonds: the network has none"
        ));
        return Ok(Some(Vec::new()));
    }
    let coeffs = harmonic_coeffs(d, path)?;
    let mut given = Vec::with_capacity(d.bonds.len());
    for b in &d.bonds {
        let Some(c) = coeffs.get(&b.ty) else {
            return Err(line_err(path, b.line, format!(
                "bond {} has type {}, which has no line in `Bond Coeffs`; bonds = \"file\" needs K and r0 for every bond type",
                b.id, b.ty
            )));
        };
        let (i, j) = (node_of[&b.a], node_of[&b.b]);
        given.push(GivenBond {
            i: i.min(j) as u32,
            j: i.max(j) as u32,
            k: 2.0 * c.k,
            r0: c.r0,
        });
    }
    notes.push(format!(
        "{file}: {} bonds of {} type(s) from the file (bonds = \"file\", E = K (r - r0)^2), {between} \
         of them between molecules (crosslinks)",
        given.len(),
        coeffs.len()
    ));
    Ok(Some(given))
}

/// `Bond Coeffs` as harmonic (K, r0) by type, or the reason the file's bonds cannot be kept.
fn harmonic_coeffs(d: &ParsedData, path: &Path) -> Result<HashMap<u64, BondType>> {
    let Some(c) = &d.bond_coeffs else {
        let line = d.bonds.first().map_or(1, |b| b.line);
        return Err(line_err(path, line, "bonds = \"file\" needs a `Bond Coeffs` section (harmonic: type K r0), and the file has none".into()));
    };
    match c.style.as_deref() {
        None | Some("harmonic") => {}
        Some(s) => {
            return Err(line_err(path, c.line, format!(
                "bond style `{s}` cannot be kept: bonds = \"file\" reads `Bond Coeffs # harmonic` (type K r0); use bonds = \"horizon\""
            )))
        }
    }
    let mut out = HashMap::new();
    for (t, v, ln) in &c.rows {
        if v.len() != 2 {
            return Err(line_err(
                path,
                *ln,
                format!(
                    "Bond Coeffs: type {} has {} numbers; harmonic has 2 (K r0)",
                    t[0],
                    v.len()
                ),
            ));
        }
        if v[0].is_nan() || v[1].is_nan() || v[0] < 0.0 || v[1] <= 0.0 {
            return Err(line_err(
                path,
                *ln,
                format!(
                    "Bond Coeffs: type {}: K = {} must be >= 0 and r0 = {} > 0",
                    t[0], v[0], v[1]
                ),
            ));
        }
        out.insert(t[0], BondType { k: v[0], r0: v[1] });
    }
    Ok(out)
}

/// Notes for what the network does not use; per-type pair coefficients that differ are refused
/// (perinet has one LJ law between all pairs).
fn unused(d: &ParsedData, path: &Path, opts: &LammpsData, notes: &mut Vec<String>) -> Result<()> {
    let file = path.display();
    for c in [&d.pair_coeffs, &d.pair_ij_coeffs].into_iter().flatten() {
        let first = c.rows.first().map(|r| &r.1);
        if let Some((t, _, ln)) = c.rows.iter().find(|r| Some(&r.1) != first) {
            return Err(line_err(path, *ln, format!(
                "pair coefficients of type {t:?} differ from those of the first type: perinet has one LJ law between all pairs ([effects.vdw]); remove the pair coefficient section or make its lines equal"
            )));
        }
        if let Some(v) = first {
            notes.push(format!(
                "{file}: pair coefficients ({}{v:?}, the same for every type) are not read: vdW comes \
                 from [effects.vdw] (for lj/cut: epsilon = {:?}, sigma = {:?})",
                c.style.as_deref().map_or(String::new(), |s| format!("{s} ")),
                v.first().copied().unwrap_or(f64::NAN),
                v.get(1).copied().unwrap_or(f64::NAN)
            ));
        }
    }
    if opts.bonds == BondSource::Horizon {
        if let Some(c) = &d.bond_coeffs {
            if c.style.as_deref().is_some_and(|s| s != "harmonic") {
                notes.push(format!(
                    "{file}: `Bond Coeffs` of style {} are not used (bonds = \"horizon\")",
                    c.style.as_deref().unwrap_or("")
                ));
            }
        }
    }
    let charged = d
        .atoms
        .iter()
        .filter(|a| a.q.is_some_and(|q| q != 0.0))
        .count();
    if charged > 0 {
        notes.push(format!(
            "{file}: {charged} atoms carry a charge; perinet has no electrostatics, charges are not used"
        ));
    }
    for (name, lines) in &d.other {
        let why = match name.as_str() {
            "Velocities" => "initial velocities come from [loading]",
            "Angles" | "Angle Coeffs" => "bending is [effects.bending], built along each fibre",
            _ => "perinet has no such terms",
        };
        notes.push(format!(
            "{file}: section `{name}` ({lines} lines) is not used: {why}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "title\n\n4 atoms\n1 atom types\n2 bonds\n1 bond types\n\n\
        -1 3 xlo xhi\n-1 1 ylo yhi\n-1 1 zlo zhi\n\nMasses\n\n1 1.5\n\n\
        Bond Coeffs # harmonic\n\n1 10.0 1.0\n\nAtoms # molecular\n\n\
        3 2 1 0.0 0.5 0.0\n1 1 1 0.0 0.0 0.0\n2 1 1 1.0 0.0 0.0\n4 2 1 0.0 1.0 0.0 # tail\n\n\
        Velocities\n\n1 0 0 0\n2 0 0 0\n3 0 0 0\n4 0 0 0\n\nBonds\n\n1 1 1 2\n2 1 3 4\n";

    fn opts(bonds: BondSource) -> LammpsData {
        LammpsData {
            path: "t.data".into(),
            spacing: None,
            bonds,
            masses: MassSource::File,
        }
    }

    fn network(text: &str, bonds: BondSource) -> Result<Network> {
        let d = parse(text, Path::new("t.data"))?;
        to_network(&d, Path::new("t.data"), &opts(bonds), 3.0)
    }

    #[test]
    fn reads_fibres_by_molecule_and_id() {
        let net = network(GOOD, BondSource::Horizon).unwrap();
        assert_eq!(net.fibres(), 2);
        assert_eq!(net.offsets, vec![0, 2, 4]);
        assert_eq!(net.x0[1], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(net.x0[2], Vector3::new(0.0, 0.5, 0.0));
        // Mean of the two consecutive-node bonds: 1.0 and 0.5.
        assert!((net.spacing - 0.75).abs() < 1e-15);
        assert_eq!(net.bounds[1], Vector3::new(3.0, 1.0, 1.0));
        assert_eq!(net.mass, Some(vec![1.5; 4]));
        assert!(net.given_bonds.is_none());
        let d = parse(GOOD, Path::new("t.data")).unwrap();
        assert_eq!(d.harmonic()[&1], BondType { k: 10.0, r0: 1.0 });
        // Nothing dropped silently: the unused bonds and velocities are named.
        let all = net.notes.join("\n");
        assert!(all.contains("2 bonds (0 between molecules)"), "{all}");
        assert!(all.contains("`Velocities` (4 lines) is not used"), "{all}");
    }

    #[test]
    fn file_bonds_keep_k_and_r0_and_cross_molecules() {
        let text = GOOD
            .replace("2 bonds\n1 bond types", "3 bonds\n2 bond types")
            .replace("1 10.0 1.0\n", "1 10.0 1.0\n2 4.0 0.8\n")
            .replace("2 1 3 4\n", "2 1 3 4\n3 2 2 3\n");
        let net = network(&text, BondSource::File).unwrap();
        let b = net.given_bonds.as_ref().unwrap();
        assert_eq!(b.len(), 3);
        assert_eq!((b[0].i, b[0].j, b[0].k, b[0].r0), (0, 1, 20.0, 1.0));
        // atoms 2 (node 1) and 3 (node 2) are in different molecules
        assert_eq!((b[2].i, b[2].j, b[2].k, b[2].r0), (1, 2, 8.0, 0.8));
        assert!(net.notes.join("\n").contains("1 of them between molecules"));
    }

    #[test]
    fn atoms_out_of_order_follow_the_chain_of_their_bonds() {
        // molecule 1: atoms 1, 2, 3 with the chain 1 - 3 - 2
        let text = "t\n\n3 atoms\n2 bonds\n\n0 3 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n\
            Atoms\n\n1 1 1 0.0 0 0\n2 1 1 2.0 0 0\n3 1 1 1.0 0 0\n\nBonds\n\n1 1 1 3\n2 1 3 2\n";
        let net = network(text, BondSource::Horizon).unwrap();
        assert_eq!(net.x0[1], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(net.x0[2], Vector3::new(2.0, 0.0, 0.0));
        assert!((net.spacing - 1.0).abs() < 1e-15);
        assert!(net.notes.join("\n").contains("ordered along the chain"));
        // Without bonds the same file passes id order only if consecutive atoms are within the
        // horizon; here 1 → 2 is 2 nm, within h = 3: accepted (the order cannot be known)...
        let no_bonds = text
            .replace("2 bonds", "0 bonds")
            .replace("\nBonds\n\n1 1 1 3\n2 1 3 2\n", "");
        assert!(network(&no_bonds, BondSource::Horizon).is_ok());
        // ...but a branch cannot be a fibre.
        let branched = text
            .replace("3 atoms\n2 bonds", "4 atoms\n3 bonds")
            .replace("3 1 1 1.0 0 0\n", "3 1 1 1.0 0 0\n4 1 1 1.0 1 0\n")
            .replace("2 1 3 2\n", "2 1 3 2\n3 1 3 4\n");
        let e = network(&branched, BondSource::Horizon)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("molecule 1: atoms 1 and 2 are consecutive by id but not bonded")
                && e.contains("atom 3 has 3 bonds"),
            "{e}"
        );
    }

    #[test]
    fn consecutive_atoms_beyond_the_horizon_are_named() {
        let text = GOOD.replace("2 1 1 1.0 0.0 0.0", "2 1 1 12.0 0.0 0.0");
        let e = network(&text, BondSource::Horizon).unwrap_err().to_string();
        assert!(
            e.contains("atoms 1 and 2 (molecule 1)") && e.contains("horizon 3 nm"),
            "{e}"
        );
        // With the file's bonds the horizon does not bound them.
        assert!(network(&text, BondSource::File).is_ok());
    }

    #[test]
    fn what_cannot_be_honoured_is_refused() {
        let cases: Vec<(String, BondSource, &str)> = vec![
            (
                GOOD.replace("Bond Coeffs # harmonic", "Bond Coeffs # fene"),
                BondSource::File,
                "bond style `fene` cannot be kept",
            ),
            (
                GOOD.replace("Bond Coeffs # harmonic\n\n1 10.0 1.0\n\n", ""),
                BondSource::File,
                "needs a `Bond Coeffs` section",
            ),
            (
                GOOD.replace("2 1 3 4", "2 2 3 4"),
                BondSource::File,
                "bond 2 has type 2, which has no line",
            ),
            (
                GOOD.replace(
                    "Masses\n\n1 1.5\n",
                    "Masses\n\n1 1.5\n\nPair Coeffs # lj/cut\n\n1 1.0 1.0\n2 2.0 1.0\n",
                ),
                BondSource::Horizon,
                "pair coefficients of type [2] differ",
            ),
            (
                GOOD.replace("1 1.5\n", "2 1.5\n"),
                BondSource::Horizon,
                "atom 1 has type 1, which has no mass",
            ),
        ];
        for (text, mode, want) in cases {
            let e = network(&text, mode).unwrap_err().to_string();
            assert!(
                e.contains(want) && e.starts_with("t.data: line"),
                "got `{e}`, want `{want}`"
            );
        }
        // A non-harmonic style is only a note when the file's bonds are not kept.
        let fene = GOOD.replace("Bond Coeffs # harmonic", "Bond Coeffs # fene");
        let net = network(&fene, BondSource::Horizon).unwrap();
        assert!(net.notes.join("\n").contains("style fene are not used"));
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
