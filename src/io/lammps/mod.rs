//! The LAMMPS interchange, export side: a scene's model written as a LAMMPS data file plus an
//! input deck (`perinet export-lammps`). Each effect says what it contributes
//! ([`crate::effects::Effect::lammps`]: styles, coefficients, data sections, fixes); this
//! module assembles the parts with what belongs to the model (atoms, masses, velocities,
//! grips, the cut-plane groups and the history). Data files are read back by
//! `network::lammps_data`. `lammps/README.md` documents the mapping term by term.

pub mod data;

pub use crate::effects::interchange::DeckKind;
use crate::effects::interchange::{LammpsPart, LammpsSettings};
use crate::error::{Error, Result};
use crate::loading::LoadSetup;
use crate::model::Model;
use crate::network::lammps_data::{BondSource, LammpsData, MassSource};
use crate::scene::{LoadedScene, NetworkSource, Scene, StepBound};
use data::DataFile;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// File names inside an export folder.
pub const DATA_FILE: &str = "data.perinet";
pub const SCENE_FILE: &str = "scene.toml";
pub const FORCES_DECK: &str = "in.forces";
pub const RUN_DECK: &str = "in.run";
/// Files the decks make LAMMPS write (relative to the folder it runs in).
pub const FORCES_DUMP: &str = "forces.dump";
pub const ENERGIES_FILE: &str = "energies.txt";
pub const TRAJ_DUMP: &str = "traj.dump";
pub const HISTORY_FILE: &str = "history.txt";
pub const BONDS_DUMP: &str = "bonds.dump";

#[derive(Debug, Clone)]
pub struct ExportOptions {
    pub deck: DeckKind,
    /// Positions to write (default: the reference positions). Bonds keep their reference
    /// lengths, so a deformed state can be exported.
    pub positions: Option<Vec<Vector3<f64>>>,
    /// Run deck: number of steps (default: the scene's).
    pub steps: Option<u64>,
    /// Run deck: trajectory dump interval in steps (default: the scene's history interval).
    pub dump_every: Option<u64>,
    /// Run deck: history (thermo) interval in steps (default: the scene's history interval).
    pub thermo_every: Option<u64>,
    /// Run deck: also dump the surviving bond list at every trajectory dump.
    pub dump_bonds: bool,
    /// Largest number of `fix bond/break` commands (one per breakable bond type) to write.
    pub max_break_types: usize,
    /// Bin bond coefficients (K, r0, critical strain) into types at this relative tolerance,
    /// so that breakage needs fewer `fix bond/break` commands (cluster decks).
    pub bin_tolerance: Option<f64>,
    /// Points of each bond table (contact branch) and of the vdW pair table (capped core).
    pub bond_table_points: usize,
    pub pair_table_points: usize,
}

/// Default points of a bond table: the force is exact at any size, the energy within
/// K (1 + κ) h²/4 with h ≈ 1.3 r0 / 1000.
pub const BOND_TABLE_POINTS: usize = 1001;
/// Default points of the vdW pair table: f/r is interpolated linearly in r²; with 100,001
/// points over r² ∈ (0, 9 nm²] the error is ~1e-7 of the force near the core radius and
/// ~3e-5 of the core force at 0.07 nm.
pub const PAIR_TABLE_POINTS: usize = 100_001;

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            deck: DeckKind::Forces,
            positions: None,
            steps: None,
            dump_every: None,
            thermo_every: None,
            dump_bonds: false,
            max_break_types: 4096,
            bin_tolerance: None,
            bond_table_points: BOND_TABLE_POINTS,
            pair_table_points: PAIR_TABLE_POINTS,
        }
    }
}

