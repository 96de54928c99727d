//! The bonds in a LAMMPS export: the bond type table, the coefficients, the bond list and, with
//! breakage, one `fix bond/break` per breakable type.
//!
//! **Types.** LAMMPS keeps bond coefficients per type. The exact table has one type per
//! distinct bit pattern of (K, r0, critical length, contact onset), so every bond keeps its
//! own numbers (S2: ~76k types). For cluster decks the coefficients can be *binned*
//! ([`LammpsSettings::bin_tolerance`]): K, r0 and the critical strain are each grouped into
//! bins no wider than twice the tolerance, a type is one combination of bins, and its
//! coefficients are the middle of its bonds' range, so every coefficient is within the
//! tolerance of the bond's own. The critical length and the contact onset of a binned type
//! follow from its r0 as perinet computes them (`s_c · max(r0, floor)`), so a perinet scene
//! that reads the binned data file (`bonds = "file"`) is exactly the binned deck. With
//! breakage, bonds of one type that share an atom get different types ("colours"):
//! `fix bond/break` breaks at most one bond per atom, type and step.
//!
//! **Laws.** Without contact: `bond_style harmonic`, E = K (r − r0)² with K = k/2, exact.
//! With the contact branch: the data file still holds the harmonic coefficients, and the deck
//! replaces the style after `read_data` by `bond_style table linear N`, one table per distinct
//! (K, r0, onset) written from the law on a uniform grid that has the onset r0 + s_k ℓ as one of its
//! points, and r0 too. The force is piecewise linear in r with its kink at a grid point, so
//! LAMMPS's linear interpolation reproduces it to rounding; the energy, quadratic, is
//! interpolated linearly and is within K (1 + κ) h²/4 of the law (h the grid step), exact at
//! r0.

use super::{DataSections, LammpsPart, LammpsSettings};
use crate::effects::bonds::Bonds;
use crate::effects::Ctx;
use crate::error::{Error, Result};
use crate::network::topology::Topology;
use nalgebra::Vector3;
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;

/// Folder (inside the export folder) of the bond tables.
pub const TABLE_DIR: &str = "bond_tables";

/// Uniform strain (x and y) of the second state at which a binned table is compared with the
/// exact one.
pub const BIN_CHECK_STRAIN: f64 = 0.1;

/// One LAMMPS bond type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondType {
    /// Harmonic K: E = K (r − r0)², spring constant 2K.
    pub k: f64,
    pub r0: f64,
    /// Critical length r0 + s_c ℓ, when the bond can break.
    pub rmax: Option<f64>,
    /// Stretch r − r0 (< 0) below which the contact branch acts, when there is one.
    pub onset: Option<f64>,
}

impl BondType {
    /// Tension of the bond at length r (pN, positive when stretched): the force on one node is
    /// the tension times the unit vector to the other. `kappa`: contact stiffness multiple.
    pub fn tension(&self, r: f64, kappa: f64) -> f64 {
        let dr = r - self.r0;
        let mut mag = dr;
        if let Some(on) = self.onset {
            if dr < on {
                mag += kappa * (dr - on);
            }
        }
        2.0 * self.k * mag
    }

    /// Energy at length r (zJ).
    pub fn energy(&self, r: f64, kappa: f64) -> f64 {
        let dr = r - self.r0;
        let mut e = dr * dr;
        if let Some(on) = self.onset {
            if dr < on {
                e += kappa * (dr - on) * (dr - on);
            }
        }
        self.k * e
    }
}

/// The type table: the law of each type and the type (0-based) of each bond.
#[derive(Debug, Clone)]
pub struct TypeTable {
    pub types: Vec<BondType>,
    pub bond_type: Vec<u32>,
}

/// Each bond's own law, as the exact table holds it.
pub fn exact_laws(bonds: &Bonds, topo: &Topology) -> Vec<BondType> {
    let contact = bonds.contact();
    (0..bonds.len())
        .map(|b| {
            let r0 = topo.r0[b];
            let dr = bonds.critical_stretch(topo, b);
            BondType {
                k: 0.5 * bonds.stiffness(b),
                r0,
                rmax: dr.is_finite().then_some(r0 + dr),
                onset: contact.map(|c| c.strain * bonds.effective_length(topo, b)),
            }
        })
        .collect()
}

