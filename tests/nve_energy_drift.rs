//! NVE: without grips, breakage or damping, velocity Verlet keeps the total energy
//! kinetic + elastic + vdW (from `Simulation::sample`) within a bound set by dt², over 10⁴
//! steps and more, on a wavy crosslinked network with vdW, started from a seeded deformed
//! state at rest.
//!
//! Bound. For a linear system velocity Verlet conserves exactly, mode by mode, the shadow
//! energy ½v² + ½ω²x²(1 − (ωdt)²/4); the true energy differs from it by (ωdt)²/4 times the
//! mode's potential energy, so |E(t) − E(0)| ≤ (ω_max dt)²/4 / (1 − (ω_max dt)²/4) · E_osc,
//! E_osc the energy of the oscillation. The engine's stable step is dt_b = min_p
//! √(2 m_p/K_p), K_p the sum of its pair stiffnesses; by Gershgorin ω_max² ≤ 2 K_p/m_p =
//! 4/dt_b², so at dt = f dt_b, (ω_max dt)²/4 ≤ f² and the bound is f²/(1 − f²) E_osc. For a
//! harmonic system the time mean of the kinetic energy is E_osc/2, so E_osc = 2⟨KE⟩. The
//! network is only mildly nonlinear at these 0.05 nm displacements (bond rotation, LJ
//! curvature), which a symplectic integrator keeps bounded too; the energy is shifted to
//! zero at the vdW cut-off so it is continuous there. Halving dt must cut the excursion
//! about 4× (dt² scaling): asserted in [3, 5].

mod common;

use common::*;

fn scene_text() -> String {
    small_network(
        4,
        r#"[effects.bonds]
[effects.crosslinks]
[effects.vdw]
shift = true
[loading]
mode = "none"
[run]
duration = 1.0
"#,
    )
}

struct Excursion {
    /// max |E − E0| over the samples (zJ).
    worst: f64,
    /// Mean kinetic energy (zJ).
    ke: f64,
    /// Mean E − E0 over the last tenth minus that over the first tenth (zJ): secular drift.
    drift: f64,
}

/// Runs `steps` steps at dt = fraction · dt_bound from a deformed state at rest.
fn run(fraction: f64, steps: u64) -> Excursion {
    let mut sim = simulation(&scene_text());
    let bound = sim.time_step.bound.expect("bonds bound the step");
    sim.dt = fraction * bound;
    sim.time_step.lower = None; // a fixed step
    sim.state.x = displaced(&sim.model.net.x0, 0.05, 17);
    sim.model.forces(&sim.state.x, &mut sim.state.f);
    let e0 = total_energy(&sim.sample());
    let mut de = Vec::new();
    let mut ke = 0.0;
    for _ in 0..steps {
        sim.step().expect("finite");
        let row = sim.sample();
        assert_eq!(row.broken.map_or(0, |b| b.0), 0);
        de.push(total_energy(&row) - e0);
        ke += row.kinetic_zJ;
    }
    let tenth = de.len() / 10;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    Excursion {
        worst: de.iter().fold(0.0, |a, d| a.max(d.abs())),
        ke: ke / de.len() as f64,
        drift: mean(&de[de.len() - tenth..]) - mean(&de[..tenth]),
    }
}

#[test]
fn energy_is_conserved_to_dt_squared() {
    let f = 0.2;
    let a = run(f, 10_000);
    let e_osc = 2.0 * a.ke;
    let bound = f * f / (1.0 - f * f) * e_osc;
    eprintln!(
        "dt = {f} dt_b, 10^4 steps: E_osc = {e_osc:.4} zJ, max |E − E0| = {:.4e} zJ ({:.3e} of E_osc), drift {:.3e} zJ, bound {bound:.4e}",
        a.worst,
        a.worst / e_osc,
        a.drift
    );
    assert!(e_osc > 1.0, "nothing oscillates");
    assert!(
        a.worst <= bound,
        "energy excursion {} above {bound}",
        a.worst
    );
    assert!(
        a.drift.abs() <= a.worst,
        "secular drift {} beyond the excursion",
        a.drift
    );

    let b = run(f / 2.0, 20_000);
    let ratio = a.worst / b.worst;
    eprintln!(
        "dt = {} dt_b, 2·10^4 steps: max |E − E0| = {:.4e} zJ, drift {:.3e} zJ, ratio {ratio:.3}",
        f / 2.0,
        b.worst,
        b.drift
    );
    // Same physical time, so the same oscillation energy (to the dt² error of each).
    assert!((b.ke / a.ke - 1.0).abs() < 0.05, "{} vs {}", b.ke, a.ke);
    assert!(
        (3.0..=5.0).contains(&ratio),
        "halving dt cut the excursion {ratio}×"
    );
}
