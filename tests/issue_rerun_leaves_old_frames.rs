//! Regression (issue 13): rerunning into a folder left the frames of the earlier run there
//! (24 `.vtp` files beside a `run.pvd` naming 17). A fresh run now first removes the run's own
//! outputs from the folder (history, summary, checkpoint, last good state, its LAMMPS dump,
//! `run.pvd` and `vtk/frame_NNNNNN.vtp`) and nothing else.

mod common;

use common::*;
use std::path::Path;

fn scene(duration: f64, vtk_every: f64) -> String {
    straight(
        1.0,
        &[([-10.0, 0.0, 0.0], [10.0, 0.0, 0.0], 0.0)],
        &format!(
            "[effects.bonds]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 3.0\n[run]\nduration = {duration:?}\n[output]\nvtk_every = {vtk_every:?}\nlammps_dump = \"traj.lammpstrj\"\n"
        ),
    )
}

fn frames(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn a_fresh_run_clears_its_own_old_outputs_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    std::fs::write(dir.path().join("s.toml"), scene(1.0, 0.05)).unwrap();
    perinet_ok(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    let long = frames(&out);
    // Files of the user's in the folder and in vtk/: they must survive.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("vtk/frame_notes.vtp"), "mine too").unwrap();

    std::fs::write(dir.path().join("s.toml"), scene(0.2, 0.1)).unwrap();
    perinet_ok(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    let short = frames(&out);
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let in_pvd = pvd.matches("<DataSet").count();
    eprintln!(
        "first run {} files in vtk/, rerun {} ({in_pvd} in run.pvd)",
        long.len(),
        short.len()
    );
    assert!(
        long.len() > in_pvd + 1,
        "the first run must leave more frames"
    );
    let ours: Vec<&String> = short.iter().filter(|f| *f != "frame_notes.vtp").collect();
    assert_eq!(ours.len(), in_pvd, "{short:?}");
    for f in &ours {
        assert!(pvd.contains(&format!("vtk/{f}")), "{f} not in run.pvd");
    }
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(out.join("vtk/frame_notes.vtp").exists());
    // The dump holds only the new run's frames.
    let dump = std::fs::read_to_string(out.join("traj.lammpstrj")).unwrap();
    assert_eq!(dump.matches("ITEM: TIMESTEP").count(), in_pvd);
}
