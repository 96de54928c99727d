//! Relaxation before loading (`[relax]`): a deposited mat sits at equilibrium under its own
//! adhesion before anyone pulls it, so a generated network (whose fibres the generator laid
//! down without regard to vdW) can be brought there first. FIRE (Bitzek et al., PRL 97,
//! 170201, 2006): velocity-Verlet dynamics whose velocity is turned towards the force and
//! which stops whenever it climbs (power F·v < 0), with the grips held where they are and (by
//! default, `hold = "faces"`) the faces the loading leaves free held along their normals. Bonds
//! may break on the way; what they release is booked as in a run. The loading run then starts
//! from the relaxed positions with the scene's initial velocities.
//!
//! Absent, the stage costs nothing.

use super::Simulation;
use crate::effects::det_sums;
use crate::error::{Checker, Result};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RelaxMethod {
    /// Fast inertial relaxation engine.
    Fire,
}

/// `[relax]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Relax {
    #[serde(default = "d_method")]
    pub method: RelaxMethod,
    /// Relaxed when the largest force on a free component is below this (pN).
    #[serde(default = "d_tolerance")]
    pub force_tolerance: f64,
    /// Most FIRE steps; a relaxation that reaches them has not converged (said in the
    /// summary, and the run fails its checks).
    #[serde(default = "d_max_steps")]
    pub max_steps: u64,
    /// What holds the mat while it relaxes (docs/physics.md, "Relaxation before loading").
    #[serde(default)]
    pub hold: RelaxHold,
    /// FIRE's largest step, in units of the run's step (docs/physics.md, "Relaxation before
    /// loading").
    #[serde(default = "d_step_factor")]
    pub step_factor: f64,
}

/// What holds the network during the relaxation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RelaxHold {
    /// The scene's grips only: faces the loading leaves free are free (a uniaxial mat then
    /// contracts under its own adhesion with no equilibrium in reach).
    Grips,
    /// Every face, as on the collector a mat is deposited on: the nodes within
    /// `loading.grip_width` of a face the loading leaves free are held along that face's
    /// normal too, and released when the loading starts.
    #[default]
    Faces,
}

fn d_method() -> RelaxMethod {
    RelaxMethod::Fire
}
fn d_tolerance() -> f64 {
    0.01
}
fn d_max_steps() -> u64 {
    50_000
}
fn d_step_factor() -> f64 {
    2.0
}

impl Default for Relax {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl Relax {
    pub fn validate(&self, c: &Checker) -> Result<()> {
        c.positive("relax.force_tolerance", self.force_tolerance)?;
        c.in_zero_to(
            "relax.step_factor",
            self.step_factor,
            MAX_STEP_FACTOR,
            " (times the run's step)",
        )?;
        if self.max_steps < 1 {
            return Err(c.fail("relax.max_steps", self.max_steps, "at least 1"));
        }
        Ok(())
    }
}

/// What a relaxation did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct RelaxSummary {
    pub steps: u64,
    pub converged: bool,
    /// Largest force on a free component at the end (pN).
    pub max_force_pN: f64,
    /// Potential energy (every effect's) at the start and the end (zJ).
    pub energy_start_zJ: f64,
    pub energy_end_zJ: f64,
    /// Bonds broken during the relaxation.
    pub broken_bonds: u64,
    pub wall_s: f64,
}

/// FIRE's constants (Bitzek et al. 2006).
const N_MIN: u32 = 5;
const F_INC: f64 = 1.1;
const F_DEC: f64 = 0.5;
const ALPHA_START: f64 = 0.1;
const F_ALPHA: f64 = 0.99;
/// Largest `step_factor`: Bitzek et al. suggest a largest FIRE step of about ten MD steps.
const MAX_STEP_FACTOR: f64 = 10.0;
/// Rows of `relax.csv`: one every this many steps, and the last.
const ROW_EVERY: u64 = 100;

/// Largest |force| on a free component (pN).
fn max_free_force(f: &[Vector3<f64>], inv_mass: &[Vector3<f64>]) -> f64 {
    f.par_iter()
        .zip(inv_mass.par_iter())
        .map(|(f, w)| {
            (0..3)
                .filter(|&k| w[k] > 0.0)
                .fold(0.0f64, |a, k| a.max(f[k].abs()))
        })
        .reduce(|| 0.0, f64::max)
}

