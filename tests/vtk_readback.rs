//! Round trip through the real VTK library: frames written by
//! `perinet::io::vtk` are read back by VTK 9's `vtkXMLPolyDataReader`
//! (via `tests/support/vtk_read.py`) and must come back bit-exact.
//!
//! Needs Debian's `/usr/bin/python3` with `python3-vtk9`.  A missing VTK is a
//! test failure, not a skip: CI installs it, and a silently skipped readback
//! test would let unreadable output ship.

use nalgebra::Vector3;
use perinet::io::vtk::{write_pvd, write_vtp, VtkFrame};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const PYTHON: &str = "/usr/bin/python3";

/// Fibres of 5, 1 and 7 nodes: two polylines around a vertex cell, so the
/// test sees VTK's verts-before-lines cell numbering.
const OFFSETS: [usize; 4] = [0, 5, 6, 13];

struct Frame {
    time: f64,
    pos: Vec<Vector3<f64>>,
    reference: Vec<Vector3<f64>>,
    vel: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    damage: Vec<f64>,
    fibre: Vec<u32>,
}

impl Frame {
    /// Deterministic values with full 53-bit mantissas (and some negative and
    /// tiny ones) so that any float32 truncation or text rounding shows.
    fn new(step: usize) -> Self {
        let n = *OFFSETS.last().unwrap();
        let s = step as f64 * std::f64::consts::E;
        let field = |a: f64| -> Vec<Vector3<f64>> {
            (0..n)
                .map(|i| {
                    let t = i as f64 * std::f64::consts::PI + a + s;
                    Vector3::new(
                        t.sin() * 13.7,
                        (t * 1.618_033_988_749_895).cos(),
                        -t.sqrt() / 3.0,
                    )
                })
                .collect()
        };
        let fibre = OFFSETS
            .windows(2)
            .enumerate()
            .flat_map(|(k, w)| std::iter::repeat_n(10 + 7 * k as u32, w[1] - w[0]))
            .collect();
        Frame {
            time: 0.1 + step as f64 / 3.0,
            pos: field(0.5),
            reference: field(1.0 / 7.0),
            vel: field(2f64.sqrt()),
            force: field(1e-9),
            damage: (0..n)
                .map(|i| ((i + step) as f64 / 3.0f64.sqrt()).fract())
                .collect(),
            fibre,
        }
    }

    fn view(&self) -> VtkFrame<'_> {
        VtkFrame {
            time: self.time,
            positions: &self.pos,
            reference: &self.reference,
            velocity: &self.vel,
            force: &self.force,
            damage: &self.damage,
            fibre: &self.fibre,
            extra: &[],
            intact: None,
        }
    }
}

