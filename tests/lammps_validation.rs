//! Cross-validation against Debian's LAMMPS (`lmp`): the cases in `validation/cases/` are
//! exported with `perinet::io::lammps`, run by LAMMPS and by perinet, and diffed: per-atom
//! forces, energies and cut-plane forces at the reference state and at a deformed state
//! (uniform strain plus a seeded random displacement field), velocity-Verlet trajectories of
//! 1000 steps, the broken-bond history of a pull to failure, and a full-scene run under
//! `mpirun -np 2`. Every comparison is a row of `report.md` (written into Cargo's test temp
//! folder, and also to `$PERINET_VALIDATION_REPORT` when set); the test fails on any row
//! that misses its tolerance. A missing `lmp` (or `mpirun`) is a failure, not a skip:
//! `scripts/test.sh` and CI install them.

use nalgebra::Vector3;
use perinet::effects::bending::Angles;
use perinet::effects::bonds::Bonds;
use perinet::effects::interchange::bounds;
use perinet::effects::interchange::lj_table::PairTable;
use perinet::effects::interchange::vdw::{lj_pairs_within, pair_table, table_bounds};
use perinet::effects::vdw::Vdw;
use perinet::integrate::Simulation;
use perinet::io::lammps::{self, DeckKind, ExportOptions};
use perinet::model::Model;
use perinet::scene::LoadedScene;
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

// Tolerances of the issue; each row of the report names the one it uses.
const FORCE_TOL: f64 = 1e-9; // max |Δf| / max |f|
const ENERGY_TOL: f64 = 1e-10; // |ΔE| / |E|
const POSITION_TOL: f64 = 1e-8; // nm
/// Cut-plane forces along a trajectory: relative to the largest |F| of the history. The
/// forces are sums of the same terms in another order, after the same positions (≤ 1e-8 nm
/// apart) times bond stiffnesses of ~300 pN/nm: 1e-8 covers that with room.
const HISTORY_TOL: f64 = 1e-8;
/// The MPI run (2 ranks): forces are summed in yet another order, and the run goes through
/// peak load and failure (bonds break), so the tolerance is the same 1e-8 of the peak force:
/// as long as the same bonds break at the same steps (checked exactly) the histories stay
/// within rounding. Past total failure fragments collide and the dynamics turn chaotic (and
/// LJ pairs reach perinet's capped core), which is why the run stops at 200 steps.
const MPI_TOL: f64 = 1e-8;
/// Runs whose deck carries a table (the capped core): the tables' forces differ from the law
/// between their points (bounded per state, see the forces cases), and the trajectories follow.
/// These start from the exact tolerances; `trajectory_case` widens them by the table's
/// interpolation bound carried along the run ([`propagated`]).
const TABLE_RUN_TOLS: Tols = Tols {
    position: POSITION_TOL,
    history: HISTORY_TOL,
    energy: HISTORY_TOL,
    kinetic: HISTORY_TOL,
    propagate: true,
};

struct Row {
    case: String,
    quantity: String,
    error: f64,
    tol: f64,
    unit: &'static str,
    /// A precondition (a count that must reach `tol`), not an error bounded by it.
    at_least: bool,
}

impl Row {
    fn pass(&self) -> bool {
        if self.at_least {
            self.error >= self.tol
        } else {
            self.error.is_finite() && self.error <= self.tol
        }
    }
}

#[derive(Default)]
struct Report {
    rows: Vec<Row>,
    notes: Vec<String>,
}

impl Report {
    fn row(&mut self, case: &str, quantity: &str, error: f64, tol: f64, unit: &'static str) {
        self.push(case, quantity, error, tol, unit, false);
    }

    /// A precondition: `count` must be at least `min` for the case to test what it claims.
    fn at_least(&mut self, case: &str, quantity: &str, count: usize, min: usize) {
        self.push(case, quantity, count as f64, min as f64, "", true);
    }

    fn push(
        &mut self,
        case: &str,
        quantity: &str,
        error: f64,
        tol: f64,
        unit: &'static str,
        at_least: bool,
    ) {
        let row = Row {
            case: case.into(),
            quantity: quantity.into(),
            error,
            tol,
            unit,
            at_least,
        };
        println!(
            "{case:28} {quantity:48} {error:10.3e} {} {tol:8.1e} {}",
            if at_least { ">=" } else { "<=" },
            if row.pass() { "pass" } else { "FAIL" }
        );
        self.rows.push(row);
    }

    fn markdown(&self, lmp_version: &str) -> String {
        let mut s = String::new();
        s.push_str("# perinet against LAMMPS: cross-validation report\n\n");
        let _ = writeln!(
            s,
            "Written by `tests/lammps_validation.rs` (`cargo test --release`); LAMMPS: {lmp_version}. \
             Cases: `validation/cases/`; method and tolerances: `validation/README.md`.\n"
        );
        s.push_str("| case | quantity | max error | tolerance | pass |\n|---|---|---|---|---|\n");
        for r in &self.rows {
            let (error, tol) = if r.at_least {
                (format!("{}", r.error), format!("≥ {}", r.tol))
            } else {
                (
                    format!("{:.3e}{}", r.error, r.unit),
                    format!("{}{}", short(r.tol), r.unit),
                )
            };
            let _ = writeln!(
                s,
                "| {} | {} | {error} | {tol} | {} |",
                r.case,
                r.quantity.replace('|', "\\|"),
                if r.pass() { "yes" } else { "**NO**" }
            );
        }
        if !self.notes.is_empty() {
            s.push_str("\nNotes:\n\n");
            for n in &self.notes {
                let _ = writeln!(s, "- {n}");
            }
        }
        s
    }
}

