//! Regression (issue 13): with `output.vtk = false` a run printed that it wrote `run.pvd` and
//! left an empty `vtk/` folder. Now it writes neither, prints only what it wrote, and
//! `summary.json` lists the files (`outputs`).

mod common;

use common::*;

#[test]
fn a_run_without_vtk_writes_and_claims_no_vtk() {
    let dir = tempfile::tempdir().unwrap();
    let text = straight(
        1.0,
        &[([-10.0, 0.0, 0.0], [10.0, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 3.0\n[run]\nduration = 0.2\n[output]\nvtk = false\n",
    );
    std::fs::write(dir.path().join("s.toml"), &text).unwrap();
    let stdout = perinet_ok(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    let out = dir.path().join("o");
    assert!(!out.join("run.pvd").exists());
    assert!(!out.join("vtk").exists(), "an empty vtk/ was left");
    assert!(
        !stdout.contains("run.pvd") && !stdout.contains("VTK"),
        "{stdout}"
    );
    assert!(
        stdout.contains("wrote o/history.csv, summary.json\n"),
        "{stdout}"
    );
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        s["outputs"],
        serde_json::json!(["history.csv", "summary.json"])
    );
    assert_eq!(s["vtk_frames"], 0);
    // With VTK on, the same run names run.pvd and its frames.
    std::fs::write(
        dir.path().join("s.toml"),
        text.replace("vtk = false", "vtk = true"),
    )
    .unwrap();
    let stdout = perinet_ok(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    assert!(
        stdout.contains("wrote o/history.csv, summary.json, run.pvd (2 VTK frames)"),
        "{stdout}"
    );
    assert!(out.join("vtk/frame_000000.vtp").exists());
}
