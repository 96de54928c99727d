//! The LAMMPS dump of a resumed run is the dump of a run never interrupted (issue 12): on
//! resume the file is cut back to the frames at or before the checkpoint, so frames written
//! after it, or torn in half by a kill, are written again once. (The SIGKILL case is in
//! tests/checkpoint_restart.rs; this one is deterministic.)

mod common;

use perinet::integrate::driver::{self, RunOptions};
use std::io::Write;
use std::path::Path;

fn scene() -> perinet::scene::LoadedScene {
    common::scene(&common::small_network(
        4,
        r#"
[effects.bonds]
[effects.breakage]
[effects.crosslinks]
[loading]
mode = "biaxial"
velocity = 5.0
grip_width = 5.0
[run]
duration = 1.0
[output]
history_every = 0.05
vtk_every = 0.1
checkpoint_every = 0.3
lammps_dump = "traj.lammpstrj"
"#,
    ))
}

fn run(out: &Path, resume: bool) -> perinet::Result<driver::Summary> {
    driver::run(
        &scene(),
        &RunOptions {
            out: out.to_path_buf(),
            threads: 1,
            quiet: true,
            resume,
        },
    )
}

#[test]
fn resuming_cuts_the_dump_back_to_the_checkpoint_and_writes_the_rest_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    run(&out, false).unwrap();
    let path = out.join("traj.lammpstrj");
    let want = std::fs::read(&path).unwrap();
    let frames = want.windows(14).filter(|w| w == b"ITEM: TIMESTEP").count();
    assert_eq!(frames, 11, "t = 0, every 0.1 ns, the end");
    let c = perinet::io::checkpoint::read(&out.join(driver::CHECKPOINT)).unwrap();
    let steps = perinet::integrate::Simulation::from_scene(&scene())
        .unwrap()
        .time_step
        .steps;
    assert!(
        c.step > 0 && c.step < steps,
        "checkpoint at step {}",
        c.step
    );

    // The checkpoint left by the finished run is older than its last frames; a kill then
    // tore a frame in half.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    f.write_all(b"ITEM: TIMESTEP\n99999\nITEM: NUMBER OF ATOMS\n3")
        .unwrap();
    drop(f);
    let s = run(&out, true).unwrap();
    assert_eq!(s.resumed_from_step, Some(c.step));
    let got = std::fs::read(&path).unwrap();
    assert!(
        got == want,
        "resumed dump differs: {} bytes, want {}",
        got.len(),
        want.len()
    );
}

#[test]
fn a_missing_dump_on_resume_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    run(&out, false).unwrap();
    std::fs::remove_file(out.join("traj.lammpstrj")).unwrap();
    let e = run(&out, true).unwrap_err().to_string();
    assert!(e.contains("traj.lammpstrj"), "{e}");
}