/// A tolerance as written in the report: one significant digit when it is a round power of ten,
/// else three.
fn short(t: f64) -> String {
    let one = format!("{t:.0e}");
    if one.parse::<f64>() == Ok(t) {
        one
    } else {
        format!("{t:.2e}")
    }
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn lmp_version() -> String {
    let out = Command::new("lmp").arg("-h").output().unwrap_or_else(|e| {
        panic!(
            "cannot run `lmp` ({e}): the LAMMPS validation needs Debian's LAMMPS. Install it with \
             `apt-get install lammps` (scripts/test.sh does this); a missing lmp is a failure, not a skip"
        )
    });
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find(|l| l.contains("Simulator"))
        .map(|l| l.trim().to_string())
        .unwrap_or_else(|| "lmp (version not reported)".into())
}

fn run_lmp(dir: &Path, deck: &str, ranks: usize) {
    let mut cmd = if ranks > 1 {
        let mut c = Command::new("mpirun");
        c.args(["--allow-run-as-root", "--oversubscribe", "-np"])
            .arg(ranks.to_string())
            .arg("lmp");
        c
    } else {
        Command::new("lmp")
    };
    let out = cmd
        .args(["-in", deck, "-log", "log.lammps", "-screen", "none"])
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot start LAMMPS in {}: {e}", dir.display()));
    if !out.status.success() {
        let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
        let tail: Vec<&str> = log.lines().rev().take(15).collect();
        panic!(
            "LAMMPS failed in {} ({}):\n{}\n{}",
            dir.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr),
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        );
    }
}

/// The two-layer wavy network of cases b and e: 4 fibres along x at z ≈ 0 and 4 along y at
/// z ≈ 1.4 nm, each a sine in-plane and a small one out of plane, nodes ≈ 1 nm apart.
fn layered_table() -> String {
    let mut s = String::from("fibre,x,y,z\n");
    let offsets = [-12.0, -4.0, 4.0, 12.0];
    let mut fibre = 0;
    for layer in 0..2 {
        for (k, &c) in offsets.iter().enumerate() {
            let phase = 0.7 * k as f64 + 1.9 * layer as f64;
            for i in 0..=40 {
                let t = -20.0 + i as f64;
                let wave = 1.2 * (2.0 * std::f64::consts::PI * t / 17.0 + phase).sin();
                let z = 1.4 * layer as f64 + 0.05 * (t / 3.0 + phase).cos();
                let (x, y) = if layer == 0 {
                    (t, c + wave)
                } else {
                    (c + wave, t)
                };
                let _ = writeln!(s, "{fibre},{x:?},{y:?},{z:?}");
            }
            fibre += 1;
        }
    }
    s
}

/// Copies a case scene (and the generated table) into its own folder.
fn stage(work: &Path, case: &str, sub: &str) -> (PathBuf, LoadedScene) {
    let dir = work.join(sub);
    std::fs::create_dir_all(&dir).unwrap();
    let src = repo().join("validation/cases").join(format!("{case}.toml"));
    let dst = dir.join(format!("{case}.toml"));
    std::fs::copy(&src, &dst).unwrap();
    std::fs::write(dir.join("layered.csv"), layered_table()).unwrap();
    let ls = LoadedScene::from_file(&dst).unwrap();
    let (ls, _) = lammps::compatible_scene(&ls);
    (dir, ls)
}

/// A small deterministic pseudo-random number in [-1, 1) (splitmix64).
fn jitter(seed: u64, i: u64) -> f64 {
    let mut z = seed
        .wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Uniform strain (1 %, −0.4 %) about the origin plus a seeded field of amplitude 0.02 nm.
fn deformed(x0: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    jittered(x0, 1.01, 0.996)
}

/// x and y scaled by `sx`, `sy` about the origin, plus a seeded field of amplitude 0.02 nm.
fn jittered(x0: &[Vector3<f64>], sx: f64, sy: f64) -> Vec<Vector3<f64>> {
    x0.iter()
        .enumerate()
        .map(|(i, p)| {
            let d = Vector3::from_fn(|k, _| 0.02 * jitter(17, 3 * i as u64 + k as u64));
            Vector3::new(p.x * sx, p.y * sy, p.z) + d
        })
        .collect()
}

/// `ITEM:`-structured dump: per frame the step and the rows after the last `ITEM:` line.
fn read_dump(path: &Path) -> Vec<(u64, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut frames = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(l) = lines.next() {
        if !l.starts_with("ITEM: TIMESTEP") {
            continue;
        }
        let step: u64 = lines.next().unwrap().trim().parse().unwrap();
        let mut rows = Vec::new();
        // Skip to the data header (ATOMS or ENTRIES), then read rows until the next frame.
        for l in lines.by_ref() {
            if l.starts_with("ITEM: ATOMS") || l.starts_with("ITEM: ENTRIES") {
                break;
            }
        }
        while let Some(l) = lines.peek() {
            if l.starts_with("ITEM:") {
                break;
            }
            let row: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            if !row.is_empty() {
                rows.push(row);
            }
            lines.next();
        }
        frames.push((step, rows));
    }
    frames
}

/// Per-atom vectors of a dump frame, indexed by atom id − 1.
fn atom_vectors(rows: &[Vec<f64>], n: usize) -> Vec<Vector3<f64>> {
    let mut out = vec![Vector3::repeat(f64::NAN); n];
    for r in rows {
        out[r[0] as usize - 1] = Vector3::new(r[1], r[2], r[3]);
    }
    out
}

fn read_energies(path: &Path) -> HashMap<String, Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let mut t = l.split_whitespace();
            let k = t.next()?;
            Some((k.to_string(), t.map(|v| v.parse().unwrap()).collect()))
        })
        .collect()
}

/// history.txt rows as [step, F_x, F_y, potential energy (every `*_zJ` column but the
/// kinetic one), kinetic, bonds], read by the names of its title line.
fn read_history(path: &Path) -> Vec<[f64; 6]> {
    let text = std::fs::read_to_string(path).unwrap();
    let title: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with('#'))
        .expect("title line")
        .trim_start_matches('#')
        .split_whitespace()
        .collect();
    let col = |name: &str| title.iter().position(|t| *t == name).unwrap();
    let potential: Vec<usize> = title
        .iter()
        .enumerate()
        .filter(|(_, t)| t.ends_with("_zJ") && **t != "kinetic_zJ")
        .map(|(k, _)| k)
        .collect();
    let (fx, fy, ke, bonds) = (
        col("force_x_pN"),
        col("force_y_pN"),
        col("kinetic_zJ"),
        col("bonds"),
    );
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let r: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [
                r[0],
                r[fx],
                r[fy],
                potential.iter().map(|&k| r[k]).sum(),
                r[ke],
                r[bonds],
            ]
        })
        .collect()
}

