//! The accuracy-versus-cost study on its reduced (quick) settings: it runs, writes its table,
//! and shows what must hold whatever the numbers: the Verlet skin changes cost only (results
//! bit-identical, since pairs beyond the cut-off add exact zeros), and every error is finite.

use perinet::studies::accuracy;

#[test]
fn quick_accuracy_study() {
    let dir = tempfile::tempdir().unwrap();
    let points = accuracy::run(dir.path(), true).unwrap();
    assert!(dir.path().join("accuracy.csv").exists());
    let skins: Vec<_> = points
        .iter()
        .filter(|p| p.knob.starts_with("skin"))
        .collect();
    assert_eq!(skins.len(), 2);
    for p in &skins {
        assert_eq!(p.peak_error, 0.0, "skin {} changed the peak force", p.value);
        assert_eq!(p.work_error, 0.0, "skin {} changed the work", p.value);
    }
    for p in &points {
        assert!(
            p.peak_error.is_finite() && p.work_error.is_finite(),
            "{p:?}"
        );
        assert!(p.peak_force_pN > 0.0 && p.work_zJ > 0.0, "{p:?}");
    }
    // The reference of each knob has zero error by construction; the page says so in numbers.
    let page = accuracy::page(&points, &accuracy::two_fibre_sweep(true), None);
    assert!(page.contains("## skin (nm)") && page.contains("Recommended settings"));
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
