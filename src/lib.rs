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
pub mod studies;

pub use error::{Error, Result};