fn max_norm(v: &[Vector3<f64>]) -> f64 {
    v.iter().map(|f| f.amax()).fold(0.0, f64::max)
}

fn max_diff(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            let d = (p - q).amax();
            if d.is_nan() {
                f64::INFINITY
            } else {
                d
            }
        })
        .fold(0.0, f64::max)
}

/// err / scale, with 0/0 = 0 (both codes exactly zero).
fn ratio(err: f64, scale: f64) -> f64 {
    if err == 0.0 {
        0.0
    } else {
        err / scale
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// Smallest sin θ over the intact angle terms at `x` (∞ without bending): LAMMPS's
/// `angle_style harmonic` clamps sin θ at 0.001, perinet does not.
fn min_angle_sine(model: &Model, x: &[Vector3<f64>]) -> f64 {
    if model.get::<Angles>().is_none() {
        return f64::INFINITY;
    }
    let t = &model.topo;
    let broken = |k: usize| model.breaks.as_ref().is_some_and(|b| b.is_broken(k));
    let mut best = f64::INFINITY;
    for f in 0..model.net.fibres() {
        let r = model.net.fibre_range(f);
        for m in r.start + 1..r.end.saturating_sub(1) {
            let (Some(bp), Some(bn)) = (t.between(m - 1, m), t.between(m, m + 1)) else {
                continue;
            };
            if broken(bp) || broken(bn) {
                continue;
            }
            let (a, b) = (x[m - 1] - x[m], x[m + 1] - x[m]);
            best = best.min(a.cross(&b).norm() / (a.norm() * b.norm()));
        }
    }
    best
}

/// The angle-style clamp must stay inactive for the two codes to be comparable.
fn angle_row(report: &mut Report, case: &str, sine: f64) {
    if sine.is_finite() {
        report.row(
            case,
            "angle clamp inactive: 0.001 / smallest sin θ",
            0.001 / sine,
            1.0,
            "",
        );
    }
}

/// The states a forces case compares.
#[derive(Clone, Copy, PartialEq)]
enum State {
    Reference,
    /// (1 %, −0.4 %) plus a random field: see [`deformed`].
    Deformed,
    /// 15 % compression in x and y plus the same random field: bonds past the contact onset.
    Compressed,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Reference => "reference",
            State::Deformed => "deformed",
            State::Compressed => "compressed",
        }
    }

    fn positions(self, x0: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        match self {
            State::Reference => x0.to_vec(),
            State::Deformed => deformed(x0),
            State::Compressed => jittered(x0, 0.85, 0.85),
        }
    }
}

/// LJ-active pairs inside the capped core at `x` (0 without vdW or core).
fn pairs_in_core(model: &Model, x: &[Vector3<f64>]) -> usize {
    match model.get::<Vdw>() {
        Some(v) if v.law.r_core > 0.0 => lj_pairs_within(v, &model.ctx(), x, v.law.r_core).len(),
        _ => 0,
    }
}

/// A precondition row when the case must exercise the capped core, else a note of the count.
fn in_core_row(report: &mut Report, name: &str, count: usize, min: usize, when: &str) {
    if min > 0 {
        report.at_least(
            name,
            &format!("LJ pairs inside the capped core{when} (the table's core is exercised)"),
            count,
            min,
        );
    } else {
        report.notes.push(format!(
            "{name}: {count} LJ pairs inside the capped core{when}"
        ));
    }
}

/// Intact bonds compressed past the contact onset at `x` (0 without contact).
fn bonds_past_onset(model: &Model, x: &[Vector3<f64>]) -> usize {
    let Some(b) = model.get::<Bonds>() else {
        return 0;
    };
    let Some(c) = b.contact() else { return 0 };
    let t = &model.topo;
    (0..t.len())
        .filter(|&k| {
            let (i, j) = t.pairs[k];
            let dr = (x[j as usize] - x[i as usize]).norm() - t.r0[k];
            dr < c.strain * b.effective_length(t, k)
        })
        .count()
}

/// How the rows of a case read the tolerance: the suite's rounding tolerance, plus what the
/// export's tables may add (their interpolation bounds at the compared state) relative to
/// the row's scale.
fn with_bound(tol: f64, bound: f64, scale: f64) -> f64 {
    if bound > 0.0 {
        tol + bound / scale
    } else {
        tol
    }
}

