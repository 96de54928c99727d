//! Reduced S1 (vdW convergence between two parallel fibres, paper Fig. 3) and a smoke test of
//! `perinet study s1 --quick`. No time stepping: fast.

use perinet::studies::{run_study, StudyName, StudyOptions};
use std::process::Command;

fn quick(out: &std::path::Path) -> serde_json::Value {
    let o = run_study(
        StudyName::S1,
        &StudyOptions {
            out: out.to_path_buf(),
            quick: true,
            threads: 1,
            index: None,
            collect: false,
            seeds: None,
            sizes: None,
            verbose: false,
        },
    )
    .expect("study s1 runs");
    o[0].results.clone()
}

fn worst_diff(r: &serde_json::Value) -> f64 {
    let a = r["aligned"].as_array().unwrap();
    let s = r["shifted"].as_array().unwrap();
    a.iter()
        .zip(s)
        .map(|(a, s)| (a[1].as_f64().unwrap() - s[1].as_f64().unwrap()).abs())
        .fold(0.0, f64::max)
}

#[test]
fn aligned_and_shifted_agree_at_one_nm_and_part_with_spacing() {
    let dir = tempfile::tempdir().unwrap();
    let r = quick(dir.path());
    // The paper: at Δx = 1 nm the two placements differ by < 10 % at d = 3 nm.
    let d3 = r["d3"]["diff_dx1"].as_f64().unwrap();
    assert!(d3 < 0.10, "d = 3: aligned vs shifted differ by {d3}");
    // perinet finds both placements within 1 % of F₀ at Δx = 1 for both distances
    // (0.3-0.4 %), and the closer pair far more sensitive at coarse spacing (55 % vs 4 %
    // at Δx = 2): the effect of node placement grows with Δx/(s_max − s0) and with 1/d.
    let d15 = r["d1.5"]["diff_dx1"].as_f64().unwrap();
    assert!(d15 < 0.01 && d3 < 0.01, "Δx = 1: {d15}, {d3}");
    let (w15, w3) = (worst_diff(&r["d1.5"]), worst_diff(&r["d3"]));
    assert!(
        w15 > 0.3 && w3 < 0.1 && w15 > 5.0 * w3,
        "worst: {w15} vs {w3}"
    );
    // F₀ is the limit: the sums at Δx = 0.05 and 0.1 nm agree to the end effect O(Δx/L).
    for d in ["d1.5", "d3"] {
        let c = r[d]["f0_change_dx0.1_vs_0.05"].as_f64().unwrap();
        assert!(c < 1e-3, "{d}: F0 changes by {c}");
    }
    // The attraction falls steeply with distance.
    let f15 = r["d1.5"]["f0_pN"].as_f64().unwrap();
    let f3 = r["d3"]["f0_pN"].as_f64().unwrap();
    assert!(f15 > 0.0 && f3 > 0.0 && f15 > 20.0 * f3);
}

#[test]
fn cli_study_s1_quick_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s1");
    let st = Command::new(env!("CARGO_BIN_EXE_perinet"))
        .args(["study", "s1", "--quick", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .expect("perinet runs");
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "README.md",
        "results.json",
        "timing.json",
        "s1.csv",
        "s1_d1.5.png",
        "s1_d1.5.svg",
        "s1_d3.png",
        "s1_d3.svg",
    ] {
        let p = out.join(f);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|_| panic!("{} missing", p.display()))
            .len();
        assert!(len > 100, "{} has {len} bytes", p.display());
    }
    let png = std::fs::read(out.join("s1_d3.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("s1_d3.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("aligned"));
    let page = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(page.contains("| aligned vs shifted at Δx = 1 nm, d = 3 nm | < 10 % |"));
    assert!(page.contains("![d = 3 nm](s1_d3.png)"));
    let csv = std::fs::read_to_string(out.join("s1.csv")).unwrap();
    // 2 distances × 5 spacings × 2 placements, plus the header.
    assert_eq!(csv.lines().count(), 21);
}