/// Sizes of an export, for messages and tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExportStats {
    pub atoms: usize,
    pub atom_types: usize,
    /// What the effects wrote, e.g. ("bond types", 12), in effect order.
    pub parts: Vec<(&'static str, usize)>,
    /// How far tabulated laws may be from perinet's at the exported state
    /// (`effects::interchange::bounds`).
    pub bounds: Vec<(&'static str, f64)>,
    pub steps: u64,
}

impl ExportStats {
    /// A count the effects reported, e.g. `stat("bond types")`; 0 when none did.
    pub fn stat(&self, what: &str) -> usize {
        self.parts
            .iter()
            .filter(|(w, _)| *w == what)
            .map(|(_, n)| n)
            .sum()
    }

    /// A bound the effects reported (`effects::interchange::bounds`); 0 when none did.
    pub fn bound(&self, what: &str) -> f64 {
        self.bounds
            .iter()
            .filter(|(w, _)| *w == what)
            .map(|(_, b)| b)
            .sum()
    }
}

/// An export in memory: the texts of the files it writes.
pub struct Export {
    pub data: String,
    pub deck: String,
    pub deck_name: &'static str,
    /// A perinet scene with the same physics whose network is the data file.
    pub scene: String,
    pub warnings: Vec<String>,
    /// What the effects report about the export (binning errors, capped pairs, tables).
    pub notes: Vec<String>,
    /// Further files (tables), relative to the export folder.
    pub files: Vec<(String, String)>,
    pub stats: ExportStats,
}

impl Export {
    /// Writes the data file, the deck and the scene into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        crate::io::atomic::write(&dir.join(DATA_FILE), self.data.as_bytes())?;
        crate::io::atomic::write(&dir.join(self.deck_name), self.deck.as_bytes())?;
        crate::io::atomic::write(&dir.join(SCENE_FILE), self.scene.as_bytes())?;
        for (name, text) in &self.files {
            let path = dir.join(name);
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
            }
            crate::io::atomic::write(&path, text.as_bytes())?;
        }
        Ok(())
    }
}

/// The scene LAMMPS can run: every section a deck cannot carry removed, with a warning for
/// each.
pub fn compatible_scene(scene: &LoadedScene) -> (LoadedScene, Vec<String>) {
    let mut out = scene.clone();
    let mut warnings = Vec::new();
    warnings.extend(out.scene.effects.make_lammps_compatible());
    // LAMMPS runs one fixed step, and so does the scene beside the deck (its `run.dt` is
    // set): a run of the compatible scene without `dt` keeps its first step too. Nothing to
    // warn about: the exported scene states its step.
    let run = &mut out.scene.run;
    if run.dt.is_none() && run.step_bound == StepBound::SillingAskari {
        run.step_follows_bound = false;
    }
    for (name, why) in scene.effects.lammps_unsupported() {
        out.scene.effects.drop_section(name);
        warnings.push(format!(
            "[effects.{name}] dropped: {why}; the export and its scene.toml run without it"
        ));
    }
    (out, warnings)
}

/// Atom types: one per distinct (volume, mass); returns each node's type, each type's volume
/// and mass.
fn atom_types(model: &Model) -> (Vec<u32>, Vec<f64>, Vec<f64>) {
    let mut key: HashMap<(u64, u64), u32> = HashMap::new();
    let (mut volume, mut mass) = (Vec::new(), Vec::new());
    let types = (0..model.net.nodes())
        .map(|p| {
            let k = (model.volume[p].to_bits(), model.mass[p].to_bits());
            *key.entry(k).or_insert_with(|| {
                volume.push(model.volume[p]);
                mass.push(model.mass[p]);
                mass.len() as u32
            })
        })
        .collect();
    (types, volume, mass)
}

