//! Regression test: the stable-step bound was computed only at the reference state, so vdW
//! contact forming during a run (much stiffer than the pairs' starting distances) went
//! unnoticed and a run could blow up silently (found by the LAMMPS validation work at vdW
//! strength 30). Now the bound is recomputed at every neighbour-list rebuild; the lowest
//! value met and a warning when the step was above it go into summary.json and stderr, and
//! by default (`run.step_follows_bound`) the step drops to `dt_fraction` of a lower bound.
//!
//! Scene: two bonded straight fibres 2 nm apart (beyond the LJ inflection at 1.369 nm, so
//! their starting pairs add no stiffness), vdW 30x, no contact branch; attraction pulls them
//! into contact within a fraction of a nanosecond.

mod common;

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
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // A run that completed: 0, or 3 when it failed its checks.
    let owed = common::status_for(&out.join("summary.json"));
    assert_eq!(o.status.code(), Some(owed));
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
    // The step held at 0.7 of the reference bound: contact makes it unstable, and the run
    // says so.
    let (s, stderr, _) = run("step_follows_bound = false");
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
    assert_eq!(s["checks"]["step_above_bound"], true);
    assert!(stderr.contains("warning: the time step"), "{stderr}");

    let fixed_residual = rows_residual(&run("step_follows_bound = false").2);

    // The step follows the bound down as contact forms (by default; here with the bound
    // rechecked every step, since this contact forms within tens of steps): it ends below the
    // lowest bound met, and the energy balance holds (residual within 5 % of the adhesion
    // energy gained, a thousandth of the fixed step's). The bound fell faster than a step
    // once (into contact between two rechecks), and the run says so: its step check fails
    // with that overrun, and the advice names the recheck interval.
    let (s, stderr, rows) = run("step_bound_recheck_every = 1");
    let w = s["warning"].as_str().expect("the overrun is reported");
    assert!(w.contains("step_bound_recheck_every"), "{w}");
    assert!(stderr.contains("warning: the time step"), "{stderr}");
    assert_eq!(s["checks"]["step_above_bound"], true);
    let overrun = s["step_course"]["largest_overrun"].as_f64().unwrap();
    assert!(overrun > 1.0 && overrun < 1.25, "{overrun}");
    let course = &s["step_course"];
    assert!(course["dt_changes"].as_u64().unwrap() >= 2, "{course}");
    let (start, end) = (
        course["dt_max_ns"].as_f64().unwrap(),
        course["dt_end_ns"].as_f64().unwrap(),
    );
    assert_eq!(start, dt, "the run starts at the same step");
    let lowest = s["dt_bound_lowest_ns"].as_f64().unwrap();
    assert!(
        end < lowest && end < 0.5 * start,
        "{end} vs {lowest}, {start}"
    );
    assert!((s["simulated_ns"].as_f64().unwrap() - 4.0).abs() < end);
    let last = rows.last().unwrap();
    let (vdw, residual) = (last[13], last[15]);
    assert!(
        vdw < -100.0,
        "the fibres should have come into contact: vdW {vdw} zJ"
    );
    let gained = rows.iter().map(|r| rows[0][13] - r[13]).fold(0.0, f64::max);
    assert!(
        residual.abs() < 0.05 * gained,
        "residual {residual} zJ vs vdW gained {gained} zJ"
    );
    assert!(
        rows_residual(&rows) < 1e-3 * fixed_residual,
        "residual {} zJ vs {fixed_residual} zJ at the fixed step",
        rows_residual(&rows)
    );
}

/// The largest |energy residual| of a history (zJ).
fn rows_residual(rows: &[Vec<f64>]) -> f64 {
    rows.iter().map(|r| r[15].abs()).fold(0.0, f64::max)
}
