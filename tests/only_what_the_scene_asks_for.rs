//! Only the effects a scene declares are built (STYLE.md: an effect nobody asked for costs
//! nothing): no vdW section, no neighbour structure; no breakage section, no break flags, and
//! the bond kernel is the non-breaking one (a bond stretched far past any critical strain
//! keeps its linear force).

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::integrate::Simulation;

fn bonds_only() -> String {
    small_network(
        2,
        "[effects.bonds]\n[effects.crosslinks]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 5.0\n[run]\nduration = 1.0\n",
    )
}

#[test]
fn a_scene_without_vdw_builds_no_neighbour_structure() {
    let m = model(&bonds_only());
    assert!(m.vdw.is_none());
    assert_eq!(m.derived.counts.vdw_pairs, 0);
    assert!(m.derived.vdw_strength_number.is_none());
    let mut s = Simulation::new(m);
    for _ in 0..10 {
        s.step().unwrap();
    }
    let r = s.sample();
    assert_eq!((r.vdw_pairs, r.neighbour_rebuilds, r.vdw_zJ), (0, 0, 0.0));
    assert_eq!(r.force_x_vdw_pN, 0.0);
    // The same network with vdW does build one.
    let with = model(&bonds_only().replace("[loading]", "[effects.vdw]\n[loading]"));
    assert!(with.vdw.is_some() && with.derived.counts.vdw_pairs > 0);
}

#[test]
fn a_scene_without_breakage_keeps_no_break_bookkeeping() {
    let m = model(&bonds_only());
    let b = m.bonds.as_ref().unwrap();
    assert!(b.breakage.is_none(), "break flags exist");
    assert!(b.contact.is_none());
    // (The topology still draws a critical strain per crosslink — `topo.crit` — whether or
    // not breakage is on; the bonds ignore it. Observed, not asserted.)
    let mut s = Simulation::new(m);
    for _ in 0..10 {
        s.step().unwrap();
    }
    let c = s.checkpoint(0, &[], &[]);
    assert!(c.broken.is_empty() && c.released.is_empty());
    let r = s.sample();
    assert_eq!(
        (r.broken_bonds, r.broken_crosslinks, r.released_zJ),
        (0, 0, 0.0)
    );
}

/// The non-breaking kernel: a two-node fibre stretched to 10× its length (strain 9, 30× the
/// default critical strain) still pulls with exactly k (r − r0), every evaluation.
#[test]
fn the_bonds_only_kernel_never_breaks() {
    let mut m = model(&straight(
        1.0,
        &[([0.0; 3], [1.0, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n[run]\nduration = 1.0\n",
    ));
    assert_eq!(m.bonds.as_ref().unwrap().len(), 1);
    let k = m.bonds.as_ref().unwrap().k[0];
    let x = vec![Vector3::zeros(), Vector3::new(10.0, 0.0, 0.0)];
    let mut f = vec![Vector3::zeros(); 2];
    for _ in 0..3 {
        m.forces(&x, &mut f);
        assert!((f[0].x - k * 9.0).abs() <= 1e-12 * k * 9.0, "{:?}", f[0]);
        assert_eq!(f[1], -f[0]);
    }
    // With breakage declared the same stretch breaks it at the first evaluation.
    let mut mb = model(&straight(
        1.0,
        &[([0.0; 3], [1.0, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n[effects.breakage]\n[run]\nduration = 1.0\n",
    ));
    mb.forces(&x, &mut f);
    assert_eq!(f[0], Vector3::zeros());
    assert_eq!(mb.bonds.as_ref().unwrap().broken_counts().0, 1);
}