/// Exports a model built from `scene` (which must already be [`compatible_scene`]).
pub fn export(scene: &LoadedScene, model: &Model, opts: &ExportOptions) -> Result<Export> {
    let x = checked_positions(scene, model, opts)?;
    let (atom_type, type_volume, masses) = atom_types(model);
    let parts = effect_parts(scene, model, opts, x, &atom_type, &type_volume)?;
    let warnings: Vec<String> = parts.iter().flat_map(|p| p.warnings.clone()).collect();
    let mut notes: Vec<String> = parts.iter().flat_map(|p| p.notes.clone()).collect();
    let files: Vec<(String, String)> = parts.iter().flat_map(|p| p.files.clone()).collect();
    let data = data_file(scene, model, x, atom_type, masses, &parts);

    let step = crate::integrate::stable::choose(scene, model)?;
    // Multiple time stepping stays out of the deck: it steps every force at the inner step.
    let dt = step.inner(step.dt);
    let steps = opts.steps.unwrap_or(if step.vdw_every > 1 {
        crate::integrate::stable::steps_for(step.duration, dt) as u64
    } else {
        step.steps
    });
    if step.vdw_every > 1 {
        notes.push(format!(
            "the scene's `run.vdw_every = {}` (the vdW forces once every {} steps) is not in \
             this deck: it steps every force at every step of {dt} ns, the integration \
             `run.vdw_every = 1` gives",
            step.vdw_every, step.vdw_every
        ));
    }
    let history_steps = ((scene.output.history_every / dt).round() as u64).max(1);
    let deck_in = DeckInput {
        scene,
        model,
        parts: &parts,
        warnings: &warnings,
        notes: &notes,
        dt,
        steps,
        dump_every: opts.dump_every.unwrap_or(history_steps).max(1),
        thermo_every: opts.thermo_every.unwrap_or(history_steps).max(1),
        dump_bonds: opts.dump_bonds,
    };
    let (deck, deck_name) = match opts.deck {
        DeckKind::Forces => (forces_deck(&deck_in), FORCES_DECK),
        DeckKind::Run => (run_deck(&deck_in), RUN_DECK),
    };
    let scene = scene_text(scene, model, opts, dt, steps)?;
    Ok(Export {
        data,
        deck,
        deck_name,
        scene,
        warnings,
        notes,
        files,
        stats: ExportStats {
            atoms: model.net.nodes(),
            atom_types: type_volume.len(),
            parts: parts.iter().flat_map(|p| p.stats.clone()).collect(),
            bounds: parts.iter().flat_map(|p| p.bounds.clone()).collect(),
            steps,
        },
    })
}

/// Checks that `scene` and `opts` can be exported: no effect without a LAMMPS equivalent, one
/// position per node, a bin tolerance in (0, 0.5) and enough table points. Returns the
/// positions to write (the reference positions unless `opts` gives others).
fn checked_positions<'a>(
    scene: &LoadedScene,
    model: &'a Model,
    opts: &'a ExportOptions,
) -> Result<&'a [Vector3<f64>]> {
    if let Some((name, why)) = scene.effects.lammps_unsupported().first() {
        return Err(Error::Unsupported {
            path: scene.path.clone(),
            what: format!(
                "[effects.{name}] has no LAMMPS equivalent ({why}); export a scene without it (the CLI drops it with a warning)"
            ),
        });
    }
    let n = model.net.nodes();
    let x = opts.positions.as_deref().unwrap_or(&model.net.x0);
    if x.len() != n {
        return Err(Error::Other(format!(
            "export: {} positions for {n} nodes",
            x.len()
        )));
    }
    if let Some(tol) = opts.bin_tolerance {
        if !(tol.is_finite() && tol > 0.0 && tol < 0.5) {
            return Err(Error::Invalid {
                path: scene.path.clone(),
                field: "--bin-tolerance".into(),
                value: tol.to_string(),
                allowed: "a relative tolerance in (0, 0.5), e.g. 1e-3".into(),
            });
        }
    }
    for (field, n, least) in [
        ("--bond-table-points", opts.bond_table_points, 11),
        ("--pair-table-points", opts.pair_table_points, 1001),
    ] {
        if n < least {
            return Err(Error::Invalid {
                path: scene.path.clone(),
                field: field.into(),
                value: n.to_string(),
                allowed: format!("at least {least} points"),
            });
        }
    }
    Ok(x)
}