fn law_bits(t: &BondType) -> [u64; 4] {
    [
        t.k.to_bits(),
        t.r0.to_bits(),
        t.rmax.map_or(0, f64::to_bits),
        t.onset.map_or(0, f64::to_bits),
    ]
}

/// Types for per-bond laws: one per distinct bit pattern and, for breakable ones, colour.
pub fn assign_types(laws: &[BondType], topo: &Topology) -> TypeTable {
    let mut types: Vec<BondType> = Vec::new();
    let mut type_of: HashMap<([u64; 4], u32), u32> = HashMap::new();
    let mut used: HashSet<([u64; 4], u32, u32)> = HashSet::new();
    let mut bond_type = Vec::with_capacity(laws.len());
    for (law, &(i, j)) in laws.iter().zip(&topo.pairs) {
        let key = law_bits(law);
        let colour = if law.rmax.is_some() {
            let mut c = 0u32;
            while used.contains(&(key, i, c)) || used.contains(&(key, j, c)) {
                c += 1;
            }
            used.insert((key, i, c));
            used.insert((key, j, c));
            c
        } else {
            0
        };
        let t = *type_of.entry((key, colour)).or_insert_with(|| {
            types.push(*law);
            types.len() as u32 - 1
        });
        bond_type.push(t);
    }
    TypeTable { types, bond_type }
}

/// Bin index of each value: sorted values are cut greedily into bins whose largest member is
/// at most (1 + 2 tol) times the smallest (non-negative values).
fn bins(values: &[f64], tol: f64) -> Vec<u32> {
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut out = vec![0u32; values.len()];
    let mut bin = 0u32;
    let mut start: Option<f64> = None;
    for &i in &idx {
        let v = values[i];
        match start {
            Some(s) if v <= s * (1.0 + 2.0 * tol) => {}
            Some(_) => {
                bin += 1;
                start = Some(v);
            }
            None => start = Some(v),
        }
        out[i] = bin;
    }
    out
}

/// Middle of the range of `values[members]`.
fn middle(values: &[f64], members: &[usize]) -> f64 {
    let (lo, hi) = members
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
            (a.min(values[m]), b.max(values[m]))
        });
    0.5 * (lo + hi)
}

/// Per-bond laws with K, r0 and the critical strain binned at relative tolerance `tol`; the
/// critical length and contact onset of each bin follow from its r0.
pub fn binned_laws(
    bonds: &Bonds,
    topo: &Topology,
    ctx: &Ctx,
    floor: f64,
    tol: f64,
) -> Vec<BondType> {
    let n = bonds.len();
    let k: Vec<f64> = (0..n).map(|b| 0.5 * bonds.stiffness(b)).collect();
    let sc: Vec<f64> = match ctx.breaks {
        Some(state) => (0..n).map(|b| state.critical_strain(topo, b)).collect(),
        None => vec![0.0; n],
    };
    let (bk, br, bs) = (bins(&k, tol), bins(&topo.r0, tol), bins(&sc, tol));
    let mut members: HashMap<(u32, u32, u32), Vec<usize>> = HashMap::new();
    for b in 0..n {
        members.entry((bk[b], br[b], bs[b])).or_default().push(b);
    }
    let contact = bonds.contact();
    let mut laws = vec![
        BondType {
            k: 0.0,
            r0: 0.0,
            rmax: None,
            onset: None
        };
        n
    ];
    for m in members.values() {
        let r0 = middle(&topo.r0, m);
        let l_eff = r0.max(floor);
        let law = BondType {
            k: middle(&k, m),
            r0,
            rmax: ctx.breaks.map(|_| r0 + middle(&sc, m) * l_eff),
            onset: contact.map(|c| c.strain * l_eff),
        };
        for &b in m {
            laws[b] = law;
        }
    }
    laws
}

/// Largest relative difference of a coefficient between two law tables.
fn max_rel(a: &[BondType], b: &[BondType], f: impl Fn(&BondType) -> Option<f64>) -> f64 {
    a.iter()
        .zip(b)
        .filter_map(|(x, y)| Some((f(x)?, f(y)?)))
        .map(|(x, y)| if x == y { 0.0 } else { (x - y).abs() / x.abs() })
        .fold(0.0, f64::max)
}

