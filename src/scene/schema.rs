//! The scene file schema: the top level, and the sections each owner defines: the network
//! source (`network`), the material (`material`), the effects (`effects`, one section per
//! effect), the loading (`loading`), and the run and output settings defined here.
//!
//! Units are LAMMPS `units nano` throughout (nm, ns, ag, pN, zJ, MPa). Unknown keys are
//! rejected (`deny_unknown_fields`) so that a misspelt field is an error, not a silent default.
//! Range checks live beside each section (`validate` methods) and in `validate.rs`.

use crate::effects::Sections;
use crate::loading::Loading;
use crate::material::Material;
use crate::network::source::NetworkSource;
use serde::{Deserialize, Serialize};

/// The schema version this build reads.
pub const SCENE_VERSION: u32 = 1;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Schema version; must equal [`SCENE_VERSION`].
    pub version: u32,
    /// Free text shown in summaries.
    #[serde(default)]
    pub title: String,
    /// Seed of every random draw (network, crosslink map, critical strains).
    #[serde(default)]
    pub seed: u64,
    /// Accept an E, a diameter, a spacing or a horizon outside the range of any fibre (the
    /// guard against unit slips, `material::Plausible`). Not serialised when false, so that
    /// scenes without it keep their checkpoint digest.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_implausible: bool,
    pub network: NetworkSource,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub effects: Sections,
    #[serde(default)]
    pub loading: Loading,
    /// Relaxation before loading; absent, none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relax: Option<crate::integrate::relax::Relax>,
    #[serde(default)]
    pub run: Run,
    #[serde(default)]
    pub output: Output,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Simulated time (ns).
    #[serde(default = "d_duration")]
    pub duration: f64,
    /// Time step (ns); when absent, `dt_fraction` of the stable bound.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Fraction of the stable time step used when `dt` is absent.
    #[serde(default = "d_dt_fraction")]
    pub dt_fraction: f64,
    /// Which stable bound sets the step (docs/physics.md, "The stable step").
    #[serde(default)]
    pub step_bound: StepBound,
    /// Steps between rechecks of the spectral bound (`step_bound = "spectral"`; a recheck
    /// also comes early when an effect's pairs change and stiffen the network), and of the
    /// Silling–Askari bound everywhere while the step follows it (`step_follows_bound`).
    #[serde(default = "d_step_bound_recheck_every")]
    pub step_bound_recheck_every: u64,
    /// Accept a `dt` above the stable bound (with a warning).
    #[serde(default)]
    pub allow_unstable_dt: bool,
    /// Under `silling_askari` without `dt`: when a bound met during the run (an effect's
    /// interacting pairs changed: vdW contact forming) falls below the step, the step drops
    /// to `dt_fraction` of it from the next step on (it never rises again). Off, the step
    /// stays and the run fails its step check (docs/physics.md, "The stable step").
    #[serde(default = "d_true", skip_serializing_if = "is_true")]
    pub step_follows_bound: bool,
    /// Multiple time stepping (r-RESPA): the vdW forces, and their list upkeep, once every
    /// `vdw_every` steps of the other effects, applied as half kicks of `vdw_every` steps at
    /// each end of such an outer step (docs/physics.md, "Multiple time stepping"). 1, the
    /// default: every effect every step. `dt` and the stable bound are the other effects'
    /// step; the vdW forces' own bound holds the outer step. Not serialised at 1, so that
    /// scenes without it keep their checkpoint digest.
    #[serde(default = "d_one_u32", skip_serializing_if = "is_one")]
    pub vdw_every: u32,
}

fn is_true(b: &bool) -> bool {
    *b
}

fn d_one_u32() -> u32 {
    1
}

fn is_one(k: &u32) -> bool {
    *k == 1
}

/// Largest `run.vdw_every`: past a few inner steps the outer step nears half a period of the
/// stiffest bond modes, where impulse multiple time stepping resonates.
pub const MAX_VDW_EVERY: u32 = 8;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval of history rows (ns).
    #[serde(default = "d_history_every")]
    pub history_every: f64,
    /// Interval of VTK snapshots (ns); 0 = none besides `vtk_times`.
    #[serde(default = "d_vtk_every")]
    pub vtk_every: f64,
    /// Extra snapshot times (ns), e.g. the paper's 17, 45, 62, 90.
    #[serde(default)]
    pub vtk_times: Vec<f64>,
    /// Write VTK at all.
    #[serde(default = "d_true")]
    pub vtk: bool,
    /// Interval of checkpoints (ns) that `perinet run --resume` continues from; 0 = none.
    #[serde(default)]
    pub checkpoint_every: f64,
    /// File name, in the output folder, of a LAMMPS text dump written at the VTK frame steps
    /// (OVITO reads it); none by default. Not serialised when absent, so that scenes without
    /// it keep their checkpoint digest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_dump: Option<String>,
}

fn d_duration() -> f64 {
    1.0
}
/// The stable bound behind a run's step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepBound {
    /// `2/ω_max` of M⁻¹K at the current state (contact stiffness only at bonds in the contact
    /// branch), by Lanczos iteration, rechecked during the run; without `dt` the step follows
    /// it (`dt_fraction` of the bound at each recheck).
    Spectral,
    /// Silling & Askari (2005), per node, with every bond at its stiffest branch: safe
    /// without a solve, loose; the step is fixed at the reference state's bound.
    #[default]
    SillingAskari,
}

impl StepBound {
    pub fn name(self) -> &'static str {
        match self {
            StepBound::Spectral => "spectral",
            StepBound::SillingAskari => "silling_askari",
        }
    }
}

fn d_step_bound_recheck_every() -> u64 {
    100
}
fn d_dt_fraction() -> f64 {
    0.7
}
fn d_history_every() -> f64 {
    0.1
}
fn d_vtk_every() -> f64 {
    0.0
}
fn d_true() -> bool {
    true
}

impl Default for Run {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Output {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
