//! The kd-tree neighbour search equals the O(N²) oracle (`pairs_within` vs
//! `pairs_within_brute`), on a generated network, on a lattice full of exact ties, and on
//! pairs placed at r(1 ± 1e-9) along random directions; and the vdW Verlet list equals the
//! brute-force list of inter-fibre pairs within cutoff + skin, minus the crosslinked pairs
//! the scene's `bonded_pairs` rule excludes.
//!
//! Both searches decide membership with the same inclusive test |x_j − x_i|² ≤ r², so they
//! must agree exactly, not within a tolerance. A pair at r(1 ± 1e-9) is 1e-9 away from the
//! boundary, ten million ulps: its computed distance cannot round across r.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::vdw::Vdw;
use perinet::neighbours::{pairs_within, pairs_within_brute};
use perinet::network::topology::BondKind;
use perinet::scene::BondedPairs;
use rand::{Rng, SeedableRng};
use std::collections::BTreeSet;

#[test]
fn kd_tree_equals_brute_force_on_a_network() {
    let m = model(&medium_network(
        2,
        "[effects.bonds]\n[run]\nduration = 0.1\n",
    ));
    let x = &m.net.x0;
    assert!(x.len() > 3000, "{} nodes", x.len());
    for r in [0.3, 1.235, 3.0, 4.0] {
        let fast = pairs_within(x, r);
        let slow = pairs_within_brute(x, r);
        assert!(!slow.is_empty());
        assert_eq!(fast, slow, "r = {r}");
    }
}

#[test]
fn kd_tree_equals_brute_force_on_a_lattice_with_ties() {
    let mut pts = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            for k in 0..3 {
                pts.push(Vector3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    for r in [1.0, 2f64.sqrt(), 2.0, 3.0] {
        assert_eq!(
            pairs_within(&pts, r),
            pairs_within_brute(&pts, r),
            "r = {r}"
        );
    }
    // Nearest neighbours at exactly r = 1 are included: 11·12·3 along x and along y,
    // 12·12·2 along z.
    assert_eq!(pairs_within(&pts, 1.0).len(), 396 + 396 + 288);
}

#[test]
fn pairs_at_r_times_one_plus_minus_1e9() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for r in [1.0, 3.0, 4.0] {
        let mut pts: Vec<Vector3<f64>> = Vec::new();
        let mut inside = Vec::new();
        let mut outside = Vec::new();
        for _ in 0..40 {
            let c = Vector3::new(
                rng.gen_range(-15.0..15.0),
                rng.gen_range(-15.0..15.0),
                rng.gen_range(-15.0..15.0),
            );
            let ci = pts.len() as u32;
            pts.push(c);
            for _ in 0..8 {
                let u = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0f64),
                )
                .normalize();
                for (scale, list) in [(1.0 - 1e-9, &mut inside), (1.0 + 1e-9, &mut outside)] {
                    list.push((ci, pts.len() as u32));
                    pts.push(c + u * (r * scale));
                }
                // And one at r itself, whichever way it rounds.
                pts.push(c + u * r);
            }
        }
        let fast = pairs_within(&pts, r);
        assert_eq!(fast, pairs_within_brute(&pts, r), "r = {r}");
        let set: BTreeSet<(u32, u32)> = fast.into_iter().collect();
        assert!(
            inside.iter().all(|p| set.contains(p)),
            "r = {r}: missed r(1 − 1e-9)"
        );
        assert!(
            outside.iter().all(|p| !set.contains(p)),
            "r = {r}: kept r(1 + 1e-9)"
        );
    }
}

/// The Verlet list of a scene under `rule`, against brute force, at the reference state and
/// after a displacement that forces a rebuild. Returns (listed pairs, crosslinked candidates).
fn verlet_list_matches(rule: &str, breakage: bool) -> (usize, usize) {
    let text = small_network(
        3,
        &format!(
            "[effects.bonds]\n{}[effects.crosslinks]\n[effects.vdw]\ncutoff = 3.0\nskin = 1.0\nbonded_pairs = \"{rule}\"\n[run]\nduration = 0.1\n",
            if breakage { "[effects.breakage]\n" } else { "" }
        ),
    );
    let mut m = model(&text);
    let reach = 4.0;
    let x1 = displaced(&m.net.x0, 0.6, 8);
    let mut listed = 0;
    let mut crosslinked = 0;
    for (state, x) in [("reference", m.net.x0.clone()), ("displaced", x1)] {
        let mut f = vec![Vector3::zeros(); x.len()];
        let before = m.get::<Vdw>().unwrap().rebuilds;
        m.forces(&x, &mut f);
        if state == "displaced" {
            assert_eq!(m.get::<Vdw>().unwrap().rebuilds, before + 1, "no rebuild");
        }
        let b = &m.topo;
        let xl: BTreeSet<(u32, u32)> = b
            .pairs
            .iter()
            .zip(&b.kind)
            .filter(|(_, k)| **k == BondKind::Crosslink)
            .map(|(p, _)| *p)
            .collect();
        let v = m.get::<Vdw>().unwrap();
        let excluded = match v.rule {
            BondedPairs::Include => false,
            BondedPairs::ExcludeAlways => true,
            // Kept (tagged, inactive until the bond breaks) when breakage can release them.
            BondedPairs::ExcludeWhileBonded | BondedPairs::ExcludeUntilSeparated => !breakage,
        };
        let fibre = &m.net.fibre;
        let candidates: Vec<(u32, u32)> = pairs_within_brute(&x, reach)
            .into_iter()
            .filter(|&(i, j)| fibre[i as usize] != fibre[j as usize])
            .collect();
        crosslinked = candidates.iter().filter(|p| xl.contains(p)).count();
        let want: Vec<(u32, u32)> = candidates
            .into_iter()
            .filter(|p| !(excluded && xl.contains(p)))
            .collect();
        let got = v.pairs();
        assert_eq!(got, want, "{rule}, breakage {breakage}, {state}");
        assert_eq!(
            v.list_len(),
            2 * got.len(),
            "full list holds each pair twice"
        );
        listed = got.len();
    }
    (listed, crosslinked)
}

#[test]
fn verlet_list_equals_brute_force_minus_excluded_pairs() {
    let (all, xl) = verlet_list_matches("include", false);
    assert!(
        xl > 0,
        "no crosslinked pair among the candidates: the test would be idle"
    );
    let (excl, _) = verlet_list_matches("exclude_while_bonded", false);
    assert_eq!(
        excl + xl,
        all,
        "exclusion removes exactly the crosslinked pairs"
    );
    let (always, _) = verlet_list_matches("exclude_always", true);
    assert_eq!(always, excl);
    let (tagged, _) = verlet_list_matches("exclude_while_bonded", true);
    assert_eq!(tagged, all);
    let (until, _) = verlet_list_matches("exclude_until_separated", true);
    assert_eq!(until, all);
}