/// Per-atom bond forces and the total bond energy of `laws` at positions x (all bonds intact).
fn forces(
    laws: &[BondType],
    topo: &Topology,
    x: &[Vector3<f64>],
    kappa: f64,
) -> (Vec<Vector3<f64>>, f64) {
    let mut f = vec![Vector3::zeros(); x.len()];
    let mut e = 0.0;
    for (law, &(i, j)) in laws.iter().zip(&topo.pairs) {
        let d = x[j as usize] - x[i as usize];
        let r = d.norm();
        if r > 0.0 {
            let fi = d * (law.tension(r, kappa) / r);
            f[i as usize] += fi;
            f[j as usize] -= fi;
        }
        e += law.energy(r, kappa);
    }
    (f, e)
}

/// What binning changes at one state: (max |Δf| pN, max |f| pN, ΔE zJ, E zJ).
fn binning_error(
    exact: &[BondType],
    binned: &[BondType],
    topo: &Topology,
    x: &[Vector3<f64>],
    kappa: f64,
) -> (f64, f64, f64, f64) {
    let (fe, ee) = forces(exact, topo, x, kappa);
    let (fb, eb) = forces(binned, topo, x, kappa);
    let df = fe
        .iter()
        .zip(&fb)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    let fmax = fe.iter().map(|a| a.norm()).fold(0.0, f64::max);
    (df, fmax, eb - ee, ee)
}

fn binning_note(
    tol: f64,
    exact: &[BondType],
    binned: &[BondType],
    (exact_types, binned_types): (usize, usize),
    topo: &Topology,
    x: &[Vector3<f64>],
    kappa: f64,
) -> String {
    let mut s = format!(
        "bond coefficients binned at relative tolerance {tol:e}: {binned_types} bond types \
         ({exact_types} exact); largest coefficient change K {:.2e}, r0 {:.2e}, critical length {:.2e}",
        max_rel(exact, binned, |t| Some(t.k)),
        max_rel(exact, binned, |t| Some(t.r0)),
        max_rel(exact, binned, |t| t.rmax),
    );
    let strained: Vec<Vector3<f64>> = x
        .iter()
        .map(|p| {
            Vector3::new(
                p.x * (1.0 + BIN_CHECK_STRAIN),
                p.y * (1.0 + BIN_CHECK_STRAIN),
                p.z,
            )
        })
        .collect();
    for (label, state) in [
        ("the exported state".to_string(), x),
        (
            format!("{} % biaxial strain", 100.0 * BIN_CHECK_STRAIN),
            &strained[..],
        ),
    ] {
        let (df, fmax, de, e) = binning_error(exact, binned, topo, state, kappa);
        let _ = write!(
            s,
            "; bond forces against the exact types at {label}: max |Δf| = {df:.4e} pN \
             (max |f| = {fmax:.4e} pN{}), bond energy {:+.4e} zJ of {e:.6e} zJ",
            if fmax > 0.0 {
                format!(", {:.2e} of it", df / fmax)
            } else {
                String::new()
            },
            de
        );
    }
    s
}

/// Grid of a bond table: N points from `lo` with step `h`, LAMMPS's own arithmetic.
struct Grid {
    lo: f64,
    h: f64,
    n: usize,
}

impl Grid {
    /// A grid over [lo_target, hi_target] of n points that has both `points` (the contact
    /// onset and the rest length) among its points, with a step LAMMPS recomputes bit for bit
    /// from the first and last point.
    fn new(lo_target: f64, hi_target: f64, points: Option<(f64, f64)>, n: usize) -> Self {
        let m1 = (n - 1) as f64;
        let mut h0 = (hi_target - lo_target) / m1;
        let lo = match points {
            Some((a, b)) if a > lo_target && b < hi_target && b > a => {
                // a whole number of steps between the two points, each at least h0 (so that
                // the grid still reaches hi_target), the first point at or above lo_target
                h0 = (b - a) / ((b - a) / h0).floor().max(1.0);
                a - ((a - lo_target) / h0).floor() * h0
            }
            _ => lo_target,
        };
        // LAMMPS takes delta = (r[n-1] − r[0])/(n − 1) and its points lo + i·delta: find an h
        // for which that gives back h.
        let mut h = h0;
        for _ in 0..8 {
            let next = ((lo + m1 * h) - lo) / m1;
            if next == h {
                break;
            }
            h = next;
        }
        Grid { lo, h, n }
    }

    fn r(&self, i: usize) -> f64 {
        self.lo + i as f64 * self.h
    }
}

