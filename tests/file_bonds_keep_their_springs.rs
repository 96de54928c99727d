//! `bonds = "file"` keeps the data file's spring constants exactly (k = 2K, no micromodulus
//! and no calibration on the bonds), while the same file with `bonds = "horizon"` gets perinet's
//! bonds with the micromodulus calibrated on them. A pair the file bonds twice gets both bonds.
//! Needs no LAMMPS.

use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;
use perinet::effects::Effect;
use perinet::model::Model;
use perinet::scene::LoadedScene;

/// One chain of five atoms with uneven segments (0.83, ~1.07, ~0.95, 0.85 nm), two harmonic
/// types whose rest lengths are not the atoms' distances (a stressed state), and the pair 2–3
/// bonded twice (types 1 and 2).
const DATA: &str = "a chain, written by tests/file_bonds_keep_their_springs.rs

5 atoms
1 atom types
5 bonds
2 bond types

-10 10 xlo xhi
-10 10 ylo yhi
-2 2 zlo zhi

Masses

1 1.0

Bond Coeffs # harmonic

1 50.0 0.9
2 7.0 1.6

Atoms # molecular

1 1 1 0.0 0.0 0.0
2 1 1 0.83 0.0 0.0
3 1 1 1.9 0.05 0.0
4 1 1 2.85 0.0 0.0
5 1 1 3.7 0.0 0.0

Bonds

1 1 1 2
2 1 2 3
3 1 3 4
4 1 4 5
5 2 2 3
";

/// The file's bonds as (node i, node j, K, r0): atom ids are nodes + 1 here.
const FILE_BONDS: [(usize, usize, f64, f64); 5] = [
    (0, 1, 50.0, 0.9),
    (1, 2, 50.0, 0.9),
    (2, 3, 50.0, 0.9),
    (3, 4, 50.0, 0.9),
    (1, 2, 7.0, 1.6),
];

fn scene(dir: &std::path::Path, bonds: &str, horizon: f64) -> LoadedScene {
    scene_with(dir, bonds, horizon, "")
}

/// As [`scene`], with `extra` lines in `[network.lammps]`.
fn scene_with(dir: &std::path::Path, bonds: &str, horizon: f64, extra: &str) -> LoadedScene {
    std::fs::write(dir.join("chain.data"), DATA).unwrap();
    let toml = format!(
        "version = 1\ntitle = \"a chain\"\n\
         [network.lammps]\npath = \"chain.data\"\nbonds = \"{bonds}\"\n{extra}\
         [material]\nhorizon = {horizon}\n\
         [effects.bonds]\n\
         [loading]\nmode = \"none\"\n"
    );
    let path = dir.join(format!("{bonds}.toml"));
    std::fs::write(&path, toml).unwrap();
    LoadedScene::from_file(&path).unwrap()
}

#[test]
fn the_files_spring_constants_are_the_bonds_exactly() {
    let dir = tempfile::tempdir().unwrap();
    // A horizon shorter than the 1.07 nm segment: it bounds nothing when the file gives the bonds.
    let ls = scene(dir.path(), "file", 1.0);
    let m = Model::build(&ls).unwrap();
    let b = m.get::<Bonds>().unwrap();
    assert_eq!(b.len(), 5);
    for k in 0..b.len() {
        let want = if m.topo.r0[k] == 0.9 { 100.0 } else { 14.0 };
        assert_eq!(b.stiffness(k), want, "bond {k}: k = 2K of its type");
    }
    assert!(b.calibration().is_none() && b.micromodulus().is_none());
    let report = b.report();
    assert!(!report.contains_key("micromodulus"), "{report:?}");
    let springs = &report["bond_springs"];
    assert_eq!(springs["source"], "file");
    assert_eq!(springs["k_min_pN_per_nm"], 14.0);
    assert_eq!(springs["k_max_pN_per_nm"], 100.0);
}

#[test]
fn a_pair_bonded_twice_gets_both_bonds() {
    let dir = tempfile::tempdir().unwrap();
    let ls = scene(dir.path(), "file", 3.0);
    let mut m = Model::build(&ls).unwrap();
    let x = m.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    // Harmonic: the force on i is 2K (r − r0) toward j, for every bond of the file.
    let mut want = vec![Vector3::<f64>::zeros(); x.len()];
    for &(i, j, k, r0) in &FILE_BONDS {
        let d = x[j] - x[i];
        let r = d.norm();
        let fi = d * (2.0 * k * (r - r0) / r);
        want[i] += fi;
        want[j] -= fi;
    }
    let scale = want.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(scale > 1.0, "the file's state is stressed: {scale} pN");
    for (p, (got, w)) in f.iter().zip(&want).enumerate() {
        assert!(
            (got - w).norm() <= 1e-12 * scale,
            "node {p}: {got:?} against {w:?}"
        );
    }
    let e: f64 = m.energies(&x).iter().sum();
    let e_want: f64 = FILE_BONDS
        .iter()
        .map(|&(i, j, k, r0)| k * ((x[j] - x[i]).norm() - r0).powi(2))
        .sum();
    assert!((e - e_want).abs() <= 1e-12 * e_want, "{e} against {e_want}");
}

#[test]
fn the_horizon_rule_calibrates_its_own_bonds_on_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let ls = scene(dir.path(), "horizon", 3.0);
    let m = Model::build(&ls).unwrap();
    let b = m.get::<Bonds>().unwrap();
    let cal = b.calibration().expect("horizon bonds are calibrated");
    assert!(cal.c_pN_per_nm6 > 0.0, "{cal:?}");
    assert!(b.report().contains_key("micromodulus"));
    // Every pair of the chain within 3 nm, once each: not the file's five bonds and constants.
    assert!(m.topo.pairs.windows(2).all(|w| w[0] < w[1]));
    assert!(m.topo.len() > 5, "{} bonds", m.topo.len());
    // With a horizon below the 1.07 nm segment the horizon rule has no bond there: refused.
    let short = scene(dir.path(), "horizon", 1.0);
    let err = Model::build(&short).err().expect("refused").to_string();
    assert!(err.contains("farther than the horizon"), "{err}");
}

/// A spacing far from the nodes' distances changes the node volumes only: the warning says that
/// the masses and the spring constants are the file's, not ρ A Δ and a calibration.
#[test]
fn a_misdeclared_spacing_warns_about_what_it_changes() {
    let dir = tempfile::tempdir().unwrap();
    let ls = scene_with(dir.path(), "file", 1.0, "spacing = 0.5\n");
    let mut m = Model::build(&ls).unwrap();
    let x = m.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let w = m.preflight(&x, &f).warnings;
    let spacing = w
        .iter()
        .find(|w| w.contains("use the spacing Δ = 0.5 nm"))
        .unwrap_or_else(|| panic!("{w:?}"));
    assert!(
        spacing.contains("the masses are the file's `Masses`")
            && spacing.contains("the bonds' spring constants are the file's either way"),
        "{spacing}"
    );
    for k in 0..m.topo.len() {
        let want = if m.topo.r0[k] == 0.9 { 100.0 } else { 14.0 };
        assert_eq!(m.get::<Bonds>().unwrap().stiffness(k), want);
    }
}
