//! Reduced S1 (vdW convergence between two parallel fibres, paper Fig. 3) and a smoke test of
//! `perinet-study s1 --quick`. No time stepping: fast.

use perinet_studies::s1;
use std::process::Command;

#[test]
fn aligned_and_shifted_agree_at_one_nm_and_part_with_spacing() {
    let data = s1::measure(true).expect("S1 measures");
    let at = |d: f64| data.distances.iter().find(|x| x.d == d).unwrap();
    let (close, far) = (at(1.5), at(3.0));
    // The paper: at Δx = 1 nm the two placements differ by < 10 % at d = 3 nm. perinet finds
    // both placements within 1 % of F₀ at Δx = 1 for both distances, and the closer pair far
    // more sensitive at coarse spacing: the effect of node placement grows with
    // Δx/(s_max − s0) and with 1/d.
    assert!(far.diff_at(1.0) < 0.01 && close.diff_at(1.0) < 0.01);
    let (w15, w3) = (close.worst().1, far.worst().1);
    assert!(
        w15 > 0.3 && w3 < 0.1 && w15 > 5.0 * w3,
        "worst: {w15} vs {w3}"
    );
    assert!(close.grows_with_spacing() && far.grows_with_spacing());
    // F₀ is the limit: the sums at Δx = 0.05 and 0.1 nm agree to the end effect O(Δx/L).
    for d in [close, far] {
        assert!(
            d.f0_change < 1e-3,
            "d = {}: F0 changes by {}",
            d.d,
            d.f0_change
        );
    }
    // The attraction falls steeply with distance.
    assert!(close.f0_pN > 20.0 * far.f0_pN && far.f0_pN > 0.0);
    // The page says so, in numbers from the data.
    let (page, finding) = s1::page(&data);
    assert!(
        finding.contains("within the paper's < 10.0 % at d = 3 nm"),
        "{finding}"
    );
    assert!(
        finding.contains("grows steadily at d = 1.5 nm"),
        "{finding}"
    );
    assert!(finding.contains("is more sensitive"), "{finding}");
    assert!(page.contains(&format!("{:.4}", close.f0_pN)));
}

#[test]
fn cli_study_s1_quick_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s1");
    let st = Command::new(env!("CARGO_BIN_EXE_perinet-study"))
        .args(["s1", "--quick", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .expect("perinet-study runs");
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "README.md",
        "results.json",
        "outcome.json",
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
    assert!(page.contains("| aligned vs shifted at Δx = 1 nm, d = 3 nm | < 10.0 % |"));
    assert!(page.contains("![d = 3 nm](s1_d3.png)"));
    // The page names the engine that computed it.
    assert!(page.contains(perinet::ENGINE), "{page}");
    let csv = std::fs::read_to_string(out.join("s1.csv")).unwrap();
    // 2 distances × 5 spacings × 2 placements, plus the header.
    assert_eq!(csv.lines().count(), 21);
}