/// The text of one bond table (LAMMPS `bond_style table` format).
fn table_text(key: &str, t: &BondType, grid: &Grid, kappa: f64) -> String {
    let mut s = format!(
        "# perinet export-lammps: bond law {key}: E = K (r - r0)^2 (+ K kappa (dr - onset)^2 below the onset)\n\
         # K = {:?}, r0 = {:?}, onset dr = {:?}, kappa = {kappa:?}\n\n{key}\nN {} EQ {:?}\n\n",
        t.k,
        t.r0,
        t.onset.unwrap_or(f64::NEG_INFINITY),
        grid.n,
        t.r0
    );
    for i in 0..grid.n {
        let r = grid.r(i);
        let _ = writeln!(
            s,
            "{} {r:?} {:?} {:?}",
            i + 1,
            t.energy(r, kappa),
            -t.tension(r, kappa)
        );
    }
    s
}

/// The lengths a table spans for bonds of a type whose bonds are now between `current.0` and
/// `current.1` long: from 2 % of ℓ = max(r0, floor) (98 % compression) to just past the
/// critical length, or to 400 % strain without breakage.
fn table_range(t: &BondType, current: (f64, f64), floor: f64) -> (f64, f64) {
    let l = t.r0.max(floor);
    let lo = (0.02 * l).min(0.5 * current.0);
    let hi = match t.rmax {
        Some(rmax) => 1.02 * rmax.max(current.1),
        None => (t.r0 + 4.0 * l).max(1.1 * current.1),
    };
    (lo, hi)
}

/// The bonds' share of an export.
pub fn lammps_part(bonds: &Bonds, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart> {
    let topo = ctx.topo;
    let mut part = LammpsPart::default();
    if bonds.is_empty() {
        return Ok(part);
    }
    let kappa = bonds.contact().map_or(0.0, |c| c.stiffness);
    let table = type_table(&mut part, bonds, ctx, settings, kappa);
    let TypeTable { types, bond_type } = order_by_law(table);
    let break_fixes = types.iter().filter(|t| t.rmax.is_some()).count();
    check_break_fixes(break_fixes, settings.max_break_types)?;
    // The data file always holds the harmonic coefficients (a data file others, and perinet
    // with bonds = "file", can read); with contact the deck then replaces the style by the
    // tables after read_data.
    part.styles.push("bond_style      harmonic".into());
    let data = data_sections(&types, &bond_type, topo);
    if bonds.contact().is_some() {
        tables(&mut part, &types, &bond_type, topo, settings, kappa)?;
    }
    part.data = data;
    part.energy = Some("ebond");
    // Ghost atoms must reach every bond partner (and, for fix bond/break, two bonds away).
    let longest = types
        .iter()
        .map(|t| t.rmax.unwrap_or(1.5 * t.r0))
        .fold(0.0f64, f64::max);
    part.ghost_reach = 2.0 * longest + 2.0;
    if break_fixes > 0 {
        crate::effects::breakage::lammps_fixes(&mut part, &types, topo);
        if bonds.contact().is_some() {
            part.warnings.push(
                "[effects.contact] with breakage: LAMMPS deletes a broken bond and its contact branch \
                 with it, where perinet keeps the contact branch of a broken bond; the runs differ \
                 once a broken bond is compressed past the onset"
                    .into(),
            );
        }
    }
    part.stats.splice(
        0..0,
        [
            ("bonds", topo.len()),
            ("bond types", types.len()),
            ("fix bond/break", break_fixes),
        ],
    );
    Ok(part)
}

/// The bond types of the export: one per bond law (each bond's own, or binned at
/// [`LammpsSettings::bin_tolerance`], with a note in `part` on what binning changes).
fn type_table(
    part: &mut LammpsPart,
    bonds: &Bonds,
    ctx: &Ctx,
    settings: &LammpsSettings,
    kappa: f64,
) -> TypeTable {
    let topo = ctx.topo;
    let exact = exact_laws(bonds, topo);
    match settings.bin_tolerance {
        None => assign_types(&exact, topo),
        Some(tol) => {
            let floor = settings.material.bond_length_floor;
            let binned = binned_laws(bonds, topo, ctx, floor, tol);
            let t = assign_types(&binned, topo);
            let exact_types = assign_types(&exact, topo).types.len();
            part.notes.push(binning_note(
                tol,
                &exact,
                &binned,
                (exact_types, t.types.len()),
                topo,
                settings.positions,
                kappa,
            ));
            t
        }
    }
}

/// Refuses more breakable bond types (`fix bond/break` commands) than `max` allows.
fn check_break_fixes(break_fixes: usize, max: usize) -> Result<()> {
    if break_fixes > max {
        return Err(Error::Other(format!(
            "breakage needs {break_fixes} bond types, hence {break_fixes} `fix bond/break` commands \
             (LAMMPS breaks bonds per type, and every bond here has its own critical length); the limit \
             is {} (--max-break-types). Each such fix loops over all bonds every step and keeps its own \
             per-atom arrays: bin the bond coefficients (--bin-tolerance, e.g. 1e-3), export without \
             breakage (--drop breakage), or raise the limit",
            max
        )));
    }
    Ok(())
}

/// The bonds' data file sections: the counts, the bond list and the harmonic coefficients of
/// each type.
fn data_sections(types: &[BondType], bond_type: &[u32], topo: &Topology) -> DataSections {
    let mut list = String::new();
    for (b, (&t, &(i, j))) in bond_type.iter().zip(&topo.pairs).enumerate() {
        let _ = writeln!(list, "{} {} {} {}", b + 1, t + 1, i + 1, j + 1);
    }
    let mut coeffs = String::new();
    for (t, ty) in types.iter().enumerate() {
        let _ = writeln!(coeffs, "{} {:?} {:?}", t + 1, ty.k, ty.r0);
    }
    DataSections {
        counts: vec![
            format!("{} bonds", topo.len()),
            format!("{} bond types", types.len()),
        ],
        coeffs: vec![("Bond Coeffs # harmonic".into(), coeffs)],
        topology: vec![("Bonds".into(), list)],
    }
}

/// Renumbers types so that those with one force law (differing only in critical length or
/// colour) are consecutive, for `bond_coeff A*B` to share a table.
fn order_by_law(t: TypeTable) -> TypeTable {
    let key = |ty: &BondType| {
        [
            ty.k.to_bits(),
            ty.r0.to_bits(),
            ty.onset.map_or(0, f64::to_bits),
        ]
    };
    let mut first: HashMap<[u64; 3], usize> = HashMap::new();
    for (i, ty) in t.types.iter().enumerate() {
        first.entry(key(ty)).or_insert(i);
    }
    let mut order: Vec<usize> = (0..t.types.len()).collect();
    order.sort_by_key(|&i| (first[&key(&t.types[i])], i));
    let mut new_of = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        new_of[old] = new as u32;
    }
    TypeTable {
        types: order.iter().map(|&i| t.types[i]).collect(),
        bond_type: t.bond_type.iter().map(|&b| new_of[b as usize]).collect(),
    }
}

