//! perinet: peridynamics of electrospun nanofibre networks with van der Waals attraction
//! between fibres, after Bobaru (2007). Units are LAMMPS `units nano` throughout.
//!
//! A scene ([`scene`]) describes a network ([`network`]), the effects it wants ([`effects`]),
//! how it is loaded and run; [`model`] assembles it, [`integrate`] steps it with velocity
//! Verlet, [`measure`] records forces across cut planes, energies and work, and [`io`] writes
//! CSV, VTK and JSON.

pub mod cli;
pub mod effects;
pub mod error;
pub mod integrate;
pub mod io;
pub mod measure;
pub mod model;
pub mod neighbours;
pub mod network;
pub mod scene;
pub mod studies;

pub use error::{Error, Result};
