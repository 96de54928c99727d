//! Regression (issue 12): the default run wrote its last VTK frame twice, at steps 21,274 and
//! 21,275. The run takes ⌈duration/dt⌉ steps, but a `vtk_times` entry was rounded to the
//! nearest step, so `vtk_times = [duration]` fell on the step before the last whenever
//! duration/dt has a fractional part below one half, one step before the end frame. A frame
//! time now maps to the first step at or after it, by the same rule as the duration.

mod common;

use perinet::integrate::driver::{self, RunOptions};

/// A straight fibre under uniaxial pull; `run` is appended.
fn scene(run: &str) -> String {
    common::straight(
        1.0,
        &[([-10.0, 0.0, 0.0], [10.0, 0.0, 0.0], 0.0)],
        &format!("[effects.bonds]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 2.0\n{run}\n"),
    )
}

/// (time, file) of every frame of a run of `text`.
fn frames(text: &str) -> (Vec<(f64, String)>, driver::Summary) {
    let dir = tempfile::tempdir().unwrap();
    let summary = driver::run(
        &common::scene(text),
        &RunOptions {
            out: dir.path().to_path_buf(),
            threads: 1,
            quiet: true,
            resume: false,
        },
    )
    .unwrap();
    let json = common::vtk_read(&dir.path().join("run.pvd"));
    let list = json["datasets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["time"].as_f64().unwrap(),
                std::path::Path::new(d["file"].as_str().unwrap())
                    .file_name()
                    .unwrap()
                    .to_string_lossy()
                    .into_owned(),
            )
        })
        .collect();
    (list, summary)
}

#[test]
fn a_frame_time_at_the_end_of_the_run_is_the_last_frame_once() {
    // The time step this scene runs with, then a duration 10.3 steps long: 11 steps, and
    // 10.3 rounds to 10.
    let dt = common::simulation(&scene("[run]\nduration = 1.0")).dt;
    let duration = 10.3 * dt;
    let text = scene(&format!(
        "[run]\nduration = {duration:?}\ndt = {dt:?}\n[output]\nvtk_times = [{duration:?}]"
    ));
    let (list, summary) = frames(&text);
    assert_eq!(summary.steps, 11);
    let names: Vec<&str> = list.iter().map(|f| f.1.as_str()).collect();
    assert_eq!(names, ["frame_000000.vtp", "frame_000011.vtp"], "{list:?}");
    assert_eq!(list[1].0, summary.simulated_ns);
    assert_eq!(summary.vtk_frames, 2);
}

#[test]
fn a_frame_time_mid_run_is_the_first_step_at_or_after_it() {
    let dt = common::simulation(&scene("[run]\nduration = 1.0")).dt;
    // 4.2 and 6.7 steps in: frames at steps 5 and 7; exactly 3 steps in: step 3.
    let times = [4.2 * dt, 6.7 * dt, 3.0 * dt];
    let text = scene(&format!(
        "[run]\nduration = {:?}\ndt = {dt:?}\n[output]\nvtk_times = [{:?}, {:?}, {:?}]",
        20.0 * dt,
        times[0],
        times[1],
        times[2]
    ));
    let (list, _) = frames(&text);
    let names: Vec<&str> = list.iter().map(|f| f.1.as_str()).collect();
    assert_eq!(
        names,
        [
            "frame_000000.vtp",
            "frame_000003.vtp",
            "frame_000005.vtp",
            "frame_000007.vtp",
            "frame_000020.vtp"
        ]
    );
    for (t, name) in &list {
        let step: f64 = name[6..12].parse().unwrap();
        assert_eq!(*t, step * dt, "{name}");
    }
}