/// Bond tables for the contact branch: one file per force law, `bond_coeff A*B` per run of
/// types sharing it.
fn tables(
    part: &mut LammpsPart,
    types: &[BondType],
    bond_type: &[u32],
    topo: &Topology,
    settings: &LammpsSettings,
    kappa: f64,
) -> Result<()> {
    let n = settings.bond_table_points.max(3);
    let floor = settings.material.bond_length_floor;
    let current = current_lengths(types.len(), bond_type, topo, settings.positions);
    // After read_data: replaces harmonic (coefficients are then set again, per table).
    part.settings
        .push(format!("bond_style      table linear {n}"));
    let mut start = 0;
    let mut h_max = 0.0f64;
    let mut e_bound = 0.0f64;
    let mut count = 0usize;
    while start < types.len() {
        let law = types[start];
        let end = same_law_end(types, start);
        let grid = law_grid(&types[start..end], &current[start..end], floor, n)?;
        h_max = h_max.max(grid.h);
        let bonds_here = bond_type
            .iter()
            .filter(|&&b| (start..end).contains(&(b as usize)))
            .count();
        e_bound += bonds_here as f64 * law.k * (1.0 + kappa) * grid.h * grid.h / 4.0;
        count += 1;
        let key = format!("BOND_{}", start + 1);
        let file = format!("{TABLE_DIR}/{key}.table");
        part.files
            .push((file.clone(), table_text(&key, &law, &grid, kappa)));
        let range = if end - start == 1 {
            format!("{}", start + 1)
        } else {
            format!("{}*{}", start + 1, end)
        };
        part.settings
            .push(format!("bond_coeff      {range} {file} {key}"));
        start = end;
    }
    part.notes.push(format!(
        "contact branch: bond_style table linear {n}, {count} tables in {TABLE_DIR}/ (one per \
         force law), the onset on a table point: forces as perinet's to rounding; energies \
         interpolated linearly, within {e_bound:.3e} zJ in all (largest grid step {h_max:.3e} nm)"
    ));
    part.stats.push(("bond tables", count));
    part.bounds.push((super::bounds::ELASTIC_ENERGY, e_bound));
    Ok(())
}

