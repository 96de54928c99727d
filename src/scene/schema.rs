//! The scene file schema: every section and field a scene may hold, with its default.
//!
//! Units are LAMMPS `units nano` throughout (nm, ns, ag, pN, zJ, MPa). Unknown keys are
//! rejected (`deny_unknown_fields`) so that a misspelt field is an error, not a silent default.
//! Range checks live in `validate.rs`; this file only says what can be written.

use serde::{Deserialize, Serialize};

/// The schema version this build reads.
pub const SCENE_VERSION: u32 = 1;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Schema version; must equal [`SCENE_VERSION`].
    pub version: u32,
    /// Free text shown in summaries.
    #[serde(default)]
    pub title: String,
    /// Seed of every random draw (network, crosslink map, critical strains).
    #[serde(default)]
    pub seed: u64,
    pub network: NetworkSource,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub effects: Effects,
    #[serde(default)]
    pub loading: Loading,
    #[serde(default)]
    pub run: Run,
    #[serde(default)]
    pub output: Output,
}

/// Where the fibre network comes from. Exactly one variant, written as a sub-table,
/// e.g. `[network.generate]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum NetworkSource {
    /// Algorithm 1 of the paper.
    Generate(Generate),
    /// A node table: CSV with header `fibre,x,y,z`, nodes in order along each fibre.
    Table(Table),
    /// Straight fibres between given end points (tests, S1).
    Straight(Straight),
    /// A LAMMPS data file (atoms with molecule ids = fibres).
    Lammps(LammpsData),
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generate {
    /// Growth box lower corner (nm).
    #[serde(default = "d_box_min")]
    pub box_min: [f64; 3],
    /// Growth box upper corner (nm).
    #[serde(default = "d_box_max")]
    pub box_max: [f64; 3],
    /// Node spacing Δ along a fibre (nm).
    #[serde(default = "d_spacing")]
    pub spacing: f64,
    /// Waviness γ (standard deviation of the random direction perturbation).
    #[serde(default = "d_gamma")]
    pub gamma: f64,
    /// Reduction b of γ per retry when a new node falls outside the box.
    #[serde(default = "d_gamma_step")]
    pub gamma_step: f64,
    /// Largest number of nodes in one fibre.
    #[serde(default = "d_n_max")]
    pub n_max: usize,
    /// Depth of the band at the start face in which seeds are drawn (nm).
    #[serde(default = "d_seed_band")]
    pub seed_band: f64,
    /// Fibre families: growth direction and number of fibres.
    #[serde(default = "d_families")]
    pub families: Vec<Family>,
    /// Rotate each fibre about the z axis through the box centre by θ ~ U[0, π].
    #[serde(default = "d_true")]
    pub rotate: bool,
    /// Half-width l of the cut [-l,l]² (nm); none keeps the whole box.
    #[serde(default)]
    pub cut_half_width: Option<f64>,
    /// Pieces of fibre with fewer nodes than this after the cut are dropped.
    #[serde(default = "d_min_fibre_nodes")]
    pub min_fibre_nodes: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Family {
    /// Growth direction: "+x", "-x", "+y", "-y", "+z", "-z".
    pub direction: String,
    pub count: usize,
    /// Waviness of this family; defaults to the generator's γ.
    #[serde(default)]
    pub gamma: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Path of the CSV, relative to the scene file.
    pub path: String,
    /// Nominal node spacing used for node volumes V = A Δ (nm); defaults to the mean
    /// segment length of the table.
    #[serde(default)]
    pub spacing: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Straight {
    /// Node spacing Δ (nm).
    pub spacing: f64,
    pub fibres: Vec<StraightFibre>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StraightFibre {
    pub start: [f64; 3],
    pub end: [f64; 3],
    /// Shift of all nodes along the fibre axis (nm), e.g. Δ/2 for the S1 "shifted" case.
    #[serde(default)]
    pub shift: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LammpsData {
    /// Path of the data file, relative to the scene file.
    pub path: String,
    /// Nominal node spacing for node volumes (nm); defaults to the mean fibre bond length.
    #[serde(default)]
    pub spacing: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Micromodulus {
    /// c chosen so a straight fibre under uniform strain carries exactly E·A·ε.
    Calibrated,
    /// The 1-D continuum value c = 2E/(A h²).
    Continuum,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Influence {
    /// g = 1.
    Constant,
    /// g = 1 − |ξ|/h.
    Conical,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E (MPa).
    #[serde(default = "d_youngs")]
    pub youngs_modulus: f64,
    /// Fibre diameter d (nm); cross-section A = π d²/4.
    #[serde(default = "d_diameter")]
    pub diameter: f64,
    /// Density ρ (ag/nm³).
    #[serde(default = "d_density")]
    pub density: f64,
    /// Peridynamic horizon h (nm).
    #[serde(default = "d_horizon")]
    pub horizon: f64,
    #[serde(default = "d_micromodulus")]
    pub micromodulus: Micromodulus,
    #[serde(default = "d_influence")]
    pub influence: Influence,
    /// Bonds shorter than this (nm) act as if this long, for stiffness and critical stretch.
    #[serde(default = "d_bond_floor")]
    pub bond_length_floor: f64,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Linear microelastic bonds along fibres (and at bonded crossovers).
    #[serde(default)]
    pub bonds: Option<BondsEffect>,
    /// Irreversible breakage of bonds at a critical strain.
    #[serde(default)]
    pub breakage: Option<Breakage>,
    /// Contact repulsion in compression.
    #[serde(default)]
    pub contact: Option<Contact>,
    /// van der Waals (LJ 12-6) between nodes of different fibres.
    #[serde(default)]
    pub vdw: Option<Vdw>,
    /// Bonds at crossovers.
    #[serde(default)]
    pub crosslinks: Option<Crosslinks>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondsEffect {}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Breakage {
    /// Critical strain s_c of fibre bonds.
    #[serde(default = "d_sc")]
    pub critical_strain: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Bond strain below which the contact branch acts (negative).
    #[serde(default = "d_contact_strain")]
    pub strain: f64,
    /// Extra stiffness of the contact branch, as a multiple of the bond stiffness.
    #[serde(default = "d_contact_stiffness")]
    pub stiffness: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BondedPairs {
    /// No LJ between nodes joined by a crosslink bond while the bond holds; LJ acts once it
    /// breaks (what LAMMPS `special_bonds lj 0` with `fix bond/break` does).
    ExcludeWhileBonded,
    /// No LJ between nodes that were ever joined by a crosslink bond.
    ExcludeAlways,
    /// LJ between every pair of nodes of different fibres, bonded or not (the paper's words).
    Include,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vdw {
    /// Repulsive coefficient α (zJ/nm⁶ before `strength`).
    #[serde(default = "d_one")]
    pub alpha: f64,
    /// Attractive coefficient β (zJ/nm⁶ before `strength`).
    #[serde(default = "d_one")]
    pub beta: f64,
    /// Length a (nm).
    #[serde(default = "d_lj_a")]
    pub a: f64,
    /// Multiplier of α and β together (keeps the zero-force distance).
    #[serde(default = "d_one")]
    pub strength: f64,
    /// Cut-off radius (nm).
    #[serde(default = "d_cutoff")]
    pub cutoff: f64,
    /// Verlet skin (nm): the list holds pairs within cutoff+skin, rebuilt when a node has
    /// moved more than skin/2.
    #[serde(default = "d_skin")]
    pub skin: f64,
    /// Below this distance (nm) the LJ force is held at its value there (0 = raw LJ).
    #[serde(default = "d_core")]
    pub core_radius: f64,
    /// Shift the energy to zero at the cut-off.
    #[serde(default)]
    pub shift: bool,
    #[serde(default = "d_bonded_pairs")]
    pub bonded_pairs: BondedPairs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NegativeDraw {
    /// A draw below zero becomes zero: the crosslink breaks at its first stretch.
    Zero,
    /// Draw again until non-negative.
    Redraw,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrawPer {
    /// One critical strain for all bonds of a crossover.
    Crossover,
    /// One draw per crosslink bond.
    Bond,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crosslinks {
    /// Fibre centre lines closer than this touch (nm); default: the LJ zero-force distance.
    #[serde(default = "d_contact_distance")]
    pub contact_distance: f64,
    /// Fraction of crossovers that are bonded, chosen at random.
    #[serde(default = "d_one")]
    pub fraction: f64,
    /// Mean critical strain of crosslink bonds; defaults to the fibre s_c.
    #[serde(default)]
    pub critical_strain_mean: Option<f64>,
    /// Standard deviation of the crosslink critical strain.
    #[serde(default)]
    pub critical_strain_sd: f64,
    #[serde(default = "d_negative_draw")]
    pub negative_draw: NegativeDraw,
    #[serde(default = "d_draw_per")]
    pub draw_per: DrawPer,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadMode {
    /// Grips at all four side faces.
    Biaxial,
    /// Grips at the faces normal to x only.
    Uniaxial,
    /// No grips.
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripConstraint {
    /// Only the velocity component normal to the gripped face is prescribed.
    Normal,
    /// All three components are prescribed (tangential ones as the initial profile).
    Clamped,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialVelocity {
    /// Linear from −v0 at one grip to +v0 at the other, in each loaded direction.
    Linear,
    /// At rest (grips still move).
    Zero,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    #[serde(default = "d_load_mode")]
    pub mode: LoadMode,
    /// Nodes within this distance (nm) of a loaded face belong to its grip.
    #[serde(default = "d_grip_width")]
    pub grip_width: f64,
    /// Grip speed v0 (nm/ns) of each face.
    #[serde(default = "d_one")]
    pub velocity: f64,
    #[serde(default = "d_initial_velocity")]
    pub initial_velocity: InitialVelocity,
    #[serde(default = "d_grip_constraint")]
    pub constraint: GripConstraint,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Simulated time (ns).
    #[serde(default = "d_duration")]
    pub duration: f64,
    /// Time step (ns); when absent, `dt_fraction` of the stable bound.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Fraction of the stable time step used when `dt` is absent.
    #[serde(default = "d_dt_fraction")]
    pub dt_fraction: f64,
    /// Accept a `dt` above the stable bound (with a warning).
    #[serde(default)]
    pub allow_unstable_dt: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval of history rows (ns).
    #[serde(default = "d_history_every")]
    pub history_every: f64,
    /// Interval of VTK snapshots (ns); 0 = none besides `vtk_times`.
    #[serde(default = "d_vtk_every")]
    pub vtk_every: f64,
    /// Extra snapshot times (ns), e.g. the paper's 17, 45, 62, 90.
    #[serde(default)]
    pub vtk_times: Vec<f64>,
    /// Write VTK at all.
    #[serde(default = "d_true")]
    pub vtk: bool,
    /// Interval of checkpoints (ns) that `perinet run --resume` continues from; 0 = none.
    #[serde(default)]
    pub checkpoint_every: f64,
    /// File name, in the output folder, of a LAMMPS text dump written at the VTK frame steps
    /// (OVITO reads it); none by default. Not serialised when absent, so that scenes without
    /// it keep their checkpoint digest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_dump: Option<String>,
}

fn d_box_min() -> [f64; 3] {
    [-300.0, -300.0, -2.5]
}
fn d_box_max() -> [f64; 3] {
    [300.0, 300.0, 2.5]
}
fn d_spacing() -> f64 {
    1.0
}
fn d_gamma() -> f64 {
    0.15
}
fn d_gamma_step() -> f64 {
    0.01
}
fn d_n_max() -> usize {
    2000
}
fn d_seed_band() -> f64 {
    1.0
}
fn d_families() -> Vec<Family> {
    ["+x", "+y", "-x", "-y"]
        .iter()
        .map(|d| Family {
            direction: d.to_string(),
            count: 25,
            gamma: None,
        })
        .collect()
}
fn d_true() -> bool {
    true
}
fn d_min_fibre_nodes() -> usize {
    2
}
fn d_youngs() -> f64 {
    1500.0
}
fn d_diameter() -> f64 {
    1.2
}
fn d_density() -> f64 {
    1.1
}
fn d_horizon() -> f64 {
    3.0
}
fn d_micromodulus() -> Micromodulus {
    Micromodulus::Calibrated
}
fn d_influence() -> Influence {
    Influence::Constant
}
fn d_bond_floor() -> f64 {
    0.5
}
fn d_sc() -> f64 {
    0.30
}
fn d_contact_strain() -> f64 {
    -0.10
}
fn d_contact_stiffness() -> f64 {
    10.0
}
fn d_one() -> f64 {
    1.0
}
fn d_lj_a() -> f64 {
    1.1
}
fn d_cutoff() -> f64 {
    3.0
}
fn d_skin() -> f64 {
    1.0
}
fn d_core() -> f64 {
    1.0
}
fn d_bonded_pairs() -> BondedPairs {
    BondedPairs::ExcludeWhileBonded
}
fn d_contact_distance() -> f64 {
    2f64.powf(1.0 / 6.0) * 1.1
}
fn d_negative_draw() -> NegativeDraw {
    NegativeDraw::Zero
}
fn d_draw_per() -> DrawPer {
    DrawPer::Crossover
}
fn d_load_mode() -> LoadMode {
    LoadMode::None
}
fn d_grip_width() -> f64 {
    30.0
}
fn d_initial_velocity() -> InitialVelocity {
    InitialVelocity::Linear
}
fn d_grip_constraint() -> GripConstraint {
    GripConstraint::Normal
}
fn d_duration() -> f64 {
    1.0
}
fn d_dt_fraction() -> f64 {
    0.7
}
fn d_history_every() -> f64 {
    0.1
}
fn d_vtk_every() -> f64 {
    0.0
}

impl Default for Material {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Loading {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Run {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Output {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Breakage {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Vdw {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Crosslinks {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Contact {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
impl Default for Generate {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}
