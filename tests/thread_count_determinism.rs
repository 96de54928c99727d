//! The same seed gives the same network bit for bit, and a full run (bonds, breakage,
//! contact, crosslinks, vdW with Verlet rebuilds, biaxial grips) gives the same history and
//! final state bit for bit with 1 and 2 threads (SPEC: "on any machine and any thread
//! count"), through the library and through `perinet run --threads`.
//!
//! The network has ~4,500 nodes and ~27,000 bonds so that rayon really splits the per-node
//! and per-bond loops (minimum chunk 2,048) and the deterministic sums (chunks of 4,096)
//! have more than one chunk: a thread-count dependence in any of them would show.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::integrate::with_threads;
use perinet::measure::HistoryRow;

fn scene_text() -> String {
    medium_network(
        2,
        r#"[effects.bonds]
[effects.breakage]
critical_strain = 0.05
[effects.contact]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "biaxial"
grip_width = 10.0
velocity = 3.0
[run]
duration = 2.0
[output]
history_every = 0.1
vtk_every = 1.0
"#,
    )
}

fn bits3(v: &[Vector3<f64>]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

/// Every field of a history row, floats as bit patterns.
fn row_bits(r: &HistoryRow) -> Vec<u64> {
    let mut b = vec![
        r.step,
        r.time_ns.to_bits(),
        r.strain.to_bits(),
        r.force_x_pN.to_bits(),
        r.force_y_pN.to_bits(),
    ];
    b.extend(
        r.parts_x_pN
            .iter()
            .chain(&r.parts_y_pN)
            .map(|v| v.to_bits()),
    );
    b.extend([
        r.work_zJ.to_bits(),
        r.grip_work_zJ.to_bits(),
        r.kinetic_zJ.to_bits(),
    ]);
    b.extend(r.energies_zJ.iter().map(|v| v.to_bits()));
    b.extend([r.released_zJ.to_bits(), r.energy_residual_zJ.to_bits()]);
    if let Some((x, y)) = r.broken {
        b.extend([x, y]);
    }
    b.extend(&r.counters);
    b
}

struct Outcome {
    threads: usize,
    rows: Vec<Vec<u64>>,
    last: HistoryRow,
    x: Vec<[u64; 3]>,
    v: Vec<[u64; 3]>,
    f: Vec<[u64; 3]>,
    x0: Vec<[u64; 3]>,
}

fn run_with(threads: usize) -> Outcome {
    with_threads(threads, || {
        let mut sim = simulation(&scene_text());
        let x0 = bits3(&sim.model.net.x0);
        let steps = sim.time_step.steps;
        let mut rows = vec![row_bits(&sim.sample())];
        let mut last = sim.sample();
        for s in 1..=steps {
            sim.step().expect("finite");
            if s % 10 == 0 || s == steps {
                last = sim.sample();
                rows.push(row_bits(&last));
            }
        }
        Outcome {
            threads: rayon::current_num_threads(),
            rows,
            last,
            x: bits3(&sim.state.x),
            v: bits3(&sim.state.v),
            f: bits3(&sim.state.f),
            x0,
        }
    })
    .unwrap()
}

#[test]
fn same_seed_same_network_bitwise() {
    let ls = scene(&scene_text());
    let a = perinet::model::build_network(&ls).unwrap();
    let b = perinet::model::build_network(&ls).unwrap();
    assert_eq!(bits3(&a.x0), bits3(&b.x0));
    assert_eq!(a.fibre, b.fibre);
    assert_eq!(a.offsets, b.offsets);
    // A different seed is a different network (the seed is really used).
    let c = perinet::model::build_network(&scene(&medium_network(3, ""))).unwrap();
    assert_ne!(bits3(&a.x0), bits3(&c.x0));
}

#[test]
fn history_and_state_identical_for_one_and_two_threads() {
    let one = run_with(1);
    let two = run_with(2);
    assert_eq!((one.threads, two.threads), (1, 2));
    // The run exercised what it should: bonds broke, crosslinks too, the list was rebuilt.
    let (broken, broken_xl) = one.last.broken.unwrap();
    assert!(broken > 100, "{broken}");
    assert!(broken_xl > 0);
    // The last counter is the vdW list's rebuild count (see the vdW effect's columns).
    assert!(*one.last.counters.last().unwrap() > 2);
    assert!(
        one.x.len() > 4096,
        "{} nodes: loops would not split",
        one.x.len()
    );
    assert_eq!(one.x0, two.x0, "network");
    assert_eq!(one.rows.len(), two.rows.len());
    for (k, (a, b)) in one.rows.iter().zip(&two.rows).enumerate() {
        assert_eq!(a, b, "history row {k} differs between 1 and 2 threads");
    }
    assert!(one.x == two.x, "final positions differ");
    assert!(one.v == two.v, "final velocities differ");
    assert!(one.f == two.f, "final forces differ");
}

/// `perinet run scene.toml` in `dir` into `t1` and `t2`, with 1 and 2 threads.
fn run_on_one_and_two_threads(dir: &std::path::Path) {
    for t in ["1", "2"] {
        let out = format!("t{t}");
        perinet_ran(
            dir,
            &[
                "run",
                "scene.toml",
                "--out",
                &out,
                "--threads",
                t,
                "--quiet",
            ],
        );
    }
}

#[test]
fn cli_history_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), scene_text()).unwrap();
    run_on_one_and_two_threads(dir.path());
    let read = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    let h1 = read("t1/history.csv");
    assert!(h1.len() > 1000);
    assert!(h1 == read("t2/history.csv"), "history.csv bytes differ");
    // The VTK frames (t = 0, 1, 2 ns) too.
    let mut frames: Vec<String> = std::fs::read_dir(dir.path().join("t1/vtk"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    frames.sort();
    assert_eq!(frames.len(), 3, "{frames:?}");
    for f in &frames {
        assert!(
            read(&format!("t1/vtk/{f}")) == read(&format!("t2/vtk/{f}")),
            "{f} differs"
        );
    }
    let summary = |t: &str| -> serde_json::Value {
        serde_json::from_slice(&read(&format!("t{t}/summary.json"))).unwrap()
    };
    assert_eq!(summary("1")["threads"], 1);
    assert_eq!(summary("2")["threads"], 2);
    assert_eq!(summary("1")["work_end_zJ"], summary("2")["work_end_zJ"]);
}

/// The relaxation before loading too: FIRE's power and norms are sums over every node, and
/// a relaxed run's `relax.csv` and history are the same bytes with 1 and 2 threads.
#[test]
fn relaxed_run_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let text = scene_text().replace(
        "[run]\nduration = 2.0",
        "[relax]\nmax_steps = 400\n[run]\nduration = 0.3",
    );
    assert!(text.contains("[relax]"));
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    run_on_one_and_two_threads(dir.path());
    let read = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    let relax = read("t1/relax.csv");
    assert!(relax.split(|&b| b == b'\n').count() > 4, "FIRE took steps");
    assert!(relax == read("t2/relax.csv"), "relax.csv bytes differ");
    assert!(
        read("t1/history.csv") == read("t2/history.csv"),
        "history.csv bytes differ"
    );
}
