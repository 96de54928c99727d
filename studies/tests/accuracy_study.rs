//! The accuracy-versus-cost study in its reduced (quick) form: it runs, writes its table and
//! its estimate, and shows what must hold whatever the numbers: the Verlet skin changes cost
//! only (results bit-identical, since pairs beyond the cut-off add exact zeros), every error
//! is finite, the estimate carried into the study tables is the sum of the default's errors
//! over the knobs it names, and timings are medians of at least three runs.

use perinet_studies::accuracy::{self, Basis, Estimate, REPEATS};
use perinet_studies::{run_study, StudyName, StudyOptions};

#[test]
fn quick_accuracy_study() {
    let dir = tempfile::tempdir().unwrap();
    let opts = StudyOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        ..Default::default()
    };
    let out = run_study(StudyName::Accuracy, &opts).expect("accuracy runs");
    let data: accuracy::AccuracyData = serde_json::from_value(out[0].results.clone()).unwrap();
    assert!(REPEATS >= 3 && data.repeats == REPEATS);
    for k in &data.knobs {
        for p in &k.points {
            assert!(
                p.peak_error.is_finite() && p.work_error.is_finite(),
                "{}: {p:?}",
                k.name
            );
            assert!(
                p.peak_force_pN > 0.0 && p.work_zJ > 0.0,
                "{}: {p:?}",
                k.name
            );
            assert_eq!(p.walls_s.len(), REPEATS);
            let (lo, hi) = p
                .walls_s
                .iter()
                .fold((f64::INFINITY, 0.0f64), |a, &w| (a.0.min(w), a.1.max(w)));
            assert!(
                lo <= p.wall_s && p.wall_s <= hi,
                "the median lies within the runs"
            );
        }
        if k.name.starts_with("Verlet skin") {
            for p in &k.points {
                assert_eq!(
                    (p.peak_error, p.work_error),
                    (0.0, 0.0),
                    "skin {} changed a result",
                    p.value
                );
            }
        }
        // The reference of the spacing is an estimate of the converged value, not one of the
        // points, unless the three finest could not be extrapolated.
        if k.name.starts_with("spacing Δ at fixed") {
            match &k.work_basis {
                Basis::Extrapolated { order, .. } => {
                    assert!(*order >= accuracy::ORDER_RANGE.0 && *order <= accuracy::ORDER_RANGE.1);
                    assert!(k.points.iter().all(|p| p.work_error > 0.0));
                }
                Basis::Finest { own_error, .. } => assert!(own_error.is_finite()),
                Basis::Exact { .. } => panic!("spacing has no exact setting"),
            }
        }
    }
    // Every run is checked as its summary would check it, and no recommendation rests on a
    // failed one.
    let page = std::fs::read_to_string(dir.path().join("README.md")).unwrap();
    let all = data.knobs.iter().flat_map(|k| &k.points);
    let sp = data.spectral.as_ref().expect("the spectral sweep ran");
    for p in all.chain(sp.points.iter().map(|q| &q.point)) {
        let c = p.checks.as_ref().expect("checked");
        assert_eq!(c.valid, c.failed.is_empty(), "{p:?}");
        assert!(c.residual_over_grip_work.is_some_and(|r| r.is_finite()));
    }
    // The spectral sweep: against the Silling–Askari run at the default settings, whose
    // step is the dt fraction of a bound the spectral one is never below at the start (the
    // Gershgorin bound of the same matrix, with contact at every bond). Each run's largest
    // step is at least its first (the Silling–Askari step only falls from its first).
    let d = accuracy::Setting::studies_default();
    assert!(!d.spectral);
    let sa = &sp.silling_askari;
    assert_eq!(sa.value, d.dt_fraction);
    let default_point = data.knobs[0]
        .points
        .iter()
        .find(|p| p.value == data.knobs[0].default)
        .unwrap();
    assert_eq!(sa.peak_force_pN, default_point.peak_force_pN);
    let dt_knob = data.knobs.iter().find(|k| k.name == "dt fraction").unwrap();
    let want = ((sa.work_zJ - dt_knob.work_reference) / dt_knob.work_reference).abs();
    assert_eq!(
        sa.work_error, want,
        "the default against the converged work"
    );
    assert!(sp.points.len() >= 2);
    for q in &sp.points {
        let p = &q.point;
        assert!(q.rechecks >= p.steps / sp.recheck_every, "{q:?}");
        assert!(
            p.dt_ns.1 >= sa.dt_ns.1 * p.value / sa.value * (1.0 - 1e-12),
            "{q:?} against {sa:?}"
        );
        let want = ((p.peak_force_pN - sa.peak_force_pN) / sa.peak_force_pN).abs();
        assert_eq!(p.peak_error, want);
        assert!(q.converged_peak_error.is_finite() && q.converged_work_error.is_finite());
    }
    assert!(page.contains("## Step bound: spectral against Silling–Askari"));
    let recommended = page
        .lines()
        .find(|l| l.starts_with("- **spectral step bound**"))
        .expect("a recommendation line");
    for q in sp
        .points
        .iter()
        .filter(|q| !q.point.checks.as_ref().unwrap().valid)
    {
        assert!(
            !recommended.contains(&format!("fraction {:.2} ", q.point.value)),
            "a failed run recommended: {recommended}"
        );
    }
    // The estimate is the sum over the carried knobs, read back as the studies read it.
    let e = Estimate::read(dir.path()).expect("default_error.json");
    let sum: f64 = e.knobs.iter().map(|k| k.1).sum();
    assert!(
        (e.peak - sum).abs() < 1e-15 && e.peak > 0.0 && e.work > 0.0,
        "{e:?}"
    );
    assert_eq!(e.engine, perinet::ENGINE);
    // Node spacing dominates the default's error.
    let largest = e.knobs.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(largest.0.starts_with("spacing"), "{largest:?}");
    assert!(page.contains("## Verlet skin (nm)") && page.contains("Recommended settings"));
    assert!(page.contains(&format!(
        "off its converged value by {}",
        perinet_studies::text::pct(e.peak)
    )));
    // The log-log figure leaves out the points of zero error, and says which.
    assert!(page.contains("Left out (zero error") && page.contains("Verlet skin (nm) = 1"));
    assert!(dir.path().join("pareto.png").exists() && dir.path().join("accuracy.csv").exists());
}

#[test]
fn resampling_keeps_the_geometry() {
    use nalgebra::Vector3;
    // A bent polyline (two straight legs) resampled at 0.3 nm: consecutive nodes are 0.3 nm
    // apart along the arc, so chords are 0.3 except across the bend.
    let poly: Vec<_> = (0..=10)
        .map(|k| Vector3::new(k as f64, 0.0, 0.0))
        .chain((1..=10).map(|k| Vector3::new(10.0, k as f64, 0.0)))
        .collect();
    let r = accuracy::resample(&poly, 0.3);
    assert_eq!(r.len(), (20.0f64 / 0.3).floor() as usize + 1);
    let straight = r
        .windows(2)
        .filter(|w| ((w[1] - w[0]).norm() - 0.3).abs() < 1e-12)
        .count();
    assert!(straight >= r.len() - 2, "{straight} of {}", r.len() - 1);
}
