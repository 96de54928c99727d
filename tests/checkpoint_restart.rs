//! A run killed with SIGKILL at any moment and resumed with `--resume` finishes with a
//! history identical, byte for byte, to the uninterrupted run (issue 5), and so is its LAMMPS
//! dump (issue 12).

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const SCENE: &str = r#"
version = 1
seed = 5
[network.generate]
box_min = [-60.0, -60.0, -2.5]
box_max = [60.0, 60.0, 2.5]
cut_half_width = 40.0
families = [
  { direction = "+x", count = 6 }, { direction = "+y", count = 6 },
  { direction = "-x", count = 6 }, { direction = "-y", count = 6 },
]
[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
fraction = 0.5
critical_strain_sd = 0.1
[effects.vdw]
strength = 3.0
[loading]
mode = "biaxial"
velocity = 3.0
grip_width = 8.0
[run]
duration = 6.0
[output]
history_every = 0.05
vtk_every = 2.0
checkpoint_every = 0.4
lammps_dump = "traj.lammpstrj"
"#;

fn perinet() -> Command {
    Command::new(env!("CARGO_BIN_EXE_perinet"))
}

fn run_to_end(scene: &Path, out: &Path, resume: bool) {
    let mut c = perinet();
    c.args([
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    if resume {
        c.arg("--resume");
    }
    let st = c.status().expect("perinet runs");
    // A run that completed: 0, or 3 when it failed its checks (the spectral scene's overrun).
    let owed = common::status_for(&out.join("summary.json"));
    assert_eq!(st.code(), Some(owed), "run failed: {st}");
}

#[test]
fn killed_and_resumed_run_gives_identical_history() {
    killed_and_resumed(SCENE);
}

/// Under the spectral bound the step follows the bound (here rechecked every 20 steps): the
/// checkpoint carries the step's course, and the resumed run its schedule.
#[test]
fn killed_and_resumed_spectral_run_gives_identical_history() {
    let scene = SCENE.replace(
        "[run]\n",
        "[run]\nstep_bound = \"spectral\"\nstep_bound_recheck_every = 20\n",
    );
    let s = killed_and_resumed(&scene);
    let changes = s["step_course"]["dt_changes"].as_u64().unwrap();
    assert!(changes > 0, "the step never changed: the test did not test");
}

/// Under multiple time stepping (`run.vdw_every`) the checkpoint carries the fast and the
/// slow forces apart, and a resumed run continues on the same bits.
#[test]
fn killed_and_resumed_multiple_time_step_run_gives_identical_history() {
    let scene = SCENE.replace("[run]\n", "[run]\nvdw_every = 3\n");
    let s = killed_and_resumed(&scene);
    assert_eq!(s["vdw_every"].as_u64(), Some(3), "the run did not step so");
}

/// Kills and resumes a run of `text`; returns the resumed run's summary.
fn killed_and_resumed(text: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let reference = dir.path().join("reference");
    let t0 = Instant::now();
    run_to_end(&scene, &reference, false);
    let full = t0.elapsed();
    let want = std::fs::read(reference.join("history.csv")).unwrap();
    let rows = want.iter().filter(|&&b| b == b'\n').count();
    assert!(rows > 100, "history has {rows} lines");

    // Kill four times, each run soon after it has written a checkpoint beyond the last
    // one (so every kill leaves progress to resume from), at a different delay after that
    // write: a fixed fraction of the whole run's time raced the process start-up and the
    // resumed runs' head start, and on a fast machine the runs ended before their kill.
    let out = dir.path().join("killed");
    let mut kills = 0;
    for delay_ms in [0u64, 1, 2, 4] {
        let last = perinet_checkpoint_step(&out);
        let mut c = perinet();
        c.args([
            "run",
            scene.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
            "--resume",
            "--out",
            out.to_str().unwrap(),
        ]);
        let mut child = c.spawn().unwrap();
        let deadline = Instant::now() + full.mul_f64(20.0).max(Duration::from_secs(60));
        while child.try_wait().unwrap().is_none()
            && perinet_checkpoint_step(&out) <= last
            && Instant::now() < deadline
        {
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(Duration::from_millis(delay_ms));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL on Unix
            kills += 1;
        }
        child.wait().unwrap();
        // Never a half-written file: the history present parses line by line.
        if let Ok(text) = std::fs::read_to_string(out.join("history.csv")) {
            let n = text.lines().next().unwrap().split(',').count();
            assert!(
                text.lines().all(|l| l.split(',').count() == n),
                "torn history.csv"
            );
        }
    }
    assert!(
        kills >= 3,
        "only {kills} of 4 runs were killed before they ended: the test did not test"
    );
    let before = perinet_checkpoint_step(&out);
    assert!(before > 0, "no checkpoint was left by the killed runs");
    run_to_end(&scene, &out, true);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let s: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(
        s["resumed_from_step"].as_u64(),
        Some(before),
        "the last run did not resume"
    );
    let got = std::fs::read(out.join("history.csv")).unwrap();
    assert!(
        got == want,
        "resumed history differs from the uninterrupted one"
    );
    // The LAMMPS dump too: frames written after the last checkpoint (or torn by the kill)
    // were cut off on resume and written again.
    let dump_a = std::fs::read(reference.join("traj.lammpstrj")).unwrap();
    let dump_b = std::fs::read(out.join("traj.lammpstrj")).unwrap();
    assert!(
        dump_a == dump_b,
        "resumed dump differs from the uninterrupted one ({} vs {} bytes)",
        dump_b.len(),
        dump_a.len()
    );
    let pvd_a = std::fs::read_to_string(reference.join("run.pvd")).unwrap();
    let pvd_b = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    assert_eq!(
        pvd_a.matches("<DataSet").count(),
        pvd_b.matches("<DataSet").count()
    );
    s
}

/// Step of the checkpoint in `out`, read through the library.
fn perinet_checkpoint_step(out: &Path) -> u64 {
    perinet::io::checkpoint::read(&out.join("checkpoint.bin")).map_or(0, |c| c.step)
}

#[test]
fn checkpoint_of_another_scene_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE.replace("duration = 6.0", "duration = 1.0")).unwrap();
    let out = dir.path().join("out");
    run_to_end(&scene, &out, false);
    assert!(out.join("checkpoint.bin").exists());
    std::fs::write(
        &scene,
        SCENE
            .replace("duration = 6.0", "duration = 1.0")
            .replace("seed = 5", "seed = 6"),
    )
    .unwrap();
    let o = perinet()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--quiet",
            "--resume",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint") && err.contains("another scene"),
        "{err}"
    );
}
