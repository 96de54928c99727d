//! Reduced S5: uniaxial stretch at v0 = 3 nm/ns of the l = 80 nm network with and without
//! vdW (the `--quick` version of `perinet study s5`).
//!
//! What perinet finds at strength 1: the middle third contracts laterally with and without
//! vdW, by about the same amount (within 2 points): the contraction is not vdW-driven at the
//! SPEC strength (the map shows how it grows with the strength). vdW changes the peak force
//! by under 5 %.

use perinet_studies::s5::{S5Data, LATERAL_TOL};
use perinet_studies::{run_study, StudyName, StudyOptions};

#[test]
fn contraction_appears_with_and_without_vdw_at_strength_one() {
    let dir = tempfile::tempdir().unwrap();
    let opts = StudyOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        ..Default::default()
    };
    let out = run_study(StudyName::S5, &opts).expect("study s5 runs");
    let d: S5Data = serde_json::from_value(out[0].results.clone()).unwrap();
    let last = d.times.len() - 1;
    let (on, off) = (d.on.lateral_strain[last], d.off.lateral_strain[last]);
    assert!(
        on < -LATERAL_TOL && off < -LATERAL_TOL,
        "on {on}, off {off}"
    );
    assert!((on - off).abs() < LATERAL_TOL, "on {on}, off {off}");
    // Contraction grows as the strain does.
    for r in [&d.on, &d.off] {
        assert!(
            r.lateral_strain.windows(2).all(|w| w[1] <= w[0]),
            "{:?}",
            r.lateral_strain
        );
    }
    assert!((d.on.peak_pN / d.off.peak_pN - 1.0).abs() < 0.05);
    // The page's finding is that one, when both runs are valid.
    let page = std::fs::read_to_string(dir.path().join("README.md")).unwrap();
    if d.on.checks.valid && d.off.checks.valid {
        assert!(page.contains("the contraction is not vdW-driven"), "{page}");
        assert!(
            page.contains("Without vdW the network contracts as well"),
            "{page}"
        );
    } else {
        assert!(page.contains("no finding on what vdW changes"), "{page}");
    }
    let lateral = std::fs::read_to_string(dir.path().join("vdw/lateral.csv")).unwrap();
    assert!(lateral.starts_with("time_ns,strain,"));
}
