//! Reduced S4: biaxial work with vdW over work without, on the l = 60 nm network (seed 1,
//! times scaled to the paper's strains), at strengths ×1 and ×100.
//!
//! What perinet finds: at the SPEC strength (×1, strength number 0.008) vdW changes the
//! biaxial work by well under 10 %: the paper's "far less work without vdW" does not appear.
//! Strong vdW (×100, number 0.8) *lowers* the work sharply: the network breaks under the
//! added attraction instead of being toughened by it.

use perinet_studies::run::Runner;
use perinet_studies::{biaxial, scenes, RunResult};

fn run(dir: &std::path::Path, strength: Option<f64>) -> RunResult {
    let mut s = biaxial::scene(60.0, 1, true);
    scenes::set_vdw_strength(&mut s, strength);
    s.output.vtk = false;
    let name = format!("{strength:?}");
    let r = Runner::default()
        .run(&s, &dir.join(&name), &name)
        .expect("run");
    assert!(r.summary.stopped.is_none(), "{name} stopped");
    assert_eq!(r.summary.engine, perinet::ENGINE);
    r
}

#[test]
fn vdw_does_not_toughen_at_strength_one_and_weakens_when_strong() {
    let dir = tempfile::tempdir().unwrap();
    let off = run(dir.path(), None);
    let one = run(dir.path(), Some(1.0));
    let strong = run(dir.path(), Some(100.0));
    assert!(off.work_end() > 0.0);
    let r1 = one.work_end() / off.work_end();
    let r100 = strong.work_end() / off.work_end();
    assert!((r1 - 1.0).abs() < 0.1, "x1: W_on/W_off = {r1}");
    assert!(r100 < 0.6, "x100: W_on/W_off = {r100}");
    // The engine's own numbers name the strength: 100 times the SPEC's.
    let (n1, n100) = (one.vdw_numbers().unwrap(), strong.vdw_numbers().unwrap());
    assert!((n100.vdw_strength_number / n1.vdw_strength_number - 100.0).abs() < 1e-9);
    assert!(off.vdw_numbers().is_none());
}
