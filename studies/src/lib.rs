//! The studies of Bobaru (2007) on top of the perinet engine: S1–S6, the vdW-strength ×
//! crosslink-spread map and the accuracy-versus-cost study, each one command
//! (`perinet-study NAME`, which `perinet study NAME` runs).
//!
//! A study builds its scene family from the base scenes under `scenes/` ([`scenes`]), runs
//! each member into its own folder through the engine's driver ([`run`]), reads back the
//! engine's typed results (`perinet::measure::History`, `perinet::integrate::driver::Summary`)
//! and measures them with the engine's definitions of peak force and work ([`measures`]).
//! Each study then turns what it measured into a plain data structure, and a page function of
//! that structure alone writes `README.md`: every finding sentence, every number and every
//! comparison word on it is computed from those values, with the paper's claim ([`paper`])
//! beside it, so a test can feed a page synthetic results and read what it says.
//!
//! Trust: a cached run is reused only when it came from this engine (`perinet::ENGINE`);
//! a run whose `summary.checks` failed is marked invalid in every table and figure, and no
//! finding rests on it (the page says how many were excluded and why).
//!
//! `--quick` is the reduced version the tests run: networks cut to a smaller half-width and
//! every time scaled so that the same time means the same strain.

pub mod accuracy;
pub mod biaxial;
pub mod debris;
pub mod framework;
pub mod map;
pub mod measures;
pub mod paper;
pub mod plot;
pub mod run;
pub mod s1;
pub mod s2;
pub mod s3;
pub mod s4;
pub mod s5;
pub mod s6;
pub mod scenes;
pub mod snapshots;
pub mod stats;
pub mod text;

pub use framework::{run_study, Ctx, Outcome, Report, StudyName, StudyOptions};
pub use run::{RunResult, Runner, StalePolicy};

pub use perinet::{Error, Result};
