//! Regression (issue 13): a run with an explicit `run.dt` above the stable bound (allowed by
//! `allow_unstable_dt`) ended with a warning that blamed vdW contact formed at a later time
//! and advised lowering `run.dt_fraction`, which an explicit `dt` ignores; the bound was
//! exceeded from t = 0. Now the warning says so and names `run.dt`.

mod common;

use common::*;

/// Two bonded straight fibres 2 nm apart that vdW (30x) pulls into contact.
fn scene(run: &str) -> String {
    straight(
        1.0,
        &[
            ([-20.0, 0.0, 0.0], [20.0, 0.0, 0.0], 0.0),
            ([-20.0, 2.0, 0.0], [20.0, 2.0, 0.0], 0.0),
        ],
        &format!("[effects.bonds]\n[effects.vdw]\nstrength = 30.0\n[run]\nduration = 2.0\n{run}\n[output]\nvtk = false\n"),
    )
}

/// The run's summary. Every run here steps above a bound it meets, so it fails its checks:
/// it keeps its outputs, says why on stderr and exits with status 3.
fn summary(text: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let out = perinet(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    for part in [
        "error: the run failed its checks (",
        "the time step was above a stable bound met during the run",
        "; its outputs are in o",
    ] {
        assert!(stderr.contains(part), "{part:?} missing:\n{stderr}");
    }
    assert!(String::from_utf8_lossy(&out.stdout).contains("checks FAILED: "));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(s["checks"]["valid"], false);
    assert!(dir.path().join("o/history.csv").exists());
    s
}

#[test]
fn an_explicit_dt_above_the_bound_is_blamed_from_the_start() {
    let reference = summary(&scene(""))["dt_bound_ns"].as_f64().unwrap();
    let dt = 1.2 * reference;
    let s = summary(&scene(&format!("dt = {dt:?}\nallow_unstable_dt = true")));
    let w = s["warning"].as_str().expect("a warning");
    eprintln!("{w}");
    assert!(w.contains("(`run.dt`) was above the stable bound"), "{w}");
    assert!(w.contains("from the start (t = 0)"), "{w}");
    assert!(w.contains("lower `run.dt`"), "{w}");
    assert!(!w.contains("dt_fraction"), "{w}");
    assert_eq!(s["checks"]["step_above_bound"], true);

    // The default step (a fraction of the bound) made unstable by contact later: that is
    // what is blamed, with `run.dt_fraction` as the remedy.
    let s = summary(&scene(""));
    let w = s["warning"].as_str().expect("a warning");
    assert!(w.contains("met during the run"), "{w}");
    assert!(w.contains("lower `run.dt_fraction` to at most"), "{w}");
    // An explicit dt below the reference bound but above the bound met later: `run.dt`.
    let s = summary(&scene(&format!("dt = {:?}", 0.7 * reference)));
    let w = s["warning"].as_str().expect("a warning");
    assert!(
        w.contains("met during the run") && w.contains("lower `run.dt` to"),
        "{w}"
    );
}
