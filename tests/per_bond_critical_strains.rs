//! The crosslinks' own critical strains are kept apart from the bond table's per-bond arrays
//! (`Topology::crit`, one entry per crosslink, not per bond): each crosslink breaks at its
//! own draw, every fibre bond at the scene's `critical_strain`, and the bonds effect's
//! critical stretch is that strain times the bond's effective length, exactly.

mod common;

use common::*;
use perinet::effects::bonds::Bonds;
use perinet::network::topology::BondKind;

#[test]
fn crosslinks_break_at_their_own_draws_and_fibre_bonds_at_the_scene_value() {
    let s = simulation(&small_network(
        3,
        "[effects.bonds]\n[effects.breakage]\ncritical_strain = 0.3\n[effects.crosslinks]\n\
         critical_strain_sd = 0.1\n[loading]\nmode = \"uniaxial\"\ngrip_width = 5.0\n\
         [run]\nduration = 1.0\n",
    ));
    let (topo, b) = (&s.model.topo, s.model.get::<Bonds>().unwrap());
    let crosslinks: Vec<u32> = (0..topo.len() as u32)
        .filter(|&k| topo.kind[k as usize] == BondKind::Crosslink)
        .collect();
    assert!(!crosslinks.is_empty(), "the network has crosslinks");
    let listed: Vec<u32> = topo.crit.iter().map(|e| e.0).collect();
    assert_eq!(listed, crosslinks, "one entry per crosslink, increasing");
    let mut own = 0;
    for k in 0..topo.len() {
        let sc = match topo.kind[k] {
            BondKind::Crosslink => {
                let sc = topo.crit(k).expect("a crosslink has its own strain");
                own += usize::from(sc != 0.3);
                sc
            }
            BondKind::Fibre => {
                assert_eq!(topo.crit(k), None, "fibre bond {k}");
                0.3
            }
        };
        assert_eq!(
            b.critical_stretch(topo, k),
            sc * b.effective_length(topo, k),
            "bond {k}"
        );
    }
    assert!(own > 0, "the draws differ from the fibre value");
}
