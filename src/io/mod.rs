//! Files perinet reads and writes: node tables, history CSV, VTK, JSON, LAMMPS data files and
//! decks, checkpoints, atomic writes.

pub mod atomic;
pub mod checkpoint;
pub mod dump;
pub mod lammps;
pub mod table;
pub mod vtk;
