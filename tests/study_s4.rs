//! Reduced S4: biaxial work with vdW over work without, on the l = 60 nm network (seed 1,
//! times scaled to the paper's strains), at the strengths of the map's quick grid.
//!
//! What perinet finds (docs/results.md, map): at the SPEC strength (×1, strength number
//! 0.008) vdW changes the biaxial work by well under 10 %: the paper's "far less work without
//! vdW" does not appear. Strong vdW (×100, number 0.8) *lowers* the work sharply: the
//! network breaks under the added attraction instead of being toughened by it.

use perinet::studies::run::Runner;
use perinet::studies::{biaxial, scenes};

fn work(dir: &std::path::Path, strength: Option<f64>) -> f64 {
    let mut s = biaxial::scene(60.0, 1, true);
    scenes::set_vdw_strength(&mut s, strength);
    s.output.vtk = false;
    let name = format!("{strength:?}");
    let r = Runner {
        threads: 0,
        verbose: false,
        share_roots: vec![],
    }
    .run(&s, &dir.join(&name), &name)
    .expect("run");
    assert!(r.summary["stopped"].is_null(), "{name} stopped");
    r.history.last("work_zJ")
}

#[test]
fn vdw_does_not_toughen_at_strength_one_and_weakens_when_strong() {
    let dir = tempfile::tempdir().unwrap();
    let off = work(dir.path(), None);
    let one = work(dir.path(), Some(1.0));
    let strong = work(dir.path(), Some(100.0));
    assert!(off > 0.0);
    let r1 = one / off;
    let r100 = strong / off;
    assert!((r1 - 1.0).abs() < 0.1, "x1: W_on/W_off = {r1}");
    assert!(r100 < 0.6, "x100: W_on/W_off = {r100}");
}
