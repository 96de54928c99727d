//! The run loop of `perinet run`: steps the simulation, writes `history.csv`, VTK frames with
//! their `.pvd` series and `summary.json`, and shows progress. All checks that can fail on
//! user input happen before the output folder is touched.

use super::Simulation;
use crate::error::{Error, Result};
use crate::io::{atomic, checkpoint, dump, vtk};
use crate::measure::HistoryRow;
use crate::model::{Derived, Model};
use crate::scene::LoadedScene;
use std::io::IsTerminal;
use std::ops::ControlFlow;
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

#[derive(Debug, Clone, serde::Serialize)]
#[allow(non_snake_case)] // unit suffixes name the columns: force_x_pN, work_zJ
pub struct Summary {
    pub title: String,
    pub scene: String,
    pub threads: usize,
    pub steps: u64,
    pub dt_ns: f64,
    pub dt_bound_ns: Option<f64>,
    /// Lowest bound met during the run (at vdW list rebuilds) and when (ns).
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
    pub neighbour_rebuilds: u64,
    pub vtk_frames: usize,
    /// Step of the checkpoint this run continued from, if it resumed.
    pub resumed_from_step: Option<u64>,
    pub stopped: Option<String>,
    pub derived: Derived,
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
    fn new(ls: &LoadedScene, dt: f64, steps: u64) -> Self {
        let o = &ls.scene.output;
        let to_steps = |t: f64| ((t / dt).round() as u64).min(steps);
        // A frame time is the first step at or after it, by the rule that sets the step
        // count (model.rs): `vtk_times = [duration]` is then the last step, not the one before.
        let at_time = |t: f64| ((t / dt - 1e-9).ceil().max(0.0) as u64).min(steps);
        let mut vtk_steps: Vec<u64> = o.vtk_times.iter().map(|&t| at_time(t)).collect();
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
        self.vtk && self.frame(step, last)
    }
    /// A frame is due (VTK when `output.vtk`, the LAMMPS dump when `output.lammps_dump`).
    fn frame(&self, step: u64, last: u64) -> bool {
        step == 0
            || step == last
            || (self.vtk_every > 0 && step.is_multiple_of(self.vtk_every))
            || self.vtk_steps.binary_search(&step).is_ok()
    }
}

struct Writer {
    out: PathBuf,
    rows: Vec<HistoryRow>,
    frames: Vec<(f64, PathBuf)>,
    dump: Option<dump::DumpWriter>,
}

impl Writer {
    fn new(out: &Path) -> Result<Self> {
        std::fs::create_dir_all(out.join("vtk")).map_err(|e| Error::io(out, e))?;
        Ok(Writer {
            out: out.to_path_buf(),
            rows: Vec::new(),
            frames: Vec::new(),
            dump: None,
        })
    }

    fn flush_history(&self) -> Result<()> {
        let mut text = String::with_capacity(256 * (self.rows.len() + 1));
        text.push_str(HistoryRow::HEADER);
        text.push('\n');
        for r in &self.rows {
            text.push_str(&r.csv());
            text.push('\n');
        }
        atomic::write(&self.out.join("history.csv"), text.as_bytes())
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
            vtk::write_pvd(&self.out.join("run.pvd"), &self.frames)
                .map_err(|e| Error::Other(e.to_string()))?;
        }
        Ok(())
    }
}

/// Writes the current state of a simulation as one `.vtp`.
pub fn write_frame(sim: &Simulation, path: &Path) -> Result<()> {
    let m = &sim.model;
    let n = m.net.nodes();
    let disp = sim.displacement();
    let damage = m
        .bonds
        .as_ref()
        .map_or_else(|| vec![0.0; n], |b| b.damage(n));
    let intact = intact_bonds(m);
    let frame = vtk::VtkFrame {
        time: sim.state.t,
        positions: &sim.state.x,
        displacement: &disp,
        velocity: &sim.state.v,
        force: &sim.state.f,
        damage: &damage,
        fibre: &m.net.fibre,
        intact: intact.as_ref().map(|(next, xl)| vtk::Intact {
            next_intact: next,
            crosslinks: xl,
        }),
    };
    vtk::write_vtp(path, &m.net.offsets, &frame).map_err(|e| Error::Other(e.to_string()))
}

/// Per node, whether its fibre bond to the next node is intact, and the node pairs of the
/// intact crosslink bonds: what a frame's cells follow.
type IntactBonds = (Vec<bool>, Vec<(u32, u32)>);