fn forces_case(
    report: &mut Report,
    work: &Path,
    case: &str,
    label: &str,
    states: &[State],
    min_in_core: usize,
) {
    for &state in states {
        let name = format!("{label} {}", state.name());
        let (dir, ls) = stage(work, case, &format!("{case}_{}", state.name()));
        let mut model = Model::build(&ls).unwrap();
        let x = state.positions(&model.net.x0);
        let n = x.len();
        let mut f = vec![Vector3::zeros(); n];
        model.forces(&x, &mut f);
        angle_row(report, &name, min_angle_sine(&model, &x));
        if model.get::<Vdw>().is_some_and(|v| v.law.r_core > 0.0) {
            in_core_row(report, &name, pairs_in_core(&model, &x), min_in_core, "");
        }
        if model.get::<Bonds>().is_some_and(|b| b.contact().is_some()) {
            report.at_least(
                &name,
                "bonds past the contact onset (the contact branch is exercised)",
                bonds_past_onset(&model, &x),
                1,
            );
        }
        let opts = ExportOptions {
            deck: DeckKind::Forces,
            positions: Some(x.clone()),
            ..Default::default()
        };
        let export = lammps::export(&ls, &model, &opts).unwrap();
        export.write(&dir).unwrap();
        let bound = |what: &str| export.stats.bound(what);
        run_lmp(&dir, lammps::FORCES_DECK, 1);
        let frames = read_dump(&dir.join(lammps::FORCES_DUMP));
        let fl = atom_vectors(&frames[0].1, n);
        let scale = max_norm(&f);
        let tol = with_bound(FORCE_TOL, bound(bounds::VDW_FORCE), scale);
        report.row(
            &name,
            &format!(
                "per-atom force: max |Δf| / max |f|{}",
                table_note(tol, FORCE_TOL)
            ),
            ratio(max_diff(&f, &fl), scale),
            tol,
            "",
        );
        let e = read_energies(&dir.join(lammps::ENERGIES_FILE));
        // Relative to the largest energy of the state: an energy that is exactly zero in
        // perinet (angles at their reference) is rounding noise in LAMMPS (θ0 goes through
        // degrees), and a relative error of that noise would measure nothing.
        let energies = model.energies(&x);
        let scale_e = energies.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        for (effect, energy) in model.effects.iter().zip(energies) {
            let column = effect.energy_column();
            let other = e[column][0];
            let s = energy.abs().max(other.abs()).max(scale_e);
            let b = match column {
                "elastic_zJ" => bound(bounds::ELASTIC_ENERGY),
                "vdw_zJ" => bound(bounds::VDW_ENERGY),
                _ => 0.0,
            };
            let tol = with_bound(ENERGY_TOL, b, s);
            report.row(
                &name,
                &format!(
                    "{column}: |ΔE| / max(|E|, largest energy of the state){}",
                    table_note(tol, ENERGY_TOL)
                ),
                ratio((energy - other).abs(), s),
                tol,
                "",
            );
        }
        // Cut-plane forces (all components), relative to the largest.
        let mut p = Vec::new();
        let mut l = Vec::new();
        for (plane, key) in [(0, "cut_force_x0_pN"), (1, "cut_force_y0_pN")] {
            let c = model
                .cut_forces(&x, plane)
                .into_iter()
                .fold(Vector3::zeros(), |a, b| a + b);
            p.push(c);
            l.push(Vector3::from_column_slice(&e[key]));
        }
        // LAMMPS sums the forces on a whole half (internal ones cancel), so its rounding
        // scales with the atom forces, not with the cut force, which may be ~0.
        let s = max_norm(&p).max(scale);
        let b = bound(bounds::VDW_CUT_X).max(bound(bounds::VDW_CUT_Y));
        let tol = with_bound(FORCE_TOL, b, s);
        report.row(
            &name,
            &format!(
                "cut-plane force x=0, y=0: max |ΔF| / max(|F|, |f|){}",
                table_note(tol, FORCE_TOL)
            ),
            ratio(max_diff(&p, &l), s),
            tol,
            "",
        );
    }
}

/// " (tolerance: rounding + table interpolation bound)" when a table widened it.
fn table_note(tol: f64, base: f64) -> &'static str {
    if tol > base {
        " (tolerance: rounding + the table's interpolation bound)"
    } else {
        ""
    }
}

struct PerinetRun {
    /// Positions at each dump step.
    frames: Vec<(u64, Vec<Vector3<f64>>)>,
    /// step, [F_x, F_y, potential energy, kinetic], broken bonds at each history step.
    history: Vec<(u64, [f64; 4], usize)>,
    /// Broken bonds (1-based atom id pairs) at each dump step.
    broken: Vec<(u64, BTreeSet<(u64, u64)>)>,
    model_bonds: Vec<(u64, u64)>,
    /// Most LJ-active pairs inside the capped core at one step.
    most_in_core: usize,
    min_sine: f64,
    /// The vdW table's bound at each dump frame (with a table).
    bounds: Vec<FrameBound>,
}

fn perinet_run(
    ls: &LoadedScene,
    model: Model,
    steps: u64,
    dump_every: u64,
    thermo_every: u64,
) -> PerinetRun {
    // The table the export writes at the reference state.
    let table = model.get::<Vdw>().filter(|v| v.law.r_core > 0.0).map(|v| {
        pair_table(v, &model.ctx(), &model.net.x0, lammps::PAIR_TABLE_POINTS)
            .unwrap()
            .0
    });
    let step = perinet::integrate::stable::choose(ls, &model).unwrap();
    let mut sim = Simulation::new(model, step);
    let mut run = PerinetRun {
        frames: Vec::new(),
        history: Vec::new(),
        broken: Vec::new(),
        model_bonds: sim
            .model
            .topo
            .pairs
            .iter()
            .map(|&(i, j)| (i as u64 + 1, j as u64 + 1))
            .collect(),
        most_in_core: 0,
        min_sine: f64::INFINITY,
        bounds: Vec::new(),
    };
    loop {
        let s = sim.state.step;
        if s.is_multiple_of(thermo_every) {
            let r = sim.sample();
            run.history.push((
                s,
                [
                    r.force_x_pN,
                    r.force_y_pN,
                    r.energies_zJ.iter().sum(),
                    r.kinetic_zJ,
                ],
                r.broken.map_or(0, |b| b.0 as usize),
            ));
        }
        if s.is_multiple_of(dump_every) {
            run.frames.push((s, sim.state.x.clone()));
            if let Some(t) = &table {
                run.bounds.push(frame_bound(&sim, t));
            }
            if let Some(b) = &sim.model.breaks {
                let pairs = &sim.model.topo.pairs;
                let set = (0..b.len())
                    .filter(|&k| b.is_broken(k))
                    .map(|k| (pairs[k].0 as u64 + 1, pairs[k].1 as u64 + 1))
                    .collect();
                run.broken.push((s, set));
            }
        }
        run.min_sine = run.min_sine.min(min_angle_sine(&sim.model, &sim.state.x));
        run.most_in_core = run
            .most_in_core
            .max(pairs_in_core(&sim.model, &sim.state.x));
        if s == steps {
            break;
        }
        sim.step().expect("perinet run stays finite");
    }
    run
}

struct LammpsRun {
    frames: Vec<(u64, Vec<Vector3<f64>>)>,
    history: Vec<[f64; 6]>,
    broken: Vec<(u64, BTreeSet<(u64, u64)>)>,
}

