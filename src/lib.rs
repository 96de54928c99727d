//! perinet: peridynamics of electrospun nanofibre networks with van der Waals attraction
//! between fibres, after Bobaru (2007). Units are LAMMPS `units nano` throughout.
//!
//! A scene ([`scene`]) describes a network ([`network`]), its [`material`], the effects it
//! wants ([`effects`], one home each) and its [`loading`]; [`model`] assembles it,
//! [`integrate`] steps it with velocity Verlet, [`measure`] records forces across cut planes,
//! energies and work, [`report`] holds the typed results behind the CLI's commands, and
//! [`io`] writes CSV, VTK, checkpoints and LAMMPS files beside the engine.

pub mod cli;
pub mod effects;
pub mod error;
pub mod integrate;
pub mod io;
pub mod loading;
pub mod material;
pub mod measure;
pub mod model;
pub mod neighbours;
pub mod network;
pub mod report;
pub mod scene;

pub use error::{Error, Result};

/// The engine that computes: crate version and a digest of its source (see `build.rs`).
/// Every run's summary carries it, and a study reuses a cached run only from the same engine.
pub const ENGINE: &str = concat!(
    "perinet ",
    env!("CARGO_PKG_VERSION"),
    "+src.",
    env!("PERINET_SOURCE_DIGEST")
);