/// The intact bonds of the model (None without bonds: whole fibres are drawn).
fn intact_bonds(m: &Model) -> Option<IntactBonds> {
    use crate::network::topology::BondKind;
    let b = m.bonds.as_ref()?;
    let n = m.net.nodes();
    let next = (0..n)
        .map(|i| {
            i + 1 < n
                && b.between(i, i + 1)
                    .is_some_and(|k| b.kind[k] == BondKind::Fibre && !b.is_broken(k))
        })
        .collect();
    let crosslinks = (0..b.len())
        .filter(|&k| b.kind[k] == BondKind::Crosslink && !b.is_broken(k))
        .map(|k| b.pairs[k])
        .collect();
    Some((next, crosslinks))
}

/// Opens the scene's LAMMPS dump in `out`: new, or cut back to the frames up to the step a
/// resumed run continues from.
fn open_dump(
    ls: &LoadedScene,
    out: &Path,
    resume: Option<u64>,
) -> Result<Option<dump::DumpWriter>> {
    let Some(name) = &ls.scene.output.lammps_dump else {
        return Ok(None);
    };
    let path = out.join(name);
    Ok(Some(match resume {
        Some(step) => dump::DumpWriter::resume(&path, step)?,
        None => dump::DumpWriter::create(&path)?,
    }))
}

/// Appends the current state to the LAMMPS dump.
fn write_dump(sim: &Simulation, w: &mut dump::DumpWriter) -> Result<()> {
    let m = &sim.model;
    let n = m.net.nodes();
    let damage = m
        .bonds
        .as_ref()
        .map_or_else(|| vec![0.0; n], |b| b.damage(n));
    let mol: Vec<u32> = m.net.fibre.iter().map(|f| f + 1).collect();
    w.append(&dump::DumpFrame {
        step: sim.state.step,
        bounds: dump::bounds(m.net.bounds, &sim.state.x),
        mol: &mol,
        atom_type: &dump::atom_types(&m.volume, &m.mass),
        x: &sim.state.x,
        v: &sim.state.v,
        f: &sim.state.f,
        damage: &damage,
    })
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
pub fn run(ls: &LoadedScene, opts: &RunOptions) -> Result<Summary> {
    run_observed(ls, opts, &mut |_| {})
}

/// As [`run`], and calls `observer` with the simulation at every history row (t = 0
/// included), for measurements a study adds without touching the engine (e.g. the lateral
/// contraction of S5).
pub fn run_observed(
    ls: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) + Send),
) -> Result<Summary> {
    run_controlled(ls, opts, &mut |sim| {
        observer(sim);
        ControlFlow::Continue(())
    })
}

/// As [`run_observed`], and the observer decides at every history row whether the run goes
/// on (progress reports, Ctrl-C in Python). `ControlFlow::Break(reason)` stops the run at
/// that row: it writes its history, a checkpoint when the scene asks for checkpoints (so
/// `--resume` continues from there), and a summary whose `stopped` gives the reason and the
/// step, then returns [`Error::Stopped`].
pub fn run_controlled(
    ls: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) -> ControlFlow<String> + Send),
) -> Result<Summary> {
    super::with_threads(opts.threads, || run_in_pool(ls, opts, observer))?
}

