//! Files perinet reads and writes: node tables, history CSV, VTK, JSON, atomic writes.

pub mod atomic;
pub mod checkpoint;
pub mod table;
pub mod vtk;
