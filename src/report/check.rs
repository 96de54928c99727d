//! `perinet check`: the pre-flight of a scene. Everything `run` would derive (counts, the
//! micromodulus calibration, the time step and its bound, the strain lengths), the state the
//! run starts from (each effect's energy, the largest force, what only an effect can measure,
//! such as the vdW pairs inside the core), a few timed steps that estimate the wall time and
//! show whether the network starts far from equilibrium, and every warning. Keys name their
//! units.

use crate::error::Result;
use crate::integrate::{stable, Simulation};
use crate::model::{Derived, Model};
use crate::scene::LoadedScene;
use serde::Serialize;
use std::time::Instant;

/// How much `check` runs.
#[derive(Debug, Clone, Copy)]
pub struct CheckOptions {
    /// Steps to time and to watch for bonds breaking at the start (0: none).
    pub probe_steps: u64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions { probe_steps: 50 }
    }
}

/// What `perinet check` prints.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    pub scene: String,
    #[serde(flatten)]
    pub derived: Derived,
    /// Under multiple time stepping (`run.vdw_every` > 1): steps of the other effects per
    /// vdW step, and their step Δt (ns); `dt_ns` and `steps` are then the outer step's, as
    /// in the run's summary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vdw_every: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_inner_ns: Option<f64>,
    pub duration_ns: f64,
    pub initial: Initial,
    /// The first steps of the run (none with `probe_steps = 0`).
    pub probe: Option<Probe>,
    /// The wall time of the whole run, from the probe's steps.
    pub estimate: Option<Estimate>,
    pub warnings: Vec<String>,
}

/// The state a run starts from (t = 0).
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct Initial {
    /// Each effect's energy under its history column (`elastic_zJ`, `vdw_zJ`, ...), and
    /// what the effects measure at the start (`vdw_pairs_inside_core`, ...).
    #[serde(flatten)]
    pub values: serde_json::Map<String, serde_json::Value>,
    /// Kinetic energy of the initial velocity profile (zJ).
    pub kinetic_zJ: f64,
    /// Kinetic plus every effect's energy (zJ).
    pub total_zJ: f64,
    /// The largest net force on a node, the node, its fibre and its position.
    pub max_force_pN: f64,
    pub max_force_node: usize,
    pub max_force_fibre: u32,
    pub max_force_at_nm: [f64; 3],
}

/// The first steps of the run.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct Probe {
    pub steps: u64,
    pub time_ns: f64,
    /// Strain along x (the `strain` column) at the end of the probe.
    pub strain: f64,
    pub broken_bonds: usize,
    pub broken_crosslinks: usize,
    pub max_speed_nm_per_ns: f64,
    pub kinetic_zJ: f64,
}

/// Wall time of the run, extrapolated from the probe (VTK and checkpoint writing excluded).
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    pub timed_steps: u64,
    pub threads: usize,
    pub wall_per_step_s: f64,
    /// One history row costs an energy pass besides its step.
    pub wall_per_history_row_s: f64,
    pub history_rows: u64,
    pub wall_s: f64,
}

/// The pre-flight of a scene: builds the model, evaluates the start, times a few steps.
pub fn check(scene: &LoadedScene, opts: &CheckOptions) -> Result<CheckReport> {
    let model = Model::build(scene)?;
    let step = stable::choose(scene, &model)?;
    let mut sim = Simulation::new(model, step);
    let derived = sim.derived();
    // As in the run's summary.
    let every = sim.time_step.vdw_every;
    let vdw_every = (every > 1).then_some(every);
    let dt_inner_ns = (every > 1).then(|| sim.time_step.inner(sim.dt));
    let x = sim.state.x.clone();
    let pre = sim.model.preflight(&x, &sim.state.f);
    let mut warnings = pre.warnings;
    let initial = initial(&sim, pre.values);
    if let Some(r) = &scene.relax {
        warnings.push(format!(
            "the scene relaxes (`[relax]`, at most {} steps) before loading: `initial`, the \
             probe and the warnings about the start describe the network before relaxation, \
             and the estimate leaves the relaxation out",
            r.max_steps
        ));
    }
    let (probe, estimate) = if opts.probe_steps > 0 {
        let (p, e, w) = run_probe(scene, &mut sim, opts.probe_steps);
        warnings.extend(w);
        (Some(p), Some(e))
    } else {
        (None, None)
    };
    Ok(CheckReport {
        scene: scene.path.display().to_string(),
        derived,
        vdw_every,
        dt_inner_ns,
        duration_ns: scene.run.duration,
        initial,
        probe,
        estimate,
        warnings,
    })
}

