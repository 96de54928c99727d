//! Reduced S2 (cut sizes l = 50, 65, 80 nm, seed 1) and S3 (seeds 1–3 at l = 80 nm), the
//! `--quick` versions, run into sibling folders so that S3's seed 1 is S2's l = 80 run.
//!
//! What perinet finds at this size: the network has failed by the paper's end time (the
//! smoothed F_x at "90 ns" is within ±20 % of zero), x and y peaks agree within 15 %, and
//! the work hardly changes after "45 ns": W(90)/W(45) ≈ 1 for every seed, far below the
//! paper's 1.51–1.57, because F_x has fallen below 20 % of its peak by about "45 ns". The
//! pages mark every run that fails its checks and rest no finding on it.

use perinet_studies::s2::S2Data;
use perinet_studies::s3::{S3Data, S3Numbers};
use perinet_studies::{paper, run_study, StudyName, StudyOptions};

fn quick(dir: &std::path::Path, name: StudyName) -> serde_json::Value {
    let opts = StudyOptions {
        out: dir.join(name.as_str()),
        quick: true,
        ..Default::default()
    };
    run_study(name, &opts).expect("study runs")[0]
        .results
        .clone()
}

#[test]
fn s2_and_s3_quick() {
    let dir = tempfile::tempdir().unwrap();
    let s2: S2Data = serde_json::from_value(quick(dir.path(), StudyName::S2)).unwrap();
    let page2 = std::fs::read_to_string(dir.path().join("s2/README.md")).unwrap();
    assert_eq!(
        s2.sizes.iter().map(|r| r.l).collect::<Vec<_>>(),
        [50.0, 65.0, 80.0]
    );
    assert!(
        s2.sizes.windows(2).all(|w| w[1].fibres > w[0].fibres),
        "bigger cuts keep more fibres"
    );
    for r in &s2.sizes {
        assert!(
            r.end_over_peak.abs() < paper::S2_END_OVER_PEAK,
            "l = {}: {}",
            r.l,
            r.end_over_peak
        );
        assert!(
            r.peak_diff() < 0.15,
            "l = {}: x/y peaks differ by {}",
            r.l,
            r.peak_diff()
        );
        // Every invalid run is marked in its row and named in the exclusions.
        let row = page2
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", r.l)))
            .unwrap();
        assert_eq!(row.contains("**invalid**"), !r.checks.valid, "{row}");
        if !r.checks.valid {
            assert!(page2.contains(&format!("`{}` (", r.name)), "{page2}");
        }
    }
    let main = s2.sizes.iter().find(|r| r.l == s2.main_l).unwrap();
    let finding = page2
        .lines()
        .find(|l| l.starts_with("**Finding.**"))
        .unwrap();
    assert_eq!(
        finding.contains("has no valid result"),
        !main.checks.valid,
        "{finding}"
    );

    let v: serde_json::Value = quick(dir.path(), StudyName::S3);
    let s3: S3Data = serde_json::from_value(v["data"].clone()).unwrap();
    let page3 = std::fs::read_to_string(dir.path().join("s3/README.md")).unwrap();
    assert_eq!(s3.seeds.len(), 3);
    assert!(
        dir.path().join("s3/seed1/reused_from.json").exists(),
        "S3 seed 1 is S2's l = 80 run"
    );
    let paper_min = paper::s3_ductility()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    for s in &s3.seeds {
        let ductility = s.w90_zJ / s.w45_zJ;
        assert!(
            ductility < 1.2 && ductility < paper_min,
            "seed {}: {ductility}",
            s.seed
        );
        let failed = s.failure_ns.expect("F_x falls below 20 % of its peak");
        assert!(
            failed < 1.1 * s3.t45,
            "seed {}: failed at {failed} ns, not by about {} ns",
            s.seed,
            s3.t45
        );
    }
    let n = S3Numbers::of(&s3);
    let finding = page3
        .lines()
        .find(|l| l.starts_with("**Finding.**"))
        .unwrap();
    if n.valid >= 3 {
        assert!(
            finding.contains("less ductile than the paper's networks"),
            "{finding}"
        );
        assert!(
            finding.contains(&format!(
                "has median {} at",
                perinet_studies::text::pct(n.triples45.median)
            )),
            "{finding}"
        );
    } else {
        assert!(finding.contains("too few to compare"), "{finding}");
    }
    assert_eq!(
        page3.contains("**Excluded.**"),
        s3.seeds.iter().any(|s| !s.checks.valid)
    );
}
