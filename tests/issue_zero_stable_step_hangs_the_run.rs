//! Regression: a node of one fibre exactly on a node of another under raw LJ
//! (`effects.vdw.core_radius = 0`) has an infinite pair curvature, so the stable step bound
//! was 0 ns, dt = 0.7 × 0 = 0 and the step count saturated at u64::MAX: `perinet run` looped
//! forever without advancing time. A node pair 1e-6 nm apart gave a bound of ~1e-44 ns, no
//! better. The same happens with a zero-length crosslink bond and `bond_length_floor = 0`.
//! Now the scene is refused, naming the file, `run.dt`, the node that sets the bound and the
//! field to change.

mod common;

use common::*;
use perinet::integrate::Simulation;
use perinet::scene::LoadedScene;
use std::path::Path;

/// Fibre 0 along x; fibre 1 along y with a node `gap` nm above fibre 0's node at x = 0.
fn write(dir: &Path, gap: f64, rest: &str) -> std::path::PathBuf {
    let mut csv = String::from("fibre,x,y,z\n");
    for k in -5..=5 {
        csv.push_str(&format!("0,{k},0,0\n"));
    }
    for k in -5..=5 {
        let z = if k == 0 { gap } else { 0.0 };
        csv.push_str(&format!("1,0,{k},{z:e}\n"));
    }
    std::fs::write(dir.join("nodes.csv"), csv).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        format!("version = 1\n[network.table]\npath = \"nodes.csv\"\n[effects.bonds]\n{rest}[run]\nduration = 1.0\n"),
    )
    .unwrap();
    path
}

fn refusal(path: &Path) -> String {
    let ls = LoadedScene::from_file(path).unwrap();
    match Simulation::from_scene(&ls) {
        Ok(s) => panic!("built with dt {} ns and {} steps", s.dt, s.time_step.steps),
        Err(e) => e.to_string(),
    }
}

#[test]
fn coincident_nodes_under_raw_lj_are_refused_not_run_forever() {
    let dir = tempfile::tempdir().unwrap();
    for gap in [0.0, 1e-6] {
        let path = write(dir.path(), gap, "[effects.vdw]\ncore_radius = 0.0\n");
        let msg = refusal(&path);
        for frag in [
            path.to_str().unwrap(),
            "field `run.dt`",
            "fewer than 2^53 steps",
            "node 5 (fibre 0)",
            "`effects.vdw.core_radius` > 0",
        ] {
            assert!(msg.contains(frag), "gap {gap}: {frag:?} missing in\n{msg}");
        }
    }
    // With the default capped core the same scenes build and run.
    for gap in [0.0, 1e-6] {
        let path = write(dir.path(), gap, "[effects.vdw]\n");
        let ls = LoadedScene::from_file(&path).unwrap();
        let s = Simulation::from_scene(&ls).unwrap();
        assert!(s.dt > 1e-3, "{}", s.dt);
    }
}

#[test]
fn zero_length_crosslink_without_a_length_floor_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        0.0,
        "[material]\nbond_length_floor = 0.0\n[effects.crosslinks]\n",
    );
    let msg = refusal(&path);
    assert!(
        msg.contains("bond of (nearly) zero length: raise `material.bond_length_floor`"),
        "{msg}"
    );
}

#[test]
fn the_cli_refuses_with_exit_code_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), 0.0, "[effects.vdw]\ncore_radius = 0.0\n");
    let out = perinet(
        dir.path(),
        &["run", "scene.toml", "--out", "out", "--quiet"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("scene.toml: field `run.dt`"), "{stderr}");
    assert!(!dir.path().join("out").exists());
}
