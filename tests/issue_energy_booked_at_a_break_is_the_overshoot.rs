//! Regression: a breaking bond booked the energy it held at the first evaluation past its
//! critical stretch, ½ k δ², although velocity Verlet only took ½ k δ_before δ out of the
//! potential over that step (δ_before one step earlier): the difference, ½ k δ (δ − δ_before),
//! is first order in dt and went into the energy residual at every break. On the validation
//! network of case (d) (56 of 352 bonds break) the residual was 2.3 % of the grip work at
//! dt_fraction 0.7 and halved with dt; booked as what the step removes it is 0.06 %, and
//! shrinks faster than dt.

mod common;

use common::*;

fn residual(dt_fraction: f64) -> (f64, u64) {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/d_breakage.toml"),
    )
    .unwrap()
    .replace("[run]", &format!("[run]\ndt_fraction = {dt_fraction}"));
    let mut sim = simulation(&text);
    sim.sample();
    for _ in 0..sim.time_step.steps {
        sim.step().unwrap();
    }
    let r = sim.sample();
    (
        r.energy_residual_zJ.abs() / r.grip_work_zJ,
        r.broken.unwrap().0,
    )
}

#[test]
fn the_energy_booked_at_a_break_is_what_the_step_removed() {
    let (r1, broken) = residual(0.7);
    let (r2, _) = residual(0.35);
    eprintln!("residual / grip work: {r1:.3e} at dt_fraction 0.7, {r2:.3e} at 0.35 ({broken} bonds broken)");
    assert!(broken > 20, "too few breaks to test: {broken}");
    assert!(r1 < 2e-3, "residual {r1:.3e} of the grip work");
    assert!(
        r1 / r2 > 2.5,
        "halving dt cut the residual only {:.2}x",
        r1 / r2
    );
}
