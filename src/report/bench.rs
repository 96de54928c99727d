//! `perinet bench`: medians of the time of a full step and of each effect's kernels on a
//! scene, from its reference state on (speed is shown by benchmarks, never by timed tests).

use crate::error::{Error, Result};
use crate::integrate::Simulation;
use crate::scene::LoadedScene;
use nalgebra::Vector3;
use std::time::Instant;

/// Time of one effect's force kernel (and its list rebuild, if it has one).
#[derive(Debug, Clone)]
pub struct EffectTiming {
    pub name: &'static str,
    /// Median seconds per force evaluation.
    pub forces_s: f64,
    /// Median seconds per rebuild of its position-dependent structures.
    pub rebuild_s: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct BenchReport {
    pub nodes: usize,
    pub bonds: usize,
    pub threads: usize,
    pub steps: u64,
    pub repeat: usize,
    /// Effects the scene has, in evaluation order.
    pub effects: Vec<&'static str>,
    /// Median seconds per full time step.
    pub step_s: f64,
    pub timings: Vec<EffectTiming>,
    /// Listed pairs (both directions) per effect with a list, at the end.
    pub counters: Vec<(String, u64)>,
}

/// Median of a list of timings.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Runs `repeat` × `steps` steps, and after each repetition times every effect's force kernel
/// over `steps` evaluations and its rebuild three times, at the state reached.
pub fn bench(scene: &LoadedScene, steps: u64, repeat: usize) -> Result<BenchReport> {
    let mut sim = Simulation::from_scene(scene)?;
    let n = sim.model.net.nodes();
    let effects: Vec<&'static str> = sim.model.effects.iter().map(|e| e.name()).collect();
    let mut t_step = Vec::new();
    let mut t_forces = vec![Vec::new(); effects.len()];
    let mut t_rebuild: Vec<Vec<f64>> = vec![Vec::new(); effects.len()];
    let mut forces = vec![Vector3::zeros(); n];
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        for _ in 0..steps {
            sim.step().map_err(|e| {
                Error::Other(format!("bench run went non-finite at step {}", e.step))
            })?;
        }
        t_step.push(t0.elapsed().as_secs_f64() / steps.max(1) as f64);
        let x = sim.state.x.clone();
        let (ctx, list) = sim.model.parts();
        for (k, e) in list.iter_mut().enumerate() {
            let t0 = Instant::now();
            for _ in 0..steps {
                e.add_forces(&x, &ctx, &mut forces);
            }
            t_forces[k].push(t0.elapsed().as_secs_f64() / steps.max(1) as f64);
            let t0 = Instant::now();
            if e.rebuild_now(&x, &ctx) {
                e.rebuild_now(&x, &ctx);
                e.rebuild_now(&x, &ctx);
                t_rebuild[k].push(t0.elapsed().as_secs_f64() / 3.0);
            }
        }
    }
    let timings = effects
        .iter()
        .zip(t_forces.into_iter().zip(t_rebuild))
        .map(|(&name, (f, r))| EffectTiming {
            name,
            forces_s: median(f),
            rebuild_s: (!r.is_empty()).then(|| median(r)),
        })
        .collect();
    let cols = sim.columns();
    let counters = cols
        .counters
        .into_iter()
        .zip(sim.model.effects.iter().flat_map(|e| e.counters()))
        .collect();
    Ok(BenchReport {
        nodes: n,
        bonds: sim.model.topo.len(),
        threads: rayon::current_num_threads(),
        steps,
        repeat,
        effects,
        step_s: median(t_step),
        timings,
        counters,
    })
}

/// `perinet bench --run`: a whole run, timed phase by phase (medians over repetitions).
#[derive(Debug, Clone)]
pub struct RunBenchReport {
    pub nodes: usize,
    pub threads: usize,
    pub repeat: usize,
    pub steps: u64,
    pub simulated_ns: f64,
    /// Median wall time of the run and of each phase of its `summary.timing` (s), by name:
    /// `<effect> forces`, `<effect> upkeep`, integrate, measure, bound, output, relax, other.
    pub wall_s: f64,
    pub phases: Vec<(String, f64)>,
    /// Whether every repetition passed its own checks.
    pub valid: bool,
}

/// Runs the scene `repeat` times to its end in a scratch folder (removed after each run) and
/// takes the median of the wall time and of every phase of the run's time breakdown.
pub fn bench_run(scene: &LoadedScene, repeat: usize) -> Result<RunBenchReport> {
    use crate::integrate::driver::{self, RunOptions};
    let mut summaries = Vec::new();
    for i in 0..repeat.max(1) {
        let out =
            std::env::temp_dir().join(format!("perinet-bench-run-{}-{i}", std::process::id()));
        let opts = RunOptions {
            out: out.clone(),
            threads: rayon::current_num_threads(),
            quiet: true,
            resume: false,
        };
        let s = driver::run(scene, &opts);
        let _ = std::fs::remove_dir_all(&out);
        summaries.push(s?);
    }
    let first = &summaries[0];
    let of = |get: &dyn Fn(&driver::Summary) -> f64| median(summaries.iter().map(get).collect());
    let mut phases = Vec::new();
    for (k, e) in first.timing.effects.iter().enumerate() {
        phases.push((
            format!("{} forces", e.name),
            of(&|s| s.timing.effects[k].forces_s),
        ));
        phases.push((
            format!("{} upkeep", e.name),
            of(&|s| s.timing.effects[k].upkeep_s),
        ));
    }
    for (name, get) in [
        (
            "integrate",
            (|s: &driver::Summary| s.timing.integrate_s) as fn(&driver::Summary) -> f64,
        ),
        ("measure", |s| s.timing.measure_s),
        ("bound", |s| s.timing.bound_s),
        ("output", |s| s.timing.output_s),
        ("relax", |s| s.timing.relax_s),
        ("other", |s| s.timing.other_s),
    ] {
        phases.push((name.to_string(), of(&get)));
    }
    Ok(RunBenchReport {
        nodes: first.derived.counts.nodes,
        threads: first.threads,
        repeat: summaries.len(),
        steps: first.steps,
        simulated_ns: first.simulated_ns,
        wall_s: of(&|s| s.wall_s),
        phases,
        valid: summaries.iter().all(|s| s.checks.valid),
    })
}
