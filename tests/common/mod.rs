//! Helpers shared by the integration tests: scene builders, a seeded displacement field, the
//! CLI runner and a history reader. Every scene here is small enough to run in well under a
//! second in release mode.
//!
//! Each test binary uses a different subset, so unused items are expected.
#![allow(dead_code)]

use nalgebra::Vector3;
use perinet::model::Model;
use perinet::network::Network;
use perinet::scene::LoadedScene;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Parses and validates scene text; `name` stands in for the file in messages.
pub fn scene(text: &str) -> LoadedScene {
    LoadedScene::from_str(text, Path::new("<test scene>"))
        .unwrap_or_else(|e| panic!("test scene is invalid: {e}\n{text}"))
}

/// A small generated wavy network (paper Algorithm 1, γ = 0.3, two families, no rotation) in
/// a 40 × 40 × 3 nm box: about 350 nodes, a dozen real 3-D crossovers. `effects` and any other
/// sections are appended verbatim.
pub fn small_network(seed: u64, rest: &str) -> String {
    format!(
        r#"version = 1
seed = {seed}
[network.generate]
box_min = [-20.0, -20.0, -1.5]
box_max = [20.0, 20.0, 1.5]
gamma = 0.3
families = [ {{ direction = "+x", count = 4 }}, {{ direction = "+y", count = 4 }} ]
rotate = false
{rest}
"#
    )
}

/// A medium network (four families of 12 fibres, rotated, cut to [-50, 50]²): about 5,000
/// nodes and 30,000 bonds, enough that rayon really splits every per-node and per-bond loop
/// (their minimum chunk is 2,048 items) when two threads are available.
pub fn medium_network(seed: u64, rest: &str) -> String {
    format!(
        r#"version = 1
seed = {seed}
[network.generate]
box_min = [-60.0, -60.0, -2.0]
box_max = [60.0, 60.0, 2.0]
gamma = 0.3
cut_half_width = 50.0
families = [
  {{ direction = "+x", count = 12 }}, {{ direction = "+y", count = 12 }},
  {{ direction = "-x", count = 12 }}, {{ direction = "-y", count = 12 }},
]
{rest}
"#
    )
}

/// The energy-balance network (tests/energy_balance.rs, tests/multiple_time_stepping.rs):
/// four families of 6 fibres cut to [-40, 40]², bonds, contact, crosslinks and vdW (`vdw`
/// the lines of its section), no breakage, biaxial grips, and `run` the lines of the run
/// section.
pub fn balance_network(vdw: &str, run: &str) -> String {
    format!(
        r#"version = 1
seed = 3
[network.generate]
box_min = [-60.0, -60.0, -2.5]
box_max = [60.0, 60.0, 2.5]
cut_half_width = 40.0
families = [
  {{ direction = "+x", count = 6 }}, {{ direction = "+y", count = 6 }},
  {{ direction = "-x", count = 6 }}, {{ direction = "-y", count = 6 }},
]
[effects.bonds]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
{vdw}
[loading]
mode = "biaxial"
velocity = 2.0
grip_width = 8.0
[run]
{run}
"#
    )
}

/// Straight fibres given as (start, end, shift) with spacing Δ, then `rest`.
pub fn straight(spacing: f64, fibres: &[([f64; 3], [f64; 3], f64)], rest: &str) -> String {
    let list: Vec<String> = fibres
        .iter()
        .map(|(a, b, s)| {
            format!(
                "{{ start = [{:?}, {:?}, {:?}], end = [{:?}, {:?}, {:?}], shift = {:?} }}",
                a[0], a[1], a[2], b[0], b[1], b[2], s
            )
        })
        .collect();
    format!(
        "version = 1\n[network.straight]\nspacing = {spacing:?}\nfibres = [{}]\n{rest}\n",
        list.join(", ")
    )
}

/// A network of one-node fibres at the given points (for pair-law tests), with spacing Δ
/// setting the node volumes V = A Δ.
pub fn point_fibres(points: &[Vector3<f64>], spacing: f64) -> Network {
    Network::from_fibres(points.iter().map(|p| vec![*p]).collect(), spacing, None)
}

/// Builds a model from scene text.
pub fn model(text: &str) -> Model {
    Model::build(&scene(text)).unwrap_or_else(|e| panic!("model build failed: {e}"))
}

/// Reference positions displaced by a seeded field uniform in [−amp, amp]³ (nm).
pub fn displaced(x0: &[Vector3<f64>], amp: f64, seed: u64) -> Vec<Vector3<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    x0.iter()
        .map(|p| {
            p + Vector3::new(
                rng.gen_range(-amp..=amp),
                rng.gen_range(-amp..=amp),
                rng.gen_range(-amp..=amp),
            )
        })
        .collect()
}

/// The `perinet` binary built for this test run.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_perinet"))
}

/// Runs `perinet` with arguments in `dir`.
pub fn perinet(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .current_dir(dir)
        .args(args)
        .output()
        .expect("failed to start perinet")
}

/// Runs `perinet` and requires success, returning stdout.
pub fn perinet_ok(dir: &Path, args: &[&str]) -> String {
    let out = perinet(dir, args);
    assert!(
        out.status.success(),
        "perinet {args:?} failed ({:?}):\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 stdout")
}

