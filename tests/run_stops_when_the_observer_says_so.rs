//! The run loop's stop hook (issue 12, what Python's Ctrl-C and progress callbacks use): an
//! observer that returns `ControlFlow::Break` stops the run at that history row. The run
//! writes the history so far, a summary saying why, a checkpoint to resume from, returns
//! `Error::Stopped`, and `--resume` then finishes with the history of a run never stopped.

mod common;

use perinet::integrate::driver::{self, RunOptions};
use perinet::Error;
use std::ops::ControlFlow;
use std::path::Path;

fn scene() -> perinet::scene::LoadedScene {
    common::scene(&common::small_network(
        2,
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
history_every = 0.02
vtk_every = 0.25
checkpoint_every = 0.5
"#,
    ))
}

fn opts(out: &Path, resume: bool) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: 1,
        quiet: true,
        resume,
    }
}

#[test]
fn a_run_stopped_by_its_observer_writes_what_it_has_and_resumes_exactly() {
    let ls = scene();
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference");
    let full = driver::run(&ls, &opts(&reference, false)).unwrap();
    assert_eq!(full.stopped, None);
    let want = std::fs::read_to_string(reference.join("history.csv")).unwrap();
    let rows = want.lines().count() - 1;
    assert!(rows > 20, "{rows} history rows");

    // Stop at the 12th row (t = 0 is the first): between two checkpoints.
    let out = dir.path().join("stopped");
    let mut seen = Vec::new();
    let err = driver::run_controlled(&ls, &opts(&out, false), &mut |sim| {
        seen.push(sim.state.step);
        if seen.len() == 12 {
            ControlFlow::Break("stopped by the test".into())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap_err();
    assert_eq!(seen.len(), 12, "the observer ran after it asked to stop");
    let stop_step = *seen.last().unwrap();
    match &err {
        Error::Stopped { reason, step, .. } => {
            assert_eq!(reason, "stopped by the test");
            assert_eq!(*step, stop_step);
        }
        e => panic!("expected Error::Stopped, got {e}"),
    }
    assert!(err.to_string().contains("stopped by the test"), "{err}");

    // The history holds exactly the rows up to the stop, as the full run wrote them.
    let got = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let head: Vec<&str> = want.lines().take(13).collect();
    assert_eq!(got.lines().collect::<Vec<_>>(), head);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let stopped = summary["stopped"].as_str().expect("summary.stopped");
    assert!(
        stopped.contains("stopped by the test") && stopped.contains(&format!("step {stop_step}")),
        "{stopped}"
    );
    assert_eq!(summary["steps"].as_u64(), Some(stop_step));
    let c = perinet::io::checkpoint::read(&out.join(driver::CHECKPOINT)).unwrap();
    assert_eq!(c.step, stop_step, "the checkpoint is at the stop");

    // Resuming finishes the run as if it had never stopped.
    let resumed = driver::run(&ls, &opts(&out, true)).unwrap();
    assert_eq!(resumed.resumed_from_step, Some(stop_step));
    assert_eq!(resumed.stopped, None);
    assert!(
        std::fs::read_to_string(out.join("history.csv")).unwrap() == want,
        "resumed history differs from the uninterrupted one"
    );
    assert_eq!(resumed.vtk_frames, full.vtk_frames);
}

#[test]
fn a_stop_at_the_last_row_is_a_finished_run() {
    let ls = scene();
    let dir = tempfile::tempdir().unwrap();
    let steps = perinet::integrate::Simulation::from_scene(&ls)
        .unwrap()
        .time_step
        .steps;
    let s = driver::run_controlled(&ls, &opts(dir.path(), false), &mut |sim| {
        if sim.state.step == steps {
            ControlFlow::Break("too late".into())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(s.stopped, None);
    assert_eq!(s.steps, steps);
}

#[test]
fn a_stop_at_the_first_row_writes_one_row() {
    let ls = scene();
    let dir = tempfile::tempdir().unwrap();
    let err = driver::run_controlled(&ls, &opts(dir.path(), false), &mut |_| {
        ControlFlow::Break("at once".into())
    })
    .unwrap_err();
    assert!(matches!(err, Error::Stopped { step: 0, .. }), "{err}");
    let text = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
    assert_eq!(text.lines().count(), 2);
}
