//! The micromodulus is calibrated on the bonds a network has (issue 13): a fibre under
//! uniform strain ε carries E A ε across every interior cut whatever its node spacing,
//! regular or not, and whatever `spacing` the scene states for the node volumes.
//!
//! Before: a node table at 1.05 nm with `spacing = 1.0` carried half of E A ε (the regular
//! rule assumed m = ⌊h/Δ⌋ = 3 neighbours per side, the nodes have 2), and a fibre with ±20 %
//! jitter carried whatever its local bond count gave. Generated networks keep their exact
//! numbers: every bond's stiffness is the regular rule's, bit for bit.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::{micromodulus, Bonds};
use perinet::model::Model;
use rand::{Rng, SeedableRng};

const E: f64 = 1500.0;
const D: f64 = 1.2;

fn ea() -> f64 {
    E * std::f64::consts::PI * D * D / 4.0
}

/// A node table of `fibres` written into `dir`, and the model of its scene with `table`
/// lines in `[network.table]` and `material` lines in `[material]`.
fn table_model(
    dir: &std::path::Path,
    fibres: &[Vec<Vector3<f64>>],
    table: &str,
    material: &str,
) -> Model {
    let mut csv = String::from("fibre,x,y,z\n");
    for (k, f) in fibres.iter().enumerate() {
        for p in f {
            csv.push_str(&format!("{k},{:?},{:?},{:?}\n", p.x, p.y, p.z));
        }
    }
    std::fs::write(dir.join("nodes.csv"), csv).unwrap();
    let text = format!(
        "version = 1\n[network.table]\npath = \"nodes.csv\"\n{table}\n[material]\nyoungs_modulus = {E:?}\ndiameter = {D:?}\nhorizon = 3.0\n{material}\n[effects.bonds]\n"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&path).unwrap();
    Model::build(&ls).unwrap()
}

/// Cut force across x = 0 and every node's force under the in-plane uniform strain ε
/// (every bond, whatever its direction in the plane, is stretched by ε |ξ|).
fn strained(m: &mut Model, eps: f64) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let x = perinet::report::strained(&m.net.x0, (eps, eps));
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let cut = m
        .cut_forces(&x, 0)
        .into_iter()
        .fold(Vector3::zeros(), |a, b| a + b);
    (cut, f)
}

/// Arclength positions of n nodes k Δ apart, each moved by a uniform draw in ±jitter Δ.
fn jittered(n: usize, spacing: f64, jitter: f64, seed: u64) -> Vec<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let half = (n / 2) as f64;
    (0..n)
        .map(|k| (k as f64 - half + rng.gen_range(-jitter..=jitter)) * spacing)
        .collect()
}

#[test]
fn explicit_spacing_that_disagrees_with_the_nodes_still_carries_e_a_eps() {
    let dir = tempfile::tempdir().unwrap();
    let fibre: Vec<Vector3<f64>> = (-15..=15)
        .map(|k| Vector3::new(k as f64 * 1.05, 0.0, 0.0))
        .collect();
    let eps = 0.01;
    for table in ["spacing = 1.0", "spacing = 2.5", ""] {
        let mut m = table_model(dir.path(), std::slice::from_ref(&fibre), table, "");
        let (cut, _) = strained(&mut m, eps);
        eprintln!("[{table}] cut force {} pN, E A ε {} pN", cut.x, ea() * eps);
        assert!(
            (cut.x / (ea() * eps) - 1.0).abs() < 1e-9,
            "[{table}]: {} vs {}",
            cut.x,
            ea() * eps
        );
        let cal = m
            .get::<Bonds>()
            .unwrap()
            .calibration()
            .expect("horizon bonds are calibrated")
            .clone();
        // The truth about the bonds: 2 neighbours per side at 1.05 nm under h = 3 nm.
        assert_eq!((cal.m, cal.m_min, cal.m_max), (2, 2, 2), "{cal:?}");
    }
    // The regular rule at the stated spacing would have given half (m = 3 assumed): the test
    // above can fail.
    let mat = perinet::material::Material::default();
    let assumed = micromodulus(&mat, 1.0);
    assert_eq!(assumed.m, 3);
}

