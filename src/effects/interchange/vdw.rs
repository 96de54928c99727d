//! vdW in a LAMMPS export. Without a capped core (`core_radius = 0`): `pair_style lj/cut` with
//! σ = a (α/β)^{1/6} and ε = strength β² V_p V_q/(4α) per atom-type pair (or the scene's own
//! ε, σ times strength), which is perinet's law to a few ulp. With the core (the default): the
//! capped law as a `pair_style table` ([`super::lj_table`]). Either way intra-fibre pairs are
//! excluded by molecule and crosslink-bonded pairs by `special_bonds`.

use super::lj_table::{PairTable, TABLE_FILE};
use super::{LammpsPart, LammpsSettings};
use crate::effects::vdw::{BondedPairs, Vdw};
use crate::effects::Ctx;
use crate::error::{Error, Result};
use crate::network::topology::BondKind;
use nalgebra::Vector3;

/// A pair of nodes (i < j) and their distance (nm).
pub type Pair = (u32, u32, f64);

/// Pairs of nodes of different fibres that LJ acts on closer than `r` at positions `x`: not
/// joined by an intact crosslink bond (by any crosslink bond with `exclude_always`, by one
/// whose broken pair has not yet separated with `exclude_until_separated`), or any with
/// `include`.
pub fn lj_pairs_within(v: &Vdw, ctx: &Ctx, x: &[Vector3<f64>], r: f64) -> Vec<Pair> {
    let topo = ctx.topo;
    let fibre = &ctx.net.fibre;
    let excluded = |b: usize| match v.rule {
        BondedPairs::Include => false,
        BondedPairs::ExcludeAlways => true,
        BondedPairs::ExcludeWhileBonded => !ctx.breaks.is_some_and(|s| s.is_broken(b)),
        BondedPairs::ExcludeUntilSeparated => !v.separated(b),
    };
    crate::neighbours::pairs_within(x, r)
        .into_iter()
        .filter(|&(i, j)| fibre[i as usize] != fibre[j as usize])
        .filter(|&(i, j)| {
            !topo
                .between(i as usize, j as usize)
                .is_some_and(|b| topo.kind[b] == BondKind::Crosslink && excluded(b))
        })
        .map(|(i, j)| (i, j, (x[j as usize] - x[i as usize]).norm()))
        .collect()
}