fn initial(sim: &Simulation, mut values: serde_json::Map<String, serde_json::Value>) -> Initial {
    let m = &sim.model;
    let x = &sim.state.x;
    let energies = m.energies(x);
    for (e, v) in m.effects.iter().zip(&energies) {
        values.insert(e.energy_column().to_string(), (*v).into());
    }
    let kinetic = sim.kinetic_energy();
    let (node, force) = sim
        .state
        .f
        .iter()
        .enumerate()
        .map(|(p, f)| (p, f.norm()))
        .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
    let at = x.get(node).map_or([0.0; 3], |p| [p.x, p.y, p.z]);
    Initial {
        values,
        kinetic_zJ: kinetic,
        total_zJ: kinetic + energies.iter().sum::<f64>(),
        max_force_pN: force,
        max_force_node: node,
        max_force_fibre: m.net.fibre.get(node).copied().unwrap_or(0),
        max_force_at_nm: at,
    }
}

/// Steps the simulation `steps` times (at most the run's), timing the steps and one history
/// row; warns when bonds break this early.
fn run_probe(
    scene: &LoadedScene,
    sim: &mut Simulation,
    steps: u64,
) -> (Probe, Estimate, Vec<String>) {
    let total = sim.time_step.steps;
    let n = steps.min(total);
    let mut warnings = Vec::new();
    let started = Instant::now();
    let mut done = 0;
    while done < n {
        if let Err(nf) = sim.step() {
            warnings.push(format!(
                "the run goes non-finite at step {} (t = {} ns): node {}, {}",
                nf.step, nf.time, nf.node, nf.effect
            ));
            break;
        }
        done += 1;
    }
    let per_step = started.elapsed().as_secs_f64() / done.max(1) as f64;
    let row = Instant::now();
    let _ = sim.sample();
    let per_row = row.elapsed().as_secs_f64();
    let every = ((scene.output.history_every / sim.dt).round() as u64).clamp(1, total.max(1));
    let rows = total / every + 1 + u64::from(!total.is_multiple_of(every));
    let (broken, broken_xl) = sim.model.broken_counts().unwrap_or((0, 0));
    let strain = sim.strain();
    if broken > 0 {
        let load = match &sim.model.load.grips {
            None => "without any load".to_string(),
            Some(_) => format!("at a strain of {strain:.3e}, long before the grips could"),
        };
        warnings.push(format!(
            "{broken} bond{} ({broken_xl} crosslink) broke in the first {done} steps (t = {:.4} ns), \
             {load}: the start is far from equilibrium",
            if broken == 1 { "" } else { "s" },
            sim.state.t
        ));
    }
    let probe = Probe {
        steps: done,
        time_ns: sim.state.t,
        strain,
        broken_bonds: broken,
        broken_crosslinks: broken_xl,
        max_speed_nm_per_ns: sim.state.v.iter().map(|v| v.norm()).fold(0.0, f64::max),
        kinetic_zJ: sim.kinetic_energy(),
    };
    let estimate = Estimate {
        timed_steps: done,
        threads: rayon::current_num_threads(),
        wall_per_step_s: per_step,
        wall_per_history_row_s: per_row,
        history_rows: rows,
        wall_s: per_step * total as f64 + per_row * rows as f64,
    };
    (probe, estimate, warnings)
}
