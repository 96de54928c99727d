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
use perinet::effects::vdw::Vdw;
use perinet::integrate::Simulation;
use perinet::io::lammps::{self, DeckKind, ExportOptions};
use perinet::model::Model;
use perinet::network::topology::BondKind;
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

struct Row {
    case: String,
    quantity: String,
    error: f64,
    tol: f64,
    unit: &'static str,
}

impl Row {
    fn pass(&self) -> bool {
        self.error.is_finite() && self.error <= self.tol
    }
}

#[derive(Default)]
struct Report {
    rows: Vec<Row>,
    notes: Vec<String>,
}

impl Report {
    fn row(&mut self, case: &str, quantity: &str, error: f64, tol: f64, unit: &'static str) {
        println!(
            "{case:28} {quantity:48} {error:10.3e} <= {tol:8.1e} {}",
            if error.is_finite() && error <= tol {
                "pass"
            } else {
                "FAIL"
            }
        );
        self.rows.push(Row {
            case: case.into(),
            quantity: quantity.into(),
            error,
            tol,
            unit,
        });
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
            let _ = writeln!(
                s,
                "| {} | {} | {:.3e}{} | {:.0e}{} | {} |",
                r.case,
                r.quantity.replace('|', "\\|"),
                r.error,
                r.unit,
                r.tol,
                r.unit,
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
    x0.iter()
        .enumerate()
        .map(|(i, p)| {
            let d = Vector3::from_fn(|k, _| 0.02 * jitter(17, 3 * i as u64 + k as u64));
            Vector3::new(p.x * 1.01, p.y * 0.996, p.z) + d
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

/// Closest pair of nodes of different fibres that LJ acts on (not crosslink-bonded) at `x`,
/// among the pairs of the vdW Verlet list (which holds every pair within cutoff + skin).
fn min_lj_distance(model: &Model, x: &[Vector3<f64>]) -> f64 {
    let Some(vd) = model.get::<Vdw>() else {
        return f64::INFINITY;
    };
    let t = &model.topo;
    let broken = |k: usize| model.breaks.as_ref().is_some_and(|b| b.is_broken(k));
    let mut best = f64::INFINITY;
    for (i, j) in vd.pairs() {
        let (i, j) = (i as usize, j as usize);
        let bonded = t
            .between(i, j)
            .is_some_and(|k| t.kind[k] == BondKind::Crosslink && !broken(k));
        if !bonded {
            best = best.min((x[i] - x[j]).norm());
        }
    }
    best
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

/// LJ pairs must stay above perinet's capped core for the two codes to be comparable.
fn core_row(report: &mut Report, case: &str, model: &Model, x: &[Vector3<f64>]) {
    if let Some(vd) = model.get::<Vdw>() {
        let core = vd.law.r_core;
        if core > 0.0 {
            let d = min_lj_distance(model, x);
            report.row(
                case,
                "capped core inactive: core radius / closest LJ pair",
                core / d,
                1.0,
                "",
            );
        }
    }
}

fn forces_case(report: &mut Report, work: &Path, case: &str, label: &str) {
    for state in ["reference", "deformed"] {
        let name = format!("{label} {state}");
        let (dir, ls) = stage(work, case, &format!("{case}_{state}"));
        let mut model = Model::build(&ls).unwrap();
        let x = if state == "reference" {
            model.net.x0.clone()
        } else {
            deformed(&model.net.x0)
        };
        let n = x.len();
        let mut f = vec![Vector3::zeros(); n];
        model.forces(&x, &mut f);
        core_row(report, &name, &model, &x);
        angle_row(report, &name, min_angle_sine(&model, &x));
        let opts = ExportOptions {
            deck: DeckKind::Forces,
            positions: Some(x.clone()),
            ..Default::default()
        };
        lammps::export(&ls, &model, &opts)
            .unwrap()
            .write(&dir)
            .unwrap();
        run_lmp(&dir, lammps::FORCES_DECK, 1);
        let frames = read_dump(&dir.join(lammps::FORCES_DUMP));
        let fl = atom_vectors(&frames[0].1, n);
        let scale = max_norm(&f);
        report.row(
            &name,
            "per-atom force: max |Δf| / max |f|",
            ratio(max_diff(&f, &fl), scale),
            FORCE_TOL,
            "",
        );
        let e = read_energies(&dir.join(lammps::ENERGIES_FILE));
        // Relative to the largest energy of the state: an energy that is exactly zero in
        // perinet (angles at their reference) is rounding noise in LAMMPS (θ0 goes through
        // degrees), and a relative error of that noise would measure nothing.
        let energies = model.energies(&x);
        let scale = energies.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        for (effect, energy) in model.effects.iter().zip(energies) {
            let column = effect.energy_column();
            let other = e[column][0];
            report.row(
                &name,
                &format!("{column}: |ΔE| / max(|E|, largest energy of the state)"),
                ratio(
                    (energy - other).abs(),
                    energy.abs().max(other.abs()).max(scale),
                ),
                ENERGY_TOL,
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
        report.row(
            &name,
            "cut-plane force x=0, y=0: max |ΔF| / max(|F|, |f|)",
            ratio(max_diff(&p, &l), max_norm(&p).max(scale)),
            FORCE_TOL,
            "",
        );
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
    min_lj: f64,
    min_sine: f64,
}

fn perinet_run(
    ls: &LoadedScene,
    model: Model,
    steps: u64,
    dump_every: u64,
    thermo_every: u64,
) -> PerinetRun {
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
        min_lj: f64::INFINITY,
        min_sine: f64::INFINITY,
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
        if sim.model.get::<Vdw>().is_some() {
            run.min_lj = run.min_lj.min(min_lj_distance(&sim.model, &sim.state.x));
        }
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
    history_tol: f64,
    breakage: bool,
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
    report.row(
        name,
        &format!("positions over {last} steps: max |Δx|"),
        pos,
        POSITION_TOL,
        " nm",
    );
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
        "cut-plane force history F_x, F_y: max |ΔF| / max |F|",
        df,
        history_tol,
        "",
    );
    report.row(
        name,
        "potential energy history (all effects): max |ΔE| / max |E|",
        de,
        history_tol,
        "",
    );
    report.row(
        name,
        "kinetic energy history: relative",
        dk,
        history_tol,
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

fn trajectory_case(
    report: &mut Report,
    work: &Path,
    case: &str,
    label: &str,
    steps: u64,
    ranks: usize,
    history_tol: f64,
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
    if let Some(vd) = model.get::<Vdw>() {
        if vd.law.r_core > 0.0 {
            report.row(
                &name,
                "capped core inactive at every step: core / closest LJ pair",
                vd.law.r_core / p.min_lj,
                1.0,
                "",
            );
        }
    }
    angle_row(report, &format!("{name}, every step"), p.min_sine);
    compare_runs(report, &name, &p, &l, history_tol, breakage);
}

#[test]
fn perinet_matches_lammps() {
    let version = lmp_version();
    let work = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("lammps-validation");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let mut report = Report::default();

    let cases = [
        ("a_bonded", "(a) bonds, crosslinks"),
        ("b1_vdw", "(b1) vdW only"),
        ("b2_vdw_bonds", "(b2) vdW + fibre bonds"),
        ("c_bonded_vdw", "(c) bonds + crosslinks + vdW"),
    ];
    for (case, label) in cases {
        forces_case(&mut report, &work, case, label);
    }
    forces_case(
        &mut report,
        &work,
        "f_bending",
        "(f) bonds + crosslinks + vdW + bending",
    );
    for (case, label) in cases {
        trajectory_case(
            &mut report,
            &work,
            case,
            &format!("{label} trajectory"),
            1000,
            1,
            HISTORY_TOL,
        );
    }
    trajectory_case(
        &mut report,
        &work,
        "d_breakage",
        "(d) breakage, uniaxial pull",
        900,
        1,
        HISTORY_TOL,
    );
    trajectory_case(
        &mut report,
        &work,
        "g_bending_breakage",
        "(g) bending + breakage, uniaxial pull",
        300,
        1,
        HISTORY_TOL,
    );
    trajectory_case(
        &mut report,
        &work,
        "e_full_mpi",
        "(e) full scene",
        200,
        2,
        MPI_TOL,
    );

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