fn run_reader(path: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/vtk_read.py");
    let probe = Command::new(PYTHON)
        .args(["-c", "import vtkmodules.vtkIOXML"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {PYTHON}: {e}; install python3 and python3-vtk9"));
    assert!(
        probe.status.success(),
        "{PYTHON} cannot import VTK (install Debian's python3-vtk9):\n{}",
        String::from_utf8_lossy(&probe.stderr)
    );
    let out = Command::new(PYTHON)
        .arg(&script)
        .arg(path)
        .output()
        .expect("failed to run vtk_read.py");
    assert!(
        out.status.success(),
        "vtk_read.py failed on {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("vtk_read.py printed invalid JSON")
}

fn as_u64s(v: &Value) -> Vec<u64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_u64().expect("unsigned integer"))
        .collect()
}

/// Asserts that a dumped VTK array is Float64 with `comps` components and
/// holds exactly `expected` (compared as bit patterns).
fn assert_f64_array(arr: &Value, name: &str, comps: u64, expected: &[f64]) {
    assert_eq!(arr["type"], "double", "{name}: VTK type");
    assert_eq!(arr["components"], comps, "{name}: components");
    let got: Vec<f64> = as_u64s(&arr["bits"])
        .into_iter()
        .map(f64::from_bits)
        .collect();
    assert_eq!(got.len(), expected.len(), "{name}: value count");
    for (i, (g, e)) in got.iter().zip(expected).enumerate() {
        assert_eq!(
            g.to_bits(),
            e.to_bits(),
            "{name}[{i}]: VTK read {g:e}, wrote {e:e}"
        );
    }
}

fn flat(v: &[Vector3<f64>]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

fn check_dataset(ds: &Value, f: &Frame, file: &Path) {
    let n = f.pos.len();
    assert_eq!(
        Path::new(ds["file"].as_str().unwrap())
            .canonicalize()
            .unwrap(),
        file.canonicalize().unwrap()
    );
    let time = f64::from_bits(ds["time_bits"].as_u64().expect("time_bits"));
    assert_eq!(
        time.to_bits(),
        f.time.to_bits(),
        "time: VTK side {time:e}, wrote {:e}",
        f.time
    );
    assert_eq!(ds["num_points"], n as u64);
    assert_eq!(ds["num_lines"], 2);
    assert_eq!(ds["num_verts"], 1);
    assert_eq!(ds["num_polys"], 0);
    assert_eq!(ds["num_strips"], 0);
    let lines: Vec<Vec<u64>> = ds["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(as_u64s)
        .collect();
    assert_eq!(lines, vec![(0..5).collect::<Vec<u64>>(), (6..13).collect()]);
    let verts: Vec<Vec<u64>> = ds["verts"]
        .as_array()
        .unwrap()
        .iter()
        .map(as_u64s)
        .collect();
    assert_eq!(verts, vec![vec![5]]);

    assert_f64_array(&ds["points"], "points", 3, &flat(&f.pos));

    let pa = ds["point_arrays"].as_object().unwrap();
    let mut names: Vec<&str> = pa.keys().map(String::as_str).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        ["damage", "displacement", "fibre", "force", "velocity"]
    );
    let disp: Vec<Vector3<f64>> = f
        .pos
        .iter()
        .zip(&f.reference)
        .map(|(x, x0)| x - x0)
        .collect();
    assert_f64_array(&pa["displacement"], "displacement", 3, &flat(&disp));
    assert_f64_array(&pa["velocity"], "velocity", 3, &flat(&f.vel));
    assert_f64_array(&pa["force"], "force", 3, &flat(&f.force));
    assert_f64_array(&pa["damage"], "damage", 1, &f.damage);
    let fibre = &pa["fibre"];
    assert_eq!(fibre["components"], 1);
    assert!(
        fibre.get("bits").is_none(),
        "fibre must be an integer array, got {}",
        fibre["type"]
    );
    let want: Vec<u64> = f.fibre.iter().map(|&k| u64::from(k)).collect();
    assert_eq!(as_u64s(&fibre["values"]), want);

    // VTK numbers cells verts first: the 1-node fibre (id 17), then 10 and 24.
    let ca = ds["cell_arrays"].as_object().unwrap();
    let mut cnames: Vec<&str> = ca.keys().map(String::as_str).collect();
    cnames.sort_unstable();
    assert_eq!(cnames, ["fibre", "kind"]);
    assert_eq!(ca["fibre"]["components"], 1);
    assert!(ca["fibre"].get("bits").is_none());
    assert_eq!(ca["kind"]["type"], "unsigned char");
    assert_eq!(as_u64s(&ca["kind"]["values"]), vec![0, 0, 0]);
    assert_eq!(as_u64s(&ca["fibre"]["values"]), vec![17, 10, 24]);
}

#[test]
fn vtk_reads_back_what_perinet_writes() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<Frame> = (0..2).map(Frame::new).collect();
    let mut entries: Vec<(f64, PathBuf)> = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        let path = dir.path().join(format!("frame_{i:04}.vtp"));
        write_vtp(&path, &OFFSETS, &f.view()).unwrap();
        entries.push((f.time, path));
    }
    let pvd = dir.path().join("run.pvd");
    write_pvd(&pvd, &entries).unwrap();

    let pvd_text = std::fs::read_to_string(&pvd).unwrap();
    assert!(
        pvd_text.contains("file=\"frame_0000.vtp\""),
        "pvd must use paths relative to its directory:\n{pvd_text}"
    );

    let json = run_reader(&pvd);
    let datasets = json["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), 2);
    for ((ds, f), (_, file)) in datasets.iter().zip(&frames).zip(&entries) {
        check_dataset(ds, f, file);
    }
    // Reading a single .vtp directly works too (no time attached).
    let single = run_reader(&entries[1].1);
    let mut ds = single["datasets"][0].clone();
    assert_eq!(ds["time_bits"], Value::Null);
    ds["time_bits"] = frames[1].time.to_bits().into();
    check_dataset(&ds, &frames[1], &entries[1].1);
}
