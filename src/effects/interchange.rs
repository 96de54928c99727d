//! What an effect contributes to a LAMMPS export, as data: the style commands, coefficients,
//! data-file sections and deck lines its terms need. `io::lammps` assembles the parts of a
//! model's effects into the data file and the decks, the way LAMMPS styles own their
//! `write_data` and coefficients.
//!
//! The bonds' part (type table, exact or binned, harmonic or tabulated with the contact
//! branch) is in [`bonds`]; vdW in [`vdw`], its capped LJ core as a `pair_style table` in
//! [`lj_table`].

pub mod bonds;
pub mod lj_table;
pub mod vdw;

use crate::material::Material;
use nalgebra::Vector3;

/// Names of [`LammpsPart::bounds`].
pub mod bounds {
    /// Largest bound over atoms on |Δf| of the vdW pair table (pN).
    pub const VDW_FORCE: &str = "vdw force per atom (pN)";
    /// Bound on |ΔE| of the vdW energy (zJ).
    pub const VDW_ENERGY: &str = "vdw_zJ (zJ)";
    /// Bounds on |ΔF| of the vdW part of the cut-plane forces across x = 0 and y = 0 (pN).
    pub const VDW_CUT_X: &str = "vdw cut force x0 (pN)";
    pub const VDW_CUT_Y: &str = "vdw cut force y0 (pN)";
    /// Bound on |ΔE| of the elastic energy from the bond tables (zJ).
    pub const ELASTIC_ENERGY: &str = "elastic_zJ (zJ)";
}

/// Which deck is being written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeckKind {
    /// Zero steps: per-atom forces, energies and cut-plane forces at the exported positions.
    Forces,
    /// The full scene: grips, initial velocities, breakage, time step, cut-plane history.
    Run,
}

/// What the exporter tells every effect.
pub struct LammpsSettings<'a> {
    pub deck: DeckKind,
    /// Atom type (1-based) of every node, and the node volume of each type.
    pub atom_type: &'a [u32],
    pub type_volume: &'a [f64],
    /// Largest number of `fix bond/break` commands (one per breakable bond type) to write.
    pub max_break_types: usize,
    /// Positions the data file holds (the reference state, or a deformed one).
    pub positions: &'a [Vector3<f64>],
    pub material: &'a Material,
    /// Bin bond coefficients into types at this relative tolerance (cluster decks); None:
    /// one type per distinct bit pattern.
    pub bin_tolerance: Option<f64>,
    /// Points of each `bond_style table` (contact branch) and of the `pair_style table`
    /// (capped LJ core).
    pub bond_table_points: usize,
    pub pair_table_points: usize,
}

/// Sections an effect adds to the data file.
#[derive(Debug, Clone, Default)]
pub struct DataSections {
    /// Header lines, e.g. `"12 bonds"`, `"3 bond types"`.
    pub counts: Vec<String>,
    /// Coefficient sections (title with style comment, body lines), written after `Masses`.
    pub coeffs: Vec<(String, String)>,
    /// Topology sections (title, body lines), written after `Velocities`.
    pub topology: Vec<(String, String)>,
}

/// One effect's share of a LAMMPS export.
#[derive(Debug, Clone, Default)]
pub struct LammpsPart {
    /// Style commands before `read_data`, e.g. `bond_style harmonic`.
    pub styles: Vec<String>,
    /// The `special_bonds` command, if this effect decides the 1-2 weights.
    pub special_bonds: Option<String>,
    /// Extra keyword arguments of `read_data`, e.g. `extra/special/per/atom 12`.
    pub read_data: Vec<String>,
    /// Commands after `read_data` (coefficients, pair settings).
    pub settings: Vec<String>,
    /// `neighbor` and `neigh_modify` commands, if this effect needs its own.
    pub neighbor: Vec<String>,
    /// Distance (nm) ghost atoms must reach for this effect's terms.
    pub ghost_reach: f64,
    /// LAMMPS expression of this effect's energy (thermo keyword), e.g. `ebond`.
    pub energy: Option<&'static str>,
    /// Forces deck: commands measuring this effect's part of the cut-plane forces, and
    /// `print` lines (after `run 0`) that append them to the energies file.
    pub forces_deck: Vec<String>,
    pub forces_thermo: Vec<String>,
    pub forces_prints: Vec<String>,
    /// Run deck: fixes, after the grips' and before the history's.
    pub run_fixes: Vec<String>,
    pub data: DataSections,
    pub warnings: Vec<String>,
    /// What the export did that a user should know (binning errors, pairs in the capped
    /// core): printed by the CLI and written as comments at the top of the deck.
    pub notes: Vec<String>,
    /// Extra files beside the deck (name relative to the export folder, text), e.g. tables.
    pub files: Vec<(String, String)>,
    /// Counts for the export's message: (what, how many), e.g. ("bond types", 12).
    pub stats: Vec<(&'static str, usize)>,
    /// Bounds on how far the deck's tabulated laws are from perinet's at the exported
    /// positions, by name (see [`bounds`]).
    pub bounds: Vec<(&'static str, f64)>,
}
