//! The run loop of `perinet run`: steps the simulation, writes `history.csv`, VTK frames with
//! their `.pvd` series and `summary.json`, and shows progress. All checks that can fail on
//! user input happen before the output folder is touched.

use super::Simulation;
use crate::error::{Error, Result};
use crate::io::{atomic, checkpoint, vtk};
use crate::measure::History;
use crate::model::Derived;
use crate::scene::LoadedScene;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// File name of the checkpoint inside the output folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// No progress bar.
    pub quiet: bool,
    /// Continue from `out/checkpoint.bin` when there is one.
    pub resume: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(non_snake_case)] // unit suffixes name the columns: force_x_pN, work_zJ
pub struct Summary {
    /// The engine that ran (crate version and source digest, [`crate::ENGINE`]).
    pub engine: String,
    /// Whether the run passed its own checks (energy balance, step bound, finite).
    pub checks: crate::measure::RunChecks,
    pub title: String,
    pub scene: String,
    pub threads: usize,
    pub steps: u64,
    pub dt_ns: f64,
    pub dt_bound_ns: Option<f64>,
    /// Lowest bound met during the run (when an effect's pairs changed) and when (ns).
    pub dt_bound_lowest_ns: Option<f64>,
    pub dt_bound_lowest_time_ns: Option<f64>,
    /// Set when the time step was above a bound met during the run.
    pub warning: Option<String>,
    pub simulated_ns: f64,
    pub wall_s: f64,
    pub steps_per_s: f64,
    pub ns_per_node_step: f64,
    pub peak_force_x_pN: f64,
    pub peak_force_x_time_ns: f64,
    pub peak_force_y_pN: f64,
    pub peak_force_y_time_ns: f64,
    pub final_force_x_pN: f64,
    pub final_force_y_pN: f64,
    pub work_end_zJ: f64,
    pub grip_work_end_zJ: f64,
    pub energy_residual_end_zJ: f64,
    pub broken_bonds: usize,
    pub broken_crosslinks: usize,
    /// The effects' counters at the end (e.g. `neighbour_rebuilds`), merged.
    #[serde(flatten)]
    pub counters: std::collections::BTreeMap<String, u64>,
    pub vtk_frames: usize,
    /// Step of the checkpoint this run continued from, if it resumed.
    pub resumed_from_step: Option<u64>,
    pub stopped: Option<String>,
    pub derived: Derived,
}

impl Summary {
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: format!("not a perinet summary: {e}"),
        })
    }
}

/// Steps at which something is written.
struct Schedule {
    history_every: u64,
    vtk_every: u64,
    vtk_steps: Vec<u64>,
    vtk: bool,
    checkpoint_every: u64,
}

impl Schedule {
    fn new(scene: &LoadedScene, dt: f64, steps: u64) -> Self {
        let o = &scene.output;
        let to_steps = |t: f64| ((t / dt).round() as u64).min(steps);
        let mut vtk_steps: Vec<u64> = o.vtk_times.iter().map(|&t| to_steps(t)).collect();
        vtk_steps.sort_unstable();
        vtk_steps.dedup();
        Schedule {
            history_every: to_steps(o.history_every).max(1),
            vtk_every: if o.vtk_every > 0.0 {
                to_steps(o.vtk_every).max(1)
            } else {
                0
            },
            vtk_steps,
            vtk: o.vtk,
            checkpoint_every: if o.checkpoint_every > 0.0 {
                to_steps(o.checkpoint_every).max(1)
            } else {
                0
            },
        }
    }
    fn checkpoint(&self, step: u64, last: u64) -> bool {
        self.checkpoint_every > 0 && step < last && step.is_multiple_of(self.checkpoint_every)
    }
    fn history(&self, step: u64, last: u64) -> bool {
        step.is_multiple_of(self.history_every) || step == last
    }
    fn vtk(&self, step: u64, last: u64) -> bool {
        self.vtk
            && (step == 0
                || step == last
                || (self.vtk_every > 0 && step.is_multiple_of(self.vtk_every))
                || self.vtk_steps.binary_search(&step).is_ok())
    }
}

struct Writer {
    out: PathBuf,
    history: History,
    frames: Vec<(f64, PathBuf)>,
}

impl Writer {
    fn new(out: &Path, history: History) -> Result<Self> {
        std::fs::create_dir_all(out.join("vtk")).map_err(|e| Error::io(out, e))?;
        Ok(Writer {
            out: out.to_path_buf(),
            history,
            frames: Vec::new(),
        })
    }