#[allow(clippy::too_many_arguments)]
fn lammps_run(
    dir: &Path,
    ls: &LoadedScene,
    model: &Model,
    steps: u64,
    dump_every: u64,
    thermo_every: u64,
    ranks: usize,
    bonds: &[(u64, u64)],
) -> LammpsRun {
    let opts = ExportOptions {
        deck: DeckKind::Run,
        steps: Some(steps),
        dump_every: Some(dump_every),
        thermo_every: Some(thermo_every),
        dump_bonds: !bonds.is_empty(),
        ..Default::default()
    };
    lammps::export(ls, model, &opts)
        .unwrap()
        .write(dir)
        .unwrap();
    run_lmp(dir, lammps::RUN_DECK, ranks);
    let n = model.net.nodes();
    let frames = read_dump(&dir.join(lammps::TRAJ_DUMP))
        .into_iter()
        .map(|(s, rows)| (s, atom_vectors(&rows, n)))
        .collect();
    let all: BTreeSet<(u64, u64)> = bonds.iter().copied().collect();
    let broken = if bonds.is_empty() {
        Vec::new()
    } else {
        read_dump(&dir.join(lammps::BONDS_DUMP))
            .into_iter()
            .map(|(s, rows)| {
                let alive: BTreeSet<(u64, u64)> = rows
                    .iter()
                    .map(|r| {
                        let (a, b) = (r[0] as u64, r[1] as u64);
                        (a.min(b), a.max(b))
                    })
                    .collect();
                (s, all.difference(&alive).copied().collect())
            })
            .collect()
    };
    LammpsRun {
        frames,
        history: read_history(&dir.join(lammps::HISTORY_FILE)),
        broken,
    }
}

/// Compares a perinet and a LAMMPS run; returns (max position error, history error).
fn compare_runs(
    report: &mut Report,
    name: &str,
    p: &PerinetRun,
    l: &LammpsRun,
    tols: Tols,
    breakage: bool,
    m_min: f64,
) {
    let pf: HashMap<u64, &Vec<Vector3<f64>>> = p.frames.iter().map(|(s, x)| (*s, x)).collect();
    let mut pos = 0.0f64;
    let mut matched = 0;
    for (s, x) in &l.frames {
        if let Some(px) = pf.get(s) {
            pos = pos.max(max_diff(px, x));
            matched += 1;
        }
    }
    assert!(
        matched == p.frames.len() && matched >= 2,
        "{name}: {matched} of {} trajectory frames matched",
        p.frames.len()
    );
    let last = p.frames.last().unwrap().0;
    let ph: HashMap<u64, &(u64, [f64; 4], usize)> = p.history.iter().map(|h| (h.0, h)).collect();
    let fmax = p
        .history
        .iter()
        .map(|h| h.1[0].abs().max(h.1[1].abs()))
        .fold(f64::MIN_POSITIVE, f64::max);
    let emax = p
        .history
        .iter()
        .map(|h| h.1[2].abs())
        .fold(f64::MIN_POSITIVE, f64::max);
    let tols = if tols.propagate {
        propagated(tols, &p.bounds, m_min, fmax, emax)
    } else {
        tols
    };
    let how = if tols.position > POSITION_TOL {
        " (tolerance: rounding + the table's bound carried along the run)"
    } else {
        ""
    };
    report.row(
        name,
        &format!("positions over {last} steps: max |Δx|{how}"),
        pos,
        tols.position,
        " nm",
    );
    let (mut df, mut de, mut dk, mut db) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let nbonds = p.model_bonds.len();
    for row in &l.history {
        let Some(h) = ph.get(&(row[0] as u64)) else {
            continue;
        };
        df = df.max((h.1[0] - row[1]).abs().max((h.1[1] - row[2]).abs()) / fmax);
        de = de.max((h.1[2] - row[3]).abs() / emax);
        dk = dk.max(rel(h.1[3], row[4]));
        let broken_l = nbonds - row[5] as usize;
        db = db.max(h.2.abs_diff(broken_l));
    }
    report.row(
        name,
        &format!("cut-plane force history F_x, F_y: max |ΔF| / max |F|{how}"),
        df,
        tols.history,
        "",
    );
    report.row(
        name,
        &format!("potential energy history (all effects): max |ΔE| / max |E|{how}"),
        de,
        tols.energy,
        "",
    );
    report.row(
        name,
        &format!("kinetic energy history: relative{how}"),
        dk,
        tols.kinetic,
        "",
    );
    if breakage {
        report.row(
            name,
            "broken-bond count at every history step: max |Δ|",
            db as f64,
            0.0,
            " bonds",
        );
        let lb: HashMap<u64, &BTreeSet<(u64, u64)>> =
            l.broken.iter().map(|(s, b)| (*s, b)).collect();
        let mut diff = 0usize;
        for (s, set) in &p.broken {
            let other = lb.get(s).expect("bond dump at every trajectory frame");
            diff = diff.max(set.symmetric_difference(other).count());
        }
        report.row(
            name,
            "set of broken bonds at every dump: max |symmetric difference|",
            diff as f64,
            0.0,
            " bonds",
        );
        let first_p = p.history.iter().find(|h| h.2 > 0).map(|h| h.0);
        let first_l = l
            .history
            .iter()
            .find(|r| (r[5] as usize) < nbonds)
            .map(|r| r[0] as u64);
        let (fp, fl) = (
            first_p.expect("perinet breaks a bond"),
            first_l.expect("LAMMPS breaks a bond"),
        );
        report.row(
            name,
            &format!("step of the first break (perinet {fp}): |Δ|"),
            fp.abs_diff(fl) as f64,
            0.0,
            " steps",
        );
        let total = p.history.last().unwrap().2;
        report.notes.push(format!(
            "{name}: {total} of {nbonds} bonds broken by step {last}"
        ));
    }
}

/// Tolerances of a trajectory comparison: positions (nm), cut-force, potential and kinetic
/// energy histories (relative); with `propagate`, widened by the vdW table's bound.
#[derive(Clone, Copy)]
struct Tols {
    position: f64,
    history: f64,
    energy: f64,
    kinetic: f64,
    propagate: bool,
}

impl Tols {
    const fn exact(history: f64) -> Self {
        Tols {
            position: POSITION_TOL,
            history,
            energy: history,
            kinetic: history,
            propagate: false,
        }
    }
}