/// What each effect of `model` contributes to the export at positions `x`, in effect order;
/// an effect's refusal (`Error::Other`) becomes `Error::Unsupported` naming the scene.
fn effect_parts(
    scene: &LoadedScene,
    model: &Model,
    opts: &ExportOptions,
    x: &[Vector3<f64>],
    atom_type: &[u32],
    type_volume: &[f64],
) -> Result<Vec<LammpsPart>> {
    let settings = LammpsSettings {
        deck: opts.deck,
        atom_type,
        type_volume,
        max_break_types: opts.max_break_types,
        positions: x,
        material: &scene.material,
        bin_tolerance: opts.bin_tolerance,
        bond_table_points: opts.bond_table_points,
        pair_table_points: opts.pair_table_points,
    };
    let ctx = model.ctx();
    model
        .effects
        .iter()
        .map(|e| e.lammps(&ctx, &settings))
        .collect::<Result<_>>()
        .map_err(|e| match e {
            Error::Other(what) => Error::Unsupported {
                path: scene.path.clone(),
                what,
            },
            e => e,
        })
}

/// The data file's text: the model's atoms, masses and velocities and the effects' sections.
fn data_file(
    scene: &LoadedScene,
    model: &Model,
    x: &[Vector3<f64>],
    atom_type: Vec<u32>,
    masses: Vec<f64>,
    parts: &[LammpsPart],
) -> String {
    // Box: the specimen faces, grown to hold the written positions.
    let (mut lo, mut hi) = (model.net.bounds[0], model.net.bounds[1]);
    for p in x {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let title = format!(
        "LAMMPS data file from perinet export-lammps ({}), units nano, scene {}",
        env!("CARGO_PKG_VERSION"),
        scene.path.display()
    );
    DataFile {
        title,
        positions: x,
        velocities: &model.load.velocity,
        molecule: model.net.fibre.iter().map(|f| f + 1).collect(),
        atom_type,
        masses,
        sections: parts.iter().map(|p| p.data.clone()).collect(),
        lo,
        hi,
    }
    .to_text()
}

/// Whether a perinet scene reading the binned data file's bonds (`bonds = "file"`) is the
/// binned deck: the file carries K and r0; the critical strain of each bond follows from the
/// scene, which holds only for one value per kind (no random crosslink strains).
fn binned_file_is_the_model(scene: &LoadedScene) -> bool {
    scene
        .effects
        .crosslinks
        .as_ref()
        .is_none_or(|x| x.critical_strain_sd == 0.0 && x.fraction == 1.0)
}

/// The perinet scene of the export: the same physics, the network read from the data file.
fn scene_text(
    scene: &LoadedScene,
    model: &Model,
    opts: &ExportOptions,
    dt: f64,
    steps: u64,
) -> Result<String> {
    let mut out: Scene = scene.scene.clone();
    let file_bonds = opts.bin_tolerance.is_some() && binned_file_is_the_model(scene);
    out.network = NetworkSource::Lammps(LammpsData {
        path: DATA_FILE.into(),
        spacing: Some(model.net.spacing),
        bonds: if file_bonds {
            BondSource::File
        } else {
            BondSource::Horizon
        },
        masses: MassSource::File,
    });
    out.run.dt = Some(dt);
    // The deck's integration (every force every step: see `export`).
    out.run.vdw_every = 1;
    if opts.steps.is_some() {
        let duration = steps as f64 * dt;
        out.run.duration = duration;
        out.output.vtk_times.retain(|&t| t <= duration);
    }
    let body = toml::to_string(&out)
        .map_err(|e| Error::Other(format!("cannot write the exported scene: {e}")))?;
    let mut note = String::from(if opts.positions.is_some() {
        "# The data file holds the exported (deformed) positions: this scene's reference state is\n\
         # that state, not the original reference.\n"
    } else {
        ""
    });
    if file_bonds {
        note.push_str(
            "# The deck's bond coefficients are binned; this scene reads them from the data file\n\
             # (bonds = \"file\"), so it is the binned model, not the original scene.\n",
        );
    } else if opts.bin_tolerance.is_some() {
        note.push_str(
            "# The deck's bond coefficients are binned, but this scene rebuilds the exact bonds:\n\
             # crosslink critical strains drawn at random cannot be read back from a data file.\n",
        );
    }
    Ok(format!(
        "# perinet scene written by `perinet export-lammps` from {}:\n\
         # the same physics as the LAMMPS deck beside it, network read from {DATA_FILE}.\n{note}\n{body}",
        scene.path.display()
    ))
}

struct DeckInput<'a> {
    scene: &'a LoadedScene,
    model: &'a Model,
    parts: &'a [LammpsPart],
    warnings: &'a [String],
    notes: &'a [String],
    dt: f64,
    steps: u64,
    dump_every: u64,
    thermo_every: u64,
    dump_bonds: bool,
}