    fn flush_history(&self) -> Result<()> {
        atomic::write(
            &self.out.join("history.csv"),
            self.history.to_csv().as_bytes(),
        )
    }

    fn frame(&mut self, sim: &Simulation, name: &str, in_series: bool) -> Result<()> {
        let path = if in_series {
            self.out.join("vtk").join(name)
        } else {
            self.out.join(name)
        };
        write_frame(sim, &path)?;
        if in_series {
            self.frames.push((sim.state.t, path));
            vtk::write_pvd(&self.out.join("run.pvd"), &self.frames)?;
        }
        Ok(())
    }
}

/// Writes the current state of a simulation as one `.vtp`.
pub fn write_frame(sim: &Simulation, path: &Path) -> Result<()> {
    let m = &sim.model;
    let disp = sim.displacement();
    let damage = m.damage();
    let ctx = m.ctx();
    let extra: Vec<(String, Vec<f64>)> = m
        .effects
        .iter()
        .flat_map(|e| e.point_data(&sim.state.x, &ctx))
        .collect();
    let frame = vtk::VtkFrame {
        time: sim.state.t,
        positions: &sim.state.x,
        displacement: &disp,
        velocity: &sim.state.v,
        force: &sim.state.f,
        damage: &damage,
        fibre: &m.net.fibre,
        extra: &extra,
    };
    vtk::write_vtp(path, &m.net.offsets, &frame)
}

fn progress(steps: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps  {per_sec}  ETA {eta}  {msg}",
        )
        .expect("valid template"),
    );
    bar
}

/// Runs a scene to completion and writes its outputs into `opts.out`.
pub fn run(scene: &LoadedScene, opts: &RunOptions) -> Result<Summary> {
    run_observed(scene, opts, &mut |_| {})
}

/// As [`run`], and calls `observer` with the simulation at every history row (t = 0
/// included), for measurements a study adds without touching the engine (e.g. the lateral
/// contraction of S5).
pub fn run_observed(
    scene: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) + Send),
) -> Result<Summary> {
    super::with_threads(opts.threads, || run_in_pool(scene, opts, observer))?
}

/// The checkpoint to resume from, if asked and present, checked against the scene.
fn saved_state(
    scene: &LoadedScene,
    opts: &RunOptions,
    digest: u64,
) -> Result<Option<checkpoint::Checkpoint>> {
    if !(opts.resume && opts.out.join(CHECKPOINT).exists()) {
        return Ok(None);
    }
    let c = checkpoint::read(&opts.out.join(CHECKPOINT))?;
    if c.scene_digest != digest {
        return Err(Error::Other(format!(
            "{}: the checkpoint in {} is of another scene; remove it or choose another --out",
            scene.path.display(),
            opts.out.display()
        )));
    }
    Ok(Some(c))
}