#[test]
fn jittered_spacing_carries_e_a_eps_at_every_interior_cut() {
    let dir = tempfile::tempdir().unwrap();
    let eps = 0.01;
    let mut worst_uncalibrated = 0.0f64;
    for seed in 0..12u64 {
        // Along a direction in the x-y plane, so that x = 0 cuts the fibre at a different
        // place in every realisation and the bonds are not axis-aligned.
        let angle = 0.12 * seed as f64;
        let e = Vector3::new(angle.cos(), angle.sin(), 0.0);
        let shift = Vector3::new(0.37 * seed as f64 % 1.0, 0.0, 0.0);
        let s = jittered(41, 1.0, 0.2, seed);
        let fibre: Vec<Vector3<f64>> = s.iter().map(|&a| shift + e * a).collect();
        let mut m = table_model(dir.path(), &[fibre], "", "");
        let (cut, f) = strained(&mut m, eps);
        let along = cut.dot(&e);
        assert!(
            (along / (ea() * eps) - 1.0).abs() < 1e-9,
            "seed {seed}: cut force {along} pN along the fibre vs E A ε = {} pN",
            ea() * eps
        );
        assert!((cut - e * along).norm() < 1e-9 * along, "off-axis part");
        // The patch test: every node two horizons from the ends is in equilibrium.
        for (p, fp) in f.iter().enumerate().skip(8).take(41 - 16) {
            assert!(
                fp.norm() < 1e-9 * ea() * eps,
                "seed {seed}: node {p} not in equilibrium: {fp:?}"
            );
        }
        let cal = m
            .get::<Bonds>()
            .unwrap()
            .calibration()
            .expect("horizon bonds are calibrated")
            .clone();
        assert!(cal.corrected_bonds > 0, "{cal:?}");
        assert!(cal.cut_force_error_max.unwrap() < 1e-12, "{cal:?}");
        // What one micromodulus (the fibre's base value, no per-cut factors) would give at
        // this cut: the per-cut factors are what makes it exact.
        let bonds = m.get::<Bonds>().unwrap();
        let topo = &m.topo;
        let uncalibrated: f64 = (0..topo.len())
            .filter(|&b| {
                let (i, j) = topo.pairs[b];
                (m.net.x0[i as usize].x < 0.0) != (m.net.x0[j as usize].x < 0.0)
            })
            .map(|_| {
                let v = m.volume[0];
                bonds
                    .micromodulus()
                    .expect("horizon bonds are calibrated")
                    .c
                    * v
                    * v
                    * eps
            })
            .sum();
        worst_uncalibrated = worst_uncalibrated.max((uncalibrated / (ea() * eps) - 1.0).abs());
    }
    eprintln!("one micromodulus per fibre: up to {worst_uncalibrated:.3} off E A ε");
    assert!(
        worst_uncalibrated > 0.05,
        "the jitter must matter for the test to mean anything"
    );
}

#[test]
fn fibres_of_different_spacings_and_the_conical_influence_each_carry_e_a_eps() {
    let dir = tempfile::tempdir().unwrap();
    let eps = 0.02;
    // Two fibres side by side 10 nm apart in y, at 0.5 nm and 1.3 nm (2 neighbours per side);
    // cut x = 0 crosses both, so the total is 2 E A ε.
    let a: Vec<Vector3<f64>> = (-40..=40)
        .map(|k| Vector3::new(k as f64 * 0.5 + 0.1, -5.0, 0.0))
        .collect();
    let b: Vec<Vector3<f64>> = (-15..=15)
        .map(|k| Vector3::new(k as f64 * 1.3 - 0.2, 5.0, 0.0))
        .collect();
    for table in ["", "spacing = 1.0"] {
        for influence in ["constant", "conical"] {
            let material = format!("influence = \"{influence}\"");
            let mut m = table_model(dir.path(), &[a.clone(), b.clone()], table, &material);
            let (cut, _) = strained(&mut m, eps);
            assert!(
                (cut.x / (2.0 * ea() * eps) - 1.0).abs() < 1e-9,
                "[{table}] {influence}: {} vs {}",
                cut.x,
                2.0 * ea() * eps
            );
            let cal = m
                .get::<Bonds>()
                .unwrap()
                .calibration()
                .expect("horizon bonds are calibrated")
                .clone();
            assert!(cal.c_min_pN_per_nm6 < cal.c_max_pN_per_nm6, "{cal:?}");
        }
    }
}

