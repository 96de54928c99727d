//! The command line end to end: `perinet check` prints the derived quantities, `perinet
//! generate` writes .csv and .vtp and prints the network counts (and the .csv reads back as a
//! `[network.table]` scene with the same nodes, bit for bit), `perinet run` writes
//! history.csv with the required columns, summary.json and run.pvd, and the VTK frames of a
//! real run read back through VTK hold the run's final state.

mod common;

use common::*;
use nalgebra::Vector3;
use serde_json::Value;

const PI: f64 = std::f64::consts::PI;

/// 11 nodes along x (≤ 32, see tests/issue_kdtree_panics_on_collinear_nodes.rs).
fn fibre_scene(extra: &str) -> String {
    straight(
        1.0,
        &[([0.0; 3], [10.0, 0.0, 0.0], 0.0)],
        &format!("[material]\nyoungs_modulus = 1500.0\ndiameter = 1.2\ndensity = 1.1\nhorizon = 3.0\n[effects.bonds]\n{extra}"),
    )
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs(),
        "{what}: {got} vs {want}"
    );
}

#[test]
fn check_prints_the_derived_quantities() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("fibre.toml"),
        fibre_scene("[effects.breakage]\n[effects.vdw]\n[run]\nduration = 1.0\n"),
    )
    .unwrap();
    let out = perinet_ok(dir.path(), &["check", "fibre.toml"]);
    let (first, json) = out.split_once('\n').unwrap();
    assert_eq!(first, "scene fibre.toml is valid");
    let d: Value = serde_json::from_str(json).unwrap();
    let f = |k: &str| d[k].as_f64().unwrap_or_else(|| panic!("{k} missing: {d}"));
    let area = PI * 1.2 * 1.2 / 4.0;
    close(f("area_nm2"), area, "area π d²/4");
    close(f("spacing_nm"), 1.0, "spacing");
    close(f("node_volume_nm3"), area, "V = A Δ");
    close(f("node_mass_ag"), 1.1 * area, "m = ρ V");
    // Calibrated c = E A / (V² Σk), m = 3.
    assert_eq!(d["micromodulus"]["m"], 3);
    close(
        d["micromodulus"]["c_pN_per_nm6"].as_f64().unwrap(),
        1500.0 * area / (area * area * 6.0),
        "c",
    );
    // Stable step: an interior node has bonds k = cV²/ℓ for ℓ = 1, 2, 3 on both sides,
    // K = 2 (E A/6)(1 + 1/2 + 1/3) = 11 E A/18, and dt_b = √(2 m/K) = √(36 ρ Δ/(11 E)). The
    // vdW pairs here (none: one fibre) add nothing.
    close(
        f("dt_bound_ns"),
        (36.0f64 * 1.1 / (11.0 * 1500.0)).sqrt(),
        "dt_bound",
    );
    close(f("dt_ns"), 0.7 * f("dt_bound_ns"), "dt = 0.7 dt_bound");
    assert_eq!(d["steps"].as_f64().unwrap(), (1.0 / f("dt_ns")).ceil());
    // Fracture energy per length ½ E A s_c² and the dimensionless vdW strength.
    close(
        f("fracture_energy_per_length_zJ_per_nm"),
        0.5 * 1500.0 * area * 0.09,
        "½ E A s_c²",
    );
    close(
        f("vdw_strength_number"),
        f("vdw_adhesion_per_length_zJ_per_nm") / f("fracture_energy_per_length_zJ_per_nm"),
        "strength number",
    );
    let c = &d["counts"];
    assert_eq!(c["nodes"], 11);
    assert_eq!(c["fibres"], 1);
    assert_eq!(c["bonds"], 10 + 9 + 8);
    assert_eq!(d["vdw_pairs"], 0);
}

fn generate_scene() -> String {
    small_network(
        3,
        "[effects.bonds]\n[effects.crosslinks]\n[effects.vdw]\n[run]\nduration = 0.1\n",
    )
}

