//! Range checks of a parsed scene: each section checks its own fields; this file checks the
//! top level, the run and output settings, and what ties sections together.

use super::schema::*;
use crate::error::{Checker, Error, Result};
use crate::material::LENGTH;
use crate::network::source::NetworkSource;
use std::path::Path;

pub(super) fn validate(s: &Scene, path: &Path) -> Result<()> {
    let c = Checker { path };
    if s.version != SCENE_VERSION {
        return Err(c.fail("version", s.version, &format!("{SCENE_VERSION}")));
    }
    let spacing = s.network.validate(&c)?;
    s.material.validate(&c)?;
    if !s.allow_implausible {
        s.material.check_plausible(&c)?;
        if let Some(sp) = spacing {
            LENGTH.check(&c, &format!("{}.spacing", network_field(&s.network)), sp)?;
        }
    }
    if let Some(sp) = spacing {
        check_horizon(path, s.material.horizon, sp)?;
    }
    s.effects.validate(&c)?;
    s.loading.validate(&c)?;
    if let Some(r) = &s.relax {
        r.validate(&c)?;
    }
    validate_run(&c, &s.run)?;
    if s.run.vdw_every > 1 && s.effects.vdw.is_none() {
        return Err(c.fail(
            "run.vdw_every",
            s.run.vdw_every,
            "1 in a scene without `[effects.vdw]` (the vdW forces are what it spaces out)",
        ));
    }
    validate_output(&c, &s.output, s.run.duration)
}

fn validate_run(c: &Checker, r: &Run) -> Result<()> {
    c.positive("run.duration", r.duration)?;
    if let Some(dt) = r.dt {
        c.positive("run.dt", dt)?;
        if dt > r.duration {
            return Err(c.fail("run.dt", dt, "at most `run.duration`"));
        }
    }
    c.in_zero_to("run.dt_fraction", r.dt_fraction, 1.0, "")?;
    if !(1..=1_000_000).contains(&r.step_bound_recheck_every) {
        return Err(c.fail(
            "run.step_bound_recheck_every",
            r.step_bound_recheck_every,
            "1 to 1,000,000 steps",
        ));
    }
    if !(1..=MAX_VDW_EVERY).contains(&r.vdw_every) {
        return Err(c.fail(
            "run.vdw_every",
            r.vdw_every,
            &format!("1 to {MAX_VDW_EVERY} steps"),
        ));
    }
    if r.vdw_every > 1 && r.step_bound != StepBound::SillingAskari {
        return Err(c.fail(
            "run.vdw_every",
            r.vdw_every,
            "1 with `run.step_bound = \"spectral\"` (multiple time stepping takes the \
             Silling–Askari bound)",
        ));
    }
    Ok(())
}

fn validate_output(c: &Checker, o: &Output, duration: f64) -> Result<()> {
    c.positive("output.history_every", o.history_every)?;
    c.non_negative("output.vtk_every", o.vtk_every)?;
    c.non_negative("output.checkpoint_every", o.checkpoint_every)?;
    for (i, t) in o.vtk_times.iter().enumerate() {
        c.within(&format!("output.vtk_times[{i}]"), *t, 0.0, duration)?;
    }
    if let Some(name) = &o.lammps_dump {
        check_dump_name(c, name)?;
    }
    Ok(())
}

/// Files and folders a run writes into its output folder besides the dump.
const RUN_FILES: [&str; 7] = [
    "history.csv",
    "summary.json",
    "run.pvd",
    "checkpoint.bin",
    "last_good.vtp",
    "relax.csv",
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

/// The scene's name of a network section, e.g. `network.table`.
pub(crate) fn network_field(n: &NetworkSource) -> &'static str {
    match n {
        NetworkSource::Generate(_) => "network.generate",
        NetworkSource::Straight(_) => "network.straight",
        NetworkSource::Table(_) => "network.table",
        NetworkSource::Lammps(_) => "network.lammps",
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
