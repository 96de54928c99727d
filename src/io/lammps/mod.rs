//! The LAMMPS interchange: a scene's model exported as a LAMMPS data file plus an input deck
//! (`perinet export-lammps`), and LAMMPS data files read back as networks
//! (`[network.lammps]`). `lammps/README.md` documents the mapping term by term; in short:
//!
//! - every peridynamic bond is a `bond_style harmonic` bond with `K = k/2` and `r0 = |ξ|`,
//!   where `k = c g V_p V_q / ℓ` is perinet's spring constant, through an exact type table
//!   (types deduplicated on the bit patterns of K, r0 and the critical length);
//! - vdW is `pair_style lj/cut` with `σ = a (α/β)^{1/6}`, `ε = strength β² V_p V_q/(4α)`,
//!   intra-fibre pairs excluded by molecule, crosslink-bonded pairs by `special_bonds`;
//! - masses `ρ V`, velocities (the initial profile and the grips) in the data file; grips are
//!   `fix setforce` 0 on the prescribed components; breakage is one `fix bond/break` per bond
//!   type with the critical length `r0 + s_c ℓ`;
//! - the cut-plane force is the total force on the material half x0 < 0 (y0 < 0), captured by
//!   `fix store/force` before the grips zero any component.
//!
//! What LAMMPS cannot express (the contact branch, the capped LJ core, `exclude_always` with
//! breakage) is refused or reported as a warning in the deck's header.

pub mod data;

use crate::effects::grips::LoadSetup;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::scene::{BondedPairs, LammpsData, LoadedScene, NetworkSource, Scene};
use data::{BondType, DataFile};
use nalgebra::Vector3;
use std::collections::{HashMap, HashSet};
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

/// Which deck to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeckKind {
    /// Zero steps: per-atom forces, energies and cut-plane forces at the exported positions.
    Forces,
    /// The full scene: grips, initial velocities, breakage, time step, cut-plane history.
    Run,
}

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
}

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
        }
    }
}

/// Sizes of an export, for messages and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExportStats {
    pub atoms: usize,
    pub atom_types: usize,
    pub bonds: usize,
    pub bond_types: usize,
    pub break_fixes: usize,
    pub steps: u64,
}

/// An export in memory: the texts of the files it writes.
pub struct Export {
    pub data: String,
    pub deck: String,
    pub deck_name: &'static str,
    /// A perinet scene with the same physics whose network is the data file.
    pub scene: String,
    pub warnings: Vec<String>,
    pub stats: ExportStats,
}

impl Export {
    /// Writes the data file, the deck and the scene into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        crate::io::atomic::write(&dir.join(DATA_FILE), self.data.as_bytes())?;
        crate::io::atomic::write(&dir.join(self.deck_name), self.deck.as_bytes())?;
        crate::io::atomic::write(&dir.join(SCENE_FILE), self.scene.as_bytes())?;
        Ok(())
    }
}

/// The scene LAMMPS can run: `[effects.contact]` removed (a harmonic bond has no compression
/// branch), with a warning for each change.
pub fn compatible_scene(ls: &LoadedScene) -> (LoadedScene, Vec<String>) {
    let mut out = ls.clone();
    let mut warnings = Vec::new();
    if out.scene.effects.contact.take().is_some() {
        warnings.push(
            "[effects.contact] dropped: LAMMPS bond_style harmonic has no compression branch; \
             the export and its scene.toml run without contact"
                .into(),
        );
    }
    (out, warnings)
}

