//! Only the effects a scene declares are built (STYLE.md: an effect nobody asked for costs
//! nothing): no vdW section, no neighbour structure; no breakage section, no break flags, and
//! the bond kernel is the non-breaking one (a bond stretched far past any critical strain
//! keeps its linear force).

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;
use perinet::effects::vdw::Vdw;
use perinet::integrate::Simulation;

fn bonds_only() -> String {
    small_network(
        2,
        "[effects.bonds]\n[effects.crosslinks]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 5.0\n[run]\nduration = 1.0\n",
    )
}

#[test]
fn a_scene_without_vdw_builds_no_neighbour_structure() {
    let mut s = simulation(&bonds_only());
    let names: Vec<&str> = s.model.effects.iter().map(|e| e.name()).collect();
    assert_eq!(names, ["bond"], "only the bonds are built");
    assert!(s.model.get::<Vdw>().is_none());
    let d = serde_json::to_value(s.derived()).unwrap();
    assert!(d.get("vdw_strength_number").is_none() && d.get("vdw_pairs").is_none());
    for _ in 0..10 {
        s.step().unwrap();
    }
    // Nor does the history carry vdW columns.
    let cols = s.columns().names();
    assert!(
        cols.iter()
            .all(|c| !c.contains("vdw") && !c.contains("rebuild")),
        "{cols:?}"
    );
    // The same network with vdW does build one.
    let with = simulation(&bonds_only().replace("[loading]", "[effects.vdw]\n[loading]"));
    assert!(with.model.get::<Vdw>().is_some_and(|v| v.list_len() > 0));
    assert!(with.columns().names().contains(&"vdw_pairs".to_string()));
}

#[test]
fn a_scene_without_breakage_keeps_no_break_bookkeeping() {
    let mut s: Simulation = simulation(&bonds_only());
    assert!(s.model.breaks.is_none(), "break flags exist");
    let b = s.model.get::<Bonds>().unwrap();
    assert!(b.critical_stretch(&s.model.topo, 0).is_infinite());
    assert!(b.contact().is_none());
    // (The topology still draws a critical strain per crosslink — `topo.crit` — whether or
    // not breakage is on; the bonds ignore it. Observed, not asserted.)
    for _ in 0..10 {
        s.step().unwrap();
    }
    let c = s.checkpoint(0, &Default::default(), &[]);
    assert!(c.broken.is_empty() && c.released.is_empty());
    let r = s.sample();
    assert_eq!((r.broken, r.released_zJ), (None, 0.0));
    assert!(!s.columns().names().contains(&"broken_bonds".to_string()));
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
    assert_eq!(m.topo.len(), 1);
    let k = m.get::<Bonds>().unwrap().stiffness(0);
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
    assert_eq!(mb.broken_counts().unwrap().0, 1);
}
