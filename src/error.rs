//! The library's error type: every failure a user can cause, worded for that user.
//!
//! A scene error names the file, the field and the allowed values; a file error names the
//! file and, where it can, the line.

use std::path::PathBuf;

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
    #[error("{}: field `run.dt` = {dt}: time step {dt} ns is above the stable bound {bound} ns (Silling & Askari 2005); must be at most the bound, or set `run.allow_unstable_dt = true` to run anyway", path.display())]
    UnstableStep { path: PathBuf, dt: f64, bound: f64 },
    #[error("the run went non-finite at step {step} (t = {time} ns): node {node}, {effect}; the last good state is in {}", saved.display())]
    NonFinite {
        step: u64,
        time: f64,
        node: usize,
        effect: String,
        saved: PathBuf,
    },
    #[error("the run was stopped at step {step} (t = {time} ns) before its end: {reason}")]
    Stopped {
        reason: String,
        step: u64,
        time: f64,
    },
    #[error("{0}")]
    Network(String),
    #[error("{0}")]
    Other(String),
}

impl Error {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            err: source,
        }
    }
}