/// Exports a model built from `ls` (which must already be [`compatible_scene`]).
pub fn export(ls: &LoadedScene, model: &Model, opts: &ExportOptions) -> Result<Export> {
    let s = &ls.scene;
    let unsupported = |what: &str| Error::Other(format!("{}: {what}", ls.path.display()));
    if s.effects.contact.is_some() {
        return Err(unsupported(
            "[effects.contact] has no LAMMPS equivalent; export a scene without it (the CLI drops it with a warning)",
        ));
    }
    let breakage = model.bonds.as_ref().and_then(|b| b.breakage.as_ref());
    if let (Some(v), Some(_)) = (&s.effects.vdw, breakage) {
        if v.bonded_pairs == BondedPairs::ExcludeAlways {
            return Err(unsupported(
                "effects.vdw.bonded_pairs = \"exclude_always\" with breakage has no LAMMPS equivalent \
                 (fix bond/break turns LJ on for a pair once its bond breaks, which is \"exclude_while_bonded\")",
            ));
        }
    }
    let n = model.net.nodes();
    let x = opts.positions.as_deref().unwrap_or(&model.net.x0);
    if x.len() != n {
        return Err(Error::Other(format!(
            "export: {} positions for {n} nodes",
            x.len()
        )));
    }
    let mut warnings = Vec::new();

    // Atom types: one per distinct (volume, mass).
    let mut atom_key: HashMap<(u64, u64), u32> = HashMap::new();
    let mut type_volume = Vec::new();
    let mut masses = Vec::new();
    let atom_type: Vec<u32> = (0..n)
        .map(|p| {
            let key = (model.volume[p].to_bits(), model.mass[p].to_bits());
            *atom_key.entry(key).or_insert_with(|| {
                type_volume.push(model.volume[p]);
                masses.push(model.mass[p]);
                masses.len() as u32
            })
        })
        .collect();

    // Bond types: exact bit patterns of (K, r0, rmax), coloured so that no two bonds of one
    // breakable type share an atom (fix bond/break breaks at most one bond per atom per type
    // and check; with this colouring it never has to choose).
    let mut bond_types: Vec<BondType> = Vec::new();
    let mut type_rmax: Vec<Option<f64>> = Vec::new();
    let mut bonds = Vec::new();
    if let Some(b) = &model.bonds {
        let mut type_of: HashMap<([u64; 3], u32), u32> = HashMap::new();
        let mut used: HashSet<([u64; 3], u32, u32)> = HashSet::new();
        for (bi, &(i, j)) in b.pairs.iter().enumerate() {
            let k = 0.5 * b.k[bi];
            let r0 = b.r0[bi];
            let rmax = breakage.and(b.critical_stretch(bi)).map(|dr| r0 + dr);
            let key = [k.to_bits(), r0.to_bits(), rmax.map_or(0, f64::to_bits)];
            let colour = if rmax.is_some() {
                let mut c = 0u32;
                while used.contains(&(key, i, c)) || used.contains(&(key, j, c)) {
                    c += 1;
                }
                used.insert((key, i, c));
                used.insert((key, j, c));
                c
            } else {
                0
            };
            let t = *type_of.entry((key, colour)).or_insert_with(|| {
                bond_types.push(BondType { k, r0 });
                type_rmax.push(rmax);
                bond_types.len() as u32
            });
            bonds.push((t, i, j));
        }
    }
    let break_fixes = type_rmax.iter().filter(|r| r.is_some()).count();
    if break_fixes > opts.max_break_types {
        return Err(Error::Other(format!(
            "{}: breakage needs {break_fixes} bond types, hence {break_fixes} `fix bond/break` commands \
             (LAMMPS breaks bonds per type, and every bond here has its own critical length); the limit \
             is {} (--max-break-types). Each such fix loops over all bonds every step and keeps its own \
             per-atom arrays, so this is impractical at this size: export without breakage \
             (--drop breakage), or raise the limit",
            ls.path.display(),
            opts.max_break_types
        )));
    }

    if let Some(v) = &s.effects.vdw {
        if v.core_radius > 0.0 {
            warnings.push(format!(
                "effects.vdw.core_radius = {} nm: lj/cut has no capped core; forces differ for any \
                 LJ-active pair closer than that",
                v.core_radius
            ));
        }
    }

    // Box: the specimen faces, grown to hold the written positions.
    let (mut lo, mut hi) = (model.net.bounds[0], model.net.bounds[1]);
    for p in x {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let title = format!(
        "LAMMPS data file from perinet export-lammps ({}), units nano, scene {}",
        env!("CARGO_PKG_VERSION"),
        ls.path.display()
    );
    let data = DataFile {
        title,
        positions: x,
        velocities: &model.load.velocity,
        molecule: model.net.fibre.iter().map(|f| f + 1).collect(),
        atom_type,
        masses,
        bonds: bonds.clone(),
        bond_types: bond_types.clone(),
        lo,
        hi,
    }
    .to_text();

    let steps = opts.steps.unwrap_or(model.derived.steps);
    let dt = model.derived.dt;
    let history_steps = ((s.output.history_every / dt).round() as u64).max(1);
    let deck_in = DeckInput {
        ls,
        model,
        type_volume: &type_volume,
        bond_types: &bond_types,
        type_rmax: &type_rmax,
        bonds: &bonds,
        warnings: &warnings,
        steps,
        dump_every: opts.dump_every.unwrap_or(history_steps).max(1),
        thermo_every: opts.thermo_every.unwrap_or(history_steps).max(1),
        dump_bonds: opts.dump_bonds,
    };
    let (deck, deck_name) = match opts.deck {
        DeckKind::Forces => (forces_deck(&deck_in), FORCES_DECK),
        DeckKind::Run => (run_deck(&deck_in), RUN_DECK),
    };

    let scene = scene_text(ls, model, opts, steps)?;
    Ok(Export {
        data,
        deck,
        deck_name,
        scene,
        warnings,
        stats: ExportStats {
            atoms: n,
            atom_types: type_volume.len(),
            bonds: bonds.len(),
            bond_types: bond_types.len(),
            break_fixes,
            steps,
        },
    })
}

/// The perinet scene of the export: the same physics, the network read from the data file.
fn scene_text(ls: &LoadedScene, model: &Model, opts: &ExportOptions, steps: u64) -> Result<String> {
    let mut scene: Scene = ls.scene.clone();
    scene.network = NetworkSource::Lammps(LammpsData {
        path: DATA_FILE.into(),
        spacing: Some(model.net.spacing),
    });
    scene.run.dt = Some(model.derived.dt);
    if opts.steps.is_some() {
        let duration = steps as f64 * model.derived.dt;
        scene.run.duration = duration;
        scene.output.vtk_times.retain(|&t| t <= duration);
    }
    let body = toml::to_string(&scene)
        .map_err(|e| Error::Other(format!("cannot write the exported scene: {e}")))?;
    let note = if opts.positions.is_some() {
        "# The data file holds the exported (deformed) positions: this scene's reference state is\n\
         # that state, not the original reference.\n"
    } else {
        ""
    };
    Ok(format!(
        "# perinet scene written by `perinet export-lammps` from {}:\n\
         # the same physics as the LAMMPS deck beside it, network read from {DATA_FILE}.\n{note}\n{body}",
        ls.path.display()
    ))
}

struct DeckInput<'a> {
    ls: &'a LoadedScene,
    model: &'a Model,
    type_volume: &'a [f64],
    bond_types: &'a [BondType],
    type_rmax: &'a [Option<f64>],
    bonds: &'a [(u32, u32, u32)],
    warnings: &'a [String],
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

/// Largest number of distinct atoms within three bond hops of one atom: the size the special
/// list of an atom reaches once fix bond/break rebuilds its 1-3 and 1-4 neighbours.
fn max_three_hop(n: usize, bonds: &[(u32, u32, u32)]) -> usize {
    let mut adj = vec![Vec::new(); n];
    for &(_, i, j) in bonds {
        adj[i as usize].push(j);
        adj[j as usize].push(i);
    }
    let mut best = 0;
    let mut seen: HashSet<u32> = HashSet::new();
    for p in 0..n {
        seen.clear();
        let mut frontier = vec![p as u32];
        seen.insert(p as u32);
        for _ in 0..3 {
            let mut next = Vec::new();
            for &q in &frontier {
                for &r in &adj[q as usize] {
                    if seen.insert(r) {
                        next.push(r);
                    }
                }
            }
            frontier = next;
        }
        best = best.max(seen.len() - 1);
    }
    best
}

/// The part every deck shares: system, force field, neighbour lists, cut-plane groups.
fn common(d: &DeckInput, kind: &str) -> String {
    let s = &d.ls.scene;
    let m = d.model;
    let mut o = String::new();
    let _ = writeln!(o, "# perinet export-lammps: {} deck", kind);
    let _ = writeln!(o, "# scene: {} ({})", d.ls.path.display(), s.title);
    let _ = writeln!(
        o,
        "# {} atoms, {} bonds in {} bond types; units nano (nm, ns, ag, pN, zJ)",
        m.net.nodes(),
        d.bonds.len(),
        d.bond_types.len()
    );
    let _ = writeln!(
        o,
        "# Mapping and limits: lammps/README.md in the perinet repository."
    );
    for w in d.warnings {
        let _ = writeln!(o, "# WARNING: {w}");
    }
    o.push('\n');
    o.push_str("units           nano\natom_style      molecular\nboundary        s s s\nnewton          on\natom_modify     map array sort 0 0.0\n");
    let has_bonds = !d.bonds.is_empty();
    let vdw = s.effects.vdw.as_ref();
    if has_bonds {
        o.push_str("bond_style      harmonic\n");
    }
    if let Some(v) = vdw {
        let _ = writeln!(o, "pair_style      lj/cut {:?}", v.cutoff);
    }
    // 1-2 pairs of different fibres are crosslink-bonded pairs; along a fibre the molecule
    // exclusion below removes every pair anyway. Coulomb weights match so that LAMMPS keeps
    // only 1-2 special lists (1-3 and 1-4 weights of 1 need none).
    let f12 = match vdw.map(|v| v.bonded_pairs) {
        Some(BondedPairs::Include) => "1.0",
        _ => "0.0",
    };
    let _ = writeln!(o, "special_bonds   lj {f12} 1.0 1.0 coul {f12} 1.0 1.0");
    let breakage = d.type_rmax.iter().any(|r| r.is_some());
    let extra = if breakage {
        // fix bond/break rebuilds 1-3 and 1-4 lists of the atoms a break touches, without a
        // bound check: room for the whole three-hop neighbourhood.
        let max12 = {
            let mut deg = vec![0usize; m.net.nodes()];
            for &(_, i, j) in d.bonds {
                deg[i as usize] += 1;
                deg[j as usize] += 1;
            }
            deg.into_iter().max().unwrap_or(0)
        };
        let three = max_three_hop(m.net.nodes(), d.bonds);
        format!(
            " extra/special/per/atom {}",
            three.saturating_sub(max12) + 4
        )
    } else {
        String::new()
    };
    let _ = writeln!(o, "read_data       {DATA_FILE}{extra}");
    if let Some(v) = vdw {
        let sigma = v.a * (v.alpha / v.beta).powf(1.0 / 6.0);
        for (i, vi) in d.type_volume.iter().enumerate() {
            for (j, vj) in d.type_volume.iter().enumerate().skip(i) {
                let eps = v.strength * v.beta * v.beta * vi * vj / (4.0 * v.alpha);
                let _ = writeln!(o, "pair_coeff      {} {} {eps:?} {sigma:?}", i + 1, j + 1);
            }
        }
        let _ = writeln!(
            o,
            "pair_modify     shift {}",
            if v.shift { "yes" } else { "no" }
        );
        let _ = writeln!(o, "neighbor        {:?} bin", v.skin);
        o.push_str("neigh_modify    every 1 delay 0 check yes exclude molecule/intra all\n");
    } else {
        o.push_str("neighbor        1.0 bin\nneigh_modify    every 1 delay 0 check yes\n");
    }
    // Ghost atoms must reach every bond partner (and, for fix bond/break, two bonds away).
    let longest = d
        .bond_types
        .iter()
        .zip(d.type_rmax)
        .map(|(bt, r)| r.unwrap_or(1.5 * bt.r0))
        .fold(0.0f64, f64::max);
    let reach = 2.0 * longest + 2.0;
    let _ = writeln!(o, "comm_modify     cutoff {reach:?}");
    o.push_str("\n# material halves by reference position (perinet's cut planes x = 0, y = 0)\n");
    for (k, axis) in ["x", "y"].iter().enumerate() {
        let neg: Vec<usize> = (0..m.net.nodes())
            .filter(|&p| m.net.x0[p][k] < 0.0)
            .collect();
        group_lines(&mut o, &format!("neg{axis}"), &neg);
        let _ = writeln!(o, "group           pos{axis} subtract all neg{axis}");
    }
    o.push('\n');
    let _ = writeln!(
        o,
        "variable        elastic_zJ equal {}",
        if has_bonds { "ebond" } else { "0.0" }
    );
    let _ = writeln!(
        o,
        "variable        vdw_zJ equal {}",
        if vdw.is_some() { "evdwl" } else { "0.0" }
    );
    o
}

fn forces_deck(d: &DeckInput) -> String {
    let mut o = common(d, "forces");
    let vdw = d.ls.scene.effects.vdw.is_some();
    o.push_str(
        "\n# cut-plane force: total force on the negative half (internal forces cancel)\n\
         compute         cutx negx reduce sum fx fy fz\n\
         compute         cuty negy reduce sum fx fy fz\n",
    );
    if vdw {
        o.push_str(
            "compute         vdwx negx group/group posx pair yes\n\
             compute         vdwy negy group/group posy pair yes\n",
        );
    }
    let extra = if vdw { " c_vdwx[1] c_vdwy[2]" } else { "" };
    let _ = writeln!(
        o,
        "thermo_style    custom step v_elastic_zJ v_vdw_zJ pe ke c_cutx[1] c_cuty[2]{extra}"
    );
    o.push_str("thermo_modify   format float %24.17g norm no\n");
    let _ = writeln!(
        o,
        "dump            forces all custom 1 {FORCES_DUMP} id fx fy fz"
    );
    o.push_str("dump_modify     forces format float %24.17g sort id\n");
    o.push_str("run             0\n\n");
    let _ = writeln!(
        o,
        "print           \"elastic_zJ $(v_elastic_zJ:%.17g)\" file {ENERGIES_FILE} screen no"
    );
    let _ = writeln!(
        o,
        "print           \"vdw_zJ $(v_vdw_zJ:%.17g)\" append {ENERGIES_FILE} screen no"
    );
    for (plane, c) in [("x0", "cutx"), ("y0", "cuty")] {
        let _ = writeln!(
            o,
            "print           \"cut_force_{plane}_pN $(c_{c}[1]:%.17g) $(c_{c}[2]:%.17g) $(c_{c}[3]:%.17g)\" append {ENERGIES_FILE} screen no"
        );
    }
    if vdw {
        for (plane, c) in [("x0", "vdwx"), ("y0", "vdwy")] {
            let _ = writeln!(
                o,
                "print           \"cut_force_vdw_{plane}_pN $(c_{c}[1]:%.17g) $(c_{c}[2]:%.17g) $(c_{c}[3]:%.17g)\" append {ENERGIES_FILE} screen no"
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
    let _ = writeln!(o, "timestep        {:?}", m.derived.dt);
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
    let breakable: Vec<(usize, f64)> = d
        .type_rmax
        .iter()
        .enumerate()
        .filter_map(|(t, r)| r.map(|r| (t + 1, r)))
        .collect();
    if !breakable.is_empty() {
        let _ = writeln!(
            o,
            "# breakage: one fix bond/break per bond type, critical length r0 + s_c*max(r0, floor) ({} fixes)",
            breakable.len()
        );
        for (t, r) in &breakable {
            let _ = writeln!(o, "fix             brk{t} all bond/break 1 {t} {r:?}");
        }
    }
    o.push_str(
        "compute         cutx negx reduce sum f_store[1]\n\
         compute         cuty negy reduce sum f_store[2]\n",
    );
    let _ = writeln!(o, "thermo          {}", d.thermo_every);
    o.push_str(
        "thermo_style    custom step time v_elastic_zJ v_vdw_zJ pe ke c_cutx c_cuty bonds\n",
    );
    o.push_str("thermo_modify   format float %24.17g norm no\n");
    let _ = writeln!(
        o,
        "fix             history all print {} \"$(step) $(c_cutx:%.17g) $(c_cuty:%.17g) $(v_elastic_zJ:%.17g) $(v_vdw_zJ:%.17g) $(ke:%.17g) $(bonds)\" file {HISTORY_FILE} screen no title \"# step force_x_pN force_y_pN elastic_zJ vdw_zJ kinetic_zJ bonds\"",
        d.thermo_every
    );
    let _ = writeln!(
        o,
        "dump            traj all custom {} {TRAJ_DUMP} id x y z",
        d.dump_every
    );
    o.push_str("dump_modify     traj format float %24.17g sort id\n");
    if d.dump_bonds && !d.bonds.is_empty() {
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

/// Reads a LAMMPS data file as a network (the `[network.lammps]` source).
pub fn read_network(path: &Path, spacing: Option<f64>) -> Result<crate::network::Network> {
    let d = data::read(path)?;
    data::to_network(&d, path, spacing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_compress_runs() {
        assert_eq!(id_ranges(&[0, 1, 2, 5, 7, 8]), vec!["1:3", "6", "8:9"]);
        assert!(id_ranges(&[]).is_empty());
    }

    #[test]
    fn three_hops_of_a_chain() {
        let bonds: Vec<(u32, u32, u32)> = (0..9).map(|i| (1, i, i + 1)).collect();
        assert_eq!(max_three_hop(10, &bonds), 6);
    }
}
