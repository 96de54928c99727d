//! Checkpoints: everything a run needs to continue exactly where it stopped, so that a run
//! killed at any moment and resumed writes the same history, bit for bit, as one that was
//! never interrupted. Written atomically (bincode, exact doubles), checked against the scene
//! it came from by a digest of the scene text. Each effect saves its own state.

use crate::effects::EffectState;
use crate::error::{Error, Result};
use crate::measure::History;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Bumped when the layout changes.
pub const FORMAT: u32 = 5;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// FNV-1a digest of the scene text.
    pub scene_digest: u64,
    pub step: u64,
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub f: Vec<[f64; 3]>,
    /// Under multiple time stepping (`run.vdw_every` > 1), the fast and the slow forces apart
    /// (`f` is their sum, from which neither comes back to the bit); empty otherwise.
    pub f_fast: Vec<[f64; 3]>,
    pub f_slow: Vec<[f64; 3]>,
    /// Under multiple time stepping, the lowest bound of the vdW forces alone met, and when.
    pub vdw_bound_seen: Option<(f64, f64)>,
    pub work: (f64, Option<f64>),
    pub grip_work: (f64, Option<f64>),
    pub e0: Option<f64>,
    pub bound_seen: Option<(f64, f64)>,
    /// The step where the checkpoint was taken, and its course under the spectral bound.
    #[serde(default)]
    pub step_course: Option<StepCourse>,
    /// Break state: flags and released energies per bond (empty without breakage).
    pub broken: Vec<bool>,
    pub released: Vec<f64>,
    /// Each effect's state, by effect name.
    pub effects: Vec<(String, EffectState)>,
    /// What the relaxation before loading did, if the scene has one.
    pub relax: Option<crate::integrate::relax::RelaxSummary>,
    /// The history rows and VTK frames written so far.
    pub history: History,
    pub frames: Vec<(f64, std::path::PathBuf)>,
}

/// A run's step at a checkpoint (it changes during a run under the spectral bound).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StepCourse {
    pub dt: f64,
    pub steps: u64,
    pub watch: Option<crate::integrate::StepWatch>,
}

/// FNV-1a, 64 bit: stable across Rust versions, unlike `DefaultHasher`.
pub fn digest(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub fn write(path: &Path, c: &Checkpoint) -> Result<()> {
    let bytes =
        bincode::serialize(c).map_err(|e| Error::Other(format!("{}: {e}", path.display())))?;
    super::atomic::write(path, &bytes)
}

pub fn read(path: &Path) -> Result<Checkpoint> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let c: Checkpoint = bincode::deserialize(&bytes).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        message: format!("not a perinet checkpoint of this version: {e}"),
    })?;
    if c.format != FORMAT {
        return Err(Error::Parse {
            path: path.to_path_buf(),
            message: format!("checkpoint format {} (this build reads {FORMAT})", c.format),
        });
    }
    Ok(c)
}