/// `key: N` from a stdout line starting with `key:`.
fn count(stdout: &str, key: &str) -> usize {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("{key}:")))
        .unwrap_or_else(|| panic!("no `{key}:` line in\n{stdout}"));
    line[key.len() + 1..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn generate_writes_csv_and_vtp_and_the_csv_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("net.toml"), generate_scene()).unwrap();
    let csv_out = perinet_ok(dir.path(), &["generate", "net.toml", "--out", "net.csv"]);
    let vtp_out = perinet_ok(dir.path(), &["generate", "net.toml", "--out", "net.vtp"]);
    // Both print the same counts, and they are the library's.
    let m = model(&generate_scene());
    let cn = &simulation(&generate_scene()).derived().counts;
    for out in [&csv_out, &vtp_out] {
        assert_eq!(count(out, "fibres"), cn.fibres);
        assert_eq!(count(out, "nodes"), cn.nodes);
        assert_eq!(count(out, "bonds"), cn.bonds);
        assert_eq!(count(out, "crossovers"), cn.crossovers.unwrap());
        assert_eq!(count(out, "bonded crossovers"), cn.bonded_crossovers);
        let bonds_line = out.lines().find(|l| l.starts_with("bonds:")).unwrap();
        assert!(
            bonds_line.contains(&format!(
                "({} along fibres, {} crosslink)",
                cn.fibre_bonds, cn.crosslink_bonds
            )),
            "{bonds_line}"
        );
    }
    assert!(cn.crossovers.unwrap() > 0 && cn.crosslink_bonds > 0);

    // The .csv as a node table: the same nodes bit for bit, the same fibres.
    std::fs::write(
        dir.path().join("table.toml"),
        "version = 1\n[network.table]\npath = \"net.csv\"\n[effects.bonds]\n[run]\nduration = 0.1\n",
    )
    .unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&dir.path().join("table.toml")).unwrap();
    let t = perinet::model::Model::build(&ls).unwrap();
    assert_eq!(t.net.nodes(), m.net.nodes());
    assert_eq!(t.net.offsets, m.net.offsets);
    for (a, b) in t.net.x0.iter().zip(&m.net.x0) {
        for k in 0..3 {
            assert_eq!(a[k].to_bits(), b[k].to_bits(), "node {a:?} vs {b:?}");
        }
    }
    // Generated segments are Δ = 1 nm long, so the table's mean-segment spacing is 1 nm.
    assert!((t.net.spacing - 1.0).abs() < 1e-12);

    // The .vtp through VTK: every node, in order, as Float64 points.
    let v = vtk_read(&dir.path().join("net.vtp"));
    let ds = &v["datasets"][0];
    assert_eq!(ds["num_points"], m.net.nodes() as u64);
    let pts = vtk_f64(&ds["points"]);
    let want: Vec<f64> = m.net.x0.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    assert!(pts
        .iter()
        .zip(&want)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    let cells = ds["num_lines"].as_u64().unwrap() + ds["num_verts"].as_u64().unwrap();
    let kind = ds["cell_arrays"]["kind"]["values"].as_array().unwrap();
    assert_eq!(kind.len() as u64, cells);
    // Nothing is broken yet: every fibre whole, every crosslink bond a line.
    let pieces = kind.iter().filter(|k| k.as_u64() == Some(0)).count();
    assert_eq!(pieces, m.net.fibres());
    assert_eq!(kind.len() - pieces, cn.crosslink_bonds);
}

const REQUIRED: [&str; 9] = [
    "time_ns",
    "strain",
    "force_x_pN",
    "force_y_pN",
    "work_zJ",
    "kinetic_zJ",
    "elastic_zJ",
    "vdw_zJ",
    "broken_bonds",
];

fn run_scene() -> String {
    small_network(
        6,
        r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "biaxial"
grip_width = 5.0
velocity = 2.0
[run]
duration = 0.5
[output]
history_every = 0.05
vtk_every = 0.25
"#,
    )
}