/// `a:b` ranges of sorted 0-based node indices, as 1-based LAMMPS atom ids.
fn id_ranges(ids: &[usize]) -> Vec<String> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < ids.len() {
        let start = ids[k];
        let mut end = start;
        while k + 1 < ids.len() && ids[k + 1] == end + 1 {
            k += 1;
            end = ids[k];
        }
        out.push(if end == start {
            format!("{}", start + 1)
        } else {
            format!("{}:{}", start + 1, end + 1)
        });
        k += 1;
    }
    out
}

/// `group NAME id ...` lines for a set of nodes (LAMMPS appends to a group on repeats).
fn group_lines(s: &mut String, name: &str, ids: &[usize]) {
    if ids.is_empty() {
        let _ = writeln!(s, "group           {name} empty");
        return;
    }
    for chunk in id_ranges(ids).chunks(128) {
        let _ = writeln!(s, "group           {name} id {}", chunk.join(" "));
    }
}

/// The part every deck shares: system, force field, neighbour lists, cut-plane groups.
fn common(d: &DeckInput, kind: &str) -> String {
    let mut o = String::new();
    deck_header(&mut o, d, kind);
    o.push('\n');
    system_lines(&mut o, d);
    o.push_str("\n# material halves by reference position (perinet's cut planes x = 0, y = 0)\n");
    let m = d.model;
    for (k, axis) in ["x", "y"].iter().enumerate() {
        let neg: Vec<usize> = (0..m.net.nodes())
            .filter(|&p| m.net.x0[p][k] < 0.0)
            .collect();
        group_lines(&mut o, &format!("neg{axis}"), &neg);
        let _ = writeln!(o, "group           pos{axis} subtract all neg{axis}");
    }
    o.push('\n');
    for (e, p) in m.effects.iter().zip(d.parts) {
        let name = e.energy_column();
        let _ = writeln!(
            o,
            "variable        {name} equal {}",
            p.energy.unwrap_or("0.0")
        );
    }
    o
}

/// The comment lines that open a deck of `kind`: scene, sizes, warnings and notes.
fn deck_header(o: &mut String, d: &DeckInput, kind: &str) {
    let s = &d.scene.scene;
    let _ = writeln!(o, "# perinet export-lammps: {} deck", kind);
    let _ = writeln!(o, "# scene: {} ({})", d.scene.path.display(), s.title);
    let counts: Vec<String> = d
        .parts
        .iter()
        .flat_map(|p| p.stats.iter())
        .map(|(what, n)| format!("{n} {what}"))
        .collect();
    let _ = writeln!(
        o,
        "# {} atoms{}; units nano (nm, ns, ag, pN, zJ)",
        d.model.net.nodes(),
        counts.iter().map(|c| format!(", {c}")).collect::<String>()
    );
    let _ = writeln!(
        o,
        "# Mapping and limits: lammps/README.md in the perinet repository."
    );
    for w in d.warnings {
        let _ = writeln!(o, "# WARNING: {w}");
    }
    for n in d.notes {
        let _ = writeln!(o, "# NOTE: {n}");
    }
}