/// What the table bound is at one frame of a perinet run: time (ns), the largest per-atom
/// force bound (pN), the bounds on the vdW cut forces (pN) and energy (zJ), the stiffness of
/// the terms across the cut planes (pN/nm), Σ|f| (pN), Σ|v| (nm/ns) and the kinetic energy.
#[derive(Clone, Copy, Default)]
struct FrameBound {
    t: f64,
    force: f64,
    cut: f64,
    energy: f64,
    k_cross: f64,
    sum_f: f64,
    sum_v: f64,
    kinetic: f64,
}

/// The table's bound at the state of `sim` (see [`FrameBound`]).
fn frame_bound(sim: &Simulation, table: &PairTable) -> FrameBound {
    let m = &sim.model;
    let (x, ctx) = (&sim.state.x, m.ctx());
    let v = m.get::<Vdw>().expect("a vdW table");
    let b: HashMap<&str, f64> = table_bounds(table, v, &ctx, x).into_iter().collect();
    let side = |p: usize, k: usize| m.net.x0[p][k] < 0.0;
    let mut k_cross = [0.0f64; 2];
    if let Some(bonds) = m.get::<Bonds>() {
        for (i, &(p, q)) in m.topo.pairs.iter().enumerate() {
            let intact = !m.breaks.as_ref().is_some_and(|s| s.is_broken(i));
            for (k, kc) in k_cross.iter_mut().enumerate() {
                if intact && side(p as usize, k) != side(q as usize, k) {
                    *kc += bonds.stiffness(i);
                }
            }
        }
    }
    for (p, q, r) in lj_pairs_within(v, &ctx, x, v.law.cutoff) {
        let (p, q) = (p as usize, q as usize);
        for (k, kc) in k_cross.iter_mut().enumerate() {
            if side(p, k) != side(q, k) {
                *kc += v.law.curvature(r).abs() * m.volume[p] * m.volume[q];
            }
        }
    }
    let kinetic: f64 = sim
        .state
        .v
        .iter()
        .zip(&m.mass)
        .map(|(v, m)| 0.5 * m * v.norm_squared())
        .sum();
    FrameBound {
        t: sim.state.t,
        force: b[bounds::VDW_FORCE],
        cut: b[bounds::VDW_CUT_X].max(b[bounds::VDW_CUT_Y]),
        energy: b[bounds::VDW_ENERGY],
        k_cross: k_cross[0].max(k_cross[1]),
        sum_f: sim.state.f.iter().map(|f| f.norm()).sum(),
        sum_v: sim.state.v.iter().map(|v| v.norm()).sum(),
        kinetic,
    }
}

/// Tolerances widened by the table's interpolation error carried along a run. A force error of
/// at most B on a node of mass m moves it by at most B t²/(2m) in a time t (for stable linear
/// dynamics: the response to a bounded force never outgrows that of a free mass), with B the
/// largest per-atom bound met at any frame. A position error δx changes a term across a cut
/// plane by at most its stiffness times 2δx, the potential energy by Σ|f| δx, the kinetic
/// energy by Σ m|v| δv with δv ≤ B t/m; the table adds its own bounds on top. Each is taken
/// relative to the scale of its row.
fn propagated(base: Tols, frames: &[FrameBound], m_min: f64, fmax: f64, emax: f64) -> Tols {
    let b = frames.iter().map(|f| f.force).fold(0.0, f64::max);
    let dx = |t: f64| b * t * t / (2.0 * m_min);
    let worst = |g: &dyn Fn(&FrameBound) -> f64| frames.iter().map(g).fold(0.0, f64::max);
    Tols {
        position: base.position + worst(&|f| dx(f.t)),
        history: base.history + worst(&|f| f.k_cross * 2.0 * dx(f.t) + f.cut) / fmax,
        energy: base.energy + worst(&|f| f.sum_f * dx(f.t) + f.energy) / emax,
        kinetic: base.kinetic
            + worst(&|f| {
                if f.kinetic > 0.0 {
                    b * f.t * f.sum_v / f.kinetic
                } else {
                    0.0
                }
            }),
        propagate: false,
    }
}

#[allow(clippy::too_many_arguments)]
fn trajectory_case(
    report: &mut Report,
    work: &Path,
    case: &str,
    label: &str,
    steps: u64,
    ranks: usize,
    tols: Tols,
    min_in_core: usize,
) {
    let sub = format!("{case}_run{ranks}");
    let (dir, ls) = stage(work, case, &sub);
    let model = Model::build(&ls).unwrap();
    let breakage = model.breaks.is_some();
    let (dump_every, thermo_every) = if breakage { (20, 1) } else { (100, 10) };
    let pm = Model::build(&ls).unwrap();
    let p = perinet_run(&ls, pm, steps, dump_every, thermo_every);
    let l = lammps_run(
        &dir,
        &ls,
        &model,
        steps,
        dump_every,
        thermo_every,
        ranks,
        if breakage { &p.model_bonds } else { &[] },
    );
    let name = if ranks > 1 {
        format!("{label} (mpirun -np {ranks})")
    } else {
        label.to_string()
    };
    if model.get::<Vdw>().is_some_and(|v| v.law.r_core > 0.0) {
        in_core_row(
            report,
            &name,
            p.most_in_core,
            min_in_core,
            " at one step (most)",
        );
    }
    angle_row(report, &format!("{name}, every step"), p.min_sine);
    let m_min = model.mass.iter().copied().fold(f64::INFINITY, f64::min);
    compare_runs(report, &name, &p, &l, tols, breakage, m_min);
}

