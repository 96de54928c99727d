//! vdW pairs form and re-form as nodes move (SPEC: "never damaged; pairs form and re-form"):
//! two one-node fibres moved by hand, with `Model::forces` updating the Verlet list (cut-off
//! 3 nm, skin 1 nm: a full build lists pairs within 4 nm, and a node that has moved more than
//! 0.5 nm since its row was searched has it searched again, within 4.5 nm).

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::vdw::Vdw;
use perinet::model::Model;

fn two_nodes() -> Model {
    let ls = scene(&straight(
        1.0,
        &[([0.0; 3], [1.0, 0.0, 0.0], 0.0)],
        "[effects.vdw]\ncutoff = 3.0\nskin = 1.0\n[run]\ndt = 0.001\nduration = 0.01\n",
    ));
    let pts = [Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)];
    Model::from_network(&ls, point_fibres(&pts, 1.0)).unwrap()
}

fn at(m: &mut Model, p0: Vector3<f64>, p1: Vector3<f64>) -> [Vector3<f64>; 2] {
    let x = [p0, p1];
    let mut f = vec![Vector3::zeros(); 2];
    m.forces(&x, &mut f);
    [f[0], f[1]]
}

/// Times the list was brought up to date: full builds and row searches.
fn upkeeps(m: &Model) -> u64 {
    let v = m.get::<Vdw>().unwrap();
    v.rebuilds + v.updates
}

/// Expected force on node 0 from node 1 at these positions: dw/dr V² along the line.
fn lj(m: &Model, p0: Vector3<f64>, p1: Vector3<f64>) -> Vector3<f64> {
    let d = p1 - p0;
    let r = d.norm();
    let v = m.volume[0];
    d / r * m.get::<Vdw>().unwrap().law.de_dr(r) * v * v
}

#[test]
fn pair_acts_again_after_its_nodes_separate_and_return() {
    let mut m = two_nodes();
    let p0 = Vector3::zeros();
    let near = Vector3::new(1.3, 0.6, -0.2); // r = 1.45 nm: attractive
    let far = Vector3::new(9.0, 4.0, -1.0); // r ≈ 9.9 nm > cutoff + skin

    let f_near = at(&mut m, p0, near);
    assert!(
        f_near[0].dot(&near) > 0.0,
        "attraction pulls node 0 towards node 1"
    );
    assert!((f_near[0] - lj(&m, p0, near)).norm() <= 1e-13 * f_near[0].norm());
    assert_eq!(f_near[1], -f_near[0]);
    assert_eq!(m.get::<Vdw>().unwrap().pairs(), vec![(0, 1)]);

    let builds = upkeeps(&m);
    let f_far = at(&mut m, p0, far);
    assert_eq!(f_far, [Vector3::zeros(); 2]);
    assert!(m.get::<Vdw>().unwrap().pairs().is_empty());
    assert_eq!(upkeeps(&m), builds + 1);

    // Back: the pair is found again and acts exactly as before (no memory, no damage).
    let f_back = at(&mut m, p0, near);
    assert_eq!(f_back, f_near);
    assert_eq!(m.get::<Vdw>().unwrap().pairs(), vec![(0, 1)]);
}

#[test]
fn verlet_skin_never_misses_a_pair_inside_the_cutoff() {
    let mut m = two_nodes();
    let e = Vector3::new(2.0, -1.0, 2.0) / 3.0; // unit
                                                // Built with the nodes 3.5 nm apart: inside cutoff + skin, so listed, but no force yet.
    let f = at(&mut m, Vector3::zeros(), e * 3.5);
    assert_eq!(f, [Vector3::zeros(); 2]);
    assert_eq!(m.get::<Vdw>().unwrap().pairs(), vec![(0, 1)]);
    let builds = upkeeps(&m);
    // Each node moves 0.45 nm (< skin/2) towards the other: 2.6 nm, inside the cut-off,
    // without an update. The listed pair acts.
    let (p0, p1) = (e * 0.45, e * 3.05);
    let f = at(&mut m, p0, p1);
    assert_eq!(upkeeps(&m), builds, "no update below skin/2");
    assert!(f[0].norm() > 0.0);
    assert!((f[0] - lj(&m, p0, p1)).norm() <= 1e-13 * f[0].norm());

    // Moved 4.8 nm apart: node 1's row searched again, the pair not listed. The same moves
    // bring them to 3.9 nm, still beyond the cut-off: no update is due and none is needed;
    // the force is rightly zero.
    let mut m = two_nodes();
    at(&mut m, Vector3::zeros(), e * 4.8);
    assert!(m.get::<Vdw>().unwrap().pairs().is_empty());
    let builds = upkeeps(&m);
    let f = at(&mut m, e * 0.45, e * 4.35);
    assert_eq!(upkeeps(&m), builds);
    assert_eq!(f, [Vector3::zeros(); 2]);
    // One more step past skin/2 for node 1 triggers the update, and at 2.9 nm it acts.
    let (p0, p1) = (e * 0.45, e * 3.35);
    let f = at(&mut m, p0, p1);
    assert_eq!(upkeeps(&m), builds + 1);
    assert!((f[0] - lj(&m, p0, p1)).norm() <= 1e-13 * f[0].norm());
    assert!(f[0].norm() > 0.0);
}
