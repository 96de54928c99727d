//! Regression: under `exclude_while_bonded` a crosslink that breaks while its two nodes sit
//! inside the LJ repulsive range (the generator fuses crossing fibres whose nodes can be
//! 0.07 nm apart) switches the pair's LJ on at once: the capped core kicks the pair apart
//! with its full force and the pair's LJ energy appears from nothing. In strong-vdW scenes
//! that kick drove most of the breakage and, before it was booked over the step, most of the
//! energy residual. The default rule `exclude_until_separated` keeps LJ off for such a pair
//! until it has first separated to the zero-force distance, where the force is zero.
//!
//! Two straight fibres crossing 0.3 nm apart, horizon 1 nm: one crosslink bond, between the
//! two crossing nodes, breaking at 10 % strain.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::model::Model;

fn crossing(rule: &str) -> Model {
    model(&straight(
        1.0,
        &[
            ([-5.0, 0.0, 0.0], [5.0, 0.0, 0.0], 0.0),
            ([0.0, -5.0, 0.3], [0.0, 5.0, 0.3], 0.0),
        ],
        &format!(
            "[material]\nhorizon = 1.0\n[effects.bonds]\n[effects.breakage]\n[effects.crosslinks]\ncritical_strain_mean = 0.1\n[effects.vdw]\nbonded_pairs = \"{rule}\"\n[run]\nduration = 1.0\n"
        ),
    ))
}

/// vdW energy (zJ) and the released energy after evaluating at x.
fn at(m: &mut Model, x: &[Vector3<f64>]) -> (f64, f64) {
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(x, &mut f);
    (effect_energy(m, "vdw_zJ", x), m.released())
}

#[test]
fn a_broken_crosslink_gets_no_kick_until_its_pair_has_separated() {
    let mut now = crossing("exclude_while_bonded");
    let mut late = crossing("exclude_until_separated");
    assert_eq!(now.topo.crosslink_bonds(), 1);
    let b = (0..now.topo.len())
        .find(|&k| now.topo.kind[k] == perinet::network::topology::BondKind::Crosslink)
        .unwrap();
    let (i, j) = now.topo.pairs[b];
    let (i, j) = (i as usize, j as usize);
    let law = now.get::<perinet::effects::vdw::Vdw>().unwrap().law;
    let vv = now.volume[i] * now.volume[j];
    let pair = |x: &[Vector3<f64>]| law.energy((x[j] - x[i]).norm()) * vv;
    // At the reference both rules leave the bonded pair out: the same vdW energy.
    let x0 = now.net.x0.clone();
    let (a, b0) = (at(&mut now, &x0), at(&mut late, &x0));
    assert_eq!(a.0, b0.0);
    // Lift fibre 1 by 0.1 nm: the 0.3 nm crosslink (length floor 0.5 nm) breaks at a stretch
    // of 0.05 nm; the pair sits 0.4 nm apart, deep in the repulsive range.
    let mut x = x0.clone();
    for p in x.iter_mut().filter(|p| p.z > 0.1) {
        p.z += 0.1;
    }
    let (e_now, released_now) = at(&mut now, &x);
    let (e_late, released_late) = at(&mut late, &x);
    assert_eq!(now.broken_counts().unwrap().1, 1, "the crosslink broke");
    assert_eq!(late.broken_counts().unwrap().1, 1);
    let p_in = pair(&x);
    assert!(p_in > 0.0, "the pair is in the repulsive range");
    // exclude_while_bonded: the pair's (positive) LJ energy appears at the break, booked
    // against it; exclude_until_separated: LJ stays off, nothing appears.
    assert!(
        ((e_now - e_late) / p_in - 1.0).abs() < 1e-9,
        "{e_now} {e_late} {p_in}"
    );
    assert!(((released_late - released_now) / p_in - 1.0).abs() < 1e-9);
    // Separated past the zero-force distance, the pair's LJ switches on under
    // exclude_until_separated too (its energy, now attractive, booked): the rules agree again.
    let mut far = x.clone();
    for p in far.iter_mut().filter(|p| p.z > 0.1) {
        p.z += 1.0;
    }
    assert!((far[j] - far[i]).norm() > law.zero_force_distance());
    let p_far = pair(&far);
    assert!(p_far < 0.0);
    let (e_now, r_now) = at(&mut now, &far);
    let (e_late, r_late) = at(&mut late, &far);
    assert!(
        (e_now - e_late).abs() < 1e-12 * e_now.abs(),
        "{e_now} vs {e_late}"
    );
    assert!(((r_late - released_late) / -p_far - 1.0).abs() < 1e-9);
    assert_eq!(
        r_now, released_now,
        "nothing more to book under exclude_while_bonded"
    );
}
