//! `perinet bench --run` times a whole run (issue 8): every phase of the run's time breakdown
//! as a median over repetitions, the phases adding up to the run's wall time, and nothing
//! left behind in the scratch folder it ran in.

mod common;

use std::process::Command;

#[test]
fn bench_run_reports_every_phase_of_a_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    let text = common::small_network(
        3,
        "[effects.bonds]\n[effects.breakage]\n[effects.vdw]\n[loading]\nmode = \"biaxial\"\nvelocity = 20.0\ngrip_width = 4.0\n[run]\nduration = 5.0\n",
    );
    std::fs::write(&scene, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_perinet"))
        .args(["bench", scene.to_str().unwrap(), "--run", "--repeat", "3"])
        .env("TMPDIR", dir.path())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("x 3 repetitions"), "{out}");
    let value = |line: &str| -> f64 {
        line.split_whitespace()
            .find_map(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("no number in {line:?}"))
    };
    let wall = value(
        out.lines()
            .find(|l| l.starts_with("run:"))
            .expect("run line"),
    );
    let phases: Vec<(&str, f64)> = out
        .lines()
        .filter(|l| l.contains(" %"))
        .map(|l| {
            (
                l.split(':').next().unwrap(),
                value(l.split(':').nth(1).unwrap()),
            )
        })
        .collect();
    for want in [
        "bond forces",
        "vdw forces",
        "vdw upkeep",
        "integrate",
        "measure",
        "output",
    ] {
        assert!(phases.iter().any(|p| p.0 == want), "no {want} in {out}");
    }
    // Medians of parts need not add up exactly to the median of the whole; closely they do,
    // up to the printed resolution (ms) of each phase.
    let sum: f64 = phases.iter().map(|p| p.1).sum();
    let printed = 0.0005 * (phases.len() + 1) as f64;
    assert!(
        (sum - wall).abs() <= 0.25 * wall + printed,
        "phases {sum} s against the run's {wall} s"
    );
    // The scratch folders are gone.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("perinet-bench-run-")
        })
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
