//! The library's error type: every failure a user can cause, worded for that user, and the
//! [`Checker`] every scene section validates its fields with.
//!
//! A scene error names the file, the field and the allowed values; a file error names the
//! file and, where it can, the line.

use std::path::{Path, PathBuf};

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    // The io error is part of the message, not a separate cause: printing the chain would
    // say it twice.
    #[error("{}: {err}", path.display())]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("{}: field `{field}` = {value}: must be {allowed}", path.display())]
    Invalid {
        path: PathBuf,
        field: String,
        value: String,
        allowed: String,
    },
    #[error("{}: line {line}: {message}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: field `run.dt` = {dt}: time step {dt} ns is above the stable bound {bound} ns (run.step_bound = \"{kind}\") at the reference state; must be at most the bound, or set `run.allow_unstable_dt = true` to run anyway", path.display())]
    UnstableStep {
        path: PathBuf,
        dt: f64,
        bound: f64,
        kind: &'static str,
    },
    /// A run that completed and wrote its outputs but failed its own checks (exit status 3).
    #[error("the run failed its checks ({failed}); its outputs are in {}", out.display())]
    ChecksFailed { failed: String, out: PathBuf },
    #[error("the run went non-finite at step {} (t = {} ns): node {}, {}; the last good state is in {}", failure.step, failure.time, failure.node, failure.effect, saved.display())]
    NonFinite { failure: NonFinite, saved: PathBuf },
    /// What a LAMMPS deck cannot express, for a scene file.
    #[error("{}: {what}", path.display())]
    Unsupported { path: PathBuf, what: String },
    #[error("the run was stopped at step {step} (t = {time} ns) before its end: {reason}")]
    Stopped {
        reason: String,
        step: u64,
        time: f64,
    },
    #[error("{0}")]
    Network(String),
    #[error(transparent)]
    Vtk(#[from] crate::io::vtk::VtkError),
    #[error("{0}")]
    Other(String),
}

/// A force evaluation that went non-finite: the step, the first bad node and the effect
/// behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    pub step: u64,
    pub time: f64,
    pub node: usize,
    pub effect: String,
}

impl Error {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            err: source,
        }
    }
}

/// Range checks of scene fields: each failure names the file, the field and what is allowed.
pub struct Checker<'a> {
    pub path: &'a Path,
}

impl Checker<'_> {
    pub fn fail(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> Error {
        Error::Invalid {
            path: self.path.to_path_buf(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
    pub fn positive(&self, field: &str, v: f64) -> Result<()> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, v, "a finite number > 0"))
        }
    }
    pub fn non_negative(&self, field: &str, v: f64) -> Result<()> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, v, "a finite number >= 0"))
        }
    }
    /// `v` in the half-open (0, hi]; `unit` follows the range in the message (e.g. " (times
    /// the run's step)"), empty for none.
    pub fn in_zero_to(&self, field: &str, v: f64, hi: f64, unit: &str) -> Result<()> {
        if v.is_finite() && v > 0.0 && v <= hi {
            Ok(())
        } else {
            Err(self.fail(field, v, &format!("in (0, {hi}]{unit}")))
        }
    }
    pub fn within(&self, field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.fail(field, v, &format!("in [{lo}, {hi}]")))
        }
    }
    pub fn finite3(&self, field: &str, v: [f64; 3]) -> Result<()> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.fail(field, format!("{v:?}"), "three finite numbers"))
        }
    }
}