/// The exit status `perinet run` owes a run that completed with this `summary.json`: 0 when
/// it passed its checks, 3 when it failed them.
pub fn status_for(summary: &Path) -> i32 {
    let s: serde_json::Value = serde_json::from_slice(
        &std::fs::read(summary).unwrap_or_else(|e| panic!("{summary:?}: {e}")),
    )
    .expect("summary.json is JSON");
    if s["checks"]["valid"] == true {
        0
    } else {
        3
    }
}

/// Runs `perinet run …` (`args` with its `--out DIR`), requires that the run completed, with
/// the status its checks call for ([`status_for`]), and returns stdout.
pub fn perinet_ran(dir: &Path, args: &[&str]) -> String {
    let out = perinet(dir, args);
    let folder = args
        .iter()
        .position(|&a| a == "--out")
        .map(|k| args[k + 1])
        .expect("a run with --out");
    assert_eq!(
        out.status.code(),
        Some(status_for(&dir.join(folder).join("summary.json"))),
        "perinet {args:?}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 stdout")
}

/// history.csv as (header, rows of numbers).
pub fn read_history(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("bad value {v}")))
                .collect::<Vec<f64>>()
        })
        .collect();
    (header, rows)
}

/// Index of a history column.
pub fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("history has no column {name}: {header:?}"))
}

/// Total energy kinetic + every effect's energy + released of a sampled row (zJ).
pub fn total_energy(r: &perinet::measure::HistoryRow) -> f64 {
    r.kinetic_zJ + r.energies_zJ.iter().sum::<f64>() + r.released_zJ
}

/// Energy of the model at positions x: every effect's, with the current neighbour list and
/// break state (nothing is updated).
pub fn potential_energy(m: &Model, x: &[Vector3<f64>]) -> f64 {
    m.energies(x).iter().sum()
}

/// Energy of the effect whose history column is `column` (e.g. `elastic_zJ`) at x.
pub fn effect_energy(m: &Model, column: &str, x: &[Vector3<f64>]) -> f64 {
    let k = m
        .effects
        .iter()
        .position(|e| e.energy_column() == column)
        .unwrap_or_else(|| panic!("the model has no effect with energy {column}"));
    m.energies(x)[k]
}

/// A scene's simulation at its reference state with the scene's time step.
pub fn simulation(text: &str) -> perinet::integrate::Simulation {
    perinet::integrate::Simulation::from_scene(&scene(text))
        .unwrap_or_else(|e| panic!("simulation setup failed: {e}"))
}

/// A model's simulation with the time step its scene would choose.
pub fn simulate(ls: &LoadedScene, m: Model) -> perinet::integrate::Simulation {
    let step =
        perinet::integrate::stable::choose(ls, &m).unwrap_or_else(|e| panic!("time step: {e}"));
    perinet::integrate::Simulation::new(m, step)
}

/// The value of counter `name` (e.g. `vdw_pairs`) in a sampled row of `sim`.
pub fn counter(
    sim: &perinet::integrate::Simulation,
    row: &perinet::measure::HistoryRow,
    name: &str,
) -> u64 {
    let cols = sim.columns();
    let k = cols
        .counters
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no counter {name}: {:?}", cols.counters));
    row.counters[k]
}

/// Debian's Python with VTK 9, as tests/vtk_readback.rs uses it.
pub const PYTHON: &str = "/usr/bin/python3";

/// Reads a .pvd or .vtp with the real VTK library through tests/support/vtk_read.py and
/// returns its JSON dump. A missing VTK is a failure, not a skip (see tests/vtk_readback.rs).
pub fn vtk_read(path: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/vtk_read.py");
    let out = Command::new(PYTHON)
        .arg(&script)
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {PYTHON}: {e}; install python3-vtk9"));
    assert!(
        out.status.success(),
        "vtk_read.py failed on {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("vtk_read.py printed invalid JSON")
}

/// A VTK Float64 array from `vtk_read` as f64 values (from their bit patterns).
pub fn vtk_f64(arr: &serde_json::Value) -> Vec<f64> {
    assert_eq!(arr["type"], "double", "VTK array type");
    arr["bits"]
        .as_array()
        .expect("bits")
        .iter()
        .map(|b| f64::from_bits(b.as_u64().expect("u64")))
        .collect()
}

/// A corpus folder holds exactly the cases of its test's table (files `NAME.ext`), and its
/// README lists every case in a table row `| NAME |`.
#[allow(dead_code)]
pub fn assert_corpus_matches(dir: &Path, ext: &str, cases: &[&str]) {
    let on_disk: std::collections::BTreeSet<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| n.strip_suffix(ext).map(str::to_string))
        .collect();
    let listed: std::collections::BTreeSet<String> = cases.iter().map(|c| c.to_string()).collect();
    assert_eq!(
        on_disk,
        listed,
        "files in {} vs the table of cases",
        dir.display()
    );
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for c in cases {
        assert!(
            readme.contains(&format!("| {c} |")),
            "{c} not in {}/README.md",
            dir.display()
        );
    }
}
