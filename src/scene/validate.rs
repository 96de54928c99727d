//! Range checks of a parsed scene. Each failure names the field and its allowed values.

use super::schema::*;
use crate::error::{Error, Result};
use std::path::Path;

struct Checker<'a> {
    path: &'a Path,
}

impl Checker<'_> {
    fn fail(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> Error {
        Error::Invalid {
            path: self.path.to_path_buf(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
    fn positive(&self, field: &str, v: f64) -> Result<()> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, v, "a finite number > 0"))
        }
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<()> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, v, "a finite number >= 0"))
        }
    }
    fn within(&self, field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.fail(field, v, &format!("in [{lo}, {hi}]")))
        }
    }
    fn finite3(&self, field: &str, v: [f64; 3]) -> Result<()> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.fail(field, format!("{v:?}"), "three finite numbers"))
        }
    }
}

pub(super) fn validate(s: &Scene, path: &Path) -> Result<()> {
    let c = Checker { path };
    if s.version != SCENE_VERSION {
        return Err(c.fail("version", s.version, &format!("{SCENE_VERSION}")));
    }
    let spacing = match &s.network {
        NetworkSource::Generate(g) => {
            validate_generate(&c, g)?;
            Some(g.spacing)
        }
        NetworkSource::Straight(st) => {
            c.positive("network.straight.spacing", st.spacing)?;
            if st.fibres.is_empty() {
                return Err(c.fail("network.straight.fibres", "[]", "at least one fibre"));
            }
            for (i, f) in st.fibres.iter().enumerate() {
                let field = format!("network.straight.fibres[{i}]");
                c.finite3(&format!("{field}.start"), f.start)?;
                c.finite3(&format!("{field}.end"), f.end)?;
                if !f.shift.is_finite() {
                    return Err(c.fail(&format!("{field}.shift"), f.shift, "a finite number"));
                }
                let len: f64 = (0..3).map(|k| (f.end[k] - f.start[k]).powi(2)).sum::<f64>();
                if len.sqrt() < st.spacing {
                    return Err(c.fail(
                        &format!("{field}.end"),
                        format!("{:?}", f.end),
                        "at least one spacing away from `start`",
                    ));
                }
            }
            Some(st.spacing)
        }
        NetworkSource::Table(t) => {
            if let Some(sp) = t.spacing {
                c.positive("network.table.spacing", sp)?;
            }
            t.spacing
        }
        NetworkSource::Lammps(l) => {
            if let Some(sp) = l.spacing {
                c.positive("network.lammps.spacing", sp)?;
            }
            l.spacing
        }
    };

    let m = &s.material;
    c.positive("material.youngs_modulus", m.youngs_modulus)?;
    c.positive("material.diameter", m.diameter)?;
    c.positive("material.density", m.density)?;
    c.positive("material.horizon", m.horizon)?;
    c.non_negative("material.bond_length_floor", m.bond_length_floor)?;
    if let Some(sp) = spacing {
        check_horizon(path, m.horizon, sp)?;
    }

    let e = &s.effects;
    let needs_bonds = |name: &str| -> Result<()> {
        if e.bonds.is_none() {
            Err(c.fail(
                &format!("effects.{name}"),
                "present",
                "used together with [effects.bonds]",
            ))
        } else {
            Ok(())
        }
    };
    if let Some(b) = &e.breakage {
        needs_bonds("breakage")?;
        c.positive("effects.breakage.critical_strain", b.critical_strain)?;
    }
    if let Some(ct) = &e.contact {
        needs_bonds("contact")?;
        c.within("effects.contact.strain", ct.strain, -0.99, 0.0)?;
        c.non_negative("effects.contact.stiffness", ct.stiffness)?;
    }
    if let Some(v) = &e.vdw {
        c.positive("effects.vdw.alpha", v.alpha)?;
        c.positive("effects.vdw.beta", v.beta)?;
        c.positive("effects.vdw.a", v.a)?;
        c.positive("effects.vdw.strength", v.strength)?;
        c.positive("effects.vdw.cutoff", v.cutoff)?;
        c.non_negative("effects.vdw.skin", v.skin)?;
        let r0 = v.a * (v.alpha / v.beta).powf(1.0 / 6.0) * 2f64.powf(1.0 / 6.0);
        if !(v.core_radius.is_finite() && v.core_radius >= 0.0 && v.core_radius < r0) {
            return Err(c.fail(
                "effects.vdw.core_radius",
                v.core_radius,
                &format!("in [0, {r0:.6}) nm (below the LJ zero-force distance)"),
            ));
        }
        if v.cutoff <= r0 {
            return Err(c.fail(
                "effects.vdw.cutoff",
                v.cutoff,
                &format!("above the LJ zero-force distance {r0:.6} nm"),
            ));
        }
    }
    if let Some(x) = &e.crosslinks {
        needs_bonds("crosslinks")?;
        c.positive("effects.crosslinks.contact_distance", x.contact_distance)?;
        c.within("effects.crosslinks.fraction", x.fraction, 0.0, 1.0)?;
        if let Some(mean) = x.critical_strain_mean {
            c.positive("effects.crosslinks.critical_strain_mean", mean)?;
        }
        c.non_negative(
            "effects.crosslinks.critical_strain_sd",
            x.critical_strain_sd,
        )?;
    }

    let l = &s.loading;
    c.positive("loading.grip_width", l.grip_width)?;
    c.non_negative("loading.velocity", l.velocity)?;

    let r = &s.run;
    c.positive("run.duration", r.duration)?;
    if let Some(dt) = r.dt {
        c.positive("run.dt", dt)?;
        if dt > r.duration {
            return Err(c.fail("run.dt", dt, "at most `run.duration`"));
        }
    }
    if !(r.dt_fraction.is_finite() && r.dt_fraction > 0.0 && r.dt_fraction <= 1.0) {
        return Err(c.fail("run.dt_fraction", r.dt_fraction, "in (0, 1]"));
    }

    let o = &s.output;
    c.positive("output.history_every", o.history_every)?;
    c.non_negative("output.vtk_every", o.vtk_every)?;
    c.non_negative("output.checkpoint_every", o.checkpoint_every)?;
    for (i, t) in o.vtk_times.iter().enumerate() {
        c.within(&format!("output.vtk_times[{i}]"), *t, 0.0, r.duration)?;
    }
    if let Some(name) = &o.lammps_dump {
        check_dump_name(&c, name)?;
    }
    Ok(())
}