fn run_in_pool(
    scene: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) + Send),
) -> Result<Summary> {
    let mut sim = Simulation::from_scene(scene)?;
    let (steps, dt) = (sim.time_step.steps, sim.dt);
    if let Some(b) = sim.time_step.bound.filter(|&b| dt > b) {
        eprintln!("warning: time step {dt} ns is above the stable bound {b} ns (allow_unstable_dt = true)");
    }
    let schedule = Schedule::new(scene, dt, steps);
    let digest =
        checkpoint::digest(&serde_json::to_string(&scene.scene).expect("scene serialises"));
    let saved = saved_state(scene, opts, digest)?;
    let mut writer = Writer::new(&opts.out, History::new(sim.columns()))?;
    let started = Instant::now();
    let resumed_from_step = saved.as_ref().map(|c| c.step);
    match saved {
        Some(c) => {
            sim.restore(&c)?;
            writer.history = c.history;
            writer.frames = c.frames;
        }
        None => {
            let first = sim.sample();
            observer(&sim);
            writer.history.rows.push(first);
            if schedule.vtk(0, steps) {
                writer.frame(&sim, "frame_000000.vtp", true)?;
            }
        }
    }
    let bar = progress(steps, opts.quiet);
    bar.set_position(sim.state.step);
    let mut failure = None;
    while sim.state.step < steps {
        if let Err(nf) = sim.step() {
            writer.frame(&sim, "last_good.vtp", false)?;
            failure = Some(nf);
            break;
        }
        let s = sim.state.step;
        if schedule.history(s, steps) {
            let row = sim.sample();
            observer(&sim);
            bar.set_position(s);
            bar.set_message(format!(
                "strain {:.3}  broken {}",
                row.strain,
                row.broken.map_or(0, |b| b.0)
            ));
            writer.history.rows.push(row);
        }
        if schedule.vtk(s, steps) {
            writer.frame(&sim, &format!("frame_{s:06}.vtp"), true)?;
            writer.flush_history()?;
        }
        if schedule.checkpoint(s, steps) {
            writer.flush_history()?;
            let c = sim.checkpoint(digest, &writer.history, &writer.frames);
            checkpoint::write(&opts.out.join(CHECKPOINT), &c)?;
        }
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    writer.flush_history()?;
    let summary = summarise(
        scene,
        &sim,
        &writer,
        wall,
        resumed_from_step,
        failure.as_ref(),
    );
    if let Some(w) = &summary.warning {
        eprintln!("warning: {w}");
    }
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    atomic::write(&opts.out.join("summary.json"), json.as_bytes())?;
    match failure {
        Some(failure) => Err(Error::NonFinite {
            failure,
            saved: opts.out.join("last_good.vtp"),
        }),
        None => Ok(summary),
    }
}

/// The summary of a run that has ended (finished or stopped by `failure`).
fn summarise(
    scene: &LoadedScene,
    sim: &Simulation,
    writer: &Writer,
    wall: f64,
    resumed_from_step: Option<u64>,
    failure: Option<&crate::error::NonFinite>,
) -> Summary {
    let dt = sim.dt;
    let warning = sim.bound_seen.filter(|&(b, _)| dt > b).map(|(b, t)| {
        format!(
            "the time step {dt} ns was above the stable bound {b} ns met at t = {t} ns, when contact formed during the run had stiffened the network; lower run.dt_fraction"
        )
    });
    let h = &writer.history;
    let last = h.rows.last().expect("row at t = 0");
    let raw_peak = |get: fn(&crate::measure::HistoryRow) -> f64| {
        h.rows
            .iter()
            .fold((f64::NEG_INFINITY, 0.0), |(best, t), r| {
                if get(r) > best {
                    (get(r), r.time_ns)
                } else {
                    (best, t)
                }
            })
    };
    let (px, tx) = raw_peak(|r| r.force_x_pN);
    let (py, ty) = raw_peak(|r| r.force_y_pN);
    let done = sim.state.step;
    let (broken, broken_xl) = last.broken.unwrap_or((0, 0));
    let counters = h
        .columns
        .counters
        .iter()
        .cloned()
        .zip(last.counters.iter().copied())
        .collect();
    let checks = crate::measure::RunChecks::of(h, warning.is_some(), failure.is_some());
    Summary {
        engine: crate::ENGINE.to_string(),
        checks,
        title: scene.title.clone(),
        scene: scene.path.display().to_string(),
        threads: rayon::current_num_threads(),
        steps: done,
        dt_ns: dt,
        dt_bound_ns: sim.time_step.bound,
        dt_bound_lowest_ns: sim.bound_seen.map(|b| b.0),
        dt_bound_lowest_time_ns: sim.bound_seen.map(|b| b.1),
        warning,
        simulated_ns: sim.state.t,
        wall_s: wall,
        steps_per_s: done as f64 / wall,
        ns_per_node_step: wall * 1e9 / (done.max(1) as f64 * sim.model.net.nodes() as f64),
        peak_force_x_pN: px,
        peak_force_x_time_ns: tx,
        peak_force_y_pN: py,
        peak_force_y_time_ns: ty,
        final_force_x_pN: last.force_x_pN,
        final_force_y_pN: last.force_y_pN,
        work_end_zJ: last.work_zJ,
        grip_work_end_zJ: last.grip_work_zJ,
        energy_residual_end_zJ: last.energy_residual_zJ,
        broken_bonds: broken as usize,
        broken_crosslinks: broken_xl as usize,
        counters,
        vtk_frames: writer.frames.len(),
        resumed_from_step,
        stopped: failure.map(|nf| {
            format!(
                "non-finite force at step {} (t = {} ns), node {}, {}",
                nf.step, nf.time, nf.node, nf.effect
            )
        }),
        derived: sim.derived(),
    }
}