#[test]
fn perinet_matches_lammps() {
    let version = lmp_version();
    let work = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("lammps-validation");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let mut report = Report::default();

    // PERINET_VALIDATION_ONLY=h_capped_core,i_contact runs only those cases (development; the
    // test command runs them all).
    let only: Option<Vec<String>> = std::env::var("PERINET_VALIDATION_ONLY")
        .ok()
        .map(|v| v.split(',').map(|c| c.trim().to_string()).collect());
    let wanted = |case: &str| only.as_ref().is_none_or(|o| o.iter().any(|c| c == case));
    let both = [State::Reference, State::Deformed];
    let exact = Tols::exact(HISTORY_TOL);
    // (case, label, states, least LJ pairs in the core)
    let forces: [(&str, &str, &[State], usize); 8] = [
        ("a_bonded", "(a) bonds, crosslinks", &both, 0),
        ("b1_vdw", "(b1) vdW only", &both, 0),
        ("b2_vdw_bonds", "(b2) vdW + fibre bonds", &both, 0),
        ("c_bonded_vdw", "(c) bonds + crosslinks + vdW", &both, 0),
        (
            "f_bending",
            "(f) bonds + crosslinks + vdW + bending",
            &both,
            0,
        ),
        ("h_capped_core", "(h) capped LJ core (pair table)", &both, 1),
        (
            "i_contact",
            "(i) contact branch (bond table)",
            &[State::Compressed],
            0,
        ),
        ("k_vdw_strength10", "(k) vdW strength 10 + core", &both, 0),
    ];
    for (case, label, states, in_core) in forces {
        if wanted(case) {
            forces_case(&mut report, &work, case, label, states, in_core);
        }
    }
    // (case, label, steps, ranks, tolerances, least LJ pairs in the core at one step)
    let runs: [(&str, &str, u64, usize, Tols, usize); 9] = [
        (
            "a_bonded",
            "(a) bonds, crosslinks trajectory",
            1000,
            1,
            exact,
            0,
        ),
        ("b1_vdw", "(b1) vdW only trajectory", 1000, 1, exact, 0),
        (
            "b2_vdw_bonds",
            "(b2) vdW + fibre bonds trajectory",
            1000,
            1,
            exact,
            0,
        ),
        (
            "c_bonded_vdw",
            "(c) bonds + crosslinks + vdW trajectory",
            1000,
            1,
            exact,
            0,
        ),
        (
            "d_breakage",
            "(d) breakage, uniaxial pull",
            900,
            1,
            exact,
            0,
        ),
        (
            "g_bending_breakage",
            "(g) bending + breakage, uniaxial pull",
            300,
            1,
            exact,
            0,
        ),
        (
            "j_crosslinks_vdw_breakage",
            "(j) crosslinks + vdW + breakage, uniaxial pull",
            900,
            1,
            TABLE_RUN_TOLS,
            1,
        ),
        (
            "k_vdw_strength10",
            "(k) vdW strength 10 + core trajectory",
            1000,
            1,
            TABLE_RUN_TOLS,
            0,
        ),
        (
            "e_full_mpi",
            "(e) full scene",
            200,
            2,
            Tols::exact(MPI_TOL),
            0,
        ),
    ];
    for (case, label, steps, ranks, tols, in_core) in runs {
        if wanted(case) {
            trajectory_case(&mut report, &work, case, label, steps, ranks, tols, in_core);
        }
    }
    if wanted("l_file_bonds") {
        file_bonds_case(&mut report, &work);
    }

    let md = report.markdown(&version);
    let out = work.join("report.md");
    std::fs::write(&out, &md).unwrap();
    println!("report: {}", out.display());
    if let Ok(p) = std::env::var("PERINET_VALIDATION_REPORT") {
        let p = if Path::new(&p).is_absolute() {
            PathBuf::from(p)
        } else {
            repo().join(p)
        };
        std::fs::write(&p, &md).unwrap();
        println!("report copied to {}", p.display());
    }
    let failed: Vec<String> = report
        .rows
        .iter()
        .filter(|r| !r.pass())
        .map(|r| format!("{} / {}: {:e} > {:e}", r.case, r.quantity, r.error, r.tol))
        .collect();
    assert!(
        failed.is_empty(),
        "comparisons failed:\n{}",
        failed.join("\n")
    );
}

/// A bead-spring network as someone else would write it: chains of beads (molecules) along x
/// at z = 0 and along y at z = 1 nm, harmonic bonds in three types along the chains, crosslinks
/// of a fourth type where chains cross, two atom types of different mass, and the atoms of one
/// chain numbered against its order. The rest lengths are not the distances in the file, so
/// the file's positions are a stressed state. Returns the data file and each molecule's atom
/// ids along its chain (molecules in increasing id).
fn bead_spring_data() -> (String, Vec<Vec<u64>>) {
    struct A {
        id: u64,
        mol: u64,
        ty: u64,
        x: Vector3<f64>,
    }
    let mut atoms: Vec<A> = Vec::new();
    let mut chains: Vec<Vec<u64>> = Vec::new();
    let mut bonds: Vec<(u64, u64, u64)> = Vec::new();
    let mut next = 1u64;
    for mol in 1..=6u64 {
        let along_x = mol <= 3;
        let c = [-3.0, 0.0, 3.0][(mol as usize - 1) % 3];
        let n = 14;
        let mut ids: Vec<u64> = (0..n).map(|k| next + k).collect();
        next += n;
        if mol == 5 {
            // numbered against the chain: 0, 13, 1, 12, ...
            let mut mixed = Vec::new();
            for k in 0..n as usize / 2 {
                mixed.push(ids[k]);
                mixed.push(ids[n as usize - 1 - k]);
            }
            ids = mixed;
        }
        for (k, &id) in ids.iter().enumerate() {
            let t = -6.3 + 0.97 * k as f64 + 0.05 * (mol as f64);
            let wave = 0.15 * (1.3 * t + mol as f64).sin();
            let x = if along_x {
                Vector3::new(t, c + wave, 0.02 * (t + mol as f64).cos())
            } else {
                Vector3::new(c + wave, t, 1.0 + 0.02 * (t - mol as f64).cos())
            };
            atoms.push(A {
                id,
                mol,
                ty: 1 + (k as u64 % 2),
                x,
            });
        }
        let ty = if along_x { 1 } else { 2 + mol % 2 };
        for w in ids.windows(2) {
            bonds.push((ty, w[0], w[1]));
        }
        chains.push(ids);
    }
    // Crosslinks (type 4) between an x chain and a y chain where beads are within 1.2 nm.
    let pos: HashMap<u64, Vector3<f64>> = atoms.iter().map(|a| (a.id, a.x)).collect();
    let mut crosslinks = 0;
    for a in chains[..3].iter().flatten() {
        for b in chains[3..].iter().flatten() {
            if (pos[a] - pos[b]).norm() < 1.2 && crosslinks < 6 {
                bonds.push((4, *a, *b));
                crosslinks += 1;
            }
        }
    }
    assert!(crosslinks >= 3, "{crosslinks} crosslinks");
    let mut s =
        String::from("bead-spring fibre network, written by tests/lammps_validation.rs\n\n");
    let _ = writeln!(
        s,
        "{} atoms\n2 atom types\n{} bonds\n4 bond types\n",
        atoms.len(),
        bonds.len()
    );
    s.push_str("-10 10 xlo xhi\n-10 10 ylo yhi\n-2 3 zlo zhi\n\n");
    s.push_str("Masses\n\n1 1.0\n2 2.5\n\n");
    s.push_str("Pair Coeffs # lj/cut\n\n1 2.0 1.0\n2 2.0 1.0\n\n");
    s.push_str("Bond Coeffs # harmonic\n\n1 50.0 0.97\n2 80.0 0.95\n3 65.0 0.99\n4 20.0 1.1\n\n");
    s.push_str("Atoms # molecular\n\n");
    // Atoms in file order by molecule, then by id (not chain) order.
    let mut order: Vec<&A> = atoms.iter().collect();
    order.sort_by_key(|a| a.id);
    for a in order {
        let _ = writeln!(
            s,
            "{} {} {} {:?} {:?} {:?}",
            a.id, a.mol, a.ty, a.x.x, a.x.y, a.x.z
        );
    }
    s.push_str("\nBonds\n\n");
    for (k, (t, a, b)) in bonds.iter().enumerate() {
        let _ = writeln!(s, "{} {t} {a} {b}", k + 1);
    }
    (s, chains)
}

