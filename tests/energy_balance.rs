//! Energy balance on a breakage-free run with grips (issue 5): the work the grips put in
//! equals the change of kinetic + elastic + vdW energy, up to the integrator's error (second
//! order in dt for velocity Verlet with a trapezoidal power integral) and, with the default
//! unshifted LJ, the energy jumps of pairs crossing the cut-off.

mod common;
use common::*;
use perinet::model::Model;
use perinet::scene::LoadedScene;
use std::path::Path;

fn scene(dt_fraction: f64, shift: bool) -> String {
    balance_network(
        &format!("shift = {shift}"),
        &format!("duration = 3.0\ndt_fraction = {dt_fraction}"),
    )
}

/// (|residual| / grip work, grip work) at the end of the run.
fn residual(dt_fraction: f64, shift: bool) -> (f64, f64) {
    let ls = LoadedScene::from_str(&scene(dt_fraction, shift), Path::new("balance.toml")).unwrap();
    let model = Model::build(&ls).unwrap();
    assert!(model.breaks.is_none());
    let mut sim = simulate(&ls, model);
    let steps = sim.time_step.steps;
    let _ = sim.sample();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let row = sim.sample();
    (
        row.energy_residual_zJ.abs() / row.grip_work_zJ,
        row.grip_work_zJ,
    )
}

#[test]
fn grip_work_balances_the_energies_without_breakage() {
    // Unshifted LJ (`shift = false`): the energy jumps when a pair crosses the cut-off, which no
    // step size removes; the residual stays small (observed 7.6e-6 of the grip work).
    let (r, work) = residual(0.7, false);
    assert!(
        work > 1000.0,
        "the grips did little work ({work} zJ): the test would not test"
    );
    assert!(r < 1e-4, "unshifted: residual {r:.3e} of the grip work");
    // Shifted: only the integrator is left, and velocity Verlet with the trapezoidal power
    // integral is second order: each halving of dt cuts the residual about 4x (observed 3.8
    // and 4.2).
    let r: Vec<f64> = [0.7, 0.35, 0.175]
        .iter()
        .map(|&f| residual(f, true).0)
        .collect();
    eprintln!(
        "shifted: residual / grip work {:.3e}, {:.3e}, {:.3e}",
        r[0], r[1], r[2]
    );
    assert!(
        r[0] < 1e-5,
        "shifted: residual {:.3e} of the grip work",
        r[0]
    );
    for w in r.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.0..5.5).contains(&ratio),
            "halving dt cut the residual {ratio:.2}x, not ~4x"
        );
    }
}