/// Files and folders a run writes into its output folder besides the dump.
const RUN_FILES: [&str; 6] = [
    "history.csv",
    "summary.json",
    "run.pvd",
    "checkpoint.bin",
    "last_good.vtp",
    "vtk",
];

/// The dump is a plain file name inside the output folder, not one of the run's own files.
fn check_dump_name(c: &Checker, name: &str) -> Result<()> {
    let plain = !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\', '\0'])
        && !RUN_FILES.contains(&name);
    if plain {
        Ok(())
    } else {
        Err(c.fail(
            "output.lammps_dump",
            format!("{name:?}"),
            &format!(
                "a file name inside the output folder (no `/`), e.g. \"traj.lammpstrj\", other than {}",
                RUN_FILES.join(", ")
            ),
        ))
    }
}

/// The horizon must hold at least one neighbour along a fibre.
pub(crate) fn check_horizon(path: &Path, horizon: f64, spacing: f64) -> Result<()> {
    if horizon < spacing {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            field: "material.horizon".into(),
            value: horizon.to_string(),
            allowed: format!(">= the node spacing {spacing} nm"),
        });
    }
    Ok(())
}

fn validate_generate(c: &Checker, g: &Generate) -> Result<()> {
    let f = "network.generate";
    c.finite3(&format!("{f}.box_min"), g.box_min)?;
    c.finite3(&format!("{f}.box_max"), g.box_max)?;
    for k in 0..3 {
        if g.box_max[k] <= g.box_min[k] {
            return Err(c.fail(
                &format!("{f}.box_max"),
                format!("{:?}", g.box_max),
                "greater than box_min in every component",
            ));
        }
    }
    c.positive(&format!("{f}.spacing"), g.spacing)?;
    c.non_negative(&format!("{f}.gamma"), g.gamma)?;
    c.positive(&format!("{f}.gamma_step"), g.gamma_step)?;
    // A node at the far face retries with γ ← γ − b until γ reaches 0 (Algorithm 1), up to
    // γ/b times; with b = 1e-300, γ − b rounds to γ and the generator never ends. Allow at
    // most 10⁶ retries per node.
    let gamma_max = g
        .families
        .iter()
        .filter_map(|fam| fam.gamma)
        .fold(g.gamma, f64::max);
    if g.gamma_step < gamma_max * 1e-6 {
        return Err(c.fail(
            &format!("{f}.gamma_step"),
            g.gamma_step,
            &format!(
                "at least γ/10⁶ = {:e} (γ = {gamma_max}: at most 10⁶ box retries per node)",
                gamma_max * 1e-6
            ),
        ));
    }
    if g.n_max < 1 {
        return Err(c.fail(&format!("{f}.n_max"), g.n_max, "at least 1"));
    }
    c.positive(&format!("{f}.seed_band"), g.seed_band)?;
    if g.families.is_empty() {
        return Err(c.fail(&format!("{f}.families"), "[]", "at least one family"));
    }
    for (i, fam) in g.families.iter().enumerate() {
        if crate::network::generate::axis_of(&fam.direction).is_none() {
            return Err(c.fail(
                &format!("{f}.families[{i}].direction"),
                format!("{:?}", fam.direction),
                "one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\"",
            ));
        }
        if let Some(gm) = fam.gamma {
            c.non_negative(&format!("{f}.families[{i}].gamma"), gm)?;
        }
    }
    if let Some(l) = g.cut_half_width {
        c.positive(&format!("{f}.cut_half_width"), l)?;
    }
    if g.min_fibre_nodes < 1 {
        return Err(c.fail(
            &format!("{f}.min_fibre_nodes"),
            g.min_fibre_nodes,
            "at least 1",
        ));
    }
    Ok(())
}
