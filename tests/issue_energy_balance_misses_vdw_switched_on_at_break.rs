//! Regression test (fixed): the LJ energy a crosslink pair takes on when its bond breaks under
//! `exclude_while_bonded` was booked nowhere. Now the break releases ½kδ² − w(r)V_pV_q
//! (src/effects/bonds.rs, `Handover`). What the bug looked like:
//!
//! the default `bonded_pairs = "exclude_while_bonded"` and breakage, a vdW pair tagged with a
//! crosslink bond starts to act the step that bond breaks. Its nodes then often sit inside
//! the capped core (crosslinked nodes can be 0.07 nm apart), where the pair energy is large
//! and positive (w(0.07 nm) V² ≈ 34 zJ with the default core of 1 nm). That energy appears in
//! `vdw_zJ` from one step to the next without being booked anywhere, so `energy_residual_zJ`
//! (grip work − change of kinetic + elastic + vdW + released) stops closing.
//!
//! Observed on this scene (about 4,500 nodes, biaxial, v0 = 3 nm/ns, s_c = 0.05, 2 ns):
//! exclude_while_bonded: residual −1,672 zJ against 6,892 zJ of grip work (24 %);
//! exclude_always: −62 zJ of 7,018 (0.9 %); no vdW at all: −62 zJ of 6,870 (0.9 %).
//! So 0.9 % is what the integrator and the breakage discontinuities cost here, and the
//! remaining ~1,600 zJ is the activation energy of released pairs.
//!
//! Proposed fix (src/effects/vdw.rs, src/integrate/mod.rs): when a bond breaks, add the
//! current energy of the vdW pairs it releases to a booked term (like `released_zJ`, with the
//! opposite sign) so the balance closes; or, if the intent is physical, ramp the pair in.
//! Either way the choice belongs in docs/physics.md, since SPEC asks what happens "to a pair
//! whose crosslink bond breaks while its nodes sit inside the repulsive core".

mod common;

use common::*;

#[test]
fn energy_balance_closes_when_crosslinks_release_vdw_pairs() {
    let text = medium_network(
        2,
        r#"[effects.bonds]
[effects.breakage]
critical_strain = 0.05
[effects.contact]
[effects.crosslinks]
[effects.vdw]
bonded_pairs = "exclude_while_bonded"
[loading]
mode = "biaxial"
grip_width = 10.0
velocity = 3.0
[run]
duration = 2.0
"#,
    );
    let mut sim = simulation(&text);
    let steps = sim.time_step.steps;
    sim.sample();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let row = sim.sample();
    assert!(row.broken.unwrap().1 > 100);
    // The same scene with exclude_always closes to 0.9 %; allow twice that.
    assert!(
        row.energy_residual_zJ.abs() <= 0.02 * row.grip_work_zJ,
        "residual {} zJ of {} zJ grip work",
        row.energy_residual_zJ,
        row.grip_work_zJ
    );
}