pub fn lammps_part(v: &Vdw, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart> {
    let mut part = LammpsPart::default();
    let p = v.section();
    let f12 = match v.rule {
        BondedPairs::Include => "1.0",
        _ => "0.0",
    };
    // 1-2 pairs of different fibres are crosslink-bonded pairs; along a fibre the molecule
    // exclusion removes every pair anyway. Coulomb weights match so that LAMMPS keeps only
    // 1-2 special lists (1-3 and 1-4 weights of 1 need none).
    part.special_bonds = Some(format!(
        "special_bonds   lj {f12} 1.0 1.0 coul {f12} 1.0 1.0"
    ));
    if v.law.r_core > 0.0 {
        core_table(&mut part, v, ctx, settings)?;
    } else {
        part.styles
            .push(format!("pair_style      lj/cut {:?}", p.cutoff));
        let sigma = match (p.epsilon, p.sigma) {
            (Some(_), Some(s)) => s,
            _ => p.a * (p.alpha / p.beta).powf(1.0 / 6.0),
        };
        for (i, vi) in settings.type_volume.iter().enumerate() {
            for (j, vj) in settings.type_volume.iter().enumerate().skip(i) {
                let eps = match p.epsilon {
                    Some(e) => p.strength * e,
                    None => p.strength * p.beta * p.beta * vi * vj / (4.0 * p.alpha),
                };
                part.settings.push(format!(
                    "pair_coeff      {} {} {eps:?} {sigma:?}",
                    i + 1,
                    j + 1
                ));
            }
        }
        part.settings.push(format!(
            "pair_modify     shift {}",
            if p.shift { "yes" } else { "no" }
        ));
    }
    part.neighbor = vec![
        format!("neighbor        {:?} bin", p.skin),
        "neigh_modify    every 1 delay 0 check yes exclude molecule/intra all".into(),
    ];
    part.energy = Some("evdwl");
    part.forces_deck = vec![
        "compute         vdwx negx group/group posx pair yes".into(),
        "compute         vdwy negy group/group posy pair yes".into(),
    ];
    part.forces_thermo = vec!["c_vdwx[1]".into(), "c_vdwy[2]".into()];
    for (plane, c) in [("x0", "vdwx"), ("y0", "vdwy")] {
        part.forces_prints.push(format!(
            "cut_force_vdw_{plane}_pN $(c_{c}[1]:%.17g) $(c_{c}[2]:%.17g) $(c_{c}[3]:%.17g)"
        ));
    }
    Ok(part)
}

/// How far the table's forces and energy may be from the law at positions x: the largest
/// per-atom sum of pair bounds, the energy bound and the bounds on the vdW cut-plane forces
/// (pairs across a plane by reference position; internal pairs cancel in LAMMPS's sum).
pub fn table_bounds(
    table: &PairTable,
    v: &Vdw,
    ctx: &Ctx,
    x: &[Vector3<f64>],
) -> Vec<(&'static str, f64)> {
    use super::bounds::*;
    let (vol, x0) = (ctx.volume, &ctx.net.x0);
    let mut per_atom = vec![0.0f64; x.len()];
    let (mut energy, mut cut) = (0.0, [0.0f64; 2]);
    for (i, j, r) in lj_pairs_within(v, ctx, x, table.cut) {
        let (i, j) = (i as usize, j as usize);
        let vv = vol[i] * vol[j];
        let b = table.force_bound(r * r) * vv;
        per_atom[i] += b;
        per_atom[j] += b;
        energy += table.energy_bound(r * r) * vv;
        for (k, c) in cut.iter_mut().enumerate() {
            if (x0[i][k] < 0.0) != (x0[j][k] < 0.0) {
                *c += b;
            }
        }
    }
    vec![
        (VDW_FORCE, per_atom.iter().copied().fold(0.0, f64::max)),
        (VDW_ENERGY, energy),
        (VDW_CUT_X, cut[0]),
        (VDW_CUT_Y, cut[1]),
    ]
}

/// The pair table an export at positions `x` writes (its inner radius is below the closest
/// LJ-active pair there), with the LJ-active pairs inside the core.
pub fn pair_table(
    v: &Vdw,
    ctx: &Ctx,
    x: &[Vector3<f64>],
    points: usize,
) -> Result<(PairTable, Vec<Pair>)> {
    let inside = lj_pairs_within(v, ctx, x, v.law.r_core);
    let closest = inside.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    if closest == 0.0 {
        let (i, j, _) = inside.iter().find(|p| p.2 == 0.0).expect("a zero distance");
        return Err(Error::Other(format!(
            "atoms {} and {} (nodes {i} and {j}) coincide and LJ acts between them: LAMMPS's pair \
             table starts above r = 0 (perinet gives such a pair no force); move them apart or \
             bond them",
            i + 1,
            j + 1
        )));
    }
    Ok((PairTable::new(v.law, closest, points), inside))
}

/// The capped law as `pair_style table linear N`: one table per atom-type pair (the law per V²
/// times V_i V_j), all in [`TABLE_FILE`].
fn core_table(part: &mut LammpsPart, v: &Vdw, ctx: &Ctx, settings: &LammpsSettings) -> Result<()> {
    let law = v.law;
    let (table, inside) = pair_table(v, ctx, settings.positions, settings.pair_table_points)?;
    let closest = inside.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let vols = settings.type_volume;
    let mut text = String::new();
    let mut vv_max = 0.0f64;
    for (i, vi) in vols.iter().enumerate() {
        for (j, vj) in vols.iter().enumerate().skip(i) {
            let key = format!("VDW_{}_{}", i + 1, j + 1);
            text.push_str(&table.text(&key, vi * vj));
            text.push('\n');
            vv_max = vv_max.max(vi * vj);
            part.settings.push(format!(
                "pair_coeff      {} {} {TABLE_FILE} {key}",
                i + 1,
                j + 1
            ));
        }
    }
    part.files.push((TABLE_FILE.into(), text));
    part.styles
        .push(format!("pair_style      table linear {}", table.n));
    let core2 = law.r_core * law.r_core;
    let bound_core = table.force_bound(core2 * (1.0 - 1e-12)) * vv_max;
    let bound_lj = table.force_bound(core2) * vv_max;
    let inside_text = if closest.is_finite() {
        format!(
            "{} LJ pairs are inside the core at the exported state (closest {closest:.4} nm, its \
             force within {:.2e} pN of the law): the table holds their force at its core value \
             ({:.6e} pN per V_i V_j) as perinet does",
            inside.len(),
            table.force_bound(closest * closest) * vv_max,
            -law.de_dr(law.r_core),
        )
    } else {
        "no LJ pair is inside the core at the exported state; pairs that come closer during a run \
         get the capped force, as in perinet"
            .to_string()
    };
    let bounds = table_bounds(&table, v, ctx, settings.positions);
    let b = |name: &str| {
        bounds
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(0.0, |(_, v)| *v)
    };
    part.notes.push(format!(
        "capped LJ core (core_radius = {} nm): pair_style table linear {} written from perinet's law, \
         from r = {:.4e} nm to the cut-off {} nm, the core radius on a table point; {inside_text}; a \
         pair closer than {:.4e} nm stops LAMMPS (\"Pair distance < table inner cutoff\"). \
         Interpolation (linear in r²): a pair force is within {bound_lj:.2e} pN of the law just \
         outside the core, {bound_core:.2e} pN just inside it; at the exported state no atom's vdW \
         force moves by more than {:.2e} pN and the vdW energy by more than {:.2e} zJ",
        law.r_core,
        table.n,
        table.inner,
        law.cutoff,
        table.inner,
        b(super::bounds::VDW_FORCE),
        b(super::bounds::VDW_ENERGY),
    ));
    part.stats.push(("LJ pairs inside the core", inside.len()));
    part.bounds
        .extend(table_bounds(&table, v, ctx, settings.positions));
    Ok(())
}