#[test]
fn run_writes_history_summary_and_a_vtk_series_that_vtk_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("run.toml"), run_scene()).unwrap();
    let stdout = perinet_ok(dir.path(), &["run", "run.toml", "--out", "out", "--quiet"]);
    assert!(stdout.contains("wrote out/history.csv, summary.json, run.pvd (3 VTK frames)"));
    let out = dir.path().join("out");

    let (header, rows) = read_history(&out.join("history.csv"));
    for c in REQUIRED {
        column(&header, c);
    }
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let dt = summary["dt_ns"].as_f64().unwrap();
    let steps = summary["steps"].as_u64().unwrap();
    assert_eq!(steps, (0.5 / dt).ceil() as u64);
    assert_eq!(summary["vtk_frames"], 3);
    assert_eq!(summary["stopped"], Value::Null);
    // A row every round(0.05/dt) steps, plus t = 0 and the last step.
    let every = (0.05 / dt).round() as u64;
    let expect_rows = steps / every + 1 + u64::from(!steps.is_multiple_of(every));
    assert_eq!(rows.len() as u64, expect_rows);
    let t = column(&header, "time_ns");
    assert_eq!(rows[0][t], 0.0);
    close(rows.last().unwrap()[t], steps as f64 * dt, "last time");
    // Strain = 2 v0 t / (L − 2 grip width) with L = 40 nm: the nominal rate.
    let s = column(&header, "strain");
    close(
        rows.last().unwrap()[s],
        2.0 * 2.0 * steps as f64 * dt / 30.0,
        "strain",
    );
    let last = rows.last().unwrap();
    assert_eq!(
        summary["work_end_zJ"].as_f64().unwrap(),
        last[column(&header, "work_zJ")]
    );
    assert!(
        last[column(&header, "work_zJ")] > 0.0,
        "stretching costs work"
    );

    // The reference positions, from `generate --out x.csv`.
    perinet_ok(dir.path(), &["generate", "run.toml", "--out", "x.csv"]);
    let x0 = perinet::network::table::read(&dir.path().join("x.csv"), None)
        .unwrap()
        .x0;

    // The same run through the library, to know the final state exactly (runs are
    // deterministic, see tests/thread_count_determinism.rs).
    let mut sim = simulation(&run_scene());
    while sim.state.step < steps {
        sim.step().unwrap();
    }

    let v = vtk_read(&out.join("run.pvd"));
    let frames = v["datasets"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    let last = frames.last().unwrap();
    assert_eq!(
        f64::from_bits(last["time_bits"].as_u64().unwrap()),
        sim.state.t
    );
    let n = x0.len();
    assert_eq!(last["num_points"], n as u64);
    let pa = last["point_arrays"].as_object().unwrap();
    let mut names: Vec<&str> = pa.keys().map(String::as_str).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        ["damage", "displacement", "fibre", "force", "velocity"]
    );
    let pts = vtk_f64(&last["points"]);
    let disp = vtk_f64(&pa["displacement"]);
    let vel = vtk_f64(&pa["velocity"]);
    let force = vtk_f64(&pa["force"]);
    let damage = vtk_f64(&pa["damage"]);
    let flat =
        |v: &[Vector3<f64>]| -> Vec<f64> { v.iter().flat_map(|p| [p.x, p.y, p.z]).collect() };
    let same = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (p, q)) in a.iter().zip(b).enumerate() {
            assert_eq!(p.to_bits(), q.to_bits(), "{what}[{i}]: {p} vs {q}");
        }
    };
    same(&pts, &flat(&sim.state.x), "points");
    same(&vel, &flat(&sim.state.v), "velocity");
    same(&force, &flat(&sim.state.f), "force");
    // Displacement = position − reference, the reference read from the generated table.
    let want_disp: Vec<f64> = pts
        .iter()
        .zip(x0.iter().flat_map(|p| [p.x, p.y, p.z]))
        .map(|(p, r)| p - r)
        .collect();
    same(&disp, &want_disp, "displacement");
    assert!(disp.iter().any(|d| d.abs() > 0.1), "the run moved nothing");
    // Damage is a fraction of broken bonds per node.
    assert!(damage.iter().all(|d| (0.0..=1.0).contains(d)));
    let broken = sim.model.broken_counts().unwrap().0;
    assert_eq!(damage.iter().any(|d| *d > 0.0), broken > 0);
    // The first frame is the reference state.
    let first = vtk_f64(&frames[0]["points"]);
    same(&first, &flat(&x0), "first frame points");
}