fn run_in_pool(
    ls: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) -> ControlFlow<String> + Send),
) -> Result<Summary> {
    let model = Model::build(ls)?;
    let steps = model.derived.steps;
    let dt = model.derived.dt;
    if let (Some(b), true) = (
        model.derived.dt_bound,
        dt > model.derived.dt_bound.unwrap_or(f64::INFINITY),
    ) {
        eprintln!("warning: time step {dt} ns is above the stable bound {b} ns (allow_unstable_dt = true)");
    }
    let schedule = Schedule::new(ls, dt, steps);
    let digest = checkpoint::digest(&serde_json::to_string(&ls.scene).expect("scene serialises"));
    let saved = if opts.resume && opts.out.join(CHECKPOINT).exists() {
        let c = checkpoint::read(&opts.out.join(CHECKPOINT))?;
        if c.scene_digest != digest {
            return Err(Error::Other(format!(
                "{}: the checkpoint in {} is of another scene; remove it or choose another --out",
                ls.path.display(),
                opts.out.display()
            )));
        }
        Some(c)
    } else {
        None
    };
    let mut writer = Writer::new(&opts.out)?;
    let started = Instant::now();
    let mut sim = Simulation::new(model);
    let resumed_from_step = saved.as_ref().map(|c| c.step);
    // Set when the observer stops the run: the reason.
    let mut halt: Option<String> = None;
    writer.dump = open_dump(ls, &opts.out, saved.as_ref().map(|c| c.step))?;
    match saved {
        Some(c) => {
            sim.restore(&c)?;
            writer.rows = c.rows;
            writer.frames = c.frames;
        }
        None => {
            let first = sim.sample();
            halt = observer(&sim).break_value();
            writer.rows.push(first);
            if schedule.vtk(0, steps) {
                writer.frame(&sim, "frame_000000.vtp", true)?;
            }
            if let Some(d) = writer.dump.as_mut() {
                write_dump(&sim, d)?;
            }
        }
    }
    let bar = progress(steps, opts.quiet);
    bar.set_position(sim.state.step);
    let mut stopped = None;
    let mut failure = None;
    while halt.is_none() && sim.state.step < steps {
        if let Err(nf) = sim.step() {
            let saved = opts.out.join("last_good.vtp");
            writer.frame(&sim, "last_good.vtp", false)?;
            stopped = Some(format!(
                "non-finite force at step {} (t = {} ns), node {}, {}",
                nf.step, nf.time, nf.node, nf.effect
            ));
            failure = Some(Error::NonFinite {
                step: nf.step,
                time: nf.time,
                node: nf.node,
                effect: nf.effect,
                saved,
            });
            break;
        }
        let s = sim.state.step;
        if schedule.history(s, steps) {
            let row = sim.sample();
            halt = observer(&sim).break_value();
            writer.rows.push(row);
            bar.set_position(s);
            bar.set_message(format!(
                "strain {:.3}  broken {}",
                row.strain, row.broken_bonds
            ));
        }
        if schedule.vtk(s, steps) {
            writer.frame(&sim, &format!("frame_{s:06}.vtp"), true)?;
            writer.flush_history()?;
        }
        if let (Some(d), true) = (writer.dump.as_mut(), schedule.frame(s, steps)) {
            write_dump(&sim, d)?;
        }
        let halted = halt.is_some() && schedule.checkpoint_every > 0 && s < steps;
        if schedule.checkpoint(s, steps) || halted {
            writer.flush_history()?;
            let c = sim.checkpoint(digest, &writer.rows, &writer.frames);
            checkpoint::write(&opts.out.join(CHECKPOINT), &c)?;
        }
    }
    // A stop at the last step is a finished run.
    if let (Some(reason), true) = (&halt, sim.state.step < steps) {
        let (step, time) = (sim.state.step, sim.state.t);
        stopped = Some(format!(
            "{reason} at step {step} of {steps} (t = {time} ns)"
        ));
        failure = Some(Error::Stopped {
            reason: reason.clone(),
            step,
            time,
        });
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    writer.flush_history()?;
    let warning = sim.bound_seen.filter(|&(b, _)| dt > b).map(|(b, t)| {
        format!(
            "the time step {dt} ns was above the stable bound {b} ns met at t = {t} ns, when vdW contact had stiffened the network; lower run.dt_fraction"
        )
    });
    if let Some(w) = &warning {
        eprintln!("warning: {w}");
    }
    let rows = &writer.rows;
    let last = *rows.last().expect("row at t = 0");
    let peak = |get: fn(&HistoryRow) -> f64| {
        rows.iter().fold((f64::NEG_INFINITY, 0.0), |(best, t), r| {
            if get(r) > best {
                (get(r), r.time_ns)
            } else {
                (best, t)
            }
        })
    };
    let (px, tx) = peak(|r| r.force_x_pN);
    let (py, ty) = peak(|r| r.force_y_pN);
    let done = sim.state.step;
    let summary = Summary {
        title: ls.scene.title.clone(),
        scene: ls.path.display().to_string(),
        threads: rayon::current_num_threads(),
        steps: done,
        dt_ns: dt,
        dt_bound_ns: sim.model.derived.dt_bound,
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
        broken_bonds: last.broken_bonds,
        broken_crosslinks: last.broken_crosslinks,
        neighbour_rebuilds: last.neighbour_rebuilds,
        vtk_frames: writer.frames.len(),
        resumed_from_step,
        stopped,
        derived: sim.model.derived.clone(),
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    atomic::write(&opts.out.join("summary.json"), json.as_bytes())?;
    match failure {
        Some(e) => Err(e),
        None => Ok(summary),
    }
}