/// Case (l): a LAMMPS model from elsewhere keeps its bonds. The data file and the LAMMPS deck are
/// written here (not by export-lammps); perinet reads the file with `bonds = "file"` and vdW
/// given as ε, σ, and must compute LAMMPS's forces and energies.
fn file_bonds_case(report: &mut Report, work: &Path) {
    let name = "(l) a foreign data file, bonds = \"file\"";
    let dir = work.join("l_file_bonds");
    std::fs::create_dir_all(&dir).unwrap();
    let (data, chains) = bead_spring_data();
    std::fs::write(dir.join("net.data"), &data).unwrap();
    let deck =
        "units nano\natom_style molecular\nboundary s s s\natom_modify map array sort 0 0.0\n\
        bond_style harmonic\npair_style lj/cut 2.5\nspecial_bonds lj 0.0 1.0 1.0\n\
        read_data net.data\npair_coeff * * 2.0 1.0\n\
        neighbor 1.0 bin\nneigh_modify exclude molecule/intra all\n\
        thermo_style custom step ebond evdwl pe\nthermo_modify format float %24.17g norm no\n\
        dump f all custom 1 forces.dump id fx fy fz\ndump_modify f format float %24.17g sort id\n\
        run 0\n\
        print \"elastic_zJ $(ebond:%.17g)\" file energies.txt screen no\n\
        print \"vdw_zJ $(evdwl:%.17g)\" append energies.txt screen no\n";
    std::fs::write(dir.join("in.foreign"), deck).unwrap();
    run_lmp(&dir, "in.foreign", 1);
    // The deck's `pair_style lj/cut` leaves the energy unshifted (LAMMPS's default), so the
    // scene says `shift = false` (perinet's default shifts it to zero at the cut-off).
    let scene = "version = 1\ntitle = \"validation l: a foreign bead-spring data file\"\n\
        [network.lammps]\npath = \"net.data\"\nbonds = \"file\"\n\
        [effects.bonds]\n[effects.vdw]\nepsilon = 2.0\nsigma = 1.0\ncutoff = 2.5\ncore_radius = 0.0\nshift = false\n\
        [loading]\nmode = \"none\"\n";
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let ls = LoadedScene::from_file(&dir.join("scene.toml")).unwrap();
    let mut model = Model::build(&ls).unwrap();
    // perinet's nodes: molecules in increasing id, each along its chain from its lower-id end.
    let ids: Vec<u64> = chains
        .iter()
        .flat_map(|c| {
            let mut c = c.clone();
            if c[0] > c[c.len() - 1] {
                c.reverse();
            }
            c
        })
        .collect();
    let file_bonds = data.lines().skip_while(|l| *l != "Bonds").skip(2).count();
    report.row(
        name,
        "bonds: |perinet's − the file's|",
        model.topo.len().abs_diff(file_bonds) as f64,
        0.0,
        " bonds",
    );
    report.at_least(
        name,
        "crosslinks (bonds between molecules) kept",
        model.topo.crosslink_bonds(),
        3,
    );
    let masses: HashMap<u64, f64> = [(1, 1.0), (2, 2.5)].into_iter().collect();
    let atom_type: HashMap<u64, u64> = data
        .lines()
        .skip_while(|l| !l.starts_with("Atoms"))
        .skip(2)
        .take_while(|l| !l.is_empty())
        .map(|l| {
            let t: Vec<u64> = l
                .split_whitespace()
                .take(3)
                .map(|v| v.parse().unwrap())
                .collect();
            (t[0], t[2])
        })
        .collect();
    let wrong_mass = ids
        .iter()
        .enumerate()
        .filter(|(k, id)| model.mass[*k] != masses[&atom_type[id]])
        .count();
    report.row(
        name,
        "node masses from the file: mismatches",
        wrong_mass as f64,
        0.0,
        " nodes",
    );
    let x = model.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    let lammps = atom_vectors(&read_dump(&dir.join("forces.dump"))[0].1, x.len());
    let fl: Vec<Vector3<f64>> = ids.iter().map(|&id| lammps[id as usize - 1]).collect();
    let scale = max_norm(&f);
    report.row(
        name,
        "per-atom force: max |Δf| / max |f|",
        ratio(max_diff(&f, &fl), scale),
        FORCE_TOL,
        "",
    );
    let e = read_energies(&dir.join("energies.txt"));
    let energies = model.energies(&x);
    for (effect, energy) in model.effects.iter().zip(energies) {
        let column = effect.energy_column();
        let other = e[column][0];
        report.row(
            name,
            &format!("{column}: relative"),
            rel(energy, other),
            ENERGY_TOL,
            "",
        );
    }
}
