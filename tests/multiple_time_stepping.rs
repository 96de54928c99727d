//! Multiple time stepping (`run.vdw_every`, r-RESPA): the vdW forces once every k steps of
//! the other effects, as half kicks of the outer step at its two ends. Held here: it keeps
//! the energy balance, it converges to plain velocity Verlet at second order in the step,
//! its bits do not depend on the number of threads, and the outer step is what the run's
//! steps count.

mod common;
use common::*;
use nalgebra::Vector3;
use perinet::integrate::with_threads;
use perinet::model::Model;
use perinet::scene::LoadedScene;

/// The energy-balance network (`common::balance_network`: no breakage, grips; shifted LJ so
/// that only the integrator's error is left), with `vdw_every` and `dt_fraction` set.
fn text(vdw_every: u32, dt_fraction: f64, duration: f64) -> String {
    balance_network(
        "shift = true\nstrength = 3.0",
        &format!("duration = {duration:?}\ndt_fraction = {dt_fraction:?}\nvdw_every = {vdw_every}"),
    )
}

struct Ran {
    x: Vec<Vector3<f64>>,
    /// |energy residual| / grip work at the end, and the grip work (zJ).
    residual: f64,
    grip_work: f64,
    steps: u64,
    dt: f64,
    inner: f64,
    valid: bool,
}

fn run(text: &str) -> Ran {
    let ls: LoadedScene = scene(text);
    let model = Model::build(&ls).unwrap();
    let mut sim = simulate(&ls, model);
    let mut h = perinet::measure::History::new(sim.columns());
    h.rows.push(sim.sample());
    while sim.state.step < sim.time_step.steps {
        sim.step().unwrap();
    }
    h.rows.push(sim.sample());
    let last = h.rows.last().unwrap().clone();
    let checks = perinet::integrate::driver::checks(&ls, &sim, &h);
    Ran {
        x: sim.state.x.clone(),
        residual: last.energy_residual_zJ.abs() / last.grip_work_zJ,
        grip_work: last.grip_work_zJ,
        steps: sim.state.step,
        dt: sim.dt,
        inner: sim.time_step.inner(sim.dt),
        valid: checks.valid,
    }
}

/// Largest distance between the nodes of two runs (nm).
fn apart(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_outer_step_is_k_inner_steps_of_the_bound() {
    let one = run(&text(1, 0.7, 0.5));
    let three = run(&text(3, 0.7, 0.5));
    assert_eq!(
        three.inner, one.dt,
        "the inner step is the plain run's step"
    );
    assert_eq!(three.dt, 3.0 * one.dt);
    assert_eq!(three.steps, one.steps.div_ceil(3));
}

#[test]
fn the_energy_balance_holds_with_the_vdw_forces_every_few_steps() {
    let one = run(&text(1, 0.7, 3.0));
    assert!(
        one.grip_work > 1000.0,
        "the grips did little work ({} zJ): the test would not test",
        one.grip_work
    );
    for k in [2, 3, 4] {
        let r = run(&text(k, 0.7, 3.0));
        eprintln!(
            "vdw_every {k}: residual / grip work {:.3e} (every step: {:.3e})",
            r.residual, one.residual
        );
        assert!(r.valid, "vdw_every {k}: the run failed its checks");
        assert!(
            r.residual < 1e-4,
            "vdw_every {k}: residual {:.3e} of the grip work",
            r.residual
        );
    }
}

/// Against plain velocity Verlet at the same inner step, r-RESPA's difference is of second
/// order in the step: halving the step cuts it about four times.
#[test]
fn it_converges_to_plain_verlet_at_second_order() {
    // Steps given (not fractions of the bound), so that both runs end at the same time.
    let gap = |dt: f64| {
        let with_dt = |k| text(k, 0.7, 1.0).replace("[run]\n", &format!("[run]\ndt = {dt:?}\n"));
        let plain = run(&with_dt(1));
        let mts = run(&with_dt(2));
        assert_eq!(plain.steps, 2 * mts.steps, "the runs end at the same time");
        apart(&plain.x, &mts.x)
    };
    let g: Vec<f64> = [0.004, 0.002, 0.001].iter().map(|&dt| gap(dt)).collect();
    eprintln!("largest node distance to plain Verlet: {g:?}");
    assert!(g[0] > 0.0, "the two integrators gave the same bits");
    for w in g.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.0..5.5).contains(&ratio),
            "halving the step cut the difference {ratio:.2}x, not ~4x"
        );
    }
}

#[test]
fn its_bits_do_not_depend_on_the_number_of_threads() {
    let t = medium_network(
        9,
        r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
fraction = 0.5
[effects.vdw]
strength = 3.0
[loading]
mode = "biaxial"
velocity = 20.0
grip_width = 8.0
[run]
duration = 0.6
vdw_every = 3
"#,
    );
    let a = with_threads(1, || run(&t)).unwrap();
    let b = with_threads(2, || run(&t)).unwrap();
    assert!(a.steps > 10);
    assert!(
        a.x.iter().zip(&b.x).all(|(p, q)| p == q),
        "1 and 2 threads differ by up to {:e} nm",
        apart(&a.x, &b.x)
    );
}
