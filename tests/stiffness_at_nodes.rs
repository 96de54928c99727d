//! The stable step after a row search of the vdW list is checked at the nodes searched
//! (`stable::bound_at_nodes`, through `Effect::add_stiffness_at`). Every effect of a scene
//! with all of them gives there the same stiffness, to the bit, as its full
//! `add_stiffness`, in a deformed state with bonds in the contact branch and vdW pairs
//! close; and the bound at the nodes is the full bound's restricted to them.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::integrate::stable;
use rand::{Rng, SeedableRng};

#[test]
fn every_effect_gives_its_stiffness_at_chosen_nodes() {
    let mut m = model(&small_network(
        5,
        "[effects.bonds]\n[effects.breakage]\n[effects.contact]\n[effects.crosslinks]\n[effects.vdw]\nstrength = 10.0\n[effects.bending]\n[loading]\nmode = \"biaxial\"\ngrip_width = 5.0\n[run]\nduration = 0.2\n",
    ));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    // Squeeze and shake: bonds in compression, fibres pressed together.
    let x: Vec<Vector3<f64>> = m
        .net
        .x0
        .iter()
        .map(|p| {
            Vector3::new(0.85 * p.x, 0.85 * p.y, 0.5 * p.z)
                + Vector3::new(
                    rng.gen_range(-0.2..0.2),
                    rng.gen_range(-0.2..0.2),
                    rng.gen_range(-0.2..0.2),
                )
        })
        .collect();
    let mut f = vec![Vector3::zeros(); x.len()];
    m.forces(&x, &mut f);
    let nodes: Vec<u32> = (0..x.len() as u32).step_by(7).collect();
    let ctx = m.ctx();
    let mut stiff = 0;
    for e in &m.effects {
        let mut all = vec![0.0; x.len()];
        e.add_stiffness(&x, &ctx, &mut all);
        let mut at = vec![0.0; nodes.len()];
        e.add_stiffness_at(&x, &ctx, &nodes, &mut at);
        for (a, &p) in nodes.iter().enumerate() {
            assert_eq!(
                at[a].to_bits(),
                all[p as usize].to_bits(),
                "effect {} at node {p}",
                e.name()
            );
        }
        stiff += usize::from(all.iter().any(|&k| k > 0.0));
    }
    assert!(stiff >= 3, "bonds, vdW and bending add stiffness ({stiff})");
    let k = stable::node_stiffness(&m, &x);
    let want = nodes
        .iter()
        .filter(|&&p| k[p as usize] > 0.0)
        .map(|&p| {
            (
                (2.0 * m.mass[p as usize] / k[p as usize]).sqrt(),
                p as usize,
            )
        })
        .min_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(stable::bound_at_nodes(&m, &x, &nodes), want);
}