/// Every bond of a generated network has exactly the stiffness the regular rule gives it:
/// the calibration on the bonds it has changes no number of a generated network.
#[test]
fn generated_networks_keep_their_exact_numbers() {
    for text in [
        small_network(3, "[effects.bonds]\n[effects.crosslinks]\n"),
        medium_network(
            1,
            "[material]\ninfluence = \"conical\"\n[effects.bonds]\n[effects.crosslinks]\n",
        ),
        perinet::scene::DEFAULT_SCENE.to_string(),
    ] {
        let ls = scene(&text);
        let m = Model::build(&ls).unwrap();
        let mat = &ls.scene.material;
        let regular = micromodulus(mat, m.net.spacing);
        let bonds = m.get::<Bonds>().unwrap();
        let constant = mat.influence == perinet::material::Influence::Constant;
        let base = bonds
            .micromodulus()
            .expect("horizon bonds are calibrated")
            .c;
        if constant {
            assert_eq!(base.to_bits(), regular.c.to_bits(), "base value");
        } else {
            // Conical: the chords of a wavy fibre are shorter than kΔ, so they weigh more than
            // on a straight fibre, most of all the k = 3 bonds, which weigh g(3Δ) = 0 on a
            // straight fibre at h = 3Δ and g > 0 at any bend. The regular rule made such a
            // fibre stiffer than E; calibrated on its bonds, its base value is lower.
            eprintln!("conical: base value / regular rule = {}", base / regular.c);
            assert!(base < regular.c && base / regular.c > 0.5);
        }
        let mut off = 0;
        for b in 0..m.topo.len() {
            let (i, j) = m.topo.pairs[b];
            let r0 = m.topo.r0[b];
            let want = regular.c
                * mat.influence.at(r0, mat.horizon)
                * m.volume[i as usize]
                * m.volume[j as usize]
                / r0.max(mat.bond_length_floor);
            if bonds.stiffness(b).to_bits() != want.to_bits() {
                off += 1;
            }
        }
        eprintln!(
            "{} nodes: {} of {} bonds differ from the regular rule",
            m.net.nodes(),
            off,
            m.topo.len()
        );
        // Wavy generated fibres with the constant influence: above the floor a bond's weight
        // does not depend on its length, and at these γ no chord of four segments falls
        // inside the horizon, so every bond keeps the regular rule's stiffness bit for bit.
        if constant {
            assert_eq!(off, 0);
            assert_eq!(
                bonds
                    .calibration()
                    .expect("horizon bonds are calibrated")
                    .corrected_bonds,
                0
            );
        }
    }
}

#[test]
fn a_segment_longer_than_the_horizon_is_refused_naming_its_nodes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("nodes.csv"),
        "fibre,x,y,z\n0,0,0,0\n0,1,0,0\n0,5.5,0,0\n0,6.5,0,0\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "version = 1\n[network.table]\npath = \"nodes.csv\"\n[effects.bonds]\n",
    )
    .unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&dir.path().join("s.toml")).unwrap();
    let e = Model::build(&ls).err().expect("refused").to_string();
    for frag in [
        "s.toml: fibre 0 has a segment of 4.5 nm between its nodes 1 and 2",
        "[1, 0, 0]",
        "[5.5, 0, 0]",
        "`material.horizon` = 3 nm",
    ] {
        assert!(e.contains(frag), "{frag:?} not in {e}");
    }
    // Without bonds nothing needs the segment: the network is only points for vdW.
    std::fs::write(
        dir.path().join("s.toml"),
        "version = 1\n[network.table]\npath = \"nodes.csv\"\n[effects.vdw]\n[run]\ndt = 0.01\n",
    )
    .unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&dir.path().join("s.toml")).unwrap();
    assert!(Model::build(&ls).is_ok());
}