/// The system and force field: units and styles, `read_data` and the effects' settings,
/// neighbour lists and the ghost cutoff.
fn system_lines(o: &mut String, d: &DeckInput) {
    o.push_str("units           nano\natom_style      molecular\nboundary        s s s\nnewton          on\natom_modify     map array sort 0 0.0\n");
    for p in d.parts {
        for l in &p.styles {
            let _ = writeln!(o, "{l}");
        }
    }
    let special = d.parts.iter().find_map(|p| p.special_bonds.clone());
    let _ = writeln!(
        o,
        "{}",
        special.unwrap_or_else(|| "special_bonds   lj 0.0 1.0 1.0 coul 0.0 1.0 1.0".into())
    );
    let extra: String = d
        .parts
        .iter()
        .flat_map(|p| p.read_data.iter())
        .map(|a| format!(" {a}"))
        .collect();
    let _ = writeln!(o, "read_data       {DATA_FILE}{extra}");
    for p in d.parts {
        for l in &p.settings {
            let _ = writeln!(o, "{l}");
        }
    }
    let neighbor: Vec<&String> = d.parts.iter().flat_map(|p| p.neighbor.iter()).collect();
    if neighbor.is_empty() {
        o.push_str("neighbor        1.0 bin\nneigh_modify    every 1 delay 0 check yes\n");
    } else {
        for l in neighbor {
            let _ = writeln!(o, "{l}");
        }
    }
    // Ghost atoms must reach every term's partners.
    let reach = d.parts.iter().map(|p| p.ghost_reach).fold(2.0f64, f64::max);
    let _ = writeln!(o, "comm_modify     cutoff {reach:?}");
}

/// The effects' energy variables, e.g. `v_elastic_zJ v_vdw_zJ`.
fn energy_vars(d: &DeckInput) -> Vec<String> {
    d.model
        .effects
        .iter()
        .map(|e| format!("v_{}", e.energy_column()))
        .collect()
}

fn forces_deck(d: &DeckInput) -> String {
    let mut o = common(d, "forces");
    o.push_str(
        "\n# cut-plane force: total force on the negative half (internal forces cancel)\n\
         compute         cutx negx reduce sum fx fy fz\n\
         compute         cuty negy reduce sum fx fy fz\n",
    );
    let mut thermo_extra = String::new();
    for p in d.parts {
        for l in &p.forces_deck {
            let _ = writeln!(o, "{l}");
        }
        for t in &p.forces_thermo {
            let _ = write!(thermo_extra, " {t}");
        }
    }
    let _ = writeln!(
        o,
        "thermo_style    custom step {} pe ke c_cutx[1] c_cuty[2]{thermo_extra}",
        energy_vars(d).join(" ")
    );
    o.push_str("thermo_modify   format float %24.17g norm no\n");
    let _ = writeln!(
        o,
        "dump            forces all custom 1 {FORCES_DUMP} id fx fy fz"
    );
    o.push_str("dump_modify     forces format float %24.17g sort id\n");
    o.push_str("run             0\n\n");
    let mut first = true;
    for e in &d.model.effects {
        let name = e.energy_column();
        let mode = if first { "file" } else { "append" };
        first = false;
        let _ = writeln!(
            o,
            "print           \"{name} $(v_{name}:%.17g)\" {mode} {ENERGIES_FILE} screen no"
        );
    }
    for (plane, c) in [("x0", "cutx"), ("y0", "cuty")] {
        let mode = if first { "file" } else { "append" };
        first = false;
        let _ = writeln!(
            o,
            "print           \"cut_force_{plane}_pN $(c_{c}[1]:%.17g) $(c_{c}[2]:%.17g) $(c_{c}[3]:%.17g)\" {mode} {ENERGIES_FILE} screen no"
        );
    }
    for p in d.parts {
        for l in &p.forces_prints {
            let _ = writeln!(
                o,
                "print           \"{l}\" append {ENERGIES_FILE} screen no"
            );
        }
    }
    o
}