/// Shortest and longest current length (at positions `x`) of the bonds of each of the
/// `types` types.
fn current_lengths(
    types: usize,
    bond_type: &[u32],
    topo: &Topology,
    x: &[Vector3<f64>],
) -> Vec<(f64, f64)> {
    let mut current = vec![(f64::INFINITY, 0.0f64); types];
    for (&t, &(i, j)) in bond_type.iter().zip(&topo.pairs) {
        let r = (x[j as usize] - x[i as usize]).norm();
        let c = &mut current[t as usize];
        *c = (c.0.min(r), c.1.max(r));
    }
    current
}

/// The end of the run of types from `start` that share its force law (K, r0, onset).
fn same_law_end(types: &[BondType], start: usize) -> usize {
    let law = types[start];
    let mut end = start + 1;
    while end < types.len()
        && types[end].k == law.k
        && types[end].r0 == law.r0
        && types[end].onset == law.onset
    {
        end += 1;
    }
    end
}

/// The table grid of a run of types sharing one force law (the first's), whose bonds are
/// now `current` long (shortest, longest per type), with `n` points: over every type's
/// [`table_range`], the onset and r0 on grid points. Refused when it would not start above
/// zero length or not hold the bonds' current lengths.
fn law_grid(run: &[BondType], current: &[(f64, f64)], floor: f64, n: usize) -> Result<Grid> {
    let law = run[0];
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (t, &c) in run.iter().zip(current) {
        let (a, b) = table_range(t, c, floor);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let grid = Grid::new(lo, hi, law.onset.map(|o| (law.r0 + o, law.r0)), n);
    let shortest = current.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let covered = grid.lo <= shortest && grid.r(n - 1) >= hi * (1.0 - 1e-12);
    if !(grid.lo > 0.0 && grid.h > 0.0 && grid.h.is_finite() && covered) {
        return Err(Error::Other(format!(
            "the contact branch needs a bond table for K = {:?}, r0 = {:?} from {:?} to {:?} nm \
             that starts above zero length and holds the bonds' current lengths ({:?} nm): a \
             bond of zero rest length, or too few points (--bond-table-points {n})?",
            law.k, law.r0, lo, hi, shortest
        )));
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_no_wider_than_twice_the_tolerance() {
        let v = [1.0, 1.0015, 1.003, 1.0021, 2.0, 0.0, 0.0];
        let b = bins(&v, 1e-3);
        assert_eq!(b[0], b[1]);
        assert_ne!(b[0], b[2]);
        assert_eq!(b[2], b[3]);
        assert_eq!(b[5], b[6]);
        assert_ne!(b[4], b[3]);
    }

    #[test]
    fn the_grid_has_the_kink_the_rest_length_and_lammps_steps() {
        let g = Grid::new(0.02, 1.4, Some((0.9, 1.0)), 1001);
        for p in [0.9, 1.0] {
            let m = ((p - g.lo) / g.h).round() as usize;
            assert!((g.r(m) - p).abs() < 1e-14, "{p}: {}", g.r(m));
        }
        assert!(g.lo >= 0.02 - 1e-15 && g.lo < 0.02 + g.h && g.r(g.n - 1) >= 1.4 - 1e-12);
        let (first, last) = (g.r(0), g.r(g.n - 1));
        assert_eq!((last - first) / (g.n - 1) as f64, g.h);
    }

    #[test]
    fn table_force_is_minus_energy_gradient() {
        let t = BondType {
            k: 10.0,
            r0: 1.0,
            rmax: None,
            onset: Some(-0.1),
        };
        for r in [0.5, 0.85, 0.95, 1.0, 1.2] {
            let h = 1e-6;
            let fd = (t.energy(r + h, 10.0) - t.energy(r - h, 10.0)) / (2.0 * h);
            assert!((fd - t.tension(r, 10.0)).abs() < 1e-6, "r = {r}");
        }
    }
}