/// Relaxes the simulation's state in place (its time step is the largest FIRE step), and
/// returns the summary and the text of `relax.csv`. The run's own state (velocities, time,
/// integrals) is reset for loading afterwards.
/// `grip_width` (nm) is the loading's, the width of the faces `hold = "faces"` holds.
pub fn relax(sim: &mut Simulation, section: &Relax, grip_width: f64) -> (RelaxSummary, String) {
    let started = std::time::Instant::now();
    let loading_inv_mass = sim.inv_mass.clone();
    if section.hold == RelaxHold::Faces {
        hold_free_faces(sim, grip_width);
    }
    // What moves while relaxing (1) and what is held (0), from the inverse masses.
    let free: Vec<Vector3<f64>> = sim
        .inv_mass
        .iter()
        .map(|w| w.map(|w| if w > 0.0 { 1.0 } else { 0.0 }))
        .collect();
    let dt_max = section.step_factor * sim.dt;
    let mut dt = 0.5 * dt_max;
    let mut alpha = ALPHA_START;
    let mut positive = 0u32;
    let energy = |sim: &Simulation| sim.model.energies(&sim.state.x).iter().sum::<f64>();
    let broken = |sim: &Simulation| sim.model.broken_counts().map_or(0, |b| b.0 as u64);
    let (e_start, broken_start) = (energy(sim), broken(sim));
    sim.state.v.iter_mut().for_each(|v| *v = Vector3::zeros());
    let mut csv =
        String::from("step,max_force_pN,kinetic_zJ,potential_zJ,released_zJ,broken_bonds,dt_ns\n");
    let mut steps = 0;
    let mut fmax = max_free_force(&sim.state.f, sim.inv_mass());
    while steps < section.max_steps && fmax >= section.force_tolerance {
        fire_mix(sim, &free, &mut dt, &mut alpha, &mut positive, dt_max);
        sim.verlet(dt);
        steps += 1;
        fmax = max_free_force(&sim.state.f, sim.inv_mass());
        let last = steps == section.max_steps || fmax < section.force_tolerance;
        if steps % ROW_EVERY == 0 || last {
            let _ = writeln!(
                csv,
                "{steps},{fmax:?},{:?},{:?},{:?},{},{dt:?}",
                sim.kinetic_energy(),
                energy(sim),
                sim.model.released(),
                broken(sim)
            );
        }
    }
    let summary = RelaxSummary {
        steps,
        converged: fmax < section.force_tolerance,
        max_force_pN: fmax,
        energy_start_zJ: e_start,
        energy_end_zJ: energy(sim),
        broken_bonds: broken(sim) - broken_start,
        wall_s: started.elapsed().as_secs_f64(),
    };
    sim.inv_mass = loading_inv_mass;
    sim.start_loading();
    (summary, csv)
}

/// Holds the normal component of the nodes within the grip width of every face the loading
/// leaves free (with no loading, of all four side faces).
fn hold_free_faces(sim: &mut Simulation, w: f64) {
    let net = &sim.model.net;
    let loaded = sim
        .model
        .load
        .grips
        .as_ref()
        .map_or([false, false], |g| g.loaded);
    let [lo, hi] = net.bounds;
    for (p, w_p) in net.x0.iter().zip(sim.inv_mass.iter_mut()) {
        for k in (0..2).filter(|&k| !loaded[k]) {
            if p[k] <= lo[k] + w || p[k] >= hi[k] - w {
                w_p[k] = 0.0;
            }
        }
    }
}

/// One FIRE velocity update: turn v towards F by α, speed up after N_MIN downhill steps,
/// stop and slow down on an uphill one.
///
/// Only the `free` components (1 free, 0 held) take part: the held ones keep zero velocity.
fn fire_mix(
    sim: &mut Simulation,
    free: &[Vector3<f64>],
    dt: &mut f64,
    alpha: &mut f64,
    positive: &mut u32,
    dt_max: f64,
) {
    let (f, v) = (&sim.state.f, &sim.state.v);
    // Sums over fixed chunks (`det_sums`): rayon's `reduce` adds in an order that depends on
    // how the work was split, and a last-bit change in the mixing scale would change the
    // relaxed state with the thread count.
    let n = f.len();
    let fm = |i: usize| f[i].component_mul(&free[i]);
    let [power, vv, ff] = det_sums(n, |i| {
        let fi = fm(i);
        [fi.dot(&v[i]), v[i].norm_squared(), fi.norm_squared()]
    });
    if power > 0.0 {
        let a = *alpha;
        let scale = if ff > 0.0 { a * (vv / ff).sqrt() } else { 0.0 };
        let f = &sim.state.f;
        sim.state
            .v
            .par_iter_mut()
            .zip(f.par_iter())
            .zip(free.par_iter())
            .for_each(|((v, f), m)| *v = *v * (1.0 - a) + f.component_mul(m) * scale);
        *positive += 1;
        if *positive > N_MIN {
            *dt = (*dt * F_INC).min(dt_max);
            *alpha *= F_ALPHA;
        }
    } else {
        sim.state.v.iter_mut().for_each(|v| *v = Vector3::zeros());
        *dt *= F_DEC;
        *alpha = ALPHA_START;
        *positive = 0;
    }
}