/// Grip groups: one per distinct mask of prescribed components.
fn grip_groups(load: &LoadSetup) -> Vec<([bool; 3], Vec<usize>)> {
    let mut out: Vec<([bool; 3], Vec<usize>)> = Vec::new();
    if let Some(g) = &load.grips {
        for (&p, mask) in g.nodes.iter().zip(&g.mask) {
            let key = [mask.x != 0.0, mask.y != 0.0, mask.z != 0.0];
            match out.iter_mut().find(|(k, _)| *k == key) {
                Some((_, v)) => v.push(p as usize),
                None => out.push((key, vec![p as usize])),
            }
        }
    }
    for (_, v) in out.iter_mut() {
        v.sort_unstable();
    }
    out
}

fn run_deck(d: &DeckInput) -> String {
    let mut o = common(d, "run");
    let m = d.model;
    o.push_str(
        "\n# velocity Verlet; initial velocities (profile and grips) come from the data file\n",
    );
    let _ = writeln!(o, "timestep        {:?}", d.dt);
    // Before setforce, so the cut-plane sums see the forces the grips then discard.
    o.push_str("fix             store all store/force\n");
    for (k, (mask, nodes)) in grip_groups(&m.load).iter().enumerate() {
        let name = format!("grip{k}");
        group_lines(&mut o, &name, nodes);
        let c = |b: bool| if b { "0.0" } else { "NULL" };
        let _ = writeln!(
            o,
            "fix             {name} {name} setforce {} {} {}",
            c(mask[0]),
            c(mask[1]),
            c(mask[2])
        );
    }
    o.push_str("fix             nve all nve\n");
    for p in d.parts {
        for l in &p.run_fixes {
            let _ = writeln!(o, "{l}");
        }
    }
    o.push_str(
        "compute         cutx negx reduce sum f_store[1]\n\
         compute         cuty negy reduce sum f_store[2]\n",
    );
    let _ = writeln!(o, "thermo          {}", d.thermo_every);
    let vars = energy_vars(d);
    let _ = writeln!(
        o,
        "thermo_style    custom step time {} pe ke c_cutx c_cuty bonds",
        vars.join(" ")
    );
    o.push_str("thermo_modify   format float %24.17g norm no\n");
    let values: String = vars.iter().map(|v| format!(" $({v}:%.17g)")).collect();
    let names: String = m
        .effects
        .iter()
        .map(|e| format!(" {}", e.energy_column()))
        .collect();
    let _ = writeln!(
        o,
        "fix             history all print {} \"$(step) $(c_cutx:%.17g) $(c_cuty:%.17g){values} $(ke:%.17g) $(bonds)\" file {HISTORY_FILE} screen no title \"# step force_x_pN force_y_pN{names} kinetic_zJ bonds\"",
        d.thermo_every
    );
    let _ = writeln!(
        o,
        "dump            traj all custom {} {TRAJ_DUMP} id x y z",
        d.dump_every
    );
    o.push_str("dump_modify     traj format float %24.17g sort id\n");
    if d.dump_bonds && !m.topo.is_empty() {
        o.push_str("compute         blist all property/local batom1 batom2\n");
        let _ = writeln!(
            o,
            "dump            blist all local {} {BONDS_DUMP} c_blist[1] c_blist[2]",
            d.dump_every
        );
    }
    let _ = writeln!(o, "run             {}", d.steps);
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_compress_runs() {
        assert_eq!(id_ranges(&[0, 1, 2, 5, 7, 8]), vec!["1:3", "6", "8:9"]);
        assert!(id_ranges(&[]).is_empty());
    }
}
