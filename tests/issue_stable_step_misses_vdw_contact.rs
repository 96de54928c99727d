//! Regression test: the stable-step bound was computed only at the reference state, so vdW
//! contact forming during a run (much stiffer than the pairs' starting distances) went
//! unnoticed and a run could blow up silently (found by the LAMMPS validation work at vdW
//! strength 30). Now the bound is recomputed at every neighbour-list rebuild; the lowest
//! value met and a warning when the step was above it go into summary.json and stderr.
//!
//! Scene: two bonded straight fibres 2 nm apart (beyond the LJ inflection at 1.369 nm, so
//! their starting pairs add no stiffness), vdW 30x, no contact branch; attraction pulls them
//! into contact within a fraction of a nanosecond.

use std::process::Command;

const SCENE: &str = r#"
version = 1
[network.straight]
spacing = 1.0
fibres = [ { start = [-20.0, 0.0, 0.0], end = [20.0, 0.0, 0.0] }, { start = [-20.0, 2.0, 0.0], end = [20.0, 2.0, 0.0] } ]
[effects.bonds]
[effects.vdw]
strength = 30.0
[run]
duration = 4.0
DT
[output]
vtk = false
history_every = 0.5
"#;

fn run(dt_line: &str) -> (serde_json::Value, String, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, SCENE.replace("DT", dt_line)).unwrap();
    let out = dir.path().join("o");
    let o = Command::new(env!("CARGO_BIN_EXE_perinet"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let rows = hist
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (s, String::from_utf8_lossy(&o.stderr).into_owned(), rows)
}

#[test]
fn contact_forming_during_the_run_is_caught_by_the_bound() {
    // Default step (0.7 of the reference bound): contact makes it unstable.
    let (s, stderr, _) = run("");
    let dt = s["dt_ns"].as_f64().unwrap();
    let reference = s["dt_bound_ns"].as_f64().unwrap();
    let lowest = s["dt_bound_lowest_ns"].as_f64().unwrap();
    assert!(
        lowest < 0.5 * reference,
        "lowest bound {lowest} vs reference {reference}"
    );
    assert!(dt > lowest);
    assert!(s["warning"]
        .as_str()
        .unwrap()
        .contains("above the stable bound"));
    assert!(stderr.contains("warning: the time step"), "{stderr}");

    // A step below the lowest bound: no warning, and the energy balance holds
    // (residual within 2 % of the adhesion energy gained).
    let (s, stderr, rows) = run("dt_fraction = 0.18");
    assert!(s["warning"].is_null(), "{:?}", s["warning"]);
    assert!(!stderr.contains("warning"));
    assert!(s["dt_ns"].as_f64().unwrap() < s["dt_bound_lowest_ns"].as_f64().unwrap());
    let last = rows.last().unwrap();
    let (vdw, residual) = (last[13], last[15]);
    assert!(
        vdw < -100.0,
        "the fibres should have come into contact: vdW {vdw} zJ"
    );
    assert!(
        residual.abs() < 0.02 * vdw.abs(),
        "residual {residual} zJ vs vdW {vdw} zJ"
    );
}
